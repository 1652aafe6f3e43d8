#pragma once
// absorber-compare's searches in lockstep (compare_searches.hpp): each search on a thread of its
// own sends its batch and waits; when every search still running has sent one (or ended), the
// round runs, every batch of it as one batch of runs on the study's threads (each design with its
// own search's evaluation options), so a register's lanes are filled from many searches' designs
// of one family (a polish step's single design beside the other searches'). A design's
// run does not depend on its lane-mates, the order or the thread count (the ensemble's invariant),
// so every search gets what it would get alone. Internal to the search layer.
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "absorber/search/executor.hpp"

namespace absorber::detail {

class LockstepBatches {
 public:
  // `threads`: the rounds' threads.
  explicit LockstepBatches(int threads) : threads_(threads) {}
  // The executor of one search on `model` with `options` (both kept). From here the rounds wait
  // for this search's batch, until its leave().
  std::shared_ptr<RunExecutor> executor(const Model& model, const OptimizeOptions& options);
  // A search that has an executor has ended: the rounds no longer wait for it.
  void leave();

  struct Pending;  // a search's batch in a round (compare_lockstep.cpp)
  void submit(Pending& batch);  // returns when the round has run it

 private:
  void run_round(std::unique_lock<std::mutex>& lock);
  void evaluate(const std::vector<Pending*>& round);
  std::mutex m_;
  std::condition_variable ran_;
  std::size_t live_ = 0;  // the searches with an executor that have not left
  std::vector<Pending*> waiting_;
  std::vector<Workspace> workspaces_;  // the rounds' (made at the first)
  int threads_;
};

}  // namespace absorber::detail
