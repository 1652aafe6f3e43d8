// Robust design. References: closed forms for the statistics (CVaR of equally
// weighted values, Rockafellar and Uryasev 2000), the published first Sobol points and the
// (0, m, s)-net property of dimensions 1-2 (Joe and Kuo 2008), Latin hypercube stratification,
// and invariants of the search: common random numbers, the thread count changes nothing, and a
// robust optimum evaluated again on its own sample reproduces its reported statistic exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <new>
#include <set>
#include <stdexcept>
#include <string>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/search/optimize.hpp"
#include "absorber/search/executor.hpp"
#include "absorber/search/robust.hpp"
#include "search/parallel_runs.hpp"

#include "test_helpers.hpp"

using namespace absorber;

namespace {

const Model& small_model() {
  static const Model m = [] {
    Scenario s;
    s.model = "exact";
    s.impact.target_peak_m = 0.0881;
    s.simulation.t_end_s = 30.0;
    return build_model(s);
  }();
  return m;
}

OptimizeOptions small_robust_options(int threads) {
  OptimizeOptions o;
  o.pso.swarm_size = 6;
  o.pso.iterations = 2;
  o.pso.seed = 5;
  o.polish.max_evaluations = 4;
  o.threads = threads;
  o.companion_runs = false;
  o.uncertainty.samples = 3;
  o.uncertainty.seed = 11;
  o.uncertainty.ranges[0] = UncertainRange{0.5, 1.5};    // impact speed scale
  o.uncertainty.ranges[2] = UncertainRange{10.0, 14.0};  // impact time
  o.uncertainty.ranges[3] = UncertainRange{1e-4, 1e-2};  // beta0, log-uniform
  o.robust = {RobustStatistic::Cvar, 0.5};
  return o;
}

}  // namespace

TEST(RobustStatistic, ClosedFormsOfMeanWorstAndCvar) {
  const std::vector<double> v = {3, 1, 4, 10, 5, 9, 2, 6, 8, 7};  // 1..10, shuffled
  EXPECT_DOUBLE_EQ(robust_statistic(v, {RobustStatistic::Mean, 0.9}), 5.5);
  EXPECT_DOUBLE_EQ(robust_statistic(v, {RobustStatistic::Worst, 0.9}), 10.0);
  EXPECT_DOUBLE_EQ(robust_statistic(v, {RobustStatistic::Cvar, 0.9}), 10.0);  // tail of one value
  // Tail mass 2.5 values: (10 + 9 + 0.5 x 8) / 2.5.
  EXPECT_DOUBLE_EQ(robust_statistic(v, {RobustStatistic::Cvar, 0.75}), 23.0 / 2.5);
  EXPECT_DOUBLE_EQ(robust_statistic(v, {RobustStatistic::Cvar, 0.0}), 5.5);  // the whole sample: the mean
  // K = 16, alpha 0.9 (bounds/robust.json): tail 1.6 values, (16 + 0.6 x 15) / 1.6.
  std::vector<double> w;
  for (int i = 1; i <= 16; ++i) w.push_back(i);
  EXPECT_DOUBLE_EQ(robust_statistic(w, {RobustStatistic::Cvar, 0.9}), (16.0 + 0.6 * 15.0) / 1.6);
}

TEST(Sampling, SobolFirstPointsAndNetProperty) {
  // Unshifted: the first 8 points of dimensions 1 and 2 (as published, e.g. scipy's unscrambled Sobol).
  const auto p = sobol_points(8, 2, 0);
  const double d1[8] = {0, 0.5, 0.75, 0.25, 0.375, 0.875, 0.625, 0.125};
  const double d2[8] = {0, 0.5, 0.25, 0.75, 0.375, 0.875, 0.125, 0.625};
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(p[static_cast<std::size_t>(i)][0], d1[i]) << i;
    EXPECT_EQ(p[static_cast<std::size_t>(i)][1], d2[i]) << i;
  }
  // Dimensions 1-2 of the first 16 points form a (0, 4, 2)-net: every elementary box of area
  // 1/16 (2^-a by 2^-(4-a)) holds exactly one point; every 1-D projection of all five dimensions
  // is stratified in 16ths. A digital shift (seed != 0) keeps both.
  for (std::uint64_t seed : {0u, 7u}) {
    const auto q = sobol_points(16, 5, seed);
    for (int a = 0; a <= 4; ++a) {
      std::set<std::pair<int, int>> boxes;
      for (const auto& x : q) boxes.insert({static_cast<int>(x[0] * (1 << a)), static_cast<int>(x[1] * (1 << (4 - a)))});
      EXPECT_EQ(boxes.size(), 16u) << "seed " << seed << " a " << a;
    }
    for (std::size_t d = 0; d < 5; ++d) {
      std::set<int> strata;
      for (const auto& x : q) strata.insert(static_cast<int>(x[d] * 16));
      EXPECT_EQ(strata.size(), 16u) << "seed " << seed << " dim " << d;
    }
  }
}

