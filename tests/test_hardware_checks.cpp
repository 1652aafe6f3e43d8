// Structural damping, the bare arm and the benefit over it, modal convergence (hardware_checks.hpp).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "absorber/analysis/calibration.hpp"
#include "absorber/model/coefficients.hpp"
#include "absorber/search/hardware_checks.hpp"
#include "absorber/search/optimize.hpp"
#include "absorber/search/robust.hpp"
#include "analysis/model_batch.hpp"
#include "dynamics/exact_model.hpp"
#include "test_helpers.hpp"

namespace absorber {
namespace {

// The arm alone, joints at rest, hit at t = 0.5 s: a damped linear oscillator in each mode.
Scenario bare_quiet(const std::string& model, double zeta, double t_end) {
  Scenario s = test_support::quiet_scenario(t_end);
  s.model = model;
  s.absorber.enabled = false;
  s.arm.link_damping_ratio = zeta;
  s.impact.speed_m_s = 100.0;  // a peak of a few cm: well above the 1 cm threshold
  return s;
}

// Reference: the closed form of a damped oscillator hit at rest, x(tau) = v / wd e^(-z w tau)
// sin(wd tau); t_a is the last time |x| >= threshold, found by a fine scan and bisection.
double closed_form_attenuation_time(double v, double w, double z, double thr, double horizon) {
  const double wd = w * std::sqrt(1.0 - z * z);
  auto x = [&](double t) { return std::abs(v / wd * std::exp(-z * w * t) * std::sin(wd * t)) - thr; };
  const double dt = 2.0 * M_PI / wd / 400.0;
  double last = -1.0;
  for (double t = 0.0; t < horizon; t += dt)
    if (x(t) >= 0.0) last = t;
  double a = last, b = last + dt;  // x(a) >= 0 > x(b)
  for (int i = 0; i < 60; ++i) {
    const double m = 0.5 * (a + b);
    (x(m) >= 0.0 ? a : b) = m;
  }
  return a;
}

TEST(HardwareChecks, DampedBareArmMatchesTheClosedFormOfADampedOscillator) {
  for (const char* model_name : {"paper", "exact"}) {
    for (double zeta : {0.002, 0.01}) {
      const Model m = build_model(bare_quiet(model_name, zeta, 20.0));
      Workspace ws(m);
      const SimulationResult r = simulate(m, ws, std::nullopt, {});
      ASSERT_TRUE(r.ok) << r.failure;
      // The one-mode arm: m11 phi'' + c11 phi' + k11 phi = 0 with phi(l2) the tip deflection
      // (u1(l2) = 1), and c11 = 2 zeta sqrt(k11 m11) by construction of the damping ratio.
      const double w = r.omega_phi_rad_s;
      const double ta = closed_form_attenuation_time(r.impact.dphi_rate_m_s, w, zeta, m.threshold_m(), 19.5);
      EXPECT_FALSE(r.metrics.attenuation.censored);
      EXPECT_NEAR(r.metrics.attenuation.time_s, ta, 1e-3) << model_name << " zeta " << zeta;
      // The bare arm the model carries is this very run.
      EXPECT_NEAR(m.uncontrolled().attenuation_time_s, r.metrics.attenuation.time_s, 1e-12);
      EXPECT_NEAR(m.uncontrolled().residual_deflection_m, r.metrics.residual_deflection_m, 1e-15);
    }
  }
}

TEST(HardwareChecks, PerModeDampingIsTheLinearBeamsModalDamping) {
  // Two modes with their own damping ratios; the linear beam's modes (the generalised eigenproblem
  // of the state matrix of M x'' + D x' + K x = 0, an independent computation) carry exactly them.
  Scenario s = bare_quiet("exact", 0.0, 4.0);
  s.modes = 2;
  s.arm.modal_damping_ratios = {0.01, 0.03};
  s.impact.speed_m_s = 1.0;  // linear: foreshortening terms ~ (eta / l)^2 negligible
  const Model m = build_model(s);
  const ExactArm arm(m, std::nullopt);
  const int N = arm.modes();
  std::vector<double> zero(static_cast<std::size_t>(arm.dofs()), 0.0);
  const Eigen::MatrixXd M = arm.flexible_mass_matrix(zero.data()).topLeftCorner(N, N);
  const Eigen::MatrixXd K = arm.stiffness().topLeftCorner(N, N), D = arm.damping().topLeftCorner(N, N);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * N, 2 * N);
  A.topRightCorner(N, N).setIdentity();
  A.bottomLeftCorner(N, N) = -M.ldlt().solve(K);
  A.bottomRightCorner(N, N) = -M.ldlt().solve(D);
  Eigen::EigenSolver<Eigen::MatrixXd> es(A);
  std::vector<std::pair<double, double>> modes;  // (|lambda|, zeta) of each conjugate pair
  for (int i = 0; i < 2 * N; ++i) {
    const std::complex<double> l = es.eigenvalues()(i);
    if (l.imag() > 0.0) modes.emplace_back(std::abs(l), -l.real() / std::abs(l));
  }
  std::sort(modes.begin(), modes.end());
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_NEAR(modes[0].second, 0.01, 1e-6);
  EXPECT_NEAR(modes[1].second, 0.03, 1e-6);

