// Runtime distributions in the manner of the COCO / BBOB platform (Hansen et al., "COCO: a platform
// for comparing continuous optimizers in a black-box setting", 2021): for each problem and
// algorithm, many independent runs at one evaluation budget; for each run and each target
// (the best known value times 1 + delta) the number of evaluations it needed to reach the target.
// The empirical distribution of those numbers over (run, target) pairs is the figure; a run that
// never reaches a target counts as not reached. Not a Google Benchmark: it counts evaluations, not
// time, so its numbers do not depend on the machine's load.
//
//   bench_runtime_distribution [--problems LIST] [--budget N] [--seeds K] [--threads T] [--csv FILE]
//
// Problems: sphere (shifted, 4-D, 0 at (1, -2, 0.5, 3)), rastrigin (4-D, shifted, 0 at (1.2, -0.7, 2.1, -3.3)), two-basins (2-D,
// 0.5 at (0.8, 0.8), a shallow 1.0 elsewhere), paper (bounds/paper.json: t_a, exact model), wide
// (bounds/wide-single.json). The absorber problems' best known value is the best any run found
// (stated in the output), the functions' is their closed-form minimum.
// Algorithms, each at the same budget (20 particles or its own population):
//   ours           the in-house PSO, one swarm (budget / 20 - 1 iterations)
//   ours x3        three restarts of it, each a third of the budget, seeds derived as a restarted search does
//   ours de        the in-house differential evolution (pso.algorithm "de"), population 20, one run
//   pagmo pso_gen  variant 1 (inertia), gbest, eta1 = eta2 = 2, omega 0.675 (the mean of 0.95 -> 0.4)
//   pagmo sade     self-adaptive differential evolution (jDE), population 20
//   pagmo cmaes    CMA-ES, population 20
//   nlopt crs2     NLopt GN_CRS2_LM (controlled random search with local mutation), its own population
// Each run is single-threaded (so its trace is the same however many threads run); runs go in
// parallel over seeds.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <nlopt.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "absorber/analysis/calibration.hpp"
#include "absorber/search/convergence.hpp"
#include "absorber/search/objective.hpp"
#include "absorber/search/optimize.hpp"
#include "absorber/search/algorithm.hpp"
#include "absorber/search/pso.hpp"
#include "peer_common.hpp"

using namespace absorber;

namespace {

using Objective = std::function<double(const std::vector<double>&)>;  // thread-safe
// A batch as our search hands it: f[i] for xs[i]; a value above cutoff[i] may be any value above it
// (an absorber simulation stops early), as in a run of absorber-opt. The best-so-far trace is the
// same either way: a value above the cutoff is above the run's best.
using BatchObjective = std::function<void(const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff,
                                          std::vector<double>& f)>;

struct Problem {
  std::string name;
  Box box;
  Objective f;
  double best_known = std::numeric_limits<double>::quiet_NaN();  // NaN: the best any run finds
  BatchObjective batch;  // empty: f point by point
};

// The best-so-far after each evaluation of one run, in evaluation order.
struct Trace {
  std::vector<double> best;
  void add(double f) { best.push_back(best.empty() ? f : std::min(best.back(), f)); }
};

struct TracedProblem {  // a pagmo user-defined problem that records every evaluation
  Box box;
  const Objective* f = nullptr;
  Trace* trace = nullptr;
  long budget = 0;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const double v = (*f)(x);
    if (static_cast<long>(trace->best.size()) < budget) trace->add(v);
    return {v};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {box.lower, box.upper}; }
};

// One of our registered algorithms ("pso", "de") by name, as a run of absorber-opt makes it.
Trace run_ours(const Problem& p, long budget, std::uint64_t seed, int restarts, const char* algorithm = "pso") {
  Trace t;
  const long each = budget / restarts;
  for (int k = 0; k < restarts; ++k) {
    PsoOptions o;
    o.seed = restart_seed(seed, k);
    o.iterations = static_cast<int>(each / o.swarm_size) - 1;
    const auto a = make_algorithm(algorithm, o, p.box);
    run_search(*a, [&](const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff, std::vector<double>& f) {
      if (p.batch) p.batch(xs, cutoff, f);
      else
        for (std::size_t i = 0; i < xs.size(); ++i) f[i] = p.f(xs[i]);
      for (double v : f) t.add(v);
    });
  }
  return t;
}

template <class Algorithm>
Trace run_pagmo(const Problem& p, long budget, unsigned seed, const std::function<Algorithm(unsigned gens)>& make, int pop_size,
                int evals_per_gen) {
  Trace t;
  pagmo::problem prob{TracedProblem{p.box, &p.f, &t, budget}};
  pagmo::population pop(prob, static_cast<pagmo::population::size_type>(pop_size), seed);
  const unsigned gens = static_cast<unsigned>(std::max<long>(1, (budget - pop_size) / evals_per_gen));
  Algorithm algo = make(gens);
  algo.set_seed(seed);
  algo.evolve(pop);
  return t;
}

