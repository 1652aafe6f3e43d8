// One 100 s simulation of the default design: wall time, RHS evaluations,
// ns per evaluation, for both SUNDIALS integrators across tolerances, with the error of the
// peak and t_a against a tight reference run (ARKStep Verner 9(8) at rtol 1e-12) as counters.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "absorber/model/model.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/analysis/slow_flow.hpp"

using namespace absorber;

namespace {

// The timed loop of every simulation benchmark here: the scenario's own design, the last result kept.
SimulationResult timed_simulations(benchmark::State& state, const Model& model) {
  Workspace ws(model);
  SimulationResult r;
  for (auto _ : state) {
    r = simulate(model, ws);
    // A pointer, not the double: GCC may bind a double to a general register in "+m,r" and lose it.
    benchmark::DoNotOptimize(&r);
    benchmark::ClobberMemory();
  }
  return r;
}

Scenario scenario_with(IntegratorKind kind, double rtol, bool calibrated, bool exact) {
  Scenario s = paper_scenario();  // the paper as printed: each case sets what it changes
  s.simulation.integrator = kind;
  s.simulation.rtol = rtol;
  if (calibrated) s.impact.target_peak_m = 0.0881;
  if (exact) s.model = "exact";
  return s;
}

const Metrics& reference(bool calibrated, bool exact) {
  static Metrics ref[2][2];
  static bool done[2][2] = {};
  if (!done[calibrated][exact]) {
    const Model m = build_model(scenario_with(IntegratorKind::Verner98, 1e-12, calibrated, exact));
    Workspace ws(m);
    ref[calibrated][exact] = simulate(m, ws).metrics;
    done[calibrated][exact] = true;
  }
  return ref[calibrated][exact];
}

// The work-precision diagram: args (integrator, -log10 rtol, calibrated, exact model).
void BM_Simulate(benchmark::State& state) {
  const auto kind = static_cast<IntegratorKind>(state.range(0));
  const double rtol = std::pow(10.0, -static_cast<double>(state.range(1)));
  const bool calibrated = state.range(2) != 0, exact = state.range(3) != 0;
  const Model model = build_model(scenario_with(kind, rtol, calibrated, exact));
  const SimulationResult r = timed_simulations(state, model);
  const Metrics& ref = reference(calibrated, exact);
  state.counters["rhs"] = static_cast<double>(r.rhs_evaluations);
  state.counters["steps"] = static_cast<double>(r.steps);
  state.counters["ns_per_rhs"] =
      benchmark::Counter(static_cast<double>(r.rhs_evaluations), benchmark::Counter::kIsIterationInvariantRate |
                                                                     benchmark::Counter::kInvert);
  state.counters["peak_rel_err"] =
      std::abs(r.metrics.peak_endpoint_deflection_m / ref.peak_endpoint_deflection_m - 1.0);
  state.counters["ta_abs_err_s"] = std::abs(r.metrics.attenuation.time_s - ref.attenuation.time_s);
  state.counters["ta_s"] = r.metrics.attenuation.time_s;
  state.SetLabel(to_string(kind) + (exact ? " exact" : " paper") + (calibrated ? " calibrated" : " table1"));
}

}  // namespace