  // The simulated tip response against the modal solution x(t) = Re(V e^(Lambda t) V^-1 x0) from
  // the velocity the impact gives.
  Workspace ws(m);
  SimulateOptions o;
  o.record = true;
  const SimulationResult r = simulate(m, ws, std::nullopt, o);
  ASSERT_TRUE(r.ok) << r.failure;
  std::vector<double> eta(static_cast<std::size_t>(arm.dofs()), 0.0), eta_dot(eta.size(), 0.0);
  arm.apply_impact(JointState{}, eta.data(), eta_dot.data());
  Eigen::VectorXcd x0 = Eigen::VectorXcd::Zero(2 * N);
  for (int i = 0; i < N; ++i) x0(N + i) = eta_dot[static_cast<std::size_t>(i)];
  const Eigen::MatrixXcd V = es.eigenvectors();
  const Eigen::VectorXcd c = V.partialPivLu().solve(x0);
  std::vector<double> u_tip(static_cast<std::size_t>(N));  // delta(l2) = sum u_i(l2) eta_i (linear part)
  for (int i = 0; i < N; ++i) {
    std::vector<double> unit(static_cast<std::size_t>(arm.dofs()), 0.0);
    unit[static_cast<std::size_t>(i)] = 1e-9;  // small: the foreshortening term is quadratic
    u_tip[static_cast<std::size_t>(i)] = arm.tip_deflection(unit.data()) / 1e-9;
  }
  double peak = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < r.response.t_s.size(); ++k) {
    const double tau = r.response.t_s[k] - s.impact.time_s;
    if (tau <= 0.0) continue;
    const Eigen::VectorXcd x = V * (c.array() * (es.eigenvalues().array() * tau).exp()).matrix();
    double tip = 0.0;
    for (int i = 0; i < N; ++i) tip += x(i).real() * u_tip[static_cast<std::size_t>(i)];
    peak = std::max(peak, std::abs(tip));
    worst = std::max(worst, std::abs(tip - r.response.endpoint_deflection_m[k]));
  }
  ASSERT_GT(peak, 0.0);
  EXPECT_LT(worst / peak, 1e-4);  // integration at rtol 1e-6 over a few hundred periods
}

TEST(HardwareChecks, TheShorthandDampsEveryMode) {
  Scenario a = bare_quiet("exact", 0.005, 2.0), b = a;
  a.modes = b.modes = 2;
  b.arm.link_damping_ratio = 0.0;
  b.arm.modal_damping_ratios = {0.005, 0.005};
  const Model ma = build_model(a), mb = build_model(b);
  // The same ratios by either key: the same damping matrix, so the same run to the bit.
  EXPECT_EQ(ma.uncontrolled().attenuation_time_s, mb.uncontrolled().attenuation_time_s);
  EXPECT_EQ(ma.uncontrolled().residual_deflection_m, mb.uncontrolled().residual_deflection_m);
  // A mode beyond the list takes the shorthand.
  Scenario c = a;
  c.arm.modal_damping_ratios = {0.005};
  EXPECT_EQ(build_model(c).uncontrolled().residual_deflection_m, ma.uncontrolled().residual_deflection_m);
}

