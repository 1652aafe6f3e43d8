// The robust search's statistics and its validation. References: closed forms of the statistics
// over the scenarios that ran (a scenario not modelled is outside them, counted), hand counts for
// the comparison of two designs on one sample, and for samples "auto" each round against an
// independent search with that K and an independent evaluation on the validation sample.
#include <gtest/gtest.h>

#include <cmath>

#include "absorber/analysis/calibration.hpp"
#include "absorber/search/optimize.hpp"
#include "absorber/search/robust.hpp"
#include "report/opt_report.hpp"
#include "test_helpers.hpp"

using namespace absorber;

namespace {

const Model& quick_model() {
  static const Model m = [] {
    Scenario s;
    s.model = "paper";
    s.impact.target_peak_m = 0.0881;
    s.simulation.t_end_s = 20.0;
    return build_model(s);
  }();
  return m;
}

DesignEvaluation ran(double t_a) {
  DesignEvaluation e;
  e.status = EvaluationStatus::Exact;
  e.metrics.attenuation.time_s = t_a;
  return e;
}

RobustStats stats(std::vector<double> v, std::vector<int> not_modelled, double statistic) {
  RobustStats r;
  r.values = std::move(v);
  r.not_modelled = std::move(not_modelled);
  r.statistic = statistic;
  return r;
}

OptimizeOptions tiny_robust(int samples) {
  OptimizeOptions o;
  o.pso.swarm_size = 6;
  o.pso.iterations = 2;
  o.pso.seed = 3;
  o.polish.max_evaluations = 4;
  o.threads = 2;
  o.companion_runs = false;
  o.uncertainty.samples = samples;
  o.uncertainty.seed = 7;
  o.uncertainty.ranges[0] = UncertainRange{0.5, 1.5};  // impact speed scale
  o.uncertainty.ranges[1] = UncertainRange{0.5, 1.0};  // impact point: some fall on the joint
  o.uncertainty.validation_samples = 8;
  o.uncertainty.validation_seed = 99;
  o.robust = {RobustStatistic::Cvar, 0.5};
  return o;
}

}  // namespace

TEST(RobustValidation, AScenarioNotModelledIsOutsideTheStatisticsAndCounted) {
  const Model& m = quick_model();
  const std::vector<Model> models{m, m, m};
  DesignEvaluation rejected;
  rejected.status = EvaluationStatus::Rejected;
  rejected.reason = "cannot be modelled";
  const std::vector<DesignEvaluation> runs{ran(2.0), rejected, ran(4.0)};
  const EvaluationOptions eo{false, ObjectiveKind::AttenuationTime, {}};
  const DesignEvaluation mean = reduce_runs(models, runs, eo, {RobustStatistic::Mean, 0.9});
  ASSERT_TRUE(mean.robust);
  EXPECT_EQ(mean.robust->failed(), 1);
  EXPECT_EQ(mean.robust->not_modelled, std::vector<int>{1});
  EXPECT_DOUBLE_EQ(mean.robust->statistic, 3.0);  // (2 + 4) / 2: the rejected run is not in it
  EXPECT_DOUBLE_EQ(mean.robust->mean, 3.0);
  EXPECT_DOUBLE_EQ(mean.robust->worst, 4.0);
  EXPECT_DOUBLE_EQ(mean.robust->median, 3.0);
  EXPECT_DOUBLE_EQ(mean.robust->spread, 1.0);
  // The rank keeps the design below every design modelled everywhere: its failed run at 100 T.
  const double F = failed_objective(m, ObjectiveKind::AttenuationTime);
  EXPECT_DOUBLE_EQ(mean.objective, (2.0 + F + 4.0) / 3.0);
  EXPECT_FALSE(mean.feasible);
  // CVaR 0.5 of {2, 4}: the worst half, 4.
  const DesignEvaluation cvar = reduce_runs(models, runs, eo, {RobustStatistic::Cvar, 0.5});
  EXPECT_DOUBLE_EQ(cvar.robust->statistic, 4.0);
  // All modelled: the statistics and the rank are the plain ones.
  const DesignEvaluation all = reduce_runs(models, {ran(2.0), ran(6.0), ran(4.0)}, eo, {RobustStatistic::Mean, 0.9});
  EXPECT_EQ(all.robust->failed(), 0);
  EXPECT_DOUBLE_EQ(all.objective, 4.0);
  EXPECT_DOUBLE_EQ(all.robust->statistic, 4.0);
}

