// The optimiser on 2 cores: the whole bounds/paper.json run with 1 and 2 threads, and
// one PSO batch of 20 full-horizon evaluations with 1 and 2 threads (early stopping off, so the
// batch is the same work each time). Speedup = time(1 thread) / time(2 threads).
#include <benchmark/benchmark.h>

#include "absorber/model/model.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/search/optimize.hpp"

using namespace absorber;

namespace {

// 0: bounds/paper.json (exact model, the default), 1: bounds/paper-equations.json (eqs 25-26).
const OptimizeProblem& problem(int which = 0) {
  static const OptimizeProblem p[2] = {read_bounds_file(ABSORBER_SOURCE_DIR "/bounds/paper.json"),
                                       read_bounds_file(ABSORBER_SOURCE_DIR "/bounds/paper-equations.json")};
  return p[which];
}
const Model& model(int which = 0) {
  static const Model m[2] = {build_model(problem(0).scenario), build_model(problem(1).scenario)};
  return m[which];
}

void BM_PaperRun(benchmark::State& state) {
  const int which = static_cast<int>(state.range(1));
  OptimizeOptions o = problem(which).options;
  o.threads = static_cast<int>(state.range(0));
  OptimizeSummary s;
  for (auto _ : state) {
    s = optimize(model(which), o);
    benchmark::DoNotOptimize(&s);
  }
  state.SetLabel(which == 0 ? "bounds/paper.json (exact)" : "bounds/paper-equations.json (paper)");
  state.counters["simulations"] = static_cast<double>(s.simulations);
  state.counters["evals_per_s"] = s.simulations / s.wall_time_s;
  state.counters["ta_s"] = s.optimum.objective;
}

void BM_PsoBatch20(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  BatchDesignEvaluator ev(model(1), threads, EvaluationOptions{false});  // the paper model: thread scaling
  // 20 designs spread over the box (a fixed Latin-square-like pattern, the same each run).
  std::vector<AbsorberDesign> ds;
  const Box b = problem(1).options.bounds.box();
  for (int i = 0; i < 20; ++i) {
    std::vector<double> x(4);
    for (int j = 0; j < 4; ++j) x[j] = b.lower[j] + (b.upper[j] - b.lower[j]) * ((i * (2 * j + 3)) % 20 + 0.5) / 20.0;
    ds.push_back(to_design(x));
  }
  for (auto _ : state) {
    auto r = ev.evaluate(ds, {});
    benchmark::DoNotOptimize(&r);
  }
}

}  // namespace

BENCHMARK(BM_PaperRun)->ArgsProduct({{1, 2}, {0, 1}})->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_PsoBatch20)->Arg(1)->Arg(2)->Iterations(2)->Repetitions(3)->ReportAggregatesOnly(true)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