// The main job's optimum (bounds/paper.json) in its calibrated scenario, 10 s after the impact.
Scenario main_job_scenario(double zeta) {
  Scenario s = bounds_scenario(read_json_file(std::string(ABSORBER_SOURCE_DIR) + "/bounds/paper.json"));
  s.simulation.t_end_s = 20.0;
  s.metrics.residual_window_s = 2.0;
  s.arm.link_damping_ratio = zeta;
  return s;
}
const AbsorberDesign kMainOptimum{0.05, 0.000999955, 0.1, 0.7409722};

TEST(HardwareChecks, ADesignWorseThanTheBareArmIsFlagged) {
  // At 0.2 % link damping the optimum still beats the bare arm (3.50 s against 4.78 s with the
  // full horizon); at 1 % the bare arm alone settles first (0.96 s against 1.09 s).
  for (const auto& [zeta, worse] : {std::pair{0.002, false}, std::pair{0.01, true}}) {
    const Model m = build_model(main_job_scenario(zeta));
    Workspace ws(m);
    const SimulationResult r = simulate(m, ws, kMainOptimum, {});
    ASSERT_TRUE(r.ok);
    const Benefit b = benefit_over_bare_arm(m, r.metrics);
    EXPECT_EQ(b.worse_than_bare_arm, worse) << zeta;
    EXPECT_EQ(b.bound, "exact");
    // Closed forms of the definitions.
    EXPECT_DOUBLE_EQ(b.ratio_to_bare_arm, r.metrics.attenuation.time_s / m.uncontrolled().attenuation_time_s);
    EXPECT_DOUBLE_EQ(b.time_saved_s, m.uncontrolled().attenuation_time_s - r.metrics.attenuation.time_s);
    EXPECT_EQ(b.message.find("WORSE THAN THE BARE ARM") != std::string::npos, worse);
    // The ratio objective is t_a over the bare arm's.
    EXPECT_DOUBLE_EQ(objective_value(m, r.metrics, ObjectiveKind::RatioToBareArm), b.ratio_to_bare_arm);
  }
  // Undamped, the bare arm never settles: the benefit is a bound.
  const Model m0 = build_model(main_job_scenario(0.0));
  Workspace ws(m0);
  const Benefit b0 = benefit_over_bare_arm(m0, simulate(m0, ws, kMainOptimum, {}).metrics);
  EXPECT_EQ(b0.bound, "ratio at most");
  EXPECT_FALSE(b0.worse_than_bare_arm);
}

TEST(HardwareChecks, ModalConvergenceReRunsEachModeCountAsItsOwnCalibratedModel) {
  const Model m = build_model(main_job_scenario(0.002));
  const ModalConvergence c = modal_convergence(m, kMainOptimum, 1, 2);
  ASSERT_EQ(c.runs.size(), 2u);
  EXPECT_EQ(c.runs[0].modes, 1);
  EXPECT_EQ(c.runs[1].modes, 2);
  // Each run equals an independent build of its model (the same calibration target) to the bit.
  Scenario s2 = main_job_scenario(0.002);
  s2.modes = 2;
  const Model m2 = build_model(s2);
  Workspace ws(m2);
  const SimulationResult r2 = simulate(m2, ws, kMainOptimum, {});
  EXPECT_EQ(c.runs[1].design.metrics.attenuation.time_s, r2.metrics.attenuation.time_s);
  EXPECT_EQ(c.runs[1].impact_speed_m_s, m2.impact_speed_m_s());
  EXPECT_NEAR(c.runs[1].bare_arm.peak_endpoint_deflection_m, 0.0881, 0.0881e-3);  // calibrated: within 0.1 %
  // The verdict is the stated rule on those numbers.
  const double t1 = c.runs[0].design.metrics.attenuation.time_s, t2 = c.runs[1].design.metrics.attenuation.time_s;
  const double w = compute_coefficients(m, kMainOptimum).omega_phi_rad_s;
  EXPECT_DOUBLE_EQ(c.tolerance_s, std::max(kModalConvergenceTolerance * t1, M_PI / w));
  const bool agree = !c.runs[1].design.metrics.attenuation.censored && std::abs(t2 - t1) <= c.tolerance_s;
  EXPECT_EQ(c.converged, agree);
  // Beyond the accepted modes nothing runs, and the message says so.
  Scenario s3 = main_job_scenario(0.002);
  s3.modes = kMaxModesAccepted;
  const ModalConvergence none = modal_convergence(build_model(s3), kMainOptimum, 2, 2);
  EXPECT_EQ(none.runs.size(), 1u);
  EXPECT_FALSE(none.converged);
  EXPECT_EQ(none.skipped_modes.size(), 2u);
}

