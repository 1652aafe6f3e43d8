// The optimiser's multi-objective search and its checkpoints on the real kernel, kept small
// (optimize_test_helpers.hpp). References are invariants of the method: thread counts change
// nothing (bit for bit), the archive is the exact non-dominated set of every evaluation (checked by
// brute force), and resuming from any iteration gives the uninterrupted run.
#include <gtest/gtest.h>

#include "absorber/core/error.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/search/landscape.hpp"
#include "absorber/search/optimize.hpp"

#include "optimize_test_helpers.hpp"
#include "test_helpers.hpp"

using namespace absorber;
using namespace absorber::test;

namespace {
OptimizeOptions small_multi_options(int threads) {
  OptimizeOptions o = small_options(threads, true);
  // On this small problem (t_a, m3) has a front of one point (the lightest rod is also the
  // fastest); t_a against the residual trades (3 designs).
  o.multi.objectives = {"attenuation_time_s", "residual_deflection_m"};
  o.bounds.range("m3_kg") = {0.01, 0.3};
  o.bounds.range("c2_N_m_s_per_rad") = {0.0001, 0.01};
  o.pso.iterations = 6;
  o.companion_runs = false;
  return o;
}
}  // namespace

TEST(MultiObjective, OneAndTwoThreadsGiveIdenticalArchives) {
  // The engine draws its random numbers before each batch and the batch's results do not depend
  // on the thread count: the archives are the same bit for bit.
  const OptimizeSummary a = optimize(calibrated_model(), small_multi_options(1));
  const OptimizeSummary b = optimize(calibrated_model(), small_multi_options(2));
  ASSERT_TRUE(a.multi && b.multi);
  ASSERT_EQ(a.multi->archive, b.multi->archive);
  ASSERT_EQ(a.multi->values, b.multi->values);
  EXPECT_EQ(a.multi->hypervolume, b.multi->hypervolume);
  EXPECT_EQ(a.multi->knee, b.multi->knee);
  expect_same_design(a.optimum.design, b.optimum.design);
  ASSERT_GE(a.multi->archive.size(), 2u);  // a real front: the small box trades mass for t_a
}

TEST(MultiObjective, TheArchiveIsTheExactNonDominatedSetOfEveryEvaluation) {
  // Independent check by brute force over evaluations.csv's designs: every archive value is the
  // design's own (recomputed from its metrics), no evaluation dominates an archive member, and
  // every evaluation not in the archive is dominated by or equal to a member (capacity 100 is
  // not reached here). The settled stop is off (the residual needs the whole horizon).
  const Model& model = calibrated_model();
  const OptimizeSummary s = optimize(model, small_multi_options(2));
  ASSERT_TRUE(s.multi);
  const MultiObjectiveSummary& m = *s.multi;
  EXPECT_FALSE(m.early_stopping);
  auto vals = [&](const DesignEvaluation& e) {
    return std::vector<double>{objective_value(model, e.metrics), e.metrics.residual_deflection_m};
  };
  for (std::size_t a = 0; a < m.archive.size(); ++a) {
    const DesignEvaluation& e = s.evaluations[m.archive[a]];
    EXPECT_EQ(vals(e), m.values[a]);
    EXPECT_EQ(e.status, EvaluationStatus::Exact);
    for (const DesignEvaluation& other : s.evaluations) EXPECT_FALSE(dominates(vals(other), m.values[a]));
  }
  ASSERT_LT(m.archive.size(), 100u);
  // The evaluations include the polish of the front's ends (offered to the archive like the swarm's).
  ASSERT_EQ(m.polished_ends.size(), 2u);
  EXPECT_EQ(static_cast<long>(s.evaluations.size()), s.pso.evaluations + s.polish_evaluations);
  EXPECT_GT(s.polish_evaluations, 0);
  for (std::size_t i = 0; i < s.evaluations.size(); ++i) {
    const std::vector<double> v = vals(s.evaluations[i]);
    bool covered = false;
    for (const auto& mv : m.values) covered = covered || dominates(mv, v) || mv == v;
    EXPECT_TRUE(covered) << "evaluation " << i;
  }
  // The hypervolume is the archive's against the default reference (horizon after the impact,
  // the uncontrolled peak), recomputed here; the knee is the optimum, re-run in full.
  EXPECT_EQ(m.reference, (std::vector<double>{horizon_after_impact_s(model), model.uncontrolled().peak_endpoint_deflection_m}));
  EXPECT_DOUBLE_EQ(m.hypervolume, hypervolume(m.values, m.reference));
  ASSERT_TRUE(m.knee);
  expect_same_design(s.optimum.design, s.evaluations[m.archive[*m.knee]].design);
  EXPECT_EQ(s.optimum.metrics.attenuation.time_s, s.evaluations[m.archive[*m.knee]].metrics.attenuation.time_s);
  // The history's hypervolume never falls: with 2 objectives, an archive below capacity only
  // gains dominated area.
  for (std::size_t k = 1; k < m.history.size(); ++k) EXPECT_GE(m.history[k].hypervolume, m.history[k - 1].hypervolume);
}

