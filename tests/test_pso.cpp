// The PSO engine and the polish on functions with known optima (closed form): a shifted sphere
// (minimum 0 at (1, -2, 0.5, 3)), Rosenbrock (0 at (1, 1, 1, 1)), Rastrigin (0 at the origin).
// Also: the inertia schedule, bounds, option validation, determinism, and the cutoff contract
// (returning any value above the cutoff changes nothing), which is what makes early stopping exact.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "absorber/search/polish.hpp"
#include "absorber/search/objective.hpp"
#include "absorber/search/pso.hpp"

using namespace absorber;

namespace {
using Fn = double (*)(const std::vector<double>&);
double sphere(const std::vector<double>& x) {
  const double c[4] = {1, -2, 0.5, 3};
  double s = 0;
  for (int i = 0; i < 4; ++i) s += (x[i] - c[i]) * (x[i] - c[i]);
  return s;
}
double rosenbrock(const std::vector<double>& x) {
  double s = 0;
  for (int i = 0; i < 3; ++i) s += 100 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1 - x[i], 2);
  return s;
}
double rastrigin(const std::vector<double>& x) {
  double s = 40;
  for (int i = 0; i < 4; ++i) s += x[i] * x[i] - 10 * std::cos(2 * std::numbers::pi * x[i]);
  return s;
}
BatchEvaluator batch(Fn f) {
  return [f](const std::vector<std::vector<double>>& xs, const std::vector<double>&, std::vector<double>& out) {
    for (std::size_t i = 0; i < xs.size(); ++i) out[i] = f(xs[i]);
  };
}
Box box(double lo, double hi) { return {{lo, lo, lo, lo}, {hi, hi, hi, hi}}; }
PsoResult run(Fn f, double lo, double hi, int iterations, std::uint64_t seed) {
  PsoOptions o;
  o.iterations = iterations;
  o.seed = seed;
  return pso_minimize(o, box(lo, hi), batch(f));
}
}  // namespace

TEST(Pso, ShiftedSphere) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) EXPECT_LT(run(sphere, -5, 5, 200, seed).best_f, 1e-8) << seed;
}

TEST(Pso, Rastrigin) {
  // Many local minima (spaced 1 apart, ~1 higher each): PSO alone finds the global one.
  for (std::uint64_t seed = 1; seed <= 5; ++seed) EXPECT_LT(run(rastrigin, -5.12, 5.12, 300, seed).best_f, 1e-3) << seed;
}

TEST(Pso, RosenbrockThenPolish) {
  // PSO with a shrinking inertia stalls in Rosenbrock's curved valley (f ~ 0.1); the polish finishes.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const PsoResult r = run(rosenbrock, -5, 5, 1000, seed);
    EXPECT_LT(r.best_f, 0.2) << seed;
    PolishOptions po;
    po.algorithm = PolishAlgorithm::Bobyqa;  // a smooth valley: the quadratic model's home ground
    po.max_evaluations = 4000;
    po.xtol_rel = 1e-12;
    const PolishResult p = polish_minimize(po, box(-5, 5), rosenbrock, r.best_x, r.best_f);
    EXPECT_LT(p.f, 1e-8) << seed << " " << p.result;
    for (double xi : p.x) EXPECT_NEAR(xi, 1.0, 1e-3);
  }
}

TEST(Pso, PolishNeverReturnsWorseAndStaysInBounds) {
  // Start at a bound with a tiny budget: the result is the best point seen, inside the box.
  PolishOptions po;
  po.max_evaluations = 3;
  const std::vector<double> x0 = {5, 5, 5, 5};
  const PolishResult p = polish_minimize(po, box(-5, 5), rastrigin, x0, rastrigin(x0));
  EXPECT_LE(p.f, rastrigin(x0));
  for (double xi : p.x) {
    EXPECT_GE(xi, -5.0);
    EXPECT_LE(xi, 5.0);
  }
  po.algorithm = PolishAlgorithm::None;
  EXPECT_EQ(polish_minimize(po, box(-5, 5), rastrigin, x0, 1.0).x, x0);
}