// The calibration's stopping rule (docs/model.md, "The calibrated scenario") on a peak with noise
// above its tolerance: the secant from 0.3 m/s, stopped at the first iterate within 1e-5 of the
// target, or at the first one no better than the best once the best is within 0.1 %. The bare-arm
// runs are replaced by a synthetic peak, affine in the speed plus a deterministic ripple of 3e-4
// of the target (the size of the noise the one-mode crest fit once gave several modes) whose
// slope dominates near the target, as noise does: fed to the calibration's steps. Reference:
// this independent loop over the same function (the stated rule); the calibration must end on
// the same iterate and keep the same (best) speed, bit for bit.
TEST(HardwareChecks, CalibrationInNoiseStopsAtTheFirstIterateNoBetterThanItsBest) {
  Scenario s = bounds_scenario(read_json_file(std::string(ABSORBER_SOURCE_DIR) + "/bounds/paper.json"));
  const double target = *s.impact.target_peak_m, tol = std::min(1e-4, std::max(1e-6, 10.0 * s.simulation.rtol));
  const auto peak = [](double v) { return 1.9e-4 * v + 2e-6 + 3e-4 * 0.088 * std::sin(1e3 * v); };
  double v0 = 0.3, p0 = peak(v0), v1 = v0 * target / p0;
  double best_v = v0, best_err = std::abs(p0 / target - 1.0);
  int iterates = 0;
  bool by_tolerance = false, by_stall = false;
  while (iterates < 12) {
    ++iterates;
    const double p1 = peak(v1), err = std::abs(p1 / target - 1.0);
    const bool better = err < best_err;
    if (better) best_err = err, best_v = v1;
    if (err < tol) { by_tolerance = true; break; }
    if (!better && best_err <= 1e-3) { by_stall = true; break; }
    const double v2 = v1 + (target - p1) * (v1 - v0) / (p1 - p0);
    v0 = v1, p0 = p1, v1 = v2;
  }
  ASSERT_TRUE(by_stall) << "this ripple no longer exercises the noise rule (tolerance reached: " << by_tolerance << ")";
  ASSERT_FALSE(s.metrics.threshold_relative);  // else the reference would take one more run
  detail::Calibration c(s);
  int runs = 0;
  while (!c.done() && runs < 20) {
    SimulationResult r;
    r.ok = true;
    r.metrics.peak_endpoint_deflection_m = peak(c.pending().impact_speed_m_s());
    c.take(r);
    ++runs;
  }
  ASSERT_TRUE(c.done());
  EXPECT_EQ(c.model().impact_speed_m_s(), best_v);
  EXPECT_EQ(c.model().calibration_iterations(), iterates);
  EXPECT_EQ(runs, iterates + 1);  // the first peak, then one run an iterate; the best's run is the reference
}

