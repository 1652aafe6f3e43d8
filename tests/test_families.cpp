// The point absorbers (tmd, nes) in the modal and the exact model. References: the closed-form modal
// solution of the linear two-degree-of-freedom system, Warburton's (1982) optimum, the energy
// balance (an invariant), and the nonlinear energy sink's threshold (Vakakis, Gendelman).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/model/absorber_family.hpp"
#include "absorber/model/coefficients.hpp"
#include "absorber/search/polish.hpp"
#include "test_helpers.hpp"

namespace absorber {
namespace {

// No joint motion, no link damping, impact at 0.5 s, the calibrated impact.
Scenario point_scenario(AbsorberFamily family, double t_end = 3.0) {
  Scenario s = test_support::quiet_scenario(t_end);
  s.impact.target_peak_m = 0.0881;
  s.absorber.design.family = family;
  s.absorber.design.point.m_kg = 0.05;
  return s;
}

SimulationResult run(const Model& m, bool record, bool track = false) {
  Workspace ws(m);
  SimulateOptions o;
  o.record = record;
  o.track_energy = track;
  return simulate(m, ws, m.default_design(), o);
}

// The TMD's equations are the 2-DOF system M q'' + C q' + K q = 0 in q = (phi, z) with
// M = [[m11 + m u^2, m u], [m u, m]], K = diag(k11, k), C = diag(0, c) (w = u phi + z).
struct TwoDof {
  Eigen::Matrix2d M, K, C;
};
TwoDof two_dof(const Model& model, const PointAbsorberConstants& k) {
  const Coefficients arm = compute_coefficients(model, std::nullopt);
  TwoDof s;
  const double m = k.m_kg, u = k.u1r;
  s.M << arm.m11_kg + m * u * u, m * u, m * u, m;
  s.K << arm.k11_N_per_m, 0.0, 0.0, k.k_N_per_m;
  s.C << 0.0, 0.0, 0.0, k.c_N_s_per_m;
  return s;
}

TEST(Tmd, EigenvaluesMatchTheClosedFormOfTheTwoDofSystem) {
  // Reference: det(K - w^2 M) = 0 for the undamped system, a quadratic in w^2:
  // (m11 m) w^4 - (k11 m + k (m11 + m u^2)) w^2 + k11 k = 0 (M's determinant is m11 m).
  Scenario s = point_scenario(AbsorberFamily::Tmd);
  s.absorber.design.point.frequency_ratio = 0.97;
  s.absorber.design.point.damping_ratio = 0.0;
  const Model model = build_model(s);
  const PointAbsorberConstants k = point_absorber_constants(model, model.default_design().value());
  const Coefficients arm = compute_coefficients(model, std::nullopt);
  const double m = k.m_kg, u = k.u1r, m11 = arm.m11_kg, k11 = arm.k11_N_per_m, ka = k.k_N_per_m;
  const double a = m11 * m, b = -(k11 * m + ka * (m11 + m * u * u)), c = k11 * ka;
  const double disc = std::sqrt(b * b - 4 * a * c);
  const double w_low = std::sqrt((-b - disc) / (2 * a)), w_high = std::sqrt((-b + disc) / (2 * a));
  // The simulated equations' Jacobian (exact for a linear right-hand side up to rounding): its
  // eigenvalues must be +-i w_low, +-i w_high.
  RightHandSide f(model, model.default_design());
  ASSERT_EQ(f.size(), 4);
  Eigen::Matrix4d J;
  std::string err;
  for (int col = 0; col < 4; ++col) {
    double yp[4] = {0, 0, 0, 0}, ym[4] = {0, 0, 0, 0}, fp[4], fm[4];
    const double h = col < 2 ? 1e-3 : 1e-1;
    yp[col] = h;
    ym[col] = -h;
    ASSERT_TRUE(f(0.0, yp, fp, &err));
    ASSERT_TRUE(f(0.0, ym, fm, &err));
    for (int row = 0; row < 4; ++row) J(row, col) = (fp[row] - fm[row]) / (2 * h);
  }
  Eigen::EigenSolver<Eigen::Matrix4d> es(J);
  std::vector<double> w;
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(es.eigenvalues()(i).real(), 0.0, 1e-8 * w_high);
    if (es.eigenvalues()(i).imag() > 0) w.push_back(es.eigenvalues()(i).imag());
  }
  ASSERT_EQ(w.size(), 2u);
  std::sort(w.begin(), w.end());
  EXPECT_NEAR(w[0], w_low, 1e-8 * w_low);
  EXPECT_NEAR(w[1], w_high, 1e-8 * w_high);
}

TEST(Tmd, ImpulseResponseMatchesTheModalSolution) {
  // Reference: the state-space modal solution x(t) = V exp(Lambda (t - t_imp)) V^-1 x0 of the damped
  // 2-DOF system, with x0 the impact's velocity jump (h / m11 on phi, -u h / m11 on z: the mass's
  // own velocity does not jump). The simulated endpoint u1(l2) phi at every recorded sample.
  Scenario s = point_scenario(AbsorberFamily::Tmd, 2.0);
  s.simulation.rtol = 1e-13;
  // ARKStep: the samples are the recorded grid; the ensemble's quintic gives 1.2e-9 m here against
  // ARKStep's 8.6e-10 m at rtol 1e-13 (its cubic before, 6.6e-8 m).
  s.simulation.integrator = IntegratorKind::Verner98;
  const Model model = build_model(s);
  const SimulationResult r = run(model, true);
  ASSERT_TRUE(r.ok) << r.failure;
  ASSERT_TRUE(r.point_absorber.has_value());
  const TwoDof sys = two_dof(model, *r.point_absorber);
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A.topRightCorner<2, 2>() = Eigen::Matrix2d::Identity();
  A.bottomLeftCorner<2, 2>() = -sys.M.inverse() * sys.K;
  A.bottomRightCorner<2, 2>() = -sys.M.inverse() * sys.C;
  Eigen::EigenSolver<Eigen::Matrix4d> es(A);
  const Eigen::Matrix4cd V = es.eigenvectors();
  const Eigen::Vector4cd lam = es.eigenvalues();
  const double m11 = compute_coefficients(model, std::nullopt).m11_kg;
  const double h = r.impact.h(2);
  Eigen::Vector4cd x0(0.0, 0.0, h / m11, -r.point_absorber->u1r * h / m11);
  const Eigen::Vector4cd modal = V.partialPivLu().solve(x0);
  const double u_tip = r.coefficients.u1_tip, t_imp = s.impact.time_s;
  double worst = 0.0, peak = 0.0;
  for (std::size_t i = 0; i < r.response.t_s.size(); ++i) {
    const double t = r.response.t_s[i];
    double ref = 0.0;
    if (t > t_imp) {
      Eigen::Vector4cd e;
      for (int k = 0; k < 4; ++k) e(k) = modal(k) * std::exp(lam(k) * (t - t_imp));
      ref = u_tip * (V * e)(0).real();
    }
    peak = std::max(peak, std::abs(ref));
    worst = std::max(worst, std::abs(r.response.endpoint_deflection_m[i] - ref));
  }
  EXPECT_GT(peak, 0.05);
  EXPECT_LT(worst, 1e-8 * peak) << "worst deviation " << worst << " m of a " << peak << " m peak";
}

// The integral of delta^2 after the impact, from the recorded response (trapezoid).
double integral_of_delta_squared(const SimulationResult& r, double t_imp) {
  double sum = 0.0;
  for (std::size_t i = 1; i < r.response.t_s.size(); ++i) {
    if (r.response.t_s[i - 1] < t_imp) continue;
    const double a = r.response.endpoint_deflection_m[i - 1], b = r.response.endpoint_deflection_m[i];
    sum += 0.5 * (a * a + b * b) * (r.response.t_s[i] - r.response.t_s[i - 1]);
  }
  return sum;
}

TEST(Tmd, WarburtonsTuningMinimisesTheIntegralOfDeltaSquared) {
  // Reference: Warburton (1982), the optimum for an impulse on an undamped primary. The same
  // model (no joint motion, no link damping: exactly that system) minimised numerically over
  // (f, zeta) by the project's own polish (NLopt Sbplx) must land within 1 % of his formulas.
  Scenario s = point_scenario(AbsorberFamily::Tmd, 4.0);
  s.simulation.rtol = 1e-9;
  s.simulation.samples_per_period = 64;
  const Model base = build_model(s);
  const PointAbsorberConstants k0 = point_absorber_constants(base, base.default_design().value());
  auto J = [&](const std::vector<double>& x) {
    AbsorberDesign d = base.default_design().value();
    d.point.frequency_ratio = x[0];
    d.point.damping_ratio = x[1];
    Workspace ws(base);
    SimulateOptions o;
    o.record = true;
    const SimulationResult r = simulate(base, ws, d, o);
    return r.ok ? integral_of_delta_squared(r, s.impact.time_s) : HUGE_VAL;
  };
  PolishOptions po;
  po.max_evaluations = 300;
  po.xtol_rel = 1e-7;
  const std::vector<double> x0{1.0, 0.15};
  const PolishResult p = polish_minimize(po, Box{{0.85, 0.02}, {1.1, 0.3}}, J, x0, J(x0));
  EXPECT_NEAR(p.x[0], k0.warburton.frequency_ratio, 0.01 * k0.warburton.frequency_ratio);
  EXPECT_NEAR(p.x[1], k0.warburton.damping_ratio, 0.01 * k0.warburton.damping_ratio);
  // And Den Hartog's (harmonic) tuning is worse for the impulse than Warburton's.
  EXPECT_GT(J({k0.den_hartog.frequency_ratio, k0.den_hartog.damping_ratio}),
            J({k0.warburton.frequency_ratio, k0.warburton.damping_ratio}));
}

TEST(Families, EnergyBalanceHoldsForEachFamilyAndModel) {
  // Invariant: with the joints at rest (or free without torques), E(0) + (E after - E before the
  // impact) = E(end) + dissipated, to 1e-6 of the impact's input; link damping on, so both
  // dampers dissipate. The exact model with free joints takes the full impact of eq (18).
  struct Run {
    const char* model;
    MotionKind motion;
  };
  for (const Run& m : {Run{"paper", MotionKind::None}, Run{"exact", MotionKind::None}, Run{"exact", MotionKind::Free}})
    for (AbsorberFamily f : {AbsorberFamily::Rod2to1, AbsorberFamily::Tmd, AbsorberFamily::Nes}) {
      SCOPED_TRACE(std::string(m.model) + (m.motion == MotionKind::Free ? " free joints " : " ") + to_string(f));
      Scenario s = point_scenario(f, 4.0);
      s.model = m.model;
      s.motion = m.motion;
      if (m.motion == MotionKind::Free) {  // a stated impact speed: the calibration holds the joints
        s.impact.mode = ImpactMode::Full;
        s.impact.target_peak_m.reset();
        s.impact.speed_m_s = 0.5;
      }
      s.arm.link_damping_ratio = 0.002;
      if (f == AbsorberFamily::Rod2to1) s.absorber.design.c2_N_m_s_per_rad = 0.001;
      s.simulation.rtol = 1e-9;
      const Model model = build_model(s);
      const SimulationResult r = run(model, false, true);
      ASSERT_TRUE(r.ok) << r.failure;
      ASSERT_TRUE(r.energy.tracked);
      const EnergyBalance& e = r.energy;
      const double input = e.after_impact_J - e.before_impact_J;
      EXPECT_GT(input, 0.0);
      EXPECT_GT(e.dissipated_J, 0.1 * input);
      EXPECT_GT(e.absorber_dissipated_J, 0.0);  // the absorber's damper's part of it, the link's the rest
      EXPECT_LT(e.absorber_dissipated_J, e.dissipated_J);
      EXPECT_NEAR(e.initial_J + input, e.final_J + e.dissipated_J, 1e-6 * input);
    }
}

TEST(Families, ExactModelAgreesWithTheModalModelAtSmallAmplitude) {
  // Independent implementations: the exact model's point absorber (a mass on the beam's normal,
  // exact kinematics, automatic-differentiation oracle) linearises to the modal model's 2-DOF
  // equations (one mode, joints at rest). At a 1 mm impact the neglected terms are O(slope^2)
  // ~ 1e-5 of the response, so the endpoint histories agree to 1e-4 of the peak: the TMD's over
  // 1.5 s after the impact, the NES's over its first 0.3 s only (its strongly nonlinear exchange
  // amplifies any difference, ~10x per 0.2 s here: measured, the histories part after ~1 s).
  for (AbsorberFamily f : {AbsorberFamily::Tmd, AbsorberFamily::Nes}) {
    SCOPED_TRACE(to_string(f));
    Scenario s = point_scenario(f, f == AbsorberFamily::Tmd ? 2.0 : 0.8);
    s.impact.target_peak_m = 0.001;
    s.simulation.rtol = 1e-10;
    if (f == AbsorberFamily::Nes) s.absorber.design.point.k3_N_per_m3 = 1e9;  // so that the cubic spring acts at 1 mm
    const Model paper = build_model(s);
    s.model = "exact";
    s.impact.target_peak_m.reset();
    s.impact.speed_m_s = paper.impact_speed_m_s();
    const Model exact = build_model(s);
    const SimulationResult a = run(paper, true), b = run(exact, true);
    ASSERT_TRUE(a.ok && b.ok) << a.failure << b.failure;
    ASSERT_EQ(a.response.t_s.size(), b.response.t_s.size());
    double worst = 0.0, worst_stroke = 0.0, stroke = 0.0;
    for (std::size_t i = 0; i < a.response.t_s.size(); ++i) {
      worst = std::max(worst, std::abs(a.response.endpoint_deflection_m[i] - b.response.endpoint_deflection_m[i]));
      worst_stroke = std::max(worst_stroke, std::abs(a.response.beta_rad[i] - b.response.beta_rad[i]));
      stroke = std::max(stroke, std::abs(a.response.beta_rad[i]));
    }
    EXPECT_LT(worst, 1e-4 * 0.001);
    EXPECT_GT(stroke, 1e-4);
    EXPECT_LT(worst_stroke, 1e-4 * stroke);
    EXPECT_NEAR(a.point_absorber->k_N_per_m, b.point_absorber->k_N_per_m, 0.0);  // one physical spring in both
  }
}

// The share of the impact's energy the NES damper has taken by `by_s` after the impact.
double nes_share(double target_peak_m, double by_s) {
  Scenario s = point_scenario(AbsorberFamily::Nes, 0.5 + by_s);
  s.impact.target_peak_m = target_peak_m;
  s.absorber.design.point.k3_N_per_m3 = 1e5;
  s.absorber.design.point.c_N_s_per_m = 0.05;
  s.simulation.rtol = 1e-9;
  const Model model = build_model(s);
  const SimulationResult r = run(model, false, true);
  EXPECT_TRUE(r.ok) << r.failure;
  // No link damping here: the absorber's damper is the only one.
  EXPECT_NEAR(r.energy.absorber_dissipated_J, r.energy.dissipated_J, 1e-9 * r.energy.dissipated_J);
  return r.energy.dissipated_J / (r.energy.after_impact_J - r.energy.before_impact_J);
}

TEST(Nes, TransfersLittleBelowItsThresholdAndMostAboveIt) {
  // Targeted energy transfer (Vakakis, Gendelman): a purely cubic sink has no linear frequency,
  // so at small amplitude it is far from the link's and takes only what its damper takes as a
  // loose mass (a Lanchester damper, linear in c); at large amplitude its frequency meets the
  // link's and it takes most of the energy. 50 g at the tip, k3 = 1e5 N/m^3, c = 0.05 N s/m, no
  // link damping: within 3 s of the impact it dissipates 11 % of a 1 mm impact and 73 % of the
  // calibrated 8.81 cm one (measured 2026-12-14; the bounds leave room for integration noise).
  const double low = nes_share(0.001, 3.0), high = nes_share(0.0881, 3.0);
  EXPECT_LT(low, 0.15) << "share at 1 mm";
  EXPECT_GT(high, 0.6) << "share at 8.81 cm";
  EXPECT_GT(high, 5.0 * low);
}

TEST(Families, PointAbsorbersRejectWhatIsNotBuilt) {
  Scenario s = point_scenario(AbsorberFamily::Tmd);
  s.impact.mode = ImpactMode::Full;  // the modal model has no joint rows for the point mass
  try {
    validate(s);
    FAIL() << "a full impact on the modal tmd was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/impact/mode");
  }
  s.model = "exact";
  EXPECT_NO_THROW(validate(s));
  nlohmann::json j = {{"absorber", {{"family", "nes"}, {"k3_N_per_m3", -1.0}}}};
  try {
    parse_scenario(j);
    FAIL() << "a negative k3 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/absorber/k3_N_per_m3");
  }
}

}  // namespace
}  // namespace absorber