TEST(Sampling, SobolSixthDimensionIsJoeKuos) {
  // Reference: scipy.stats.qmc.Sobol(d=6, scramble=False), the first 16 points of dimension 6
  // (new-joe-kuo-6.21201: s = 4, a = 1, m = 1 1 3 3), used for a link damping range.
  const auto p = sobol_points(16, 6, 0);
  const double d6[16] = {0.0, 0.5, 0.75, 0.25, 0.125, 0.625, 0.875, 0.375, 0.3125, 0.8125, 0.5625, 0.0625, 0.4375, 0.9375, 0.6875, 0.1875};
  for (int i = 0; i < 16; ++i) EXPECT_EQ(p[static_cast<std::size_t>(i)][5], d6[i]) << i;
}

TEST(Sampling, LatinHypercubeStratifiesEveryDimension) {
  const auto p = latin_hypercube_points(20, 3, 42);
  for (std::size_t d = 0; d < 3; ++d) {
    std::set<int> strata;
    for (const auto& x : p) {
      EXPECT_GE(x[d], 0.0);
      EXPECT_LT(x[d], 1.0);
      strata.insert(static_cast<int>(x[d] * 20));
    }
    EXPECT_EQ(strata.size(), 20u);
  }
}

TEST(Sampling, ScenariosMapTheRangesAndBeta0IsLogUniform) {
  UncertaintyOptions u;
  u.samples = 16;
  u.ranges[3] = UncertainRange{1e-4, 1e-2};
  const Scenario nominal = small_model().scenario();
  const auto s = draw_scenarios(u, nominal, 16, 0);  // unshifted: point 1 is 0.5 in dimension 1
  EXPECT_NEAR(s[1].beta0_rad, 1e-3, 1e-15);             // the log-midpoint of [1e-4, 1e-2]
  EXPECT_NEAR(s[0].beta0_rad, 1e-4, 1e-18);             // the origin: the lower bound
  for (const auto& x : s) {
    EXPECT_EQ(x.impact_speed_scale, 1.0);  // not uncertain: nominal
    EXPECT_EQ(x.impact_time_s, nominal.impact.time_s);
    EXPECT_EQ(x.tip_mass_kg, nominal.arm.tip_mass_kg);
  }
}

TEST(Robust, CommonRandomNumbersAndTheOptimumReproducesItsStatistic) {
  const Model& model = small_model();
  const OptimizeOptions o = small_robust_options(2);
  const OptimizeSummary s = optimize(model, o);
  ASSERT_TRUE(s.robust && s.optimum.robust);
  ASSERT_EQ(s.robust->scenarios.size(), 3u);
  // The same K scenarios for every design: re-evaluating any evaluated design on a freshly drawn
  // set (same seed) gives its recorded values, scenario by scenario.
  const auto again = draw_scenarios(o.uncertainty, model.scenario(), 3, o.uncertainty.seed);
  const std::vector<Model> models = build_scenario_models(model, again);
  RobustBatchEvaluator search_like(models, 1, {o.early_stopping, o.objective, o.constraints}, o.robust);
  for (std::size_t i : {std::size_t{0}, s.evaluations.size() / 2, s.evaluations.size() - 1}) {
    const DesignEvaluation& e = s.evaluations[i];
    ASSERT_TRUE(e.robust);
    const DesignEvaluation r = search_like.evaluate({e.design}).front();
    EXPECT_EQ(r.robust->values, e.robust->values) << "evaluation " << i;
  }
  // The optimum's reported statistic is that of its exact runs on the search sample.
  RobustBatchEvaluator exact(models, 2, {false, o.objective, o.constraints}, o.robust);
  const DesignEvaluation r = exact.evaluate({s.optimum.design}).front();
  EXPECT_EQ(r.robust->statistic, s.optimum.robust->statistic);
  EXPECT_EQ(r.objective, s.optimum.objective);
  EXPECT_DOUBLE_EQ(s.optimum.robust->statistic, robust_statistic(s.optimum.robust->values, o.robust));
  // The scenarios differ (the statistic is over different impacts, not one repeated).
  EXPECT_NE(s.optimum.robust->values[0], s.optimum.robust->values[1]);
}