// With several modes the peak is the maximum of the endpoint's signal between step points, not a
// one-mode sinusoid through a step point (which the higher modes' rates inflated, by about 4 % with
// two modes). Reference: an independent estimate, the maximum of the recorded response on a grid
// of 8000 samples a first-mode period from the integrator's degree-5 dense output. The grid's own
// error is at most 1 - cos(pi / 457) = 2.4e-5 (457 samples a third-mode period, a crest halfway
// between two); the tolerances are that plus the measured gap of the cubic between step points
// (5e-7 with two modes, 5e-5 with three, on runs to 20 s), with a margin. And the calibration then
// reaches its 1e-5 tolerance in four bare-arm runs at most (three secant iterates), as with one mode.
TEST(HardwareChecks, SeveralModesPeakIsTheResponsesMaximumAndCalibrates) {
  for (int modes : {2, 3}) {
    Scenario s = bounds_scenario(read_json_file(std::string(ABSORBER_SOURCE_DIR) + "/bounds/paper.json"));
    s.modes = modes;
    s.impact.time_s = 1.0;  // a short run (the grid holds every sample): 3 s after the impact
    s.simulation.t_end_s = 4.0;
    s.metrics.residual_window_s = 1.0;
    s.simulation.samples_per_period = 8000;
    const Model m = build_model(s);
    EXPECT_NEAR(m.uncontrolled().peak_endpoint_deflection_m / *s.impact.target_peak_m, 1.0, 1e-5) << modes << " modes";
    EXPECT_LE(m.calibration_iterations(), 3) << modes << " modes";
    SimulateOptions o;
    o.record = true;
    Workspace ws(m);
    const SimulationResult r = simulate(m, ws, std::nullopt, o);
    ASSERT_TRUE(r.ok) << r.failure;
    double grid_max = 0.0;
    for (double d : r.response.endpoint_deflection_m) grid_max = std::max(grid_max, std::abs(d));
    EXPECT_NEAR(r.metrics.peak_endpoint_deflection_m / grid_max, 1.0, modes == 2 ? 3e-5 : 2e-4) << modes << " modes";
  }
}

TEST(HardwareChecks, DampingTableRowsAreTheirOwnScenarios) {
  const Model m = build_model(main_job_scenario(0.0));
  const std::vector<DampingRow> rows = damping_sensitivity(m, kMainOptimum, {0.002, 0.01}, 2);
  ASSERT_EQ(rows.size(), 2u);
  for (const DampingRow& r : rows) {
    ASSERT_TRUE(r.ok) << r.failure;
    const Model mz = build_model(main_job_scenario(r.link_damping_ratio));
    EXPECT_EQ(r.bare_arm.attenuation_time_s, mz.uncontrolled().attenuation_time_s);
  }
  EXPECT_FALSE(rows[0].benefit.worse_than_bare_arm);
  EXPECT_TRUE(rows[1].benefit.worse_than_bare_arm);
}

TEST(HardwareChecks, ModalDampingRatiosAreChecked) {
  using test_support::bounds_error_at;
  auto at = [](const nlohmann::json& arm) {
    try {
      parse_scenario({{"arm", arm}});
    } catch (const InputError& e) {
      return e.where();
    }
    return std::string("no error");
  };
  EXPECT_EQ(at({{"modal_damping_ratios", {0.01, 1.5}}}), "/arm/modal_damping_ratios/1");
  EXPECT_EQ(at({{"modal_damping_ratios", 0.01}}), "/arm/modal_damping_ratios");
  EXPECT_EQ(at({{"modal_damping_ratios", {0.01, "x"}}}), "/arm/modal_damping_ratios/1");
  EXPECT_EQ(at({{"modal_damping_ratios", {0.01, 0.02}}}), "no error");
  // Round trip through the scenario's JSON.
  const Scenario s = parse_scenario({{"arm", {{"modal_damping_ratios", {0.01, 0.02}}}}});
  EXPECT_EQ(parse_scenario(to_json(s)).arm.modal_damping_ratios, (std::vector<double>{0.01, 0.02}));
  EXPECT_DOUBLE_EQ(s.arm.damping_ratio(1), 0.02);
  EXPECT_DOUBLE_EQ(s.arm.damping_ratio(2), 0.0);
}

