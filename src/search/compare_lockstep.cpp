// absorber-compare's searches in lockstep, their batches run together (compare_lockstep.hpp).
#include "search/compare_lockstep.hpp"

#include <algorithm>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>

#include "search/ensemble_batch.hpp"

namespace absorber::detail {

LockstepRuns::LockstepRuns(std::size_t searches, int threads) : searches_(searches), threads_(std::max(1, threads)) {}

void LockstepRuns::add(std::size_t k, std::unique_ptr<Search> s, const Model& model) {
  if (k >= searches_.size() || searches_[k]) throw std::logic_error("lockstep: search " + std::to_string(k) + " added twice or out of range");
  s->options.executor.reset();  // the search's runs are this context's, not the other way round
  if (s->options.uncertainty.active()) throw std::logic_error("lockstep: a search with scenario models");
  s->models = search_models(model, s->options);
  for (std::size_t mode = 0; mode < kRunModes; ++mode) s->evaluation[mode] = evaluation_options(s->options, static_cast<RunMode>(mode));
  searches_[k] = std::move(s);
}

void LockstepRuns::add(std::size_t k, const Model& model, const OptimizeOptions& options) {
  auto s = std::make_unique<Search>();
  s->options = options;
  add(k, std::move(s), model);
}

void LockstepRuns::add(std::size_t k, Model&& model, const OptimizeOptions& options) {
  auto s = std::make_unique<Search>();
  s->options = options;
  const Model& m = s->owned.emplace(std::move(model));
  add(k, std::move(s), m);
}

const LockstepRuns::Search& LockstepRuns::search(std::size_t k) const {
  if (k >= searches_.size() || !searches_[k]) throw std::out_of_range("lockstep: a request of search " + std::to_string(k) + ", which is not one");
  return *searches_[k];
}

void LockstepRuns::check(std::size_t k, const std::vector<RunRequest>& requests) const {
  const Search& s = search(k);
  std::vector<std::size_t> all(requests.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  checked_designs(requests, all, s.models, s.options.bounds);
}

AbsorberDesign LockstepRuns::design(const RunRequest& r) const {
  const Search& s = search(r.model);
  return s.options.bounds.to_design(r.x, s.models.nominal->scenario().absorber.design);
}

// One batch of runs whatever the requests' searches (evaluate_requests(), each design with its
// search's evaluation options for its run mode): runs of one state size share registers whatever
// their family, limit or run mode, so a round of small batches (polish steps) fills wide
// registers instead of a narrow register per search and mode one after another.
void LockstepRuns::run(const std::vector<RunRequest>& requests, std::vector<DesignEvaluation>& out) {
  std::vector<AbsorberDesign> designs;
  designs.reserve(requests.size());
  for (const RunRequest& r : requests) {
    if (static_cast<std::size_t>(r.mode) >= kRunModes) throw std::out_of_range("RunRequest::mode " + std::to_string(static_cast<int>(r.mode)));
    designs.push_back(design(r));
  }
  std::vector<EnsembleRequest> req;
  req.reserve(requests.size());
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const Search& s = search(requests[i].model);
    req.push_back({s.models.nominal, &designs[i], requests[i].cutoff, &s.evaluation[static_cast<std::size_t>(requests[i].mode)]});
  }
  // One thread per workspace, made once: a workspace holds no model data, and one batch runs at
  // a time (a round, or a rank's chunk of one).
  if (workspaces_.empty() && !req.empty())
    for (int t = 0; t < threads_; ++t) workspaces_.emplace_back(*req.front().model);
  evaluate_requests(req, EvaluationOptions{}, workspaces_, out);  // every request has its own options
}

struct LockstepBatches::Pending {
  std::size_t search = 0;
  const std::vector<RunRequest>* requests = nullptr;
  std::vector<DesignEvaluation> out;
  std::exception_ptr error;
  bool done = false;
};

namespace {

class LockstepExecutor : public RunExecutor {
 public:
  LockstepExecutor(LockstepBatches& batches, std::size_t search) : batches_(batches), search_(search) {}
  std::vector<DesignEvaluation> run(const std::vector<RunRequest>& requests) override {
    LockstepBatches::Pending p;
    p.search = search_;
    p.requests = &requests;
    batches_.submit(p);
    if (p.error) std::rethrow_exception(p.error);
    return std::move(p.out);
  }