TEST(RobustValidation, ComparisonCountsTheScenariosBothModelled) {
  DesignEvaluation a, b;
  a.robust = stats({1.0, 5.0, 3.0, 2.0}, {}, 4.0);
  b.robust = stats({2.0, 4.0, 3.0, 9.0}, {}, 6.0);
  ValidationComparison c = compare_on_sample(a, b);
  EXPECT_EQ(c.both_modelled, 4);
  EXPECT_EQ(c.robust_faster, 2);   // scenarios 0 and 3
  EXPECT_EQ(c.nominal_faster, 1);  // scenario 1; scenario 2 is a tie
  EXPECT_TRUE(c.robust_statistic_no_worse);
  b.robust = stats({2.0, 4.0, 3.0, 9.0}, {3}, 3.5);
  c = compare_on_sample(a, b);
  EXPECT_EQ(c.both_modelled, 3);
  EXPECT_EQ(c.robust_faster, 1);
  EXPECT_FALSE(c.robust_statistic_no_worse);
}

TEST(RobustValidation, ImpactsOnTheJointAreSimulatedInTheRobustStatistics) {
  // An explicit scenario list with an impact on the rod's joint (r = 0.6) and two 1 mm beyond
  // either edge of its footprint (half the link's width b2 from the joint's centre): all three
  // are simulated (none rejected or failed).
  const Model& m = quick_model();
  const double beyond_edge_m = 0.5 * m.scenario().arm.b2_m + 0.001;
  std::vector<ScenarioSample> list(3, nominal_sample(m.scenario()));
  list[0].impact_position_m = 0.6;
  list[1].impact_position_m = 0.6 + beyond_edge_m;
  list[2].impact_position_m = 0.6 - beyond_edge_m;
  const std::vector<Model> models = build_scenario_models(m, list);
  RobustBatchEvaluator ev(models, 2, {false, ObjectiveKind::AttenuationTime, {}}, {RobustStatistic::Worst, 0.9});
  const DesignEvaluation e = ev.evaluate({AbsorberDesign{0.1, 0.0005, 0.2, 0.6}}).front();
  ASSERT_TRUE(e.robust);
  EXPECT_EQ(e.robust->failed(), 0);
  EXPECT_EQ(e.status, EvaluationStatus::Exact);
  EXPECT_EQ(impacts_on_joint_housing(list, AbsorberDesign{0.1, 0.0005, 0.2, 0.6}, m.scenario().arm), 1);
}

TEST(RobustValidation, SamplesAutoParsesAndIsChecked) {
  nlohmann::json j = {{"variables", {{"m3_kg", {{"lower", 0.05}, {"upper", 0.3}}}, {"c2_N_m_s_per_rad", {{"lower", 1e-4}, {"upper", 1e-3}}},
                                     {"rc3_m", {{"lower", 0.1}, {"upper", 0.5}}}, {"r_m", {{"lower", 0.2}, {"upper", 0.8}}}}},
                       {"uncertainty", {{"samples", "auto"}, {"auto_max_samples", 64}, {"impact_speed_scale", {{"lower", 0.5}, {"upper", 1.5}}}}},
                      {"robust", {{"statistic", "cvar"}}}};
  const OptimizeProblem p = parse_bounds(j);
  EXPECT_TRUE(p.options.uncertainty.auto_samples);
  EXPECT_EQ(p.options.uncertainty.samples, 16);
  EXPECT_EQ(p.options.uncertainty.auto_max_samples, 64);
  j["uncertainty"]["samples"] = "many";
  EXPECT_EQ(test_support::bounds_error_at(j), "/uncertainty/samples");
  j["uncertainty"]["samples"] = "auto";
  j["uncertainty"]["auto_tolerance"] = 0.0;
  EXPECT_EQ(test_support::bounds_error_at(j), "/uncertainty/auto_tolerance");
  OptimizeOptions o = tiny_robust(2);
  o.uncertainty.auto_samples = true;
  o.uncertainty.validation_samples = 0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("validation_samples"), std::string::npos) << error;
}

