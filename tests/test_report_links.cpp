// The designs a report page links to beside the optimum (report/run_page.hpp,
// link_comparison_designs). References: the rule as its header states it, checked on a hand-made
// search record whose normalised distances are worked out here by hand (moving r alone by dr on the
// rod's default box, r in [0.2, 0.8] of four free variables, is a distance |dr| / 0.6 / sqrt(4)).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "report/run_page.hpp"

namespace absorber {
namespace {

DesignEvaluation evaluation(double m3, double r, double objective, EvaluationStatus status = EvaluationStatus::Exact, bool feasible = true) {
  DesignEvaluation e;
  e.design = to_design({m3, 5e-4, 0.2, r});
  e.objective = objective;
  e.status = status;
  e.feasible = feasible;
  return e;
}

std::vector<std::string> ids(const ReportRunsRequest& r) {
  std::vector<std::string> out;
  for (const auto& l : r.linked) out.push_back(l.first);
  return out;
}

TEST(ReportLinks, AlternativesAreTheBestDesignsApartFromTheOptimumAndEachOther) {
  OptimizeSummary s;  // the rod's default box: m3 [0.05, 0.3], c2 [1e-4, 1e-3], rc3 [0.1, 0.5], r [0.2, 0.8]
  s.options.constraints.max_spring_torque_N_m = 0.7;
  s.optimum = evaluation(0.1, 0.5, 1.0);
  s.evaluations = {
      evaluation(0.1, 0.5, 1.0),                                  // 0: the optimum itself
      evaluation(0.1, 0.56, 1.1),                                 // 1: distance 0.05 from it: a near copy
      evaluation(0.1, 0.65, 1.2),                                 // 2: 0.125: the first alternative
      evaluation(0.1, 0.70, 1.3),                                 // 3: 0.042 from 2: too near 2
      evaluation(0.1, 0.30, 1.25),                                // 4: 0.167 from the optimum, 0.29 from 2
      evaluation(0.3, 0.2, 0.9, EvaluationStatus::LowerBound),    // 5: better, but a lower bound
      evaluation(0.3, 0.8, 0.95, EvaluationStatus::Exact, false), // 6: better, but infeasible
  };
  // 7..11: m3 in steps of 0.07 (0.07 / 0.25 / 2 = 0.14 apart), worse than all the above.
  for (int k = 1; k <= 5; ++k) s.evaluations.push_back(evaluation(0.1 + 0.07 * k, 0.5, 2.0 + 0.1 * k));
  ReportRunsRequest r;
  link_comparison_designs(s, &r);
  // The best six by objective that pass: 2, 4, then 7..10 (11 is the seventh).
  const std::vector<std::string> want{"e2", "e4", "e7", "e8", "e9", "e10"};
  EXPECT_EQ(r.alternatives, want);
  EXPECT_EQ(ids(r), want);  // no history here: the alternatives only, each once
  for (std::size_t k = 0; k < r.linked.size(); ++k)
    EXPECT_EQ(design_vector(r.linked[k].second), design_vector(s.evaluations[std::stoul(want[k].substr(1))].design));
  ASSERT_TRUE(r.torque_limit_N_m.has_value());
  EXPECT_DOUBLE_EQ(*r.torque_limit_N_m, 0.7);  // the build sheets' warnings use the search's limit
}

TEST(ReportLinks, HistoryLinksEachDistinctBestSoFarOnce) {
  OptimizeSummary s;
  s.optimum = evaluation(0.1, 0.5, 1.0);
  s.evaluations = {evaluation(0.1, 0.5, 1.3), evaluation(0.1, 0.52, 1.2), evaluation(0.1, 0.54, 1.0), evaluation(0.1, 0.56, 1.0)};
  // Best so far per iteration: 1.3, 1.2, 1.2, 1.0: evaluations 0, 1, (1 again), 2 (the first with 1.0).
  for (double b : {1.3, 1.2, 1.2, 1.0}) s.pso.history.push_back({static_cast<int>(s.pso.history.size()), b, b, 0.5});
  ReportRunsRequest r;
  r.linked.emplace_back("e1", s.evaluations[1].design);  // already linked (a front member): not twice
  link_comparison_designs(s, &r);
  EXPECT_TRUE(r.alternatives.empty());  // every evaluation is within 0.1 of the optimum (r moves by at most 0.06)
  EXPECT_EQ(ids(r), (std::vector<std::string>{"e1", "e0", "e2"}));
}

TEST(ReportLinks, ALongHistoryIsThinnedEvenlyKeepingItsEnds) {
  OptimizeSummary s;
  s.optimum = evaluation(0.1, 0.5, 0.0);
  for (int i = 0; i < 20; ++i) {  // a new best at every iteration, all within 0.1 of the optimum
    s.evaluations.push_back(evaluation(0.1, 0.5 + 0.001 * i, 20.0 - i));
    s.pso.history.push_back({i, 20.0 - i, 20.0 - i, 0.5});
  }
  ReportRunsRequest r;
  link_comparison_designs(s, &r);
  const std::vector<std::string> got = ids(r);
  ASSERT_EQ(got.size(), kHistoryLinks);
  EXPECT_EQ(got.front(), "e0");  // the initial swarm's best
  EXPECT_EQ(got.back(), "e19");  // and the last iteration's
  EXPECT_EQ(std::set<std::string>(got.begin(), got.end()).size(), got.size());
}

}  // namespace
}  // namespace absorber
