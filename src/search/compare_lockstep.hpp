#pragma once
// absorber-compare's searches in lockstep (compare_searches.hpp): each search on a thread of its
// own sends its batch and waits; when every search still running has sent one (or ended), the
// round runs, every batch of it as one batch of runs (each design with its own search's
// evaluation options), so a register's lanes are filled from many searches' designs of one
// family (a polish step's single design beside the other searches'). A round is one batch of
// LockstepRuns: on the study's threads, or one run() of a run-wide executor's context (mpirun:
// the ranks share the round's runs). A design's run does not depend on its lane-mates, the order,
// the thread count or the rank (the ensemble's and the executor's invariants), so every search
// gets what it would get alone. Internal to the search layer.
#include <array>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "absorber/search/executor.hpp"
#include "absorber/search/shared_executor.hpp"

namespace absorber::detail {

// Every search's runs as one context: a request's `model` names its search (a lockstep search
// has no scenario models: its own requests name model 0). A worker process builds the same
// searches from the context's description (comparison_runs(), compare_runs.cpp).
class LockstepRuns : public LocalRuns {
 public:
  // `searches`: how many there can be (0..searches-1); `threads`: a batch's.
  LockstepRuns(std::size_t searches, int threads);
  // Search k on `model` (kept: it outlives this) or its own, with `options` (a copy is kept),
  // before its first batch; a search's slot is written once, by one thread.
  void add(std::size_t k, const Model& model, const OptimizeOptions& options);
  void add(std::size_t k, Model&& model, const OptimizeOptions& options);
  // What LocalRunner throws for a wrong request among search k's own (a caller's bug).
  void check(std::size_t k, const std::vector<RunRequest>& requests) const;
  void run(const std::vector<RunRequest>& requests, std::vector<DesignEvaluation>& out) override;
  AbsorberDesign design(const RunRequest& request) const override;
  // The absorber family of search k's designs (what a register's lanes share).
  AbsorberFamily family(std::size_t k) const { return search(k).models.nominal->scenario().absorber.design.family; }

 private:
  struct Search {
    std::optional<Model> owned;
    OptimizeOptions options;
    SearchModels models;
    std::array<EvaluationOptions, kRunModes> evaluation;
  };
  const Search& search(std::size_t k) const;
  void add(std::size_t k, std::unique_ptr<Search> s, const Model& model);
  std::vector<std::unique_ptr<Search>> searches_;
  std::vector<Workspace> workspaces_;  // the batches' (made at the first)
  int threads_;
};

class LockstepBatches {
 public:
  // The rounds run on `runs` by the search that completes them, or, with `through` (a run-wide
  // executor's context of `runs`, whose calls must come from one thread), by whoever calls
  // run_ready_round(); `wake` is then called (no lock held) when a round is ready.
  explicit LockstepBatches(std::shared_ptr<LockstepRuns> runs, std::shared_ptr<RunExecutor> through = nullptr,
                           std::function<void()> wake = {});
  // The executor of search k on `model` with `options` (both kept). From here the rounds wait
  // for this search's batch, until its leave().
  std::shared_ptr<RunExecutor> executor(std::size_t k, const Model& model, const OptimizeOptions& options);
  // A search that has an executor has ended: the rounds no longer wait for it.
  void leave();

  // With `through`: whether a round waits to be run, and running it (false: none waited).
  bool round_ready() const { return ready_.load(); }
  bool run_ready_round();

  struct Pending;  // a search's batch in a round (compare_lockstep.cpp)
  void submit(Pending& batch);  // returns when the round has run it

 private:
  void complete(std::unique_lock<std::mutex>& lock);  // every search still running has sent
  void run_round(std::unique_lock<std::mutex>& lock);
  void evaluate(const std::vector<Pending*>& round);
  std::shared_ptr<LockstepRuns> runs_;
  std::shared_ptr<RunExecutor> through_;
  std::function<void()> wake_;
  std::mutex m_;
  std::condition_variable ran_;
  std::size_t live_ = 0;  // the searches with an executor that have not left
  std::vector<Pending*> waiting_;
  std::atomic<bool> ready_{false};  // with `through`: a complete round waits
};

}  // namespace absorber::detail