TEST(Robust, OneAndTwoThreadsGiveTheSameRobustOptimum) {
  const OptimizeSummary a = optimize(small_model(), small_robust_options(1));
  const OptimizeSummary b = optimize(small_model(), small_robust_options(2));
  EXPECT_EQ(a.optimum.design.m3_kg, b.optimum.design.m3_kg);
  EXPECT_EQ(a.optimum.design.r_m, b.optimum.design.r_m);
  EXPECT_EQ(a.optimum.objective, b.optimum.objective);
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (std::size_t i = 0; i < a.evaluations.size(); ++i) EXPECT_EQ(a.evaluations[i].objective, b.evaluations[i].objective);
}

TEST(Robust, BoundsFileUncertaintyIsParsedAndBadOnesNamed) {
  const nlohmann::json b = read_json_file(std::string(ABSORBER_SOURCE_DIR) + "/bounds/robust.json");
  const OptimizeProblem p = parse_bounds(b);
  EXPECT_EQ(p.options.uncertainty.samples, 16);
  EXPECT_EQ(p.options.robust.statistic, RobustStatistic::Cvar);
  EXPECT_EQ(p.options.robust.alpha, 0.9);
  ASSERT_TRUE(p.options.uncertainty.ranges[1]);
  EXPECT_EQ(p.options.uncertainty.ranges[1]->upper, 1.0);
  const auto error_at = test_support::bounds_error_at;
  nlohmann::json bad = b;
  bad["uncertainty"].erase("samples");
  EXPECT_EQ(error_at(bad), "/uncertainty/samples");
  bad = b;
  bad["uncertainty"]["impact_position_m"]["upper"] = 1.5;  // beyond l2
  EXPECT_EQ(error_at(bad), "/uncertainty/impact_position_m/upper");
  bad = b;
  bad["robust"]["alpha"] = 1.0;
  EXPECT_EQ(error_at(bad), "/robust/alpha");
  bad = b;
  bad["robust"]["statistic"] = "median";
  EXPECT_EQ(error_at(bad), "/robust/statistic");
  bad = b;
  bad.erase("uncertainty");
  EXPECT_EQ(error_at(bad), "/robust");
  bad = b;
  bad["uncertainty"]["sampling"] = "halton";
  EXPECT_EQ(error_at(bad), "/uncertainty/sampling");
  // An explicit list instead of ranges.
  bad = b;
  bad["uncertainty"] = {{"scenarios", {{{"impact_speed_scale", 0.5}}, {{"beta0_rad", 0.01}}}}};
  const OptimizeProblem listed = parse_bounds(bad);
  ASSERT_EQ(listed.options.uncertainty.scenarios.size(), 2u);
  EXPECT_EQ(listed.options.uncertainty.samples, 2);
  EXPECT_EQ(listed.options.uncertainty.scenarios[1].beta0_rad, 0.01);
  EXPECT_EQ(listed.options.uncertainty.scenarios[1].impact_speed_scale, 1.0);
  bad["uncertainty"]["scenarios"][0]["impact_speed_scale"] = -1;
  EXPECT_EQ(error_at(bad), "/uncertainty/scenarios/0/impact_speed_scale");
}