Trace run_crs2(const Problem& p, long budget, unsigned seed) {
  Trace t;
  nlopt::srand(seed);  // NLopt's global generator: runs of this algorithm are serialised below
  nlopt::opt opt(nlopt::GN_CRS2_LM, static_cast<unsigned>(p.box.dim()));
  opt.set_lower_bounds(p.box.lower);
  opt.set_upper_bounds(p.box.upper);
  opt.set_maxeval(static_cast<int>(budget));
  opt.set_min_objective(
      [](unsigned n, const double* x, double*, void* data) {
        auto* c = static_cast<std::pair<const Problem*, Trace*>*>(data);
        const double v = c->first->f(std::vector<double>(x, x + n));
        c->second->add(v);
        return v;
      },
      new std::pair<const Problem*, Trace*>(&p, &t));  // freed with the process: a bench, a few runs
  std::vector<double> x(p.box.dim());
  for (std::size_t d = 0; d < x.size(); ++d) x[d] = 0.5 * (p.box.lower[d] + p.box.upper[d]);
  double f = 0.0;
  try {
    opt.optimize(x, f);
  } catch (const std::exception&) {  // NLopt ends at maxeval with a "roundoff" or similar: the trace stands
  }
  return t;
}

// Evaluations the run needed to reach `target` (-1: not reached within its trace).
long evaluations_to(const Trace& t, double target) {
  for (std::size_t i = 0; i < t.best.size(); ++i)
    if (t.best[i] <= target) return static_cast<long>(i + 1);
  return -1;
}

Problem function_problem(const std::string& name) {
  if (name == "sphere")
    return {name, {{-5, -5, -5, -5}, {5, 5, 5, 5}}, [](const std::vector<double>& x) {
              const double c[4] = {1, -2, 0.5, 3};
              double s = 0;
              for (int i = 0; i < 4; ++i) s += (x[i] - c[i]) * (x[i] - c[i]);
              return s;
            }, 0.0};
  if (name == "rastrigin")
    return {name, {{-5.12, -5.12, -5.12, -5.12}, {5.12, 5.12, 5.12, 5.12}}, [](const std::vector<double>& x) {
              const double c[4] = {1.2, -0.7, 2.1, -3.3};  // shifted off the box's centre, where CRS2 starts
              double s = 40;
              for (int i = 0; i < 4; ++i) s += (x[i] - c[i]) * (x[i] - c[i]) - 10 * std::cos(2 * M_PI * (x[i] - c[i]));
              return s;
            }, 0.0};
  if (name == "two-basins")
    return {name, {{0, 0}, {1, 1}}, [](const std::vector<double>& x) {
              const double da = (x[0] - 0.2) * (x[0] - 0.2) + (x[1] - 0.2) * (x[1] - 0.2);
              const double db = (x[0] - 0.8) * (x[0] - 0.8) + (x[1] - 0.8) * (x[1] - 0.8);
              return std::min(1.0 + 10.0 * da, 0.5 + 20.0 * db);
            }, 0.5};
  return {};
}

struct AbsorberObjective {  // t_a of a design on a bounds file's scenario, as the search ranks it
  std::shared_ptr<const Model> model;
  DesignBounds bounds;
  AbsorberDesign base;
  EvaluationOptions options;  // the file's objective and constraints, as its search uses them
  double operator()(const std::vector<double>& x) const {
    thread_local std::unique_ptr<Workspace> ws;
    thread_local const Model* ws_model = nullptr;
    if (!ws || ws_model != model.get()) ws = std::make_unique<Workspace>(*model), ws_model = model.get();
    return evaluate_design(*model, *ws, bounds.to_design(x, base), HUGE_VAL, options).objective;
  }
  // Our search's batches on the ensemble integrator's lanes (one thread: the runs go in parallel);
  // a design's value does not depend on its lane-mates, so this is the point-by-point value.
  void batch(const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff, std::vector<double>& f) const {
    std::vector<AbsorberDesign> designs;
    for (const auto& x : xs) designs.push_back(bounds.to_design(x, base));
    BatchDesignEvaluator evaluator(*model, 1, options);
    const std::vector<DesignEvaluation> e = evaluator.evaluate(designs, cutoff);
    for (std::size_t i = 0; i < e.size(); ++i) f[i] = e[i].objective;
  }
};

