// absorber-compare's study through a run-wide executor (shared_executor.hpp). Reference: an
// invariant of the executor (where a run happens changes none of its numbers): the study whose
// every search and sweep is rebuilt from its context's description, as a worker rank rebuilds it
// under mpirun (comparison_runs()), is the threaded study bit for bit.
#include <gtest/gtest.h>

#include <memory>

#include "absorber/search/compare.hpp"
#include "absorber/search/shared_executor.hpp"
#include "compare_test_helpers.hpp"
#include "report/comparison_report.hpp"

namespace absorber {
namespace {

// Runs every batch on runs built from the context's description only (a worker's side), the
// designs of the results named by the driver's own runs (as the MPI executor places them).
class DescribedExecutor : public SharedExecutor {
 public:
  DescribedExecutor(const ComparisonProblem& p, const ComparisonOptions& o) : p_(p), o_(o) {}
  std::shared_ptr<RunExecutor> open(std::shared_ptr<LocalRuns> local, const std::string& context) override {
    ++contexts;
    return std::make_shared<Batches>(comparison_runs(p_, o_, context), std::move(local), runs);
  }
  int contexts = 0;
  long runs = 0;

 private:
  class Batches : public RunExecutor {
   public:
    Batches(std::shared_ptr<LocalRuns> worker, std::shared_ptr<LocalRuns> driver, long& runs)
        : worker_(std::move(worker)), driver_(std::move(driver)), runs_(runs) {}
    std::vector<DesignEvaluation> run(const std::vector<RunRequest>& requests) override {
      std::vector<DesignEvaluation> out;
      worker_->run(requests, out);
      for (std::size_t i = 0; i < out.size(); ++i) out[i].design = driver_->design(requests[i]);
      runs_ += static_cast<long>(out.size());
      return out;
    }

   private:
    std::shared_ptr<LocalRuns> worker_, driver_;
    long& runs_;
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
  // One context per search (each family at the mass and at the second damping ratio; the first
  // is the design scenario, whose optimum is reused) and per sweep (impact, payload, damping reruns).
  const int families = static_cast<int>(p.families.size());
  EXPECT_EQ(executor->contexts, 2 * families + 3);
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