 private:
  LockstepBatches& batches_;
  std::size_t search_;
};

}  // namespace

LockstepBatches::LockstepBatches(std::shared_ptr<LockstepRuns> runs, std::shared_ptr<RunExecutor> through, std::function<void()> wake)
    : runs_(std::move(runs)), through_(std::move(through)), wake_(std::move(wake)) {}

std::shared_ptr<RunExecutor> LockstepBatches::executor(std::size_t k, const Model& model, const OptimizeOptions& options) {
  runs_->add(k, model, options);
  auto e = std::make_shared<LockstepExecutor>(*this, k);
  const std::lock_guard<std::mutex> lock(m_);
  ++live_;
  return e;
}

void LockstepBatches::submit(Pending& batch) {
  std::unique_lock<std::mutex> lock(m_);
  waiting_.push_back(&batch);
  if (waiting_.size() == live_) complete(lock);
  ran_.wait(lock, [&] { return batch.done; });
}

void LockstepBatches::leave() {
  std::unique_lock<std::mutex> lock(m_);
  --live_;
  if (!waiting_.empty() && waiting_.size() == live_) complete(lock);
}

// Locally the last to send runs the round; through a context its driver does (wake_).
void LockstepBatches::complete(std::unique_lock<std::mutex>& lock) {
  if (!through_) return run_round(lock);
  ready_ = true;
  lock.unlock();
  if (wake_) wake_();
  lock.lock();
}

bool LockstepBatches::run_ready_round() {
  std::unique_lock<std::mutex> lock(m_);
  if (!ready_) return false;
  ready_ = false;
  run_round(lock);
  return true;
}

// Every search whose batch is in the round waits in submit() meanwhile; a search that starts
// meanwhile sends its first batch to the next round.
void LockstepBatches::run_round(std::unique_lock<std::mutex>& lock) {
  std::vector<Pending*> round;
  round.swap(waiting_);
  lock.unlock();
  try {
    evaluate(round);
  } catch (...) {  // (a lost allocation outside a part, the executor's failure): every search of the round gets it, none waits on
    for (Pending* p : round)
      if (!p->error) p->error = std::current_exception();
  }
  lock.lock();
  for (Pending* p : round) p->done = true;
  ran_.notify_all();
}

// The round's batches as one batch of LockstepRuns (a request naming its search), the results
// handed back in the same order.
void LockstepBatches::evaluate(const std::vector<Pending*>& round) {
  std::vector<RunRequest> all;
  std::vector<Pending*> sent;
  for (Pending* p : round) {
    try {
      runs_->check(p->search, *p->requests);
    } catch (...) {
      p->error = std::current_exception();
      continue;
    }
    for (const RunRequest& r : *p->requests) {
      all.push_back(r);
      all.back().model = static_cast<std::uint32_t>(p->search);
    }
    sent.push_back(p);
  }
  std::vector<DesignEvaluation> out;
  if (through_ && !all.empty()) {
    // The executor hands a batch out in chunks of consecutive runs, each chunk a batch of runs on
    // its rank: a family's runs side by side fill a chunk's registers (runs of another family take
    // registers of their own), so the round goes family by family.
    std::vector<std::size_t> order(all.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return runs_->family(all[a].model) < runs_->family(all[b].model); });
    std::vector<RunRequest> sorted;
    sorted.reserve(all.size());
    for (std::size_t i : order) sorted.push_back(all[i]);
    std::vector<DesignEvaluation> got = through_->run(sorted);
    if (got.size() != all.size()) throw std::logic_error("lockstep: a round's runs came back " + std::to_string(got.size()) + " of " + std::to_string(all.size()));
    out.resize(all.size());
    for (std::size_t j = 0; j < order.size(); ++j) out[order[j]] = std::move(got[j]);
  } else if (!all.empty()) {
    runs_->run(all, out);
  }
  if (out.size() != all.size()) throw std::logic_error("lockstep: a round's runs came back " + std::to_string(out.size()) + " of " + std::to_string(all.size()));
  auto at = out.begin();
  for (Pending* p : sent) {
    const auto n = static_cast<std::ptrdiff_t>(p->requests->size());
    p->out.assign(std::make_move_iterator(at), std::make_move_iterator(at + n));
    at += n;
  }
}

}  // namespace absorber::detail
