// absorber-compare's searches in lockstep (on threads or through the study's run-wide executor),
// side by side on threads, or one after another (compare_searches.hpp).
#include "search/compare_searches.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include "absorber/analysis/calibration.hpp"
#include "absorber/search/executor.hpp"
#include "absorber/search/shared_executor.hpp"
#include "search/compare_lockstep.hpp"
#include "search/compare_runs.hpp"
#include "dynamics/ensemble/ensemble.hpp"

namespace absorber::detail {

namespace {

// A search's batches on this process's threads, as many as the study can spare when the batch
// comes: the threads over the searches still running (one each while the queue is full, all of
// them for the last search). LocalRunner gives the same numbers on any thread count.
class SharingExecutor : public RunExecutor {
 public:
  SharingExecutor(const Model& model, const OptimizeOptions& options, const std::atomic<int>& running, int threads)
      : options_(options), running_(running), threads_(threads) {
    options_.executor.reset();
    models_ = search_models(model, options_);
    runners_.resize(static_cast<std::size_t>(threads_) + 1);
  }
  std::vector<DesignEvaluation> run(const std::vector<RunRequest>& requests) override {
    const int t = std::clamp(threads_ / std::max(1, running_.load()), 1, threads_);
    auto& slot = runners_[static_cast<std::size_t>(t)];
    if (!slot) {
      slot = std::make_unique<Runner>();
      slot->options = options_;
      slot->options.threads = t;
      slot->runner.emplace(models_, slot->options);
    }
    std::vector<DesignEvaluation> out;
    slot->runner->run(requests, 0, 1, out);
    return out;
  }

 private:
  struct Runner {
    OptimizeOptions options;
    std::optional<LocalRunner> runner;  // refers to options and the executor's models
  };
  OptimizeOptions options_;
  SearchModels models_;
  const std::atomic<int>& running_;
  int threads_ = 1;
  std::vector<std::unique_ptr<Runner>> runners_;  // by thread count
};

// How a job's search runs beside the others: nothing given, alone with the study's threads (or
// through its run-wide executor, a context of its own).
struct Beside {
  const std::atomic<int>* running = nullptr;  // side by side: the searches still running
  LockstepBatches* lockstep = nullptr;        // in lockstep (on threads or through the executor)
};

// Job k: its model (built here when the study has none), then its search, whatever throws kept.
void run_job(const ComparisonProblem& problem, const ComparisonOptions& o, std::vector<SearchJob>& jobs, std::size_t k, const Beside& beside) {
  SearchJob& job = jobs[k];
  bool in_lockstep = false;  // from its executor on, the lockstep rounds wait for this search
  try {
    if (!job.model) job.built.emplace(build_model(job.scenario));
    if (!job.search) return;
    const Model& model = job.used_model();
    OptimizeOptions opt = pinned(problem.families[job.family], job.mass_kg, o, job.limit);
    if (beside.lockstep || beside.running) {
      // The search's own runs (the reference designs) on its thread, its batches where they go.
      // A robust search side by side keeps one thread (its evaluator runs some designs itself).
      opt.threads = 1;
      if (beside.lockstep) {
        opt.executor = beside.lockstep->executor(k, model, opt);
        in_lockstep = true;
      } else if (!opt.uncertainty.active()) opt.executor = std::make_shared<SharingExecutor>(model, opt, *beside.running, o.threads);
    } else if (o.executor) {
      opt.executor = o.executor->open(search_runs(model, opt), search_context(job.family, job.mass_kg, job.limit, job.scenario));
    }
    job.summary = optimize(model, opt);
    job.summary->options.executor.reset();  // it refers to this run's executors, which end here
  } catch (...) {
    job.error = std::current_exception();
  }
  if (in_lockstep) beside.lockstep->leave();
}

// Lockstep needs the ensemble's lanes and a search whose every run goes through its executor.
bool lockstep_fits(const ComparisonProblem& problem, const std::vector<SearchJob>& jobs) {
  for (const OptimizeProblem& f : problem.families)
    if (f.options.uncertainty.active()) return false;
  for (const SearchJob& j : jobs)
    if (!is_ensemble(j.scenario.simulation.integrator)) return false;
  return true;
}

}  // namespace

void run_searches(const ComparisonProblem& problem, const ComparisonOptions& o, std::vector<SearchJob>& jobs,
                  const std::function<void(std::size_t)>& done) {
  const bool lockstep = lockstep_fits(problem, jobs);
  const int threads = std::min<int>(o.threads, static_cast<int>(jobs.size()));
  if (!lockstep && (o.executor || threads <= 1)) {  // one context at a time (the executor's rule), or one thread
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      run_job(problem, o, jobs, k, Beside{});
      done(k);
    }
    return;
  }
  std::mutex m;
  std::condition_variable ended;  // a job ended, or (through the executor) a round is ready
  std::deque<std::size_t> finished;
  const auto finish = [&](std::size_t k) {
    const std::lock_guard<std::mutex> lock(m);
    finished.push_back(k);
    ended.notify_one();
  };
  // Lockstep through the run-wide executor: one context, every search's runs (compare_lockstep.hpp),
  // a round one run() on this thread (the executor's calls come from one thread).
  const auto runs = std::make_shared<LockstepRuns>(jobs.size(), o.threads);
  std::shared_ptr<RunExecutor> through;
  if (lockstep && o.executor) through = o.executor->open(runs, lockstep_context(jobs));
  LockstepBatches batches(runs, through, [&] {
    const std::lock_guard<std::mutex> lock(m);
    ended.notify_one();
  });
  std::vector<std::thread> pool;
  std::size_t next = 0;
  std::atomic<int> running{0};
  // Lockstep: a thread per search, idle but while its own runs go, at most
  // kLockstepSearchesPerThread per study thread at a time (the default study's searches all at
  // once: a search that starts after others end runs its rounds with fewer lane-mates; each thread
  // that runs a round keeps a pool of OpenMP workers, so not one per search of a large study).
  // Side by side: `threads` workers, a search each at a time.
  constexpr int kLockstepSearchesPerThread = 16;
  const std::size_t workers = lockstep ? std::min<std::size_t>(jobs.size(), static_cast<std::size_t>(kLockstepSearchesPerThread * std::max(1, o.threads)))
                                       : static_cast<std::size_t>(threads);
  for (std::size_t t = 0; t < workers; ++t)
    pool.emplace_back([&] {
      for (;;) {
        std::size_t k;
        {
          const std::lock_guard<std::mutex> lock(m);
          if (next == jobs.size()) return;
          k = next++;
          if (!lockstep) ++running;
        }
        run_job(problem, o, jobs, k, lockstep ? Beside{nullptr, &batches} : Beside{&running, nullptr});
        if (!lockstep) --running;
        finish(k);
      }
    });
  std::exception_ptr failed;  // of done(): the threads are joined first
  for (std::size_t reported = 0; reported < jobs.size();) {
    std::size_t k;
    {
      std::unique_lock<std::mutex> lock(m);
      ended.wait(lock, [&] { return !finished.empty() || batches.round_ready(); });
      if (finished.empty()) {
        lock.unlock();
        batches.run_ready_round();
        continue;
      }
      k = finished.front();
      finished.pop_front();
    }
    ++reported;
    try {
      if (!failed) done(k);
    } catch (...) {
      failed = std::current_exception();
    }
  }
  for (std::thread& t : pool) t.join();
  if (failed) std::rethrow_exception(failed);
}

}  // namespace absorber::detail
