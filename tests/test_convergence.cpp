// The convergence verdict. References: hand-computed distances and counts on synthetic restarts
// (closed form), and a two-basin function whose basins' depths are known by construction:
//   f(x) = min(1.0 + 10 |x - a|^2, 0.5 + 20 |x - b|^2) on [0, 1]^2, a = (0.2, 0.2), b = (0.8, 0.8),
// a broad shallow basin (minimum 1.0 at a) and a narrow deep one (0.5 at b, where it is lower within
// ~0.22 of b at equal distances).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>

#include "absorber/search/convergence.hpp"
#include "absorber/search/pso.hpp"

using namespace absorber;

namespace {
const std::vector<double> kLo{0.0, 0.0}, kHi{1.0, 1.0};

RestartOutcome outcome(double f, std::vector<double> x, double late = 0.5) {
  RestartOutcome o;
  o.objective = f;
  o.x = std::move(x);
  o.last_improvement_fraction = late;
  return o;
}

double two_basins(const std::vector<double>& x) {
  const double da = (x[0] - 0.2) * (x[0] - 0.2) + (x[1] - 0.2) * (x[1] - 0.2);
  const double db = (x[0] - 0.8) * (x[0] - 0.8) + (x[1] - 0.8) * (x[1] - 0.8);
  return std::min(1.0 + 10.0 * da, 0.5 + 20.0 * db);
}

bool in_deep_basin(const std::vector<double>& x) {
  const double da = (x[0] - 0.2) * (x[0] - 0.2) + (x[1] - 0.2) * (x[1] - 0.2);
  const double db = (x[0] - 0.8) * (x[0] - 0.8) + (x[1] - 0.8) * (x[1] - 0.8);
  return 0.5 + 20.0 * db < 1.0 + 10.0 * da;
}

// Restarts of the in-house PSO on the two-basin function, seeds as a restarted search derives them.
std::vector<RestartOutcome> restarts(int n, int swarm, int iterations) {
  std::vector<RestartOutcome> out;
  for (int k = 0; k < n; ++k) {
    PsoOptions o;
    o.swarm_size = swarm;
    o.iterations = iterations;
    o.seed = restart_seed(7, k);
    const auto r = pso_minimize(o, Box{kLo, kHi},
                                [](const std::vector<std::vector<double>>& xs, const std::vector<double>&,
                                   std::vector<double>& f) {
                                  for (std::size_t i = 0; i < xs.size(); ++i) f[i] = two_basins(xs[i]);
                                });
    out.push_back(outcome(r.best_f, r.best_x));
  }
  return out;
}
}  // namespace

TEST(Convergence, OneRestartCannotJudge) {
  const auto v = judge_convergence({outcome(1.0, {0.5, 0.5})}, kLo, kHi);
  EXPECT_EQ(v.status, ConvergenceStatus::SingleRun);
  EXPECT_EQ(v.within_tolerance, 1);
  EXPECT_DOUBLE_EQ(v.design_spread, 0.0);
  EXPECT_NE(v.advice.find("pso.restarts"), std::string::npos);
}

TEST(Convergence, CountsWithinOnePercentAndNormalisesDistanceByTheBox) {
  // Box widths 1 and 10: (0.1, 0) to (0.1, 1) is 0.1 of the second axis; the normalised distance is
  // sqrt((0^2 + 0.1^2) / 2) = 0.0707107.
  const std::vector<double> lo{0.0, 0.0}, hi{1.0, 10.0};
  const auto v = judge_convergence({outcome(2.00, {0.1, 0.0}), outcome(2.019, {0.1, 1.0}), outcome(2.021, {0.9, 9.0})}, lo, hi);
  EXPECT_EQ(v.status, ConvergenceStatus::Converged);
  EXPECT_EQ(v.within_tolerance, 2);  // 2.019 <= 2.02 < 2.021
  EXPECT_NEAR(v.agreeing_design_spread, std::sqrt(0.01 / 2.0), 1e-12);
  // All three: the farthest pair (0.1, 0) and (0.9, 9): sqrt((0.8^2 + 0.9^2) / 2).
  EXPECT_NEAR(v.design_spread, std::sqrt((0.64 + 0.81) / 2.0), 1e-12);
  EXPECT_FALSE(v.flat);
  EXPECT_DOUBLE_EQ(v.best_objective, 2.0);
  EXPECT_DOUBLE_EQ(v.worst_objective, 2.021);
}

