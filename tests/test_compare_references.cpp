// The reference designs' runs a study's searches share (src/search/reference_runs.hpp): each
// distinct (model, designs, options) runs once. References: a direct optimize() without the store
// (the same search must give the same bits and count the same runs), and the count's closed form
// (a search served from the store counts its two reference runs fewer; a family's searches at
// every added mass share one model, so each extra mass repeats exactly two runs).
#include <gtest/gtest.h>

#include <memory>

#include "absorber/analysis/calibration.hpp"
#include "absorber/search/compare.hpp"
#include "absorber/search/optimize.hpp"
#include "compare_test_helpers.hpp"
#include "search/compare_runs.hpp"
#include "search/reference_runs.hpp"

namespace absorber {
namespace {

// The same run bit for bit: every number the reports read of a reference design.
void expect_same_run(const DesignEvaluation& a, const DesignEvaluation& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.metrics.attenuation.time_s, b.metrics.attenuation.time_s);
  EXPECT_EQ(a.metrics.residual_deflection_m, b.metrics.residual_deflection_m);
  EXPECT_EQ(a.metrics.peak_endpoint_deflection_m, b.metrics.peak_endpoint_deflection_m);
  EXPECT_EQ(a.metrics.max_abs_beta_rad, b.metrics.max_abs_beta_rad);
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
  EXPECT_EQ(a.k22_N_m_per_rad, b.k22_N_m_per_rad);
}

TEST(CompareReferences, ASearchServedFromTheStoreGetsTheSameBitsAndCountsTwoRunsFewer) {
  const ComparisonProblem p = test::small_comparison_problem();
  for (const OptimizeProblem& q : p.families) {
    SCOPED_TRACE(to_string(q.options.bounds.family));
    const Model model = build_model(q.scenario);
    OptimizeOptions opt = q.options;
    opt.companion_runs = false;
    opt.threads = 1;
    const OptimizeSummary direct = optimize(model, opt);
    const auto store = std::make_shared<detail::ReferenceRuns>();
    opt.reference_runs = store;
    const OptimizeSummary first = optimize(model, opt);
    opt.threads = 2;  // a run does not depend on the thread count: still the first ask's runs
    const OptimizeSummary second = optimize(model, opt);
    EXPECT_EQ(store->asks(), 2);
    EXPECT_EQ(store->repeats(), 1);
    EXPECT_EQ(first.simulations, direct.simulations);        // the first ask runs them
    EXPECT_EQ(second.simulations, direct.simulations - 2);  // the paper's optimum and the scenario's design
    for (const OptimizeSummary* s : {&first, &second}) {
      expect_same_run(s->paper_optimum, direct.paper_optimum);
      expect_same_run(s->scenario_design, direct.scenario_design);
      EXPECT_EQ(s->optimum.objective, direct.optimum.objective);
    }
    // Other options are another identity: run again, not taken from the store.
    opt.constraints.max_abs_beta_rad = 1.0;
    const OptimizeSummary limited = optimize(model, opt);
    EXPECT_EQ(store->asks(), 3);
    EXPECT_EQ(store->repeats(), 1);
    opt.reference_runs.reset();
    EXPECT_EQ(limited.simulations, optimize(model, opt).simulations);
  }
}

TEST(CompareReferences, EachExtraAddedMassRepeatsExactlyTheTwoReferenceRuns) {
  ComparisonOptions o;
  o.impact_peaks_m = {0.0881};
  o.payload_factors = {1.0};
  o.energy_horizon_s = 5.0;
  o.threads = 2;
  const ComparisonProblem p = test::small_comparison_problem();
  o.added_masses_kg = {0.05};
  const ComparisonResult one = compare_families(p, o);
  o.added_masses_kg = {0.05, 0.1};
  const ComparisonResult two = compare_families(p, o);
  o.threads = 1;  // the count does not depend on which search asked first
  EXPECT_EQ(compare_families(p, o).simulations, two.simulations);
  o.threads = 2;
  // The second mass adds each family's search at 0.1 kg, run here directly (no store) on the
  // study's family model, and nothing else: its two reference runs are the 0.05 kg search's.
  long direct = 0;
  for (std::size_t f = 0; f < p.families.size(); ++f) {
    SCOPED_TRACE(f);
    Scenario s = two.scenario;
    s.absorber = p.families[f].scenario.absorber;
    const Model model = build_model(s);
    const OptimizeSummary alone = optimize(model, detail::pinned(p.families[f], 0.1, o, two.families[f].budget));
    direct += alone.simulations;
    ASSERT_EQ(two.families[f].mass.size(), 2u);
    EXPECT_EQ(two.families[f].mass[1].attenuation_time_s, alone.optimum.metrics.attenuation.time_s);
  }
  EXPECT_EQ(two.simulations - one.simulations, direct - 2 * static_cast<long>(p.families.size()));
}

}  // namespace
}  // namespace absorber
