// absorber-compare's searches in lockstep, their batches run together (compare_lockstep.hpp).
#include "search/compare_lockstep.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "search/ensemble_batch.hpp"

namespace absorber::detail {

struct LockstepBatches::Pending {
  std::size_t group = 0;
  const SearchModels* models = nullptr;
  const OptimizeOptions* options = nullptr;
  const std::vector<RunRequest>* requests = nullptr;
  std::vector<AbsorberDesign> designs;  // of the requests
  std::vector<DesignEvaluation> out;
  std::exception_ptr error;
  bool done = false;
};

namespace {

class LockstepExecutor : public RunExecutor {
 public:
  LockstepExecutor(LockstepBatches& batches, const Model& model, const OptimizeOptions& options, std::size_t group)
      : batches_(batches), options_(options), group_(group) {
    options_.executor.reset();
    models_ = search_models(model, options_);
  }
  std::vector<DesignEvaluation> run(const std::vector<RunRequest>& requests) override {
    LockstepBatches::Pending p;
    p.group = group_;
    p.models = &models_;
    p.options = &options_;
    p.requests = &requests;
    batches_.submit(p);
    if (p.error) std::rethrow_exception(p.error);
    return std::move(p.out);
  }

 private:
  LockstepBatches& batches_;
  OptimizeOptions options_;
  SearchModels models_;
  std::size_t group_;
};

// A batch's designs, checked as LocalRunner checks them (a wrong request is the caller's bug).
void prepare(LockstepBatches::Pending& p) {
  std::vector<std::size_t> all(p.requests->size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  p.designs = checked_designs(*p.requests, all, *p.models, p.options->bounds);
  p.out.assign(p.requests->size(), DesignEvaluation{});
}

}  // namespace

std::shared_ptr<RunExecutor> LockstepBatches::executor(const Model& model, const OptimizeOptions& options, std::size_t group) {
  auto e = std::make_shared<LockstepExecutor>(*this, model, options, group);
  const std::lock_guard<std::mutex> lock(m_);
  ++live_;
  return e;
}

void LockstepBatches::submit(Pending& batch) {
  std::unique_lock<std::mutex> lock(m_);
  waiting_.push_back(&batch);
  if (waiting_.size() == live_) run_round(lock);  // the last to send runs the round
  else ran_.wait(lock, [&] { return batch.done; });
}

void LockstepBatches::leave() {
  std::unique_lock<std::mutex> lock(m_);
  --live_;
  if (!waiting_.empty() && waiting_.size() == live_) run_round(lock);
}

// Every other search waits in submit() meanwhile: nothing is sent or left while the round runs.
void LockstepBatches::run_round(std::unique_lock<std::mutex>& lock) {
  std::vector<Pending*> round;
  round.swap(waiting_);
  lock.unlock();
  try {
    evaluate(round);
  } catch (...) {  // (a lost allocation outside a part): every search of the round gets it, none waits on
    for (Pending* p : round)
      if (!p->error) p->error = std::current_exception();
  }
  lock.lock();
  for (Pending* p : round) p->done = true;
  ran_.notify_all();
}

// The round's runs by group and run mode, each part one ensemble batch (LocalRunner's path).
void LockstepBatches::evaluate(const std::vector<Pending*>& round) {
  std::map<std::pair<std::size_t, std::size_t>, std::vector<std::pair<Pending*, std::size_t>>> parts;
  for (Pending* p : round) {
    try {
      prepare(*p);
      for (std::size_t i = 0; i < p->requests->size(); ++i) parts[{p->group, static_cast<std::size_t>((*p->requests)[i].mode)}].push_back({p, i});
    } catch (...) {
      p->error = std::current_exception();
    }
  }
  for (const auto& [key, part] : parts) {
    std::vector<EnsembleRequest> req;
    for (const auto& [p, i] : part) req.push_back({&p->models->at((*p->requests)[i].model), &p->designs[i], (*p->requests)[i].cutoff});
    try {
      std::vector<DesignEvaluation> got;
      // One thread per workspace, made once: a workspace holds no model data, and one round runs
      // at a time (every search still running is in it or has not sent its batch).
      if (workspaces_.empty())
        for (int t = 0; t < std::max(1, threads_); ++t) workspaces_.emplace_back(*req.front().model);
      // One evaluation for the group: its searches differ only in the added mass's range.
      evaluate_requests(req, evaluation_options(*part.front().first->options, static_cast<RunMode>(key.second)), workspaces_, got);
      for (std::size_t j = 0; j < part.size(); ++j) part[j].first->out[part[j].second] = std::move(got[j]);
    } catch (...) {
      for (const auto& [p, i] : part) p->error = std::current_exception();
    }
  }
}

}  // namespace absorber::detail