TEST(Convergence, AgreeingButFarApartIsAFlatOptimum) {
  const auto v = judge_convergence({outcome(1.0, {0.1, 0.1}), outcome(1.005, {0.9, 0.9})}, kLo, kHi);
  EXPECT_EQ(v.status, ConvergenceStatus::Converged);
  EXPECT_TRUE(v.flat);
  EXPECT_NEAR(v.agreeing_design_spread, 0.8, 1e-12);
}

TEST(Convergence, AFixedVariableDoesNotCountInTheDistance) {
  // Third variable fixed (lower == upper): the distance is over the two free ones only.
  const auto v = judge_convergence({outcome(1.0, {0.0, 0.0, 3.0}), outcome(1.0, {0.3, 0.4, 3.0})}, {0.0, 0.0, 3.0},
                                   {1.0, 1.0, 3.0});
  EXPECT_NEAR(v.agreeing_design_spread, std::sqrt((0.09 + 0.16) / 2.0), 1e-12);
}

TEST(Convergence, AdviceFollowsWhenTheSearchesLastImproved) {
  const auto late = judge_convergence({outcome(1.0, {0.2, 0.2}, 0.95), outcome(2.0, {0.8, 0.8}, 0.9)}, kLo, kHi);
  EXPECT_EQ(late.status, ConvergenceStatus::NotConverged);
  EXPECT_NE(late.advice.find("pso.iterations"), std::string::npos);
  const auto stalled = judge_convergence({outcome(1.0, {0.2, 0.2}, 0.3), outcome(2.0, {0.8, 0.8}, 0.2)}, kLo, kHi);
  EXPECT_NE(stalled.advice.find("pso.restarts"), std::string::npos);
}

TEST(Convergence, RejectsWhatItCannotJudge) {
  EXPECT_THROW(judge_convergence({}, kLo, kHi), std::invalid_argument);
  EXPECT_THROW(judge_convergence({outcome(NAN, {0.1, 0.1})}, kLo, kHi), std::invalid_argument);
  EXPECT_THROW(judge_convergence({outcome(1.0, {0.1})}, kLo, kHi), std::invalid_argument);
}

TEST(Convergence, RestartSeedKeepsTheFirstAndSpreadsTheOthers) {
  EXPECT_EQ(restart_seed(42, 0), 42u);  // one restart: the search it always was
  std::set<std::uint64_t> seen;
  for (std::uint64_t s = 1; s <= 4; ++s)
    for (int k = 0; k < 8; ++k) seen.insert(restart_seed(s, k));
  EXPECT_EQ(seen.size(), 32u);  // 31 bits of SplitMix64: a collision among 32 has odds ~2e-7
  for (int k = 1; k < 8; ++k) EXPECT_LE(restart_seed(1, k), 2147483647u);  // a seed a bounds file accepts
}

TEST(Convergence, TwoBasinsTinySwarmsLandInBothAndAreNotConverged) {
  // Two particles, one iteration: each restart stays near its initial pair, so restarts fall in
  // either basin and none refines its basin to within 1 % of another's.
  const auto outs = restarts(6, 2, 1);
  int deep = 0, shallow = 0;
  for (const auto& o : outs) (in_deep_basin(o.x) ? deep : shallow)++;
  EXPECT_GE(deep, 1);
  EXPECT_GE(shallow, 1);
  const auto v = judge_convergence(outs, kLo, kHi);
  EXPECT_EQ(v.status, ConvergenceStatus::NotConverged);
  EXPECT_EQ(v.within_tolerance, 1);
}

TEST(Convergence, TwoBasinsFullSwarmsAllReachTheDeepOne) {
  // The paper's swarm (20 particles) over 30 iterations: every restart finds the deep basin's 0.5.
  const auto outs = restarts(4, 20, 30);
  for (const auto& o : outs) EXPECT_NEAR(o.objective, 0.5, 1e-3);
  const auto v = judge_convergence(outs, kLo, kHi);
  EXPECT_EQ(v.status, ConvergenceStatus::Converged);
  EXPECT_EQ(v.within_tolerance, 4);
  EXPECT_LT(v.agreeing_design_spread, 0.01);  // all at b = (0.8, 0.8): within 1 % of the box
  EXPECT_NEAR(v.best_objective, 0.5, 1e-3);
}