BENCHMARK(BM_Simulate)
    ->ArgsProduct({{0, 1, 2, 3, 4, 5}, {6, 7, 8, 9}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.2);


namespace {
// The exact model against the paper model, one 100 s simulation of the default design
// at the calibrated impact speed, default integrator and rtol. Arg: 0 = paper, N = exact with N modes.
void BM_SimulateModel(benchmark::State& state) {
  Scenario s = paper_scenario();  // the paper as printed: each case sets what it changes
  s.impact.speed_m_s = 523.251;  // the calibrated speed (0.0881 m uncontrolled), not recalibrated per model
  if (state.range(0) > 0) {
    s.model = "exact";
    s.modes = static_cast<int>(state.range(0));
  }
  const Model model = build_model(s);
  const SimulationResult r = timed_simulations(state, model);
  state.counters["rhs"] = static_cast<double>(r.rhs_evaluations);
  state.counters["ta_s"] = r.metrics.attenuation.time_s;
  state.counters["max_beta"] = r.metrics.max_abs_beta_rad;
  state.SetLabel(state.range(0) == 0 ? "paper" : "exact N=" + std::to_string(state.range(0)));
}
}  // namespace
BENCHMARK(BM_SimulateModel)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->MinTime(0.5);


namespace {
// The slow flow (the screening model) against the full simulation of the same design and
// scenario, 100 s each. Case: 0 = Table 1 impact (5e-5 m, the absorber does not engage),
// 1 = uncontrolled peak 5 mm (engages, one exchange every ~12 s), 2 = 0.0881 m (calibrated: an
// exchange every ~3 s in ~0.1 s bursts). Slow flow: rtol 1e-8, envelope metrics on a 0.05 s grid
// (cubic output), or no grid at all (the step points only: activation and the invariant).
Scenario slow_case(int k) {
  Scenario s = paper_scenario();  // the paper as printed: each case sets what it changes
  if (k == 1) s.impact.target_peak_m = 0.005;
  if (k == 2) s.impact.target_peak_m = 0.0881;
  return s;
}
const char* slow_case_name(int k) { return k == 0 ? "table1" : k == 1 ? "5 mm" : "0.0881 m"; }

void BM_SlowFlow(benchmark::State& state) {
  const Model model = build_model(slow_case(static_cast<int>(state.range(0))));
  SlowFlowOptions o;
  o.record = false;
  if (state.range(1) == 0) o.sample_interval_s = 0.0;
  SlowFlowResult r;
  for (auto _ : state) {
    r = run_slow_flow(model, model.default_design(), o);
    benchmark::DoNotOptimize(&r);
    benchmark::ClobberMemory();
  }
  state.counters["rhs"] = static_cast<double>(r.rhs_evaluations);
  state.counters["steps"] = static_cast<double>(r.steps);
  state.counters["ns_per_rhs"] = benchmark::Counter(static_cast<double>(r.rhs_evaluations),
                                                    benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(std::string(slow_case_name(static_cast<int>(state.range(0)))) + (state.range(1) ? ", 0.05 s grid" : ", no grid"));
}

void BM_FullSameCase(benchmark::State& state) {
  const Model model = build_model(slow_case(static_cast<int>(state.range(0))));
  const SimulationResult r = timed_simulations(state, model);
  state.counters["rhs"] = static_cast<double>(r.rhs_evaluations);
  state.SetLabel(slow_case_name(static_cast<int>(state.range(0))));
}
}  // namespace
namespace {
// One right-hand-side evaluation of each model (ns), Sec 8 design, a state mid-swing.
void BM_Rhs(benchmark::State& state) {
  Scenario s = paper_scenario();  // the paper as printed: each case sets what it changes
  if (state.range(0) > 0) {
    s.model = "exact";
    s.modes = static_cast<int>(state.range(0));
  }
  const Model model = build_model(s);
  RightHandSide f(model, model.default_design());
  std::vector<double> y(static_cast<std::size_t>(f.size()), 0.0), dy(y.size());
  const int n = f.size() / 2;
  y[0] = 0.02;                                // link coordinate(s) [m]
  y[static_cast<std::size_t>(n - 1)] = 0.3;  // beta [rad]
  y[static_cast<std::size_t>(n)] = 1.0;
  y[static_cast<std::size_t>(2 * n - 1)] = 20.0;
  std::string err;
  double t = 12.0;
  for (auto _ : state) {
    f(t, y.data(), dy.data(), &err);
    benchmark::DoNotOptimize(dy.data());
    benchmark::ClobberMemory();
    t += 1e-6;
  }
  state.SetLabel(state.range(0) == 0 ? "paper" : "exact N=" + std::to_string(state.range(0)));
}
}  // namespace
BENCHMARK(BM_Rhs)->DenseRange(0, 2)->Unit(benchmark::kNanosecond);

BENCHMARK(BM_SlowFlow)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond)->MinTime(0.3);
BENCHMARK(BM_FullSameCase)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->MinTime(0.3);

BENCHMARK_MAIN();
