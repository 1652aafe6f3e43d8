// absorber-compare's searches in lockstep, their batches run together (compare_lockstep.hpp).
#include "search/compare_lockstep.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <utility>

#include "dynamics/run_batch.hpp"
#include "search/ensemble_batch.hpp"

namespace absorber::detail {

struct LockstepBatches::Pending {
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
  LockstepExecutor(LockstepBatches& batches, const Model& model, const OptimizeOptions& options)
      : batches_(batches), options_(options) {
    options_.executor.reset();
    models_ = search_models(model, options_);
  }
  std::vector<DesignEvaluation> run(const std::vector<RunRequest>& requests) override {
    LockstepBatches::Pending p;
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
};

// A batch's designs, checked as LocalRunner checks them (a wrong request is the caller's bug).
void prepare(LockstepBatches::Pending& p) {
  std::vector<std::size_t> all(p.requests->size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  p.designs = checked_designs(*p.requests, all, *p.models, p.options->bounds);
  p.out.assign(p.requests->size(), DesignEvaluation{});
}

}  // namespace

std::shared_ptr<RunExecutor> LockstepBatches::executor(const Model& model, const OptimizeOptions& options) {
  auto e = std::make_shared<LockstepExecutor>(*this, model, options);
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

// The round's runs as one batch of runs (dynamics/run_batch.hpp), every search's with its own
// evaluation options: the runs of one state size share registers whatever their family, limit or
// run mode, so a round of small batches (polish steps) fills wide registers instead of a narrow
// register per family and mode one after another. What evaluate_requests() does for one set of
// options, item by item.
void LockstepBatches::evaluate(const std::vector<Pending*>& round) {
  struct Item {
    Pending* p;
    std::size_t i;  // into p's requests
    const Model* model;
    const EvaluationOptions* options;
  };
  std::vector<Item> items;
  std::vector<std::array<EvaluationOptions, kRunModes>> options(round.size());
  for (std::size_t k = 0; k < round.size(); ++k) {
    Pending* p = round[k];
    try {
      prepare(*p);
      for (std::size_t mode = 0; mode < kRunModes; ++mode) options[k][mode] = evaluation_options(*p->options, static_cast<RunMode>(mode));
      for (std::size_t i = 0; i < p->requests->size(); ++i) {
        const RunRequest& r = (*p->requests)[i];
        items.push_back({p, i, &p->models->at(r.model), &options[k][static_cast<std::size_t>(r.mode)]});
      }
    } catch (...) {
      p->error = std::current_exception();
    }
  }
  if (items.empty()) return;
  // One thread per workspace, made once: a workspace holds no model data, and one round runs
  // at a time (every search still running is in it or has not sent its batch).
  if (workspaces_.empty())
    for (int t = 0; t < std::max(1, threads_); ++t) workspaces_.emplace_back(*items.front().model);
  const auto design = [&items](long k) -> const AbsorberDesign& { return items[static_cast<std::size_t>(k)].p->designs[items[static_cast<std::size_t>(k)].i]; };
  const auto cutoff = [&items](long k) { return (*items[static_cast<std::size_t>(k)].p->requests)[items[static_cast<std::size_t>(k)].i].cutoff; };
  const auto slot = [&items](long k) -> DesignEvaluation& { return items[static_cast<std::size_t>(k)].p->out[items[static_cast<std::size_t>(k)].i]; };
  BatchItems batch;
  batch.count = static_cast<long>(items.size());
  batch.shape = [&](long k) {
    const Item& it = items[static_cast<std::size_t>(k)];
    return shape_of(*it.model, design(k), evaluation_simulate_options(*it.model, cutoff(k), *it.options));
  };
  batch.spec = [&](long k) -> std::optional<RunSpec> {
    const Item& it = items[static_cast<std::size_t>(k)];
    if (auto rejected = rejected_evaluation(*it.model, design(k), *it.options)) {
      slot(k) = std::move(*rejected);
      return std::nullopt;
    }
    return RunSpec{it.model, design(k), evaluation_simulate_options(*it.model, cutoff(k), *it.options)};
  };
  batch.done = [&](long k, SimulationResult&& res) {
    const Item& it = items[static_cast<std::size_t>(k)];
    slot(k) = evaluation_from_result(*it.model, design(k), res, *it.options);
  };
  batch.failed = [&](long k, std::exception_ptr e) {
    const Item& it = items[static_cast<std::size_t>(k)];
    slot(k) = failed_evaluation(*it.model, design(k), evaluation_failure(e), it.options->objective);
  };
  run_batch(batch, static_cast<int>(workspaces_.size()), &workspaces_);
}

}  // namespace absorber::detail
