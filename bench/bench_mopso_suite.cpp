// The multi-objective PSO on problems with known fronts (ZDT1, 2, 3, 4, 6 and DTLZ2 with three
// objectives; absorber/search/test_problems.hpp), beside pagmo2's nsga2 and nspso with the same
// population and generations: the suite on which changes to the engine are chosen,
// rather than on the absorber problem alone.
//
//   bench_mopso_suite [--seeds K] [--iterations N] [--swarm S] [--mutation-fraction X]
//                     [--inertia-start W0] [--inertia-end W1] [--ours-only]
//
// Budget per run: S x (N + 1) evaluations (default 100 x 251, the tests' budget). Measure: the
// hypervolume of the final set (our archive, pagmo's final population) over the true front's,
// median / min / max over seeds 1..K. Before any run, our problem definitions are checked against
// pagmo's own zdt and dtlz (independent implementations) at random points.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/nspso.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/problems/dtlz.hpp>
#include <pagmo/problems/zdt.hpp>
#include <random>
#include <string>
#include <vector>

#include "absorber/search/mopso.hpp"
#include "absorber/search/test_problems.hpp"
#include "peer_common.hpp"

using namespace absorber;

namespace {

struct Udp {  // a TestProblem as a pagmo user-defined problem
  TestProblem p;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return p.f(x); }
  pagmo::vector_double::size_type get_nobj() const { return p.objectives; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {p.box.lower, p.box.upper}; }
};

double final_hv(const std::vector<std::vector<double>>& f, const TestProblem& p) { return hypervolume(f, p.reference) / p.true_hypervolume; }

// Largest relative difference between our definition and pagmo's at 1000 random points.
double check_against_pagmo(const TestProblem& p, const pagmo::problem& theirs) {
  std::mt19937_64 gen(7);
  double worst = 0.0;
  for (int t = 0; t < 1000; ++t) {
    std::vector<double> x(p.box.dim());
    for (std::size_t j = 0; j < x.size(); ++j) x[j] = std::uniform_real_distribution<double>(p.box.lower[j], p.box.upper[j])(gen);
    const std::vector<double> a = p.f(x), b = theirs.fitness(x);
    for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]) / std::max(1.0, std::abs(b[k])));
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Flags flags(argc, argv, "bench_mopso_suite", {"--seeds", "--iterations", "--swarm", "--mutation-fraction", "--inertia-start", "--inertia-end"},
                           {"--ours-only"});
  if (!flags.ok()) return 2;
  const int seeds = flags.integer("--seeds", 10), iterations = flags.integer("--iterations", 250), swarm = flags.integer("--swarm", 100);
  const double mutation_fraction = flags.number("--mutation-fraction", MopsoOptions{}.mutation_fraction);
  const double inertia_start = flags.number("--inertia-start", PsoOptions{}.inertia_start);
  const double inertia_end = flags.number("--inertia-end", PsoOptions{}.inertia_end);
  const bool ours_only = flags.has("--ours-only");
  if (seeds < 1) {
    std::fprintf(stderr, "bench_mopso_suite: --seeds must be >= 1\n");
    return 2;
  }
  if (!ours_only && (swarm < 8 || swarm % 4 != 0)) {  // pagmo's nsga2 needs it (and throws inside the parallel loop)
    std::fprintf(stderr, "bench_mopso_suite: --swarm %d: pagmo's nsga2 needs a multiple of 4, at least 8 (or --ours-only)\n", swarm);
    return 2;
  }
  MopsoOptions base;
  base.pso.swarm_size = swarm;
  base.pso.iterations = iterations;
  base.mutation_fraction = mutation_fraction;
  base.pso.inertia_start = inertia_start;
  base.pso.inertia_end = inertia_end;
  if (std::string why; !base.IsValid(&why)) {
    std::fprintf(stderr, "bench_mopso_suite: %s\n", why.c_str());
    return 2;
  }
  std::vector<TestProblem> problems;
  std::vector<pagmo::problem> theirs;
  for (int id : {1, 2, 3, 4, 6}) {
    problems.push_back(zdt_problem(id));
    theirs.emplace_back(pagmo::zdt(static_cast<unsigned>(id), static_cast<unsigned>(problems.back().box.dim())));
  }
  problems.push_back(dtlz2_problem(12));
  theirs.emplace_back(pagmo::dtlz(2u, 12u, 3u));
  for (std::size_t q = 0; q < problems.size(); ++q) {
    const double diff = check_against_pagmo(problems[q], theirs[q]);
    if (diff > 1e-12) {
      std::fprintf(stderr, "bench_mopso_suite: %s differs from pagmo's by %g\n", problems[q].name.c_str(), diff);
      return 1;
    }
  }
  std::printf("bench_mopso_suite: swarm/population %d x %d iterations/generations (+1), %d seeds, mutation_fraction %g, "
              "inertia %g to %g; definitions equal pagmo's zdt/dtlz to 1e-12\n",
              swarm, iterations, seeds, mutation_fraction, inertia_start, inertia_end);

  const int algos = ours_only ? 1 : 3;
  const char* names[3] = {"ours, MOPSO", "pagmo nsga2", "pagmo nspso"};
  const std::size_t P = problems.size();
  std::vector<double> ratio(P * algos * seeds, 0.0);
  // Every (problem, algorithm, seed) run is independent and deterministic: spread them over threads.
#pragma omp parallel for schedule(dynamic)
  for (long job = 0; job < static_cast<long>(ratio.size()); ++job) {
    const std::size_t q = job / (algos * seeds);
    const int a = static_cast<int>(job / seeds % algos), s = static_cast<int>(job % seeds) + 1;
    const TestProblem& p = problems[q];
    std::vector<std::vector<double>> f;
    if (a == 0) {
      MopsoOptions o = base;
      o.pso.seed = static_cast<std::uint64_t>(s);
      for (const ArchiveMember& m : mopso_minimize(o, p.box, p.objectives, p.reference, batch_evaluator(p)).archive) f.push_back(m.value.f);
    } else {
      pagmo::population pop(pagmo::problem{Udp{p}}, static_cast<pagmo::population::size_type>(swarm), static_cast<unsigned>(s));
      if (a == 1) pop = pagmo::nsga2(static_cast<unsigned>(iterations), 0.95, 10., 0.01, 50., static_cast<unsigned>(s)).evolve(pop);
      else pop = pagmo::nspso(static_cast<unsigned>(iterations), 0.6, 2.0, 2.0, 1.0, 0.5, 2u, "crowding distance", false, static_cast<unsigned>(s)).evolve(pop);
      for (const auto& v : pop.get_f()) f.push_back(v);
    }
    ratio[job] = final_hv(f, p);
  }
  std::printf("\nhypervolume of the final set / the true front's, over seeds 1..%d: median (min - max)\n\n| problem |", seeds);
  for (int a = 0; a < algos; ++a) std::printf(" %s |", names[a]);
  std::printf("\n|---|%s\n", ours_only ? "---|" : "---|---|---|");
  for (std::size_t q = 0; q < P; ++q) {
    std::printf("| %s |", problems[q].name.c_str());
    for (int a = 0; a < algos; ++a) {
      const auto first = ratio.begin() + static_cast<long>((q * algos + a) * seeds);
      const std::vector<double> v(first, first + seeds);
      std::printf(" %.3f (%.3f - %.3f) |", bench::median(v), *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()));
    }
    std::printf("\n");
  }
  return 0;
}