TEST(MultiObjective, PolishedEndsAreNoWorseThanTheSwarmsAndOffTheyAreSkipped) {
  // Invariants of the polish (an epsilon-constraint local search from each end): each end's best
  // is no worse than its start, and the front's best value in each objective is no worse than
  // that of the same search without the polish (same seed: the swarm's part is identical, the
  // polish only adds evaluations). Without a polish algorithm the archive is the swarm's alone.
  OptimizeOptions with = small_multi_options(2), without = with;
  without.polish.algorithm = PolishAlgorithm::None;
  const OptimizeSummary a = optimize(calibrated_model(), with), b = optimize(calibrated_model(), without);
  ASSERT_TRUE(a.multi && b.multi);
  EXPECT_EQ(a.pso.evaluations, b.pso.evaluations);
  EXPECT_TRUE(b.multi->polished_ends.empty());
  EXPECT_EQ(b.polish_evaluations, 0);
  EXPECT_EQ(b.polish_result, "skipped");
  EXPECT_EQ(b.evaluations.size(), static_cast<std::size_t>(b.pso.evaluations));
  ASSERT_EQ(a.multi->polished_ends.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const FrontEndPolish& p = a.multi->polished_ends[k];
    EXPECT_EQ(p.objective, a.multi->objectives[k]);
    EXPECT_LE(p.end, p.start);
    EXPECT_LE(p.evaluations, with.polish.max_evaluations);
    auto best = [&](const MultiObjectiveSummary& m) {
      double v = HUGE_VAL;
      for (std::size_t i = 0; i < m.values.size(); ++i)
        if (m.feasible[i]) v = std::min(v, m.values[i][k]);
      return v;
    };
    EXPECT_LE(best(*a.multi), best(*b.multi));
    EXPECT_LE(best(*a.multi), p.end);  // the end found (another end's polish may have gone further)
  }
  EXPECT_GE(a.multi->hypervolume, b.multi->hypervolume);
}

TEST(MultiObjective, ConstrainedObjectivesKeepExactValuesAndFeasibleMembers) {
  // Three objectives with a stroke limit: the settled stop is off (the stroke must be exact), and
  // every feasible member meets the limit; the residual objective is the full-horizon value.
  OptimizeOptions o = small_multi_options(2);
  o.multi.objectives = {"attenuation_time_s", "m3_kg", "max_abs_beta_rad"};
  o.constraints.max_abs_beta_rad = 4.0;
  o.pso.iterations = 3;
  const OptimizeSummary s = optimize(calibrated_model(), o);
  ASSERT_TRUE(s.multi);
  EXPECT_FALSE(s.multi->early_stopping);
  for (std::size_t a = 0; a < s.multi->archive.size(); ++a) {
    const DesignEvaluation& e = s.evaluations[s.multi->archive[a]];
    EXPECT_TRUE(e.residual_exact);
    if (s.multi->feasible[a]) EXPECT_LE(s.multi->values[a][2], 4.0);
    EXPECT_EQ(s.multi->values[a][2], e.metrics.max_abs_beta_rad);
  }
  EXPECT_EQ(s.multi->reference[2], 4.0);  // the constraint's limit is the default reference
}

TEST(MultiObjective, BoundsFileObjectivesAreParsedAndBadOnesNamed) {
  nlohmann::json b = read_json_file(std::string(ABSORBER_SOURCE_DIR) + "/bounds/wide.json");
  const OptimizeProblem p = parse_bounds(b);
  EXPECT_EQ(p.options.multi.objectives, (std::vector<std::string>{"attenuation_time_s", "m3_kg"}));
  EXPECT_EQ(p.options.multi.archive_size, 100);
  EXPECT_FALSE(multi_objective_early_stopping(p.options));  // its stroke limit needs every run in full
  OptimizeOptions t_and_mass = p.options;
  t_and_mass.constraints.max_abs_beta_rad.reset();
  EXPECT_TRUE(multi_objective_early_stopping(t_and_mass));  // t_a and mass stay exact under the settled stop
  const auto error_at = test_support::bounds_error_at;
  nlohmann::json bad = b;
  bad["objectives"] = {"attenuation_time_s", "m_kg"};  // the point families' name
  EXPECT_EQ(error_at(bad), "/objectives/1");
  bad["objectives"] = {"attenuation_time_s", "attenuation_time_s"};
  EXPECT_EQ(error_at(bad), "/objectives/1");
  bad["objectives"] = {"attenuation_time_s", "m3_kg", "residual_deflection_m", "max_abs_beta_rad"};
  EXPECT_EQ(error_at(bad), "/objectives");
  bad = b;
  bad["objectives"] = {"attenuation_time_s", "max_spring_torque_N_m"};  // no torque limit: no default reference
  EXPECT_EQ(error_at(bad), "/hypervolume_reference/max_spring_torque_N_m");
  bad["hypervolume_reference"] = {{"max_spring_torque_N_m", -1.0}};
  EXPECT_EQ(error_at(bad), "/hypervolume_reference/max_spring_torque_N_m");
  bad["hypervolume_reference"] = {{"max_spring_torque_N_m", 500.0}};
  EXPECT_EQ(error_at(bad), "no error");
  bad = b;
  bad["mopso"]["archive_size"] = 1;
  EXPECT_EQ(error_at(bad), "/mopso/archive_size");
  bad = b;
  bad["objective"] = "decay_integral_s";
  EXPECT_EQ(error_at(bad), "/objective");
  // One objective: the single-objective search with it.
  bad = b;
  bad.erase("mopso");
  bad["objectives"] = {"decay_integral_s"};
  const OptimizeProblem one = parse_bounds(bad);
  EXPECT_FALSE(one.options.multi.active());
  EXPECT_EQ(one.options.objective, ObjectiveKind::DecayIntegral);
}

