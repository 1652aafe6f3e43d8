// Peer 3: the multi-objective PSO against pagmo2's nsga2 and nspso on the same
// two-objective problem (bounds/wide.json: t_a and the added mass, stroke <= pi, the rod on the
// link) with the same budget, over several seeds, compared by hypervolume against the same
// reference point (the search's default: the horizon after the impact, the box's upper mass).
//
//   bench_mopso_pagmo [--bounds FILE] [--iterations N] [--seeds K] [--threads T] [--t-end S] [--ours-only]
//
// --ours-only skips pagmo (its figures do not change with our engine: each seed is deterministic).
//
// Budget: 20 designs x (N + 1) for each algorithm (swarm 20; nsga2 and nspso population 20 for
// N generations). Every evaluation is a full exact simulation (the stroke limit needs the whole
// run). pagmo's algorithms take no constraints: they see (Deb-ranked t_a objective, mass), i.e.
// an infeasible design gets F (2 + violation) as its first objective (objective.hpp), the same
// number our single-objective search compares. The measure is the same for all: the hypervolume
// of the feasible designs among every evaluation an algorithm made (what a designer can pick
// from after the run), and for pagmo also that of its final population.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/nspso.hpp>
#include <pagmo/batch_evaluators/thread_bfe.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <string>
#include <vector>

#include "absorber/analysis/calibration.hpp"
#include "absorber/search/mopso.hpp"
#include "absorber/search/optimize.hpp"
#include "peer_common.hpp"

using namespace absorber;
using bench::median;
using bench::seconds_since;

namespace {

struct Shared {
  const Model* model = nullptr;
  OptimizeOptions options;
  std::mutex mutex;
  std::vector<std::vector<double>> feasible;  // objective vectors of every feasible evaluation
};
Shared g;

struct TwoObjectiveProblem {
  Box box;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    thread_local std::unique_ptr<Workspace> ws;  // one per thread, as everywhere
    if (!ws) ws = std::make_unique<Workspace>(*g.model);
    const DesignEvaluation e = evaluate_design(*g.model, *ws, g.options.bounds.to_design(x, g.model->scenario().absorber.design),
                                               HUGE_VAL, {false, ObjectiveKind::AttenuationTime, g.options.constraints});
    const pagmo::vector_double f{e.objective, added_mass_kg(e.design)};
    if (e.feasible && e.status == EvaluationStatus::Exact) {
      const std::lock_guard<std::mutex> lock(g.mutex);
      g.feasible.push_back({design_objective_value(*g.model, e, "attenuation_time_s"), added_mass_kg(e.design)});
    }
    return f;
  }
  pagmo::vector_double::size_type get_nobj() const { return 2; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {box.lower, box.upper}; }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::basic; }
};

struct Outcome {
  double all_hv = 0.0, final_hv = 0.0, seconds = 0.0;
  long evaluations = 0;
};


template <class Algo>
Outcome run_pagmo(Algo algo, const std::vector<double>& ref, unsigned seed) {
  const auto t0 = std::chrono::steady_clock::now();
  g.feasible.clear();
  pagmo::problem prob{TwoObjectiveProblem{g.options.bounds.box()}};
  algo.set_bfe(pagmo::bfe{pagmo::thread_bfe{}});
  pagmo::population pop(prob, pagmo::bfe{pagmo::thread_bfe{}}, 20u, seed);
  pop = algo.evolve(pop);
  Outcome o;
  o.all_hv = hypervolume(g.feasible, ref);
  // The final population's feasible members: those whose first objective is a t_a (below the
  // infeasible encoding's F (2 + v) >= 2 F).
  std::vector<std::vector<double>> last;
  const double F = failed_objective(*g.model);
  for (const auto& f : pop.get_f())
    if (f[0] < F) last.push_back(f);
  o.final_hv = hypervolume(last, ref);
  o.seconds = seconds_since(t0);
  o.evaluations = static_cast<long>(pop.get_problem().get_fevals());
  return o;
}

Outcome run_ours(int iterations, unsigned seed, int threads) {
  const auto t0 = std::chrono::steady_clock::now();
  OptimizeOptions o = g.options;
  o.pso.iterations = iterations;
  o.pso.seed = seed;
  o.threads = threads;
  o.companion_runs = false;
  o.polish.algorithm = PolishAlgorithm::None;  // the same budget as pagmo's: no polish of the front's ends
  const OptimizeSummary s = optimize(*g.model, o);
  std::vector<std::vector<double>> all;
  for (const DesignEvaluation& e : s.evaluations)
    if (e.feasible && e.status == EvaluationStatus::Exact)
      all.push_back({design_objective_value(*g.model, e, "attenuation_time_s"), added_mass_kg(e.design)});
  Outcome out;
  out.all_hv = hypervolume(all, s.multi->reference);
  out.final_hv = s.multi->hypervolume;
  out.seconds = seconds_since(t0);
  out.evaluations = s.pso.evaluations;
  return out;
}


}  // namespace