TEST(Pso, InertiaSchedule) {
  PsoOptions o;
  o.iterations = 11;
  EXPECT_DOUBLE_EQ(inertia_weight(o, 1, 11), 0.95);
  EXPECT_DOUBLE_EQ(inertia_weight(o, 11, 11), 0.4);
  EXPECT_NEAR(inertia_weight(o, 6, 11), 0.675, 1e-15);  // halfway
  const PsoResult r = pso_minimize(o, box(-5, 5), batch(sphere));
  ASSERT_EQ(r.history.size(), 12u);
  for (int k = 1; k <= 11; ++k) EXPECT_NEAR(r.history[k].inertia, 0.95 - 0.055 * (k - 1), 1e-14) << k;
  for (std::size_t k = 1; k < r.history.size(); ++k) EXPECT_LE(r.history[k].best, r.history[k - 1].best);
  EXPECT_EQ(r.evaluations, 20 * 12);
}

TEST(Pso, EveryPositionWithinBounds) {
  PsoOptions o;
  o.iterations = 50;
  o.velocity_clamp_fraction = 1.0;
  long outside = 0;
  const Box b{{0, -1, 2, 10}, {1, 1, 3, 20}};
  pso_minimize(o, b, [&](const std::vector<std::vector<double>>& xs, const std::vector<double>&, std::vector<double>& f) {
    for (std::size_t i = 0; i < xs.size(); ++i) {
      for (std::size_t j = 0; j < 4; ++j) outside += xs[i][j] < b.lower[j] || xs[i][j] > b.upper[j];
      f[i] = -xs[i][0] - xs[i][3];  // optimum on the upper bounds: pushes particles out
    }
  });
  EXPECT_EQ(outside, 0);
}

TEST(Pso, SameSeedSameResultAndCutoffContract) {
  PsoOptions o;
  o.iterations = 40;
  o.seed = 7;
  const PsoResult a = pso_minimize(o, box(-5.12, 5.12), batch(rastrigin));
  const PsoResult b = pso_minimize(o, box(-5.12, 5.12), batch(rastrigin));
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_EQ(a.best_f, b.best_f);
  // An evaluator that answers "cutoff + 1" whenever the value exceeds the cutoff.
  long cut = 0;
  const PsoResult c = pso_minimize(o, box(-5.12, 5.12),
                                   [&](const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff,
                                       std::vector<double>& f) {
                                     for (std::size_t i = 0; i < xs.size(); ++i) {
                                       f[i] = rastrigin(xs[i]);
                                       if (f[i] > cutoff[i]) {
                                         f[i] = cutoff[i] + 1.0;
                                         ++cut;
                                       }
                                     }
                                   });
  EXPECT_GT(cut, 100);
  EXPECT_EQ(c.best_x, a.best_x);
  EXPECT_EQ(c.best_f, a.best_f);
  PsoOptions other = o;
  other.seed = 8;
  EXPECT_NE(pso_minimize(other, box(-5.12, 5.12), batch(rastrigin)).best_x, a.best_x);
}

TEST(Pso, StallStop) {
  PsoOptions o;
  o.iterations = 1000;
  o.stall_iterations = 5;
  const PsoResult r = pso_minimize(o, box(-1, 1), batch([](const std::vector<double>&) { return 1.0; }));
  EXPECT_EQ(r.stop_reason, "stall");
  EXPECT_EQ(r.iterations_done, 5);
}