TEST(RobustValidation, SamplesAutoRoundsAreTheFixedKSearchesAndTheirValidation) {
  const Model& m = quick_model();
  OptimizeOptions o = tiny_robust(2);
  o.uncertainty.auto_samples = true;
  o.uncertainty.auto_max_samples = 8;
  o.uncertainty.auto_tolerance = 1e-9;  // never met: the rounds run to the budget, 2, 4, 8
  const OptimizeSummary s = optimize(m, o);
  ASSERT_TRUE(s.robust);
  const auto& rounds = s.robust->rounds;
  ASSERT_EQ(rounds.size(), 3u);
  EXPECT_EQ(rounds[0].samples, 2);
  EXPECT_EQ(rounds[1].samples, 4);
  EXPECT_EQ(rounds[2].samples, 8);
  EXPECT_NE(s.robust->rounds_stop.find("budget"), std::string::npos) << s.robust->rounds_stop;
  EXPECT_EQ(s.robust->scenarios.size(), 8u);  // the summary is the last round's search
  // Round K = 4 against its own fixed-K search, and its validation against an independent
  // evaluation on the same validation sample.
  OptimizeOptions fixed = tiny_robust(4);
  const OptimizeSummary f = optimize(m, fixed);
  EXPECT_EQ(rounds[1].optimum_x, design_vector(f.optimum.design));
  EXPECT_EQ(rounds[1].in_sample_s, f.optimum.robust->statistic);
  const auto validation = draw_scenarios(fixed.uncertainty, m.scenario(), 8, 99);
  const std::vector<Model> vm = build_scenario_models(m, validation);
  RobustBatchEvaluator ve(vm, 1, {false, fixed.objective, fixed.constraints}, fixed.robust);
  EXPECT_EQ(rounds[1].validation_s, ve.evaluate({f.optimum.design}).front().robust->statistic);
  for (const SampleRound& r : rounds)
    EXPECT_EQ(r.agree, std::abs(r.validation_s - r.in_sample_s) <= 1e-9 * std::abs(r.validation_s));
  // A tolerance every round meets stops at the first. Its first round is the K = 2 search above
  // (the tolerance only decides when the rounds stop): its two statistics are positive times of
  // one design within a factor of two of each other, so |validation - in sample| < 0.999999
  // validation holds; asserted first so that the stop below is not checked vacuously.
  o.uncertainty.auto_tolerance = 0.999999;
  const OptimizeSummary one = optimize(m, o);
  ASSERT_FALSE(one.robust->rounds.empty());
  const SampleRound& first = one.robust->rounds.front();
  EXPECT_EQ(first.in_sample_s, rounds[0].in_sample_s);
  EXPECT_EQ(first.validation_s, rounds[0].validation_s);
  ASSERT_GT(first.in_sample_s, 0.0);
  ASSERT_LT(first.in_sample_s, 2.0 * first.validation_s);
  ASSERT_TRUE(first.agree);
  EXPECT_EQ(one.robust->rounds.size(), 1u);
  // The report lists the rounds.
  const std::string md = optimum_markdown(m, s);
  EXPECT_NE(md.find("Sample size by validation"), std::string::npos);
}

