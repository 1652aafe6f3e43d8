// Peer 2: the optimiser against pagmo2's pso_gen on the same objective and the same
// number of evaluations, over several seeds. Not a Google Benchmark: each variant is a whole
// search, and what matters is the best t_a it reaches, then its wall time.
//
//   bench_pagmo [--bounds FILE] [--budget N] [--seeds K] [--threads T]
//
// The objective is absorber's own (objective.hpp: t_a, censored designs ranked by their residual),
// on the bounds file's scenario. Every evaluation, ours or pagmo's, is a full simulation with the
// exact "settled" stop (t_a unchanged); ours may also stop a particle once it is worse than its
// own best (the cutoff contract of pso.hpp), which pagmo's black-box fitness cannot use.
// Variants, each with `budget` evaluations (20 particles):
//   pagmo defaults     pso_gen(gen) with its defaults (constriction variant 5, lbest, omega 0.7298, eta 2.05)
//   pagmo our settings pso_gen variant 1 (inertia), gbest, eta1 = eta2 = 2, max_vel 0.5, omega 0.675
//                      (pso_gen has no inertia schedule: the mean of ours, 0.95 -> 0.4)
//   ours, PSO only     pso_minimize, (budget / 20 - 1) iterations
//   ours, PSO + polish pso_minimize over budget - 60, then LN_SBPLX for 60 (budget / 4 if smaller)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/batch_evaluators/thread_bfe.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <string>
#include <vector>

#include "absorber/search/objective.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/search/optimize.hpp"
#include "peer_common.hpp"
#include "absorber/search/polish.hpp"
#include "absorber/search/pso.hpp"

using namespace absorber;
using bench::median;
using bench::seconds_since;

namespace {

const Model* g_model = nullptr;  // the immutable model, shared by every thread

double evaluate(const std::vector<double>& x) {
  thread_local std::unique_ptr<Workspace> ws;  // one per thread, as everywhere
  if (!ws) ws = std::make_unique<Workspace>(*g_model);
  return evaluate_design(*g_model, *ws, to_design(x), HUGE_VAL, EvaluationOptions{true}).objective;
}

// The pagmo user-defined problem: the same objective, the same box.
struct AbsorberProblem {
  Box box;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return {evaluate(x)}; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {box.lower, box.upper}; }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::basic; }
};

struct Outcome {
  double best = 0.0, seconds = 0.0;
  long evaluations = 0;
};


Outcome run_pagmo(const Box& box, int budget, unsigned seed, bool our_settings) {
  const auto t0 = std::chrono::steady_clock::now();
  pagmo::problem prob{AbsorberProblem{box}};
  const unsigned gens = static_cast<unsigned>(budget / 20 - 1);
  pagmo::pso_gen algo = our_settings ? pagmo::pso_gen(gens, 0.675, 2.0, 2.0, 0.5, 1u, 1u, 4u, false, seed)
                                     : pagmo::pso_gen(gens, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, false, seed);
  algo.set_bfe(pagmo::bfe{pagmo::thread_bfe{}});
  pagmo::population pop(prob, pagmo::bfe{pagmo::thread_bfe{}}, 20u, seed);
  pop = algo.evolve(pop);
  return {pop.champion_f()[0], seconds_since(t0), static_cast<long>(pop.get_problem().get_fevals())};
}

Outcome run_ours(const Model& model, const Box& box, int budget, unsigned seed, bool polish, int threads) {
  const auto t0 = std::chrono::steady_clock::now();
  BatchDesignEvaluator evaluator(model, threads, {true});
  long evals = 0;
  const BatchEvaluator batch = [&](const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff,
                                   std::vector<double>& f) {
    std::vector<AbsorberDesign> ds;
    for (const auto& x : xs) ds.push_back(to_design(x));
    const auto r = evaluator.evaluate(ds, cutoff);
    for (std::size_t i = 0; i < r.size(); ++i) f[i] = r[i].objective;
    evals += static_cast<long>(xs.size());
  };
  const int polish_evals = polish ? std::min(60, budget / 4) : 0;
  PsoOptions o;
  o.seed = seed;
  o.iterations = (budget - polish_evals) / 20 - 1;
  const PsoResult p = pso_minimize(o, box, batch);
  double best = p.best_f;
  if (polish) {
    PolishOptions po;
    po.max_evaluations = polish_evals;
    const PolishResult r = polish_minimize(po, box, [&](const std::vector<double>& x) { ++evals; return evaluate(x); },
                                           p.best_x, p.best_f);
    best = r.f;
  }
  return {best, seconds_since(t0), evals};
}


}  // namespace

int main(int argc, char** argv) {
  const bench::Flags flags(argc, argv, "bench_pagmo", {"--bounds", "--budget", "--seeds", "--threads", "--t-end"}, {});
  if (!flags.ok()) return 2;
  const std::string bounds = flags.text("--bounds", std::string(ABSORBER_SOURCE_DIR) + "/bounds/paper-equations.json");
  const int budget = flags.integer("--budget", 400), seeds = flags.integer("--seeds", 10), threads = flags.integer("--threads", 2);
  const double t_end = flags.number("--t-end", 0.0);  // 0: the bounds file's horizon; tiny runs (CTest smoke)
  if (budget < 80 || budget % 20 != 0 || seeds < 1 || threads < 1) {
    std::fprintf(stderr, "bench_pagmo: --budget must be a multiple of 20, >= 80; --seeds, --threads >= 1\n");
    return 2;
  }
  OptimizeProblem problem = read_bounds_file(bounds);
  if (t_end > 0.0) {
    problem.scenario.simulation.t_end_s = t_end;
    problem.scenario.metrics.residual_window_s = std::min(problem.scenario.metrics.residual_window_s, 0.5 * (t_end - 10.0));
  }
  const Model model = build_model(problem.scenario);
  g_model = &model;
  const Box box = problem.options.bounds.box();
  std::printf("bench_pagmo: %s (model %s), budget %d evaluations, %d seeds, %d threads\n", bounds.c_str(),
              model.scenario().model.c_str(), budget, seeds, threads);

  const char* names[4] = {"pagmo pso_gen, defaults", "pagmo pso_gen, our settings", "ours, PSO only",
                          "ours, PSO + SBPLX polish"};
  std::vector<double> best[4], secs[4];
  for (int s = 0; s < seeds; ++s) {
    const unsigned seed = 1000u + static_cast<unsigned>(s);
    const Outcome o[4] = {run_pagmo(box, budget, seed, false), run_pagmo(box, budget, seed, true),
                          run_ours(model, box, budget, seed, false, threads), run_ours(model, box, budget, seed, true, threads)};
    for (int v = 0; v < 4; ++v) {
      best[v].push_back(o[v].best);
      secs[v].push_back(o[v].seconds);
      std::printf("seed %u  %-28s best t_a objective %.4f s  %4ld evaluations  %.1f s\n", seed, names[v], o[v].best,
                  o[v].evaluations, o[v].seconds);
    }
    std::fflush(stdout);
  }
  std::printf("\n| variant | median best [s] | min | max | median wall time [s] |\n|---|---|---|---|---|\n");
  for (int v = 0; v < 4; ++v)
    std::printf("| %s | %.3f | %.3f | %.3f | %.1f |\n", names[v], median(best[v]),
                *std::min_element(best[v].begin(), best[v].end()), *std::max_element(best[v].begin(), best[v].end()),
                median(secs[v]));
  return 0;
}