TEST(Robust, ResumeFromACheckpointEqualsTheUninterruptedRun) {
  // The robust evaluations (their per-scenario values) travel in the checkpoint too.
  OptimizeOptions o = small_robust_options(2);
  std::vector<nlohmann::json> states;
  o.checkpoint = [&](const nlohmann::json& j) { states.push_back(j); };
  const OptimizeSummary full = optimize(small_model(), o);
  ASSERT_EQ(states.size(), 3u);
  OptimizeOptions r = small_robust_options(2);
  r.resume = states[1];
  const OptimizeSummary resumed = optimize(small_model(), r);
  EXPECT_EQ(resumed.optimum.objective, full.optimum.objective);
  EXPECT_EQ(resumed.optimum.robust->values, full.optimum.robust->values);
  ASSERT_EQ(resumed.evaluations.size(), full.evaluations.size());
  for (std::size_t i = 0; i < full.evaluations.size(); ++i) {
    ASSERT_TRUE(resumed.evaluations[i].robust);
    EXPECT_EQ(resumed.evaluations[i].robust->values, full.evaluations[i].robust->values) << i;
  }
  EXPECT_EQ(resumed.simulations, full.simulations);
}

// The one parallel loop of every batch (search/parallel_runs.hpp). Invariant: a run's exception is
// that run's failure, every other run still happens, and only std::bad_alloc ends the batch.
TEST(ParallelRuns, AnExceptionFailsItsRunAndOnlyALostAllocationEndsTheBatch) {
  const long n = 40;
  std::vector<double> out(n, 0.0);
  std::vector<std::string> why(n);
  auto run = [&](long i, int) {
    if (i % 7 == 3) throw InputError("boom " + std::to_string(i));
    out[static_cast<std::size_t>(i)] = static_cast<double>(i * i);
  };
  auto fail = [&](long i, const std::string& reason) {
    out[static_cast<std::size_t>(i)] = -1.0;
    why[static_cast<std::size_t>(i)] = reason;
  };
  detail::parallel_runs(n, 2, run, fail);
  for (long i = 0; i < n; ++i) {
    if (i % 7 == 3) {
      EXPECT_EQ(out[static_cast<std::size_t>(i)], -1.0);
      EXPECT_EQ(why[static_cast<std::size_t>(i)], "the evaluation threw: boom " + std::to_string(i));
    } else {
      EXPECT_EQ(out[static_cast<std::size_t>(i)], static_cast<double>(i * i));
    }
  }
  std::vector<int> done(n, 0);
  EXPECT_THROW(detail::parallel_runs(
                   n, 2,
                   [&](long i, int) {
                     done[static_cast<std::size_t>(i)] = 1;
                     if (i == 5) throw std::bad_alloc();
                   },
                   fail),
               std::bad_alloc);
  EXPECT_EQ(std::count(done.begin(), done.end(), 1), n);  // the other runs were not abandoned
}

// The executor's local runner (every MPI rank's) gives evaluate_design's numbers, on its share of
// the requests only; a request for a model that does not exist is the caller's bug (it throws).
TEST(ParallelRuns, LocalRunnerRunsItsShareAsEvaluateDesignDoes) {
  OptimizeOptions o = small_robust_options(2);
  const SearchModels models = search_models(small_model(), o);
  ASSERT_EQ(models.size(), 4u);  // the nominal model and 3 scenarios
  LocalRunner runner(models, o);
  const std::vector<double> x{0.05, 0.001, 0.1, 0.6};
  const std::vector<RunRequest> req{{0, x, HUGE_VAL}, {1, x, HUGE_VAL}, {2, x, HUGE_VAL}, {3, x, HUGE_VAL}};
  std::vector<DesignEvaluation> out;
  runner.run(req, 1, 2, out);  // requests 1 and 3
  ASSERT_EQ(out.size(), 4u);
  const AbsorberDesign d = o.bounds.to_design(x, small_model().scenario().absorber.design);
  for (std::uint32_t m : {1u, 3u}) {
    Workspace ws(models.at(m));
    const DesignEvaluation e = evaluate_design(models.at(m), ws, d, HUGE_VAL, search_evaluation_options(o));
    EXPECT_EQ(out[m].objective, e.objective) << "model " << m;
    EXPECT_EQ(out[m].metrics.max_abs_beta_rad, e.metrics.max_abs_beta_rad);
    EXPECT_EQ(out[m].rhs_evaluations, e.rhs_evaluations);
  }
  EXPECT_EQ(out[0].rhs_evaluations, 0L);  // not this share's
  EXPECT_THROW(runner.run({{7, x, HUGE_VAL}}, 0, 1, out), std::out_of_range);
}
