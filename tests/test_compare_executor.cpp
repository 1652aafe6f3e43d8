// absorber-compare's study through a run-wide executor (shared_executor.hpp). Reference: an
// invariant of the executor (where a run happens changes none of its numbers): the study whose
// every search and sweep is rebuilt from its context's description, as a worker rank rebuilds it
// under mpirun (comparison_runs()), is the threaded study bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <set>

#include "absorber/search/compare.hpp"
#include "absorber/search/shared_executor.hpp"
#include "compare_test_helpers.hpp"
#include "report/comparison_report.hpp"

namespace absorber {
namespace {

// Runs every batch on runs built from the context's description only (a worker's side), the
// designs of the results named by the driver's own runs (as the MPI executor places them). Of the
// searches' context in lockstep (compare_lockstep.hpp) it keeps how many searches each batch (a
// round) names.
class DescribedExecutor : public SharedExecutor {
 public:
  DescribedExecutor(const ComparisonProblem& p, const ComparisonOptions& o) : p_(p), o_(o) {}
  std::shared_ptr<RunExecutor> open(std::shared_ptr<LocalRuns> local, const std::string& context) override {
    ++contexts;
    const bool lockstep = nlohmann::json::parse(context).at("kind") == "lockstep";
    lockstep_contexts += lockstep;
    return std::make_shared<Batches>(comparison_runs(p_, o_, context), std::move(local), runs, lockstep ? &rounds : nullptr);
  }
  int contexts = 0, lockstep_contexts = 0;
  long runs = 0;
  std::vector<std::set<std::uint32_t>> rounds;  // the searches each lockstep batch named

 private:
  class Batches : public RunExecutor {
   public:
    Batches(std::shared_ptr<LocalRuns> worker, std::shared_ptr<LocalRuns> driver, long& runs, std::vector<std::set<std::uint32_t>>* rounds)
        : worker_(std::move(worker)), driver_(std::move(driver)), runs_(runs), rounds_(rounds) {}
    std::vector<DesignEvaluation> run(const std::vector<RunRequest>& requests) override {
      std::vector<DesignEvaluation> out;
      worker_->run(requests, out);
      for (std::size_t i = 0; i < out.size(); ++i) out[i].design = driver_->design(requests[i]);
      runs_ += static_cast<long>(out.size());
      if (rounds_) {
        rounds_->emplace_back();
        for (const RunRequest& r : requests) rounds_->back().insert(r.model);  // a lockstep request's model: its search
      }
      return out;
    }

   private:
    std::shared_ptr<LocalRuns> worker_, driver_;
    long& runs_;
    std::vector<std::set<std::uint32_t>>* rounds_;
  };
  const ComparisonProblem& p_;
  const ComparisonOptions& o_;
};

TEST(CompareExecutor, StudyRebuiltFromDescriptionsIsTheThreadedOne) {
  const ComparisonProblem p = test::small_comparison_problem();
  ComparisonOptions o;
  o.impact_peaks_m = {0.0881};
  o.payload_factors = {1.5};
  o.added_masses_kg = {0.05};
  o.energy_horizon_s = 5.0;
  o.link_damping_ratios = {0.0, 0.005};  // 0.005: every family re-optimised on another scenario
  o.threads = 2;
  const ComparisonResult threaded = compare_families(p, o);
  const ComparisonOptions worker_options = o;  // a worker's: the same flags, no executor
  auto executor = std::make_shared<DescribedExecutor>(p, worker_options);
  o.executor = executor;
  const ComparisonResult shared = compare_families(p, o);
  // One context for every search, in lockstep (each family at the mass and at the second damping
  // ratio; the first is the design scenario, whose optimum is reused), and one per sweep (impact,
  // payload, damping reruns).
  const int families = static_cast<int>(p.families.size());
  EXPECT_EQ(executor->contexts, 1 + 3);
  EXPECT_EQ(executor->lockstep_contexts, 1);
  // A round is one batch of the context holding one batch of each search still running: the
  // batches the searches sent (a search's count, summed) outnumber the rounds, which the searches
  // one at a time (a batch a search) would make equal; every search has its batches there.
  std::set<std::uint32_t> searches;
  std::size_t batches = 0, widest = 0;
  for (const auto& round : executor->rounds) {
    searches.insert(round.begin(), round.end());
    batches += round.size();
    widest = std::max(widest, round.size());
  }
  EXPECT_EQ(searches.size(), static_cast<std::size_t>(2 * families));
  EXPECT_GE(widest, 2u);
  EXPECT_LT(executor->rounds.size(), batches);
  // Every search batch and sweep run went through it; the recorded runs (energy, bare arm,
  // frequency response) and each search's two reference designs stay on this process.
  EXPECT_GT(executor->runs, 0);
  EXPECT_LT(executor->runs, shared.simulations);
  nlohmann::json a = comparison_json(threaded), b = comparison_json(shared);
  a.erase("wall_time_s");
  b.erase("wall_time_s");
  EXPECT_EQ(a.dump(), b.dump());
  EXPECT_EQ(comparison_findings(threaded), comparison_findings(shared));
  EXPECT_EQ(threaded.simulations, shared.simulations);
}

}  // namespace
}  // namespace absorber