namespace {
void expect_same_summary(const OptimizeSummary& a, const OptimizeSummary& b) {
  expect_same_design(a.optimum.design, b.optimum.design);
  EXPECT_EQ(a.optimum.objective, b.optimum.objective);
  EXPECT_EQ(a.simulations, b.simulations);
  EXPECT_EQ(a.stopped_early, b.stopped_early);
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (std::size_t i = 0; i < a.evaluations.size(); ++i) {
    EXPECT_EQ(a.evaluations[i].objective, b.evaluations[i].objective) << i;
    EXPECT_EQ(a.evaluations[i].metrics.residual_deflection_m, b.evaluations[i].metrics.residual_deflection_m) << i;
    EXPECT_EQ(design_vector(a.evaluations[i].design), design_vector(b.evaluations[i].design)) << i;
  }
  ASSERT_EQ(a.pso.history.size(), b.pso.history.size());
  for (std::size_t k = 0; k < a.pso.history.size(); ++k) EXPECT_EQ(a.pso.history[k].best, b.pso.history[k].best);
  EXPECT_EQ(a.polish_result, b.polish_result);
}
}  // namespace

TEST(Checkpoint, ResumingFromAnyIterationGivesTheUninterruptedResult) {
  // Reference: the uninterrupted run (an invariant: the state after iteration k holds everything
  // the rest depends on). Every iteration's state is kept; resuming from the initial swarm's,
  // a middle one and the last gives the same summary bit for bit, through a JSON text round trip.
  OptimizeOptions o = small_options(2, true);
  o.companion_runs = false;
  std::vector<std::string> states;
  o.checkpoint = [&](const nlohmann::json& j) { states.push_back(j.dump()); };
  const OptimizeSummary full = optimize(calibrated_model(), o);
  ASSERT_EQ(states.size(), static_cast<std::size_t>(o.pso.iterations + 1));
  for (std::size_t k : {std::size_t{0}, std::size_t{2}, states.size() - 1}) {
    OptimizeOptions r = small_options(2, true);
    r.companion_runs = false;
    r.resume = nlohmann::json::parse(states[k]);
    expect_same_summary(full, optimize(calibrated_model(), r));
  }
  // A checkpoint of another problem is refused, naming what differs.
  OptimizeOptions other = small_options(2, true);
  other.companion_runs = false;
  other.pso.seed = 4;
  other.resume = nlohmann::json::parse(states[2]);
  try {
    optimize(calibrated_model(), other);
    ADD_FAILURE() << "a checkpoint of another seed was resumed";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "--resume");
    EXPECT_NE(std::string(e.what()).find("seed"), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, AMultiObjectiveSearchResumesWithItsArchive) {
  // The archive, the own bests' objective vectors and the engine's state travel in the checkpoint:
  // resuming after iteration 2 of 6 gives the uninterrupted archive bit for bit.
  OptimizeOptions o = small_multi_options(2);
  std::vector<std::string> states;
  o.checkpoint = [&](const nlohmann::json& j) { states.push_back(j.dump()); };
  const OptimizeSummary full = optimize(calibrated_model(), o);
  ASSERT_EQ(states.size(), 7u);
  OptimizeOptions r = small_multi_options(2);
  r.resume = nlohmann::json::parse(states[2]);
  const OptimizeSummary resumed = optimize(calibrated_model(), r);
  ASSERT_TRUE(full.multi && resumed.multi);
  EXPECT_EQ(resumed.multi->archive, full.multi->archive);
  EXPECT_EQ(resumed.multi->values, full.multi->values);
  EXPECT_EQ(resumed.multi->hypervolume, full.multi->hypervolume);
  ASSERT_EQ(resumed.multi->history.size(), full.multi->history.size());
  for (std::size_t k = 0; k < full.multi->history.size(); ++k)
    EXPECT_EQ(resumed.multi->history[k].hypervolume, full.multi->history[k].hypervolume);
  expect_same_summary(full, resumed);
  // A single-objective checkpoint is not a multi-objective one.
  OptimizeOptions single = small_options(2, true);
  single.companion_runs = false;
  std::vector<std::string> pso_states;
  single.checkpoint = [&](const nlohmann::json& j) { pso_states.push_back(j.dump()); };
  optimize(calibrated_model(), single);
  r.resume = nlohmann::json::parse(pso_states[1]);
  EXPECT_THROW(optimize(calibrated_model(), r), InputError);
}