Problem absorber_problem(const std::string& name, const std::string& file) {
  const OptimizeProblem problem = read_bounds_file(file);
  auto model = std::make_shared<const Model>(build_model(problem.scenario));
  const AbsorberObjective f{model, problem.options.bounds, model->scenario().absorber.design,
                            {true, problem.options.objective, problem.options.constraints}};
  return {name, problem.options.bounds.box(), f, std::numeric_limits<double>::quiet_NaN(),
          [f](const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff, std::vector<double>& out) {
            f.batch(xs, cutoff, out);
          }};
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

// The q-quantile of v (the lower of the two middle values' kind: the ceil(q n)-th smallest), +inf
// counting as a run that did not reach the target.
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t k = static_cast<std::size_t>(std::max(1.0, std::ceil(q * static_cast<double>(v.size()))));
  return v[k - 1];
}

std::string count_text(double n) { return std::isinf(n) ? "-" : std::to_string(static_cast<long>(n)); }

// One problem's rows of the table, its CSV rows and its trace rows.
void summarize(const Problem& p, const std::vector<Trace>& traces, const std::vector<int>& chosen, const std::vector<std::string>& names,
               int seeds, int first_seed, long budget, std::FILE* out, std::FILE* trace_out) {
  const std::vector<double> deltas{1.0, 0.1, 0.01};  // targets: best_known * (1 + delta); for a zero optimum, delta itself
  const std::string& name = p.name;
  const int n_algorithms = static_cast<int>(chosen.size());
    double best = p.best_known;
    if (std::isnan(best)) {
      best = HUGE_VAL;
      for (const Trace& t : traces)
        if (!t.best.empty()) best = std::min(best, t.best.back());
      std::printf("| %s | (best known: the best of every run, %.6g) | | | | |\n", name.c_str(), best);
    }
    for (int j = 0; j < n_algorithms; ++j) {
      const int a = chosen[static_cast<std::size_t>(j)];
      std::vector<double> finals, to10, to1;
      int reached[3] = {0, 0, 0};
      for (int s = 0; s < seeds; ++s) {
        const Trace& t = traces[static_cast<std::size_t>(j * seeds + s)];
        finals.push_back(t.best.empty() ? HUGE_VAL : t.best.back());
        for (std::size_t e = 0; e < t.best.size(); ++e)
          if (trace_out && (e == 0 || t.best[e] < t.best[e - 1]))
            std::fprintf(trace_out, "%s,%s,%d,%ld,%zu,%.17g\n", name.c_str(), names[a].c_str(), first_seed + s, budget, e + 1, t.best[e]);
        for (int d = 0; d < 3; ++d) {
          const double target = best == 0.0 ? deltas[d] : best * (1.0 + deltas[d]);
          const long n = evaluations_to(t, target);
          if (n > 0) ++reached[d];
          if (d == 1) to10.push_back(n > 0 ? static_cast<double>(n) : HUGE_VAL);
          if (d == 2) to1.push_back(n > 0 ? static_cast<double>(n) : HUGE_VAL);
          if (out)
            std::fprintf(out, "%s,%s,%d,%g,%.9g,%ld,%.9g\n", name.c_str(), names[a].c_str(), first_seed + s, deltas[d], target, n,
                         finals.back());
        }
      }
      std::printf("| %s | %s | %.4g / %.4g | %d / %d / %d of %d | %s | %s / %s / %s |\n", name.c_str(), names[a].c_str(),
                  bench::median(finals), *std::min_element(finals.begin(), finals.end()), reached[0], reached[1], reached[2], seeds,
                  count_text(bench::median(to10)).c_str(), count_text(quantile(to1, 0.25)).c_str(),
                  count_text(quantile(to1, 0.5)).c_str(), count_text(quantile(to1, 0.75)).c_str());
    }
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Flags flags(argc, argv, "bench_runtime_distribution",
                           {"--problems", "--algorithms", "--budget", "--seeds", "--first-seed", "--threads", "--csv", "--trace"}, {});
  if (!flags.ok()) return 2;
  const auto problems = split(flags.text("--problems", "sphere,rastrigin,two-basins,paper,wide"));
  const long budget = flags.integer("--budget", 600);
  const int seeds = flags.integer("--seeds", 15), threads = flags.integer("--threads", 2);
  const int first_seed = flags.integer("--first-seed", 1000);
  const std::string csv = flags.text("--csv", ""), trace_csv = flags.text("--trace", "");
  if (budget < 120 || budget % 60 != 0 || seeds < 1 || threads < 1 || first_seed < 0) {
    std::fprintf(stderr, "bench_runtime_distribution: --budget must be a multiple of 60, >= 120; --seeds, --threads >= 1; --first-seed >= 0\n");
    return 2;
  }
  const std::vector<std::string> names{"ours", "ours x3", "ours de", "pagmo pso_gen", "pagmo sade", "pagmo cmaes", "nlopt crs2"};
  const std::vector<std::string> keys{"ours", "ours-x3", "ours-de", "pso_gen", "sade", "cmaes", "crs2"};  // --algorithms
  std::vector<int> chosen;
  for (const std::string& k : split(flags.text("--algorithms", "ours,ours-x3,ours-de,pso_gen,sade,cmaes,crs2"))) {
    const auto it = std::find(keys.begin(), keys.end(), k);
    if (it == keys.end()) {
      std::fprintf(stderr, "bench_runtime_distribution: --algorithms: unknown algorithm '%s' (ours, ours-x3, ours-de, pso_gen, sade, cmaes, crs2)\n",
                   k.c_str());
      return 2;
    }
    chosen.push_back(static_cast<int>(it - keys.begin()));
  }
  const int n_algorithms = static_cast<int>(chosen.size());
  std::FILE* out = csv.empty() ? nullptr : std::fopen(csv.c_str(), "w");
  std::FILE* trace_out = trace_csv.empty() ? nullptr : std::fopen(trace_csv.c_str(), "w");
  if ((!csv.empty() && !out) || (!trace_csv.empty() && !trace_out)) {
    std::fprintf(stderr, "bench_runtime_distribution: %s %s: cannot be written\n", out || csv.empty() ? "--trace" : "--csv",
                 out || csv.empty() ? trace_csv.c_str() : csv.c_str());
    if (out) std::fclose(out), std::remove(csv.c_str());  // no half-written output
    if (trace_out) std::fclose(trace_out), std::remove(trace_csv.c_str());
    return 2;
  }
  if (out) std::fprintf(out, "problem,algorithm,seed,delta,target,evaluations_to_target,final_best\n");
  // Every improvement of every run (the best so far after that evaluation): targets from another
  // best known value, or runs of several invocations pooled, are computed from it.
  if (trace_out) std::fprintf(trace_out, "problem,algorithm,seed,budget,evaluation,best_so_far\n");
  std::printf("bench_runtime_distribution: budget %ld evaluations, %d seeds from %d, %d threads (runs in parallel)\n"
              "targets 1, 2, 3: the best known value f* times 1 + (1, 0.1, 0.01); for f* = 0: 1, 0.1, 0.01\n",
              budget, seeds, first_seed, threads);
  std::printf("\n| problem | algorithm | final best: median / min | runs reaching target 1 / 2 / 3 | evaluations to target 2: median "
              "| evaluations to target 3: 25 / 50 / 75 %% of runs |\n|---|---|---|---|---|---|\n");
  for (const std::string& name : problems) {
    Problem p = function_problem(name);
    if (p.name.empty()) {
      const std::string dir = ABSORBER_SOURCE_DIR "/bounds/";
      if (name == "paper") p = absorber_problem(name, dir + "paper.json");
      else if (name == "wide") p = absorber_problem(name, dir + "wide-single.json");
      else {
        std::fprintf(stderr, "bench_runtime_distribution: --problems: unknown problem '%s'\n", name.c_str());
        return 2;
      }
    }
    std::vector<Trace> traces(static_cast<std::size_t>(n_algorithms * seeds));
    omp_set_num_threads(threads);
#pragma omp parallel for schedule(dynamic, 1)
    for (int job = 0; job < n_algorithms * seeds; ++job) {
      const int a = chosen[static_cast<std::size_t>(job / seeds)];
      const unsigned seed = static_cast<unsigned>(first_seed + job % seeds);
      Trace t;
      switch (a) {  // the bench's own list of peers, not an extension point
        case 0: t = run_ours(p, budget, seed, 1); break;
        case 1: t = run_ours(p, budget, seed, 3); break;
        case 2: t = run_ours(p, budget, seed, 1, "de"); break;
        case 3: t = run_pagmo<pagmo::pso_gen>(p, budget, seed, [](unsigned g) { return pagmo::pso_gen(g, 0.675, 2.0, 2.0, 0.5, 1u, 1u, 4u, false); }, 20, 20); break;
        case 4: t = run_pagmo<pagmo::sade>(p, budget, seed, [](unsigned g) { return pagmo::sade(g, 2u, 1u); }, 20, 20); break;
        case 5: t = run_pagmo<pagmo::cmaes>(p, budget, seed, [](unsigned g) {  // force_bounds: pagmo's default lets CMA-ES evaluate outside the box
          return pagmo::cmaes(g, -1, -1, -1, -1, 0.5, 1e-6, 1e-6, false, true); }, 20, 20); break;
        default:
#pragma omp critical(nlopt_rng)
          t = run_crs2(p, budget, seed);
      }
      traces[static_cast<std::size_t>(job)] = std::move(t);
    }
    summarize(p, traces, chosen, names, seeds, first_seed, budget, out, trace_out);
    std::fflush(stdout);
  }
  if (out) std::fclose(out);
  if (trace_out) std::fclose(trace_out);
  return 0;
}