TEST(RobustValidation, SamplesAutoSearchesTheNominalProblemOnce) {
  // The nominal companion search does not depend on K: the rounds after the first reuse its
  // optimum. References: the nominal search run alone (the same optimum), and the fixed-K run
  // with its companion runs (the same optima and validation; its simulations less the nominal
  // search's are the second round's).
  const Model& m = quick_model();
  OptimizeOptions o = tiny_robust(2);
  o.companion_runs = true;
  o.modal_check_extra_modes = 0;
  o.damping_table = false;
  o.uncertainty.auto_samples = true;
  o.uncertainty.auto_max_samples = 4;
  o.uncertainty.auto_tolerance = 1e-9;  // never met: two rounds, K = 2 and 4
  const OptimizeSummary s = optimize(m, o);
  ASSERT_TRUE(s.robust);
  ASSERT_EQ(s.robust->rounds.size(), 2u);
  OptimizeOptions nominal = o;
  nominal.uncertainty = {};
  nominal.companion_runs = false;
  const OptimizeSummary ns = optimize(m, nominal);
  EXPECT_EQ(design_vector(s.robust->nominal_optimum.design), design_vector(ns.optimum.design));
  EXPECT_EQ(s.robust->nominal_optimum.objective, ns.optimum.objective);
  OptimizeOptions fixed = o;
  fixed.uncertainty.auto_samples = false;
  fixed.uncertainty.samples = 4;
  const OptimizeSummary f = optimize(m, fixed);
  ASSERT_TRUE(f.robust);
  EXPECT_EQ(design_vector(s.optimum.design), design_vector(f.optimum.design));
  ASSERT_TRUE(s.robust->robust_on_validation.robust && f.robust->robust_on_validation.robust);
  EXPECT_EQ(s.robust->robust_on_validation.robust->values, f.robust->robust_on_validation.robust->values);
  EXPECT_EQ(s.robust->nominal_on_validation.robust->values, f.robust->nominal_on_validation.robust->values);
  EXPECT_EQ(s.robust->nominal_optimum_on_sample.robust->values, f.robust->nominal_optimum_on_sample.robust->values);
  // The saving: the second round ran all the fixed-K run did but the nominal search.
  ASSERT_GT(ns.simulations, 0);
  EXPECT_EQ(s.robust->rounds[1].simulations, f.simulations - ns.simulations);
  EXPECT_EQ(s.simulations, s.robust->rounds[0].simulations + s.robust->rounds[1].simulations);
}

TEST(RobustValidation, ValidationOfBothOptimaIsReportedOutOfSample) {
  const Model& m = quick_model();
  OptimizeOptions o = tiny_robust(3);
  o.companion_runs = true;
  o.modal_check_extra_modes = 0;
  o.damping_table = false;
  const OptimizeSummary s = optimize(m, o);
  ASSERT_TRUE(s.robust);
  const auto& rb = *s.robust;
  ASSERT_EQ(rb.validation.size(), 8u);
  // Both optima's validation statistics are those of an independent evaluation on the sample.
  const std::vector<Model> vm = build_scenario_models(m, rb.validation);
  RobustBatchEvaluator ve(vm, 1, {false, o.objective, o.constraints}, o.robust);
  const auto r = ve.evaluate({s.optimum.design, rb.nominal_optimum.design});
  EXPECT_EQ(r[0].robust->values, rb.robust_on_validation.robust->values);
  EXPECT_EQ(r[1].robust->values, rb.nominal_on_validation.robust->values);
  // No validation run is rejected (impacts on the joint are simulated). The paper's truncated
  // equations may still break down at the largest impacts (a singular mass matrix): such a run is
  // not modelled, outside the statistic, and counted.
  const ValidationComparison c = compare_on_sample(rb.robust_on_validation, rb.nominal_on_validation);
  const auto ra = ve.runs(s.optimum.design), na = ve.runs(rb.nominal_optimum.design);
  int both = 0, robust_failed = 0, nominal_failed = 0;
  std::vector<double> modelled;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    EXPECT_NE(ra[i].status, EvaluationStatus::Rejected) << ra[i].reason;
    EXPECT_NE(na[i].status, EvaluationStatus::Rejected) << na[i].reason;
    const bool a = ra[i].status == EvaluationStatus::Exact, b = na[i].status == EvaluationStatus::Exact;
    robust_failed += a ? 0 : 1;
    nominal_failed += b ? 0 : 1;
    both += a && b ? 1 : 0;
    if (b) modelled.push_back(rb.nominal_on_validation.robust->values[i]);
  }
  EXPECT_EQ(rb.robust_on_validation.robust->failed(), robust_failed);
  EXPECT_EQ(rb.nominal_on_validation.robust->failed(), nominal_failed);
  EXPECT_EQ(c.both_modelled, both);
  ASSERT_FALSE(modelled.empty());
  EXPECT_EQ(rb.nominal_on_validation.robust->statistic, robust_statistic(modelled, o.robust));
  const std::string md = optimum_markdown(m, s);
  EXPECT_NE(md.find("Out of sample"), std::string::npos);
  EXPECT_NE(md.find(c.robust_statistic_no_worse ? "the robust optimum is the better of the two there" : "the robust optimum is WORSE there"),
            std::string::npos);
  // Statistics over different impacts are said to be so.
  EXPECT_EQ(md.find("validation impacts it could be modelled in") != std::string::npos, robust_failed + nominal_failed > 0);
}