int main(int argc, char** argv) {
  const bench::Flags flags(argc, argv, "bench_mopso_pagmo", {"--bounds", "--iterations", "--seeds", "--threads", "--t-end"}, {"--ours-only"});
  if (!flags.ok()) return 2;
  const std::string bounds = flags.text("--bounds", std::string(ABSORBER_SOURCE_DIR) + "/bounds/wide.json");
  const int iterations = flags.integer("--iterations", 31), seeds = flags.integer("--seeds", 10), threads = flags.integer("--threads", 2);
  const double t_end = flags.number("--t-end", 0.0);  // 0: the bounds file's horizon; tiny runs (CTest smoke)
  const bool ours_only = flags.has("--ours-only");
  if (iterations < 1 || seeds < 1 || threads < 1) {
    std::fprintf(stderr, "bench_mopso_pagmo: --iterations, --seeds, --threads must be >= 1\n");
    return 2;
  }
  OptimizeProblem problem = read_bounds_file(bounds);
  if (!problem.options.multi.active()) {
    std::fprintf(stderr, "bench_mopso_pagmo: %s has fewer than two objectives\n", bounds.c_str());
    return 2;
  }
  if (problem.options.multi.objectives != std::vector<std::string>{"attenuation_time_s", "m3_kg"}) {
    std::fprintf(stderr, "bench_mopso_pagmo: the peer is written for the objectives (attenuation_time_s, m3_kg)\n");
    return 2;
  }
  if (t_end > 0.0) {
    problem.scenario.simulation.t_end_s = t_end;
    problem.scenario.metrics.residual_window_s = std::min(problem.scenario.metrics.residual_window_s, 0.5 * (t_end - 10.0));
  }
  const Model model = build_model(problem.scenario);
  g.model = &model;
  g.options = problem.options;
  const std::vector<double> ref{default_hypervolume_reference(model, g.options, "attenuation_time_s").value(),
                                default_hypervolume_reference(model, g.options, "m3_kg").value()};
  std::printf("bench_mopso_pagmo: %s (model %s), 20 x %d evaluations, %d seeds, %d threads, reference (%g s, %g kg)\n",
              bounds.c_str(), model.scenario().model.c_str(), iterations + 1, seeds, threads, ref[0], ref[1]);

  const char* names[3] = {"ours, MOPSO", "pagmo nsga2 (defaults)", "pagmo nspso (defaults)"};
  std::vector<double> all[3], last[3], secs[3];
  for (int s = 0; s < seeds; ++s) {
    const unsigned seed = 1000u + static_cast<unsigned>(s);
    const auto gens = static_cast<unsigned>(iterations);
    Outcome o[3] = {run_ours(iterations, seed, threads), {}, {}};
    if (!ours_only) {
      o[1] = run_pagmo(pagmo::nsga2(gens, 0.95, 10., 0.01, 50., seed), ref, seed);
      o[2] = run_pagmo(pagmo::nspso(gens, 0.6, 2.0, 2.0, 1.0, 0.5, 2u, "crowding distance", false, seed), ref, seed);
    }
    for (int v = 0; v < (ours_only ? 1 : 3); ++v) {
      all[v].push_back(o[v].all_hv);
      last[v].push_back(o[v].final_hv);
      secs[v].push_back(o[v].seconds);
      std::printf("seed %u  %-24s hypervolume: all evaluations %.5f, final set %.5f  %4ld evaluations  %.1f s\n", seed, names[v],
                  o[v].all_hv, o[v].final_hv, o[v].evaluations, o[v].seconds);
    }
    std::fflush(stdout);
  }
  std::printf("\n| algorithm | median HV (all evaluations) | min | max | median HV (final archive / population) | median wall time [s] |\n"
              "|---|---|---|---|---|---|\n");
  for (int v = 0; v < (ours_only ? 1 : 3); ++v)
    std::printf("| %s | %.4f | %.4f | %.4f | %.4f | %.1f |\n", names[v], median(all[v]), *std::min_element(all[v].begin(), all[v].end()),
                *std::max_element(all[v].begin(), all[v].end()), median(last[v]), median(secs[v]));
  if (ours_only) return 0;
  const double best_peer = std::max(*std::max_element(all[1].begin(), all[1].end()), *std::max_element(all[2].begin(), all[2].end()));
  std::printf("\ntarget: our median %.4f %s pagmo's best %.4f\n", median(all[0]), median(all[0]) >= best_peer ? ">=" : "<",
              best_peer);
  return 0;
}