TEST(HardwareChecks, DottedSetReachesAnyScenarioKey) {
  Scenario s;
  apply_override(s, "arm.tip_mass_kg=0.5");
  EXPECT_DOUBLE_EQ(s.arm.tip_mass_kg, 0.5);
  apply_override(s, "arm.modal_damping_ratios=[0.01,0.02]");
  EXPECT_EQ(s.arm.modal_damping_ratios, (std::vector<double>{0.01, 0.02}));
  apply_override(s, "simulation.integrator=cvode-adams");
  EXPECT_EQ(s.simulation.integrator, IntegratorKind::CvodeAdams);
  auto error = [&](const std::string& a) {
    try {
      Scenario t;
      apply_override(t, a);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("arm.link_damping_ratio=2"), "--set arm.link_damping_ratio = 2: must be in [0, 1)");
  EXPECT_NE(error("arm.nope=1").find("nope"), std::string::npos);
  EXPECT_NE(error("arm..x=1").find("--set arm..x"), std::string::npos);
}

TEST(HardwareChecks, UncertaintyAcceptsALinkDampingRange) {
  nlohmann::json b = read_json_file(std::string(ABSORBER_SOURCE_DIR) + "/bounds/paper.json");
  b["uncertainty"] = {{"samples", 4}, {"link_damping_ratio", {{"lower", 0.0}, {"upper", 0.01}}}};
  const OptimizeProblem p = parse_bounds(b);
  ASSERT_TRUE(p.options.uncertainty.ranges[5]);
  const auto samples = draw_scenarios(p.options.uncertainty, p.scenario, 4, p.options.uncertainty.seed);
  ASSERT_EQ(samples.size(), 4u);
  std::set<double> seen;
  for (const ScenarioSample& x : samples) {
    EXPECT_GE(x.link_damping_ratio, 0.0);
    EXPECT_LT(x.link_damping_ratio, 0.01);
    seen.insert(x.link_damping_ratio);
    const Scenario sc = apply_sample(p.scenario, 500.0, x);
    EXPECT_EQ(sc.arm.link_damping_ratio, x.link_damping_ratio);
  }
  EXPECT_EQ(seen.size(), 4u);  // stratified: four different ratios
  b["uncertainty"]["link_damping_ratio"]["upper"] = 1.5;
  EXPECT_EQ(test_support::bounds_error_at(b), "/uncertainty/link_damping_ratio/upper");
}

int run_status(const std::string& cmd) {
  const int st = std::system((cmd + " > /dev/null 2>&1").c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(HardwareChecksCli, SimModalCheckReproducesTheRunWithThoseModes) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("absorber-hw-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "s.json") << to_json(main_job_scenario(0.002)).dump();
  const std::string design = " --set m3_kg=0.05 --set c2=0.000999955 --set rc3_m=0.1 --set r_m=0.7409722";
  const std::string base = std::string(ABSORBER_SIM) + " --quiet --scenario " + (d / "s.json").string() + design;
  ASSERT_EQ(run_status(base + " --modal-check=1 --out " + (d / "a").string()), 0);
  ASSERT_EQ(run_status(base + " --modes 2 --out " + (d / "b").string()), 0);
  const nlohmann::json a = read_json_file((d / "a" / "summary.json").string());
  const nlohmann::json b = read_json_file((d / "b" / "summary.json").string());
  const nlohmann::json& runs = a.at("modal_convergence").at("runs");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].at("attenuation_time_s").get<double>(), a.at("attenuation_time_s").get<double>());
  // The check's 2-mode run is absorber-sim's own 2-mode run (the same model, calibration, run).
  EXPECT_EQ(runs[1].at("modes").get<int>(), 2);
  EXPECT_EQ(runs[1].at("attenuation_time_s").get<double>(), b.at("attenuation_time_s").get<double>());
  EXPECT_EQ(runs[1].at("residual_deflection_m").get<double>(), b.at("residual_deflection_m").get<double>());
  // Every summary carries the bare arm of its own scenario and the benefit over it.
  EXPECT_EQ(b.at("bare_arm").at("modes").get<int>(), 2);
  EXPECT_EQ(runs[1].at("bare_arm").at("attenuation_time_s").get<double>(), b.at("bare_arm").at("attenuation_time_s").get<double>());
  EXPECT_DOUBLE_EQ(b.at("benefit").at("ratio_to_bare_arm").get<double>(),
                   b.at("attenuation_time_s").get<double>() / b.at("bare_arm").at("attenuation_time_s").get<double>());
  // Bad uses exit 2.
  EXPECT_EQ(run_status(base + " --modal-check=7"), 2);
  EXPECT_EQ(run_status(std::string(ABSORBER_SIM) + " --no-absorber --modal-check"), 2);
  fs::remove_all(d);
}

}  // namespace
}  // namespace absorber
