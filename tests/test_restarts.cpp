// Restarts of the single-objective search on the real kernel, kept small (30 s horizon, swarm 8,
// 4 iterations, no companion runs). References are invariants of the method: restart 0 is the
// plain search (same seed), the answer is the best restart, the thread count changes nothing
// (bit for bit), and the options' rules.
#include <gtest/gtest.h>

#include <map>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/search/optimize.hpp"

#include "optimize_test_helpers.hpp"  // the calibrated model on a 30 s horizon

using namespace absorber;
using absorber::test::calibrated_model;

namespace {

OptimizeOptions options(int restarts, int threads) {
  OptimizeOptions o;
  o.pso.swarm_size = 8;
  o.pso.iterations = 4;
  o.pso.seed = 5;
  o.polish.max_evaluations = 8;
  o.companion_runs = false;
  o.restarts = restarts;
  o.threads = threads;
  return o;
}

const OptimizeSummary& run(int restarts, int threads) {
  static std::map<std::pair<int, int>, OptimizeSummary> cache;
  const auto key = std::make_pair(restarts, threads);
  if (!cache.count(key)) cache[key] = optimize(calibrated_model(), options(restarts, threads));
  return cache[key];
}

}  // namespace

TEST(Restarts, OneRestartIsThePlainSearchAndCannotJudge) {
  const OptimizeSummary& s = run(1, 2);
  ASSERT_EQ(s.restarts.size(), 1u);
  EXPECT_EQ(s.restarts[0].seed, 5u);  // restart 0 keeps the file's seed
  ASSERT_TRUE(s.convergence.has_value());
  EXPECT_EQ(s.convergence->status, ConvergenceStatus::SingleRun);
  // The restart's result is the search's: the optimum is its exact re-run (never worse, the polish
  // included), and it used every evaluation of the run.
  EXPECT_LE(s.optimum.objective, s.restarts[0].objective + 1e-12);
  EXPECT_EQ(s.restarts[0].evaluations, static_cast<long>(s.evaluations.size()));
}

TEST(Restarts, TheAnswerIsTheBestRestartAndRestartZeroIsThePlainSearch) {
  const OptimizeSummary& one = run(1, 2);
  const OptimizeSummary& three = run(3, 2);
  ASSERT_EQ(three.restarts.size(), 3u);
  // Same seed, same evaluator: restart 0 of three is the one-restart search, bit for bit.
  EXPECT_EQ(three.restarts[0].objective, one.restarts[0].objective);
  EXPECT_EQ(three.restarts[0].x, one.restarts[0].x);
  EXPECT_NE(three.restarts[1].seed, three.restarts[0].seed);
  double best = three.restarts[0].objective;
  for (const auto& r : three.restarts) best = std::min(best, r.objective);
  EXPECT_EQ(three.convergence->best_objective, best);
  EXPECT_LE(three.optimum.objective, best + 1e-12);
  long total = 0;
  for (const auto& r : three.restarts) {
    EXPECT_EQ(r.first_evaluation, total);  // restarts follow one another in the list of evaluations
    // Its search: the initial swarm and 4 iterations of 8 (the PSO evaluates every particle each
    // iteration); the rest is its polish (at most its budget of 8).
    EXPECT_EQ(r.search_evaluations, 8 * (4 + 1));
    EXPECT_LE(r.evaluations - r.search_evaluations, 8);
    EXPECT_FALSE(r.interrupted);
    total += r.evaluations;
  }
  EXPECT_EQ(total, static_cast<long>(three.evaluations.size()));  // every evaluation belongs to one restart
  EXPECT_NE(three.convergence->status, ConvergenceStatus::SingleRun);
}

TEST(Restarts, OneAndTwoThreadsGiveTheSameRestarts) {
  const OptimizeSummary& a = run(3, 1);
  const OptimizeSummary& b = run(3, 2);
  ASSERT_EQ(a.restarts.size(), b.restarts.size());
  for (std::size_t k = 0; k < a.restarts.size(); ++k) {
    EXPECT_EQ(a.restarts[k].seed, b.restarts[k].seed);
    EXPECT_EQ(a.restarts[k].objective, b.restarts[k].objective);
    EXPECT_EQ(a.restarts[k].x, b.restarts[k].x);
    EXPECT_EQ(a.restarts[k].evaluations, b.restarts[k].evaluations);
  }
  EXPECT_EQ(a.optimum.objective, b.optimum.objective);
  EXPECT_EQ(a.convergence->status, b.convergence->status);
}

TEST(Restarts, TheOptionsRulesNameTheField) {
  std::string error;
  OptimizeOptions o = options(0, 1);
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("restarts = 0"), std::string::npos) << error;
  o = options(2, 1);
  o.multi.objectives = {"attenuation_time_s", "m3_kg"};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("single-objective"), std::string::npos) << error;
  o = options(2, 1);
  o.checkpoint = [](const nlohmann::json&) {};
  EXPECT_TRUE(o.IsValid(&error)) << error;  // a checkpoint holds every restart (test_faults.cpp)
  // The bounds file: the pointer, the value and the rule.
  nlohmann::json j = nlohmann::json::parse(R"({"variables": {"m3_kg": {"lower": 0.01, "upper": 0.05},
    "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001}, "rc3_m": {"lower": 0.02, "upper": 0.1},
    "r_m": {"lower": 0.2, "upper": 0.8}}, "pso": {"restarts": 0}})");
  try {
    parse_bounds(j);
    ADD_FAILURE() << "restarts 0 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/pso/restarts"), std::string::npos) << e.what();
  }
  j["pso"]["restarts"] = 4;
  EXPECT_EQ(parse_bounds(j).options.restarts, 4);
}