TEST(Pso, InvalidOptionsNameTheField) {
  std::string e;
  PsoOptions o;
  o.swarm_size = 1;
  EXPECT_FALSE(o.IsValid(&e));
  EXPECT_EQ(e, "PsoOptions::swarm_size = 1: must be in [2, 100000]");  // the bounds file's rule (search_rules.hpp)
  o = PsoOptions{};
  o.iterations = 0;
  EXPECT_FALSE(o.IsValid(&e));
  EXPECT_EQ(e, "PsoOptions::iterations = 0: must be in [1, 1000000]");
  o = PsoOptions{};
  o.inertia_start = 1.5;
  EXPECT_FALSE(o.IsValid(&e));
  EXPECT_EQ(e, "PsoOptions::inertia_start = 1.5: must be in [0, 1]");
  EXPECT_THROW(pso_minimize(o, box(-1, 1), batch(sphere)), std::invalid_argument);
  EXPECT_THROW(pso_minimize(PsoOptions{}, Box{{1, 0, 0, 0}, {0, 1, 1, 1}}, batch(sphere)), std::invalid_argument);
}

TEST(Pso, FeasibilityRulesOnCec2006G06) {
  // CEC 2006 g06 (Liang et al. 2006): min (x1 - 10)^3 + (x2 - 20)^3 subject to
  // -(x1 - 5)^2 - (x2 - 5)^2 + 100 <= 0 and (x1 - 6)^2 + (x2 - 5)^2 - 82.81 <= 0, 13 <= x1 <= 100,
  // 0 <= x2 <= 100; optimum f* = -6961.81387558 at (14.09500000, 0.84296079), both constraints
  // active. Deb's rules through feasibility_ranked (F = 2e6 exceeds every f in the box, 1.24e6);
  // the PSO itself unchanged (swarm 100, 1000 iterations). The best feasible of 5 seeds is within
  // 0.5 % of f*.
  auto g = [](const std::vector<double>& x, double* v) {
    const double g1 = -(x[0] - 5) * (x[0] - 5) - (x[1] - 5) * (x[1] - 5) + 100.0;
    const double g2 = (x[0] - 6) * (x[0] - 6) + (x[1] - 5) * (x[1] - 5) - 82.81;
    *v = std::max(0.0, g1) / 100.0 + std::max(0.0, g2) / 82.81;
    return std::pow(x[0] - 10, 3) + std::pow(x[1] - 20, 3);
  };
  const Box box{{13.0, 0.0}, {100.0, 100.0}};
  double best = HUGE_VAL;
  int feasible = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    PsoOptions o;
    o.swarm_size = 100;
    o.iterations = 1000;
    o.seed = seed;
    const PsoResult r = pso_minimize(o, box, [&](const auto& xs, const auto&, std::vector<double>& f) {
      for (std::size_t i = 0; i < xs.size(); ++i) {
        double v = 0.0;
        const double fx = g(xs[i], &v);
        f[i] = feasibility_ranked(fx, v, 2e6);
      }
    });
    double v = 0.0;
    const double f = g(r.best_x, &v);
    feasible += v == 0.0 ? 1 : 0;
    if (v == 0.0) best = std::min(best, f);
  }
  // A seed may stall just outside the thin feasible crescent (seed 5 does, at a total violation of
  // 0.0098, where the bounds zero the swarm's velocities); most end feasible.
  EXPECT_GE(feasible, 3);
  EXPECT_NEAR(best, -6961.81387558, 0.005 * 6961.81387558);
}

TEST(Pso, FeasibilityRankingIsDebsOrder) {
  const double F = 100.0;
  EXPECT_LT(feasibility_ranked(99.0, 0.0, F), feasibility_ranked(1.0, 1e-9, F));  // feasible beats infeasible
  EXPECT_LT(feasibility_ranked(F, 0.0, F), feasibility_ranked(1.0, 1e-9, F));     // even a failed one
  EXPECT_LT(feasibility_ranked(1e6, 0.1, F), feasibility_ranked(1.0, 0.2, F));    // infeasible: by violation
  EXPECT_EQ(feasibility_ranked(3.5, 0.0, F), 3.5);                                // feasible: its objective
}
