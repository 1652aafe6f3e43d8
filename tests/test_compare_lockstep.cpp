// absorber-compare's searches run together (compare_searches.hpp, compare_lockstep.hpp).
// References: the ensemble's invariant (a design's run does not depend on its lane-mates, the
// batch's order or the thread count), so a batch sent in lockstep beside other searches' batches
// gets what LocalRunner gives it alone, bit for bit; and the executor's invariant (where a
// search's batches run changes none of its numbers), so the study whose searches run side by side
// (a SUNDIALS integrator) or in lockstep is the study of its searches one after another.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "absorber/analysis/calibration.hpp"
#include "absorber/search/compare.hpp"
#include "absorber/search/executor.hpp"
#include "compare_test_helpers.hpp"
#include "report/comparison_report.hpp"
#include "search/compare_lockstep.hpp"

namespace absorber {
namespace {

// Designs spread over the family's box (a fixed sequence: the test's numbers do not move).
std::vector<RunRequest> batch(const OptimizeOptions& o, int n, int seed, RunMode mode) {
  const Box box = o.bounds.box();
  std::vector<RunRequest> out;
  for (int i = 0; i < n; ++i) {
    RunRequest r;
    r.mode = mode;
    for (std::size_t j = 0; j < box.dim(); ++j) {
      const double u = std::fmod(0.6180339887 * (seed * 7 + i * 3 + static_cast<int>(j) + 1), 1.0);
      r.x.push_back(box.lower[j] + u * (box.upper[j] - box.lower[j]));
    }
    out.push_back(r);
  }
  return out;
}

TEST(CompareLockstep, EveryBatchGetsWhatItGetsAlone) {
  const ComparisonProblem p = test::small_comparison_problem();
  ASSERT_GE(p.families.size(), 2u);
  // Two groups (the rod and the TMD: other evaluations, other state sizes), three searches in
  // the first: batches of other sizes and modes, a search that ends early, one that sends none.
  struct Search {
    std::size_t family;
    std::vector<int> sizes;
  };
  const std::vector<Search> searches{{0, {5, 1, 3}}, {0, {1, 1}}, {1, {7, 2, 1}}, {0, {}}, {1, {1}}};
  std::vector<Model> models;
  for (const OptimizeProblem& f : p.families) models.push_back(build_model(f.scenario));
  detail::LockstepBatches batches(std::make_shared<detail::LockstepRuns>(searches.size(), 2));
  std::vector<std::vector<std::vector<DesignEvaluation>>> got(searches.size());
  std::vector<std::thread> threads;
  for (std::size_t s = 0; s < searches.size(); ++s)
    threads.emplace_back([&, s] {
      OptimizeOptions o = p.families[searches[s].family].options;
      o.threads = 1;
      const auto executor = batches.executor(s, models[searches[s].family], o);
      for (std::size_t b = 0; b < searches[s].sizes.size(); ++b)
        got[s].push_back(executor->run(batch(o, searches[s].sizes[b], static_cast<int>(s * 10 + b), b == 1 ? RunMode::Exact : RunMode::Search)));
      batches.leave();
    });
  for (std::thread& t : threads) t.join();
  long runs = 0;
  for (std::size_t s = 0; s < searches.size(); ++s) {
    OptimizeOptions o = p.families[searches[s].family].options;
    o.threads = 1;
    const SearchModels m = search_models(models[searches[s].family], o);
    ThreadExecutor alone(m, o);
    ASSERT_EQ(got[s].size(), searches[s].sizes.size());
    for (std::size_t b = 0; b < searches[s].sizes.size(); ++b) {
      const auto want = alone.run(batch(o, searches[s].sizes[b], static_cast<int>(s * 10 + b), b == 1 ? RunMode::Exact : RunMode::Search));
      ASSERT_EQ(got[s][b].size(), want.size());
      for (std::size_t i = 0; i < want.size(); ++i, ++runs) {
        EXPECT_EQ(got[s][b][i].status, want[i].status) << s << " " << b << " " << i;
        EXPECT_EQ(got[s][b][i].objective, want[i].objective) << s << " " << b << " " << i;  // bit for bit
        EXPECT_EQ(got[s][b][i].metrics.attenuation.time_s, want[i].metrics.attenuation.time_s);
        EXPECT_EQ(got[s][b][i].metrics.max_abs_beta_rad, want[i].metrics.max_abs_beta_rad);
        EXPECT_EQ(got[s][b][i].design.m3_kg, want[i].design.m3_kg);
      }
    }
  }
  EXPECT_EQ(runs, 5 + 1 + 3 + 1 + 1 + 7 + 2 + 1 + 1);
}

// The study's JSON without its wall time and thread count.
std::string study(const ComparisonProblem& p, ComparisonOptions o, int threads) {
  o.threads = threads;
  nlohmann::json j = comparison_json(compare_families(p, o));
  j.erase("wall_time_s");
  j["options"].erase("threads");
  return j.dump();
}

TEST(CompareLockstep, SideBySideOnSundialsIsTheStudyOneAfterAnother) {
  // On ARKStep the searches (one per family) run side by side, one per thread, the last on both
  // threads; on 1 thread one after another. The study is the same bit for bit.
  ComparisonProblem p = test::small_comparison_problem();
  for (OptimizeProblem& f : p.families) f.scenario.simulation.integrator = IntegratorKind::Verner98;
  ComparisonOptions o;
  o.impact_peaks_m = {0.0881};
  o.payload_factors = {1.5};
  o.added_masses_kg = {0.05};
  o.energy_horizon_s = 5.0;
  EXPECT_EQ(study(p, o, 1), study(p, o, 2));
}

}  // namespace
}  // namespace absorber
