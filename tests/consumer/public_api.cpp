// The whole public surface of absorber-opt in use, from a separate project against the installed
// library (find_package(absorber); only <absorber/absorber.hpp>). Each step checks a number against
// a reference it states; the program exits 1 on the first failure (tests/consumer_test.sh).
#include <absorber/absorber.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace {
int failures = 0;
void check(bool ok, const char* what, double got, double want) {
  std::printf("%-4s %-70s got %.10g, reference %.10g\n", ok ? "ok" : "FAIL", what, got, want);
  if (!ok) ++failures;
}
bool close(double a, double b, double rel) { return std::abs(a - b) <= rel * std::abs(b); }
}  // namespace

int main() {
  using namespace absorber;
  // model/quadrature: Gauss-Legendre integrates x^3 on [0, 1] exactly (closed form 1/4).
  const GaussLegendreRule rule = gauss_legendre(8);
  const double quarter = integrate(rule, 0.0, 1.0, [](double x) { return x * x * x; });
  check(close(quarter, 0.25, 1e-14), "quadrature: int_0^1 x^3 dx", quarter, 0.25);

  // model/mode_shape: the cantilever's first root beta L = 1.8751040687 (textbook, e.g. Blevins).
  const double bl = first_tip_mass_eigenvalue(0.0);
  check(close(bl, 1.8751040687, 1e-9), "mode shape: first cantilever root", bl, 1.8751040687);

  // model/scenario: the embedded default reads back from its own JSON unchanged (round trip).
  Scenario sc = parse_scenario(default_scenario_json());
  validate(sc);
  const Scenario again = parse_scenario(to_json(sc));
  check(to_json(again) == to_json(sc), "scenario: to_json / parse_scenario round trip", 1, 1);
  sc = paper_scenario();  // from here on the paper's equations (eqs 25-26), calibrated below

  // invalid input: the JSON pointer and the rule in the message (InputError).
  try {
    nlohmann::json bad = default_scenario_json();
    bad["arm"]["l2_m"] = -1.0;
    parse_scenario(bad);
    check(false, "scenario: negative l2_m rejected", 0, 1);
  } catch (const InputError& e) {
    check(std::string(e.what()).find("/arm/l2_m") != std::string::npos, "scenario: error names /arm/l2_m", 1, 1);
  }

  // analysis/calibration: build_model() meets the calibrated peak within the 0.1 % it promises.
  sc.impact.target_peak_m = PaperStatements::uncontrolled_peak_m;
  sc.impact.speed_m_s = 0.0;
  sc.simulation.t_end_s = 30.0;
  const Model model = build_model(sc);
  check(close(model.uncontrolled().peak_endpoint_deflection_m, 0.0881, 1e-3), "calibration: uncontrolled peak (target)",
        model.uncontrolled().peak_endpoint_deflection_m, 0.0881);
  // model/model: Model::uncalibrated keeps the scenario's speed; with_calibration hands one in.
  const Model raw = Model::uncalibrated(sc);
  const Model same = raw.with_calibration(model.impact_speed_m_s(), model.calibration_iterations(), model.uncontrolled());
  check(same.impact_speed_m_s() == model.impact_speed_m_s(), "model: with_calibration keeps the speed",
        same.impact_speed_m_s(), model.impact_speed_m_s());

  // model/coefficients + model/motion + dynamics/impact: the impact's velocity jump conserves
  // momentum: M * dq = h (eq 18) for the joints-locked flexible block, so the energy after it is
  // 1/2 h^T M^-1 h from rest.
  const AbsorberDesign design = paper_sec8_design();
  const Coefficients c = compute_coefficients(model, design);
  FlexState x;
  const ImpactOutcome imp = apply_impact(model, c, joint_motion(sc.motion, 0.0), x);
  const Eigen::Vector2d h(imp.h(2), imp.h(3));
  const double e_expected = 0.5 * h.dot(flexible_mass_matrix(c, FlexState{}).inverse() * h);
  const double e_after = flexible_energy(c, x);
  check(close(e_after, e_expected, 1e-12), "impact: energy after = 1/2 h^T M^-1 h", e_after, e_expected);

  // dynamics/simulate + dynamics/metrics: the streamed metrics and those of the recorded
  // response (compute_metrics) agree to the grid's resolution of a crest (32 samples a period:
  // 1 - cos(pi / 32) < 0.5 %).
  Workspace ws(model);
  SimulateOptions rec;
  rec.record = true;
  const SimulationResult r = simulate(model, ws, design, rec);
  check(r.ok, "simulate: the Sec 8 design runs", r.ok, 1);
  MetricsConfig mc;
  mc.impact_time_s = sc.impact.time_s;
  mc.t_end_s = sc.simulation.t_end_s;
  mc.threshold_m = model.threshold_m();
  mc.omega_rad_s = r.omega_phi_rad_s;
  mc.omega_beta_rad_s = r.omega_beta_rad_s;
  std::vector<double> rate(r.response.t_s.size(), 0.0);
  const Metrics grid = compute_metrics(mc, r.response.t_s, r.response.endpoint_deflection_m, rate, r.response.beta_rad);
  check(std::abs(grid.peak_endpoint_deflection_m - r.metrics.peak_endpoint_deflection_m) <= 5e-3 * r.metrics.peak_endpoint_deflection_m,
        "metrics: grid peak vs streamed peak (<= 0.5 %)", grid.peak_endpoint_deflection_m, r.metrics.peak_endpoint_deflection_m);
  // RightHandSide is the function simulate() integrates: at rest with beta0 the link is pushed
  // only by the joint motion, so y' has the rates (zero) in its first half.
  RightHandSide f(model, design);
  std::vector<double> y(static_cast<std::size_t>(f.size()), 0.0), dy(y.size(), 1.0);
  std::string why;
  f(0.0, y.data(), dy.data(), &why);
  check(dy[0] == 0.0 && dy[1] == 0.0, "right-hand side: d(eta)/dt = eta_dot = 0 at rest", dy[0], 0.0);

  // analysis/slow_flow: the activation estimate at the impact is the slow flow's own (the same
  // computation, two entry points).
  const ActivationEstimate a = activation_at_impact(model, design);
  const SlowFlowResult sf = run_slow_flow(model, design);
  check(sf.ok && a.threshold_m == sf.activation.threshold_m, "slow flow: activation_at_impact = run_slow_flow's",
        a.threshold_m, sf.activation.threshold_m);

  // report/summary: summary.json carries the simulation's numbers unchanged.
  const nlohmann::json j = summary_json(model, design, r, a);
  const double ta = j.at("attenuation_time_s").get<double>();
  check(ta == r.metrics.attenuation.time_s, "summary_json: t_a as simulated", ta, r.metrics.attenuation.time_s);

  // search/pso: the swarm finds the minimum of a sphere, (0.3, -0.2), to 1e-3.
  PsoOptions po;
  po.swarm_size = 20;
  po.iterations = 60;
  const PsoResult pr = pso_minimize(po, Box{{-1.0, -1.0}, {1.0, 1.0}},
                                    [](const std::vector<std::vector<double>>& xs, const std::vector<double>&, std::vector<double>& fv) {
                                      for (std::size_t i = 0; i < xs.size(); ++i)
                                        fv[i] = std::pow(xs[i][0] - 0.3, 2) + std::pow(xs[i][1] + 0.2, 2);
                                    });
  check(pr.best_f < 1e-6, "pso: sphere minimum value", pr.best_f, 0.0);

  // search/optimize: a tiny search (without the optimum's re-runs at more modes and other dampings,
  // which nothing here reads); its optimum is the best of all it evaluated (by construction:
  // the exact re-run of the best design, never worse than the PSO's).
  OptimizeProblem p = parse_bounds(nlohmann::json::parse(R"({
    "scenario": {"impact": {"target_peak_m": 0.0881}, "simulation": {"t_end_s": 20}},
    "variables": {"m3_kg": {"lower": 0.05, "upper": 0.3}, "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001},
                  "rc3_m": {"lower": 0.1, "upper": 0.5}, "r_m": {"lower": 0.2, "upper": 0.8}},
    "pso": {"swarm_size": 4, "iterations": 2}, "polish": {"algorithm": "none"},
    "checks": {"modal_extra_modes": 0, "damping_table": false}})"));
  const Model m2 = build_model(p.scenario);
  std::atomic<bool> stop{false};
  int progress_calls = 0;
  const OptimizeSummary s = optimize(m2, p.options, [&](const OptimizeProgress&) { ++progress_calls; }, &stop);
  double best = HUGE_VAL;
  for (const DesignEvaluation& e : s.evaluations)
    if (e.status == EvaluationStatus::Exact) best = std::min(best, e.objective);
  check(s.optimum.objective <= best + 1e-9, "optimize: optimum <= every exact evaluation", s.optimum.objective, best);
  check(progress_calls >= 3, "optimize: progress after each PSO iteration", progress_calls, 3);
  check(!s.pareto_mass.empty(), "optimize: (t_a, m3) front not empty", static_cast<double>(s.pareto_mass.size()), 1);
  std::istringstream brief(s.BriefReport());
  std::string first_line;
  std::getline(brief, first_line);
  check(!first_line.empty(), "optimize: BriefReport", static_cast<double>(first_line.size()), 1);

  // search/compare: its options are validated before any search (the study itself is tested in
  // the project's tests; here only that the header and symbols are installed).
  ComparisonOptions co;
  std::string co_error;
  check(co.IsValid(&co_error), "compare: default options valid", 1, 1);
  co.added_mass_kg = -1.0;
  check(!co.IsValid(&co_error) && co_error.find("added_mass_kg") != std::string::npos, "compare: negative mass refused", 0, 0);

  std::printf("%d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
