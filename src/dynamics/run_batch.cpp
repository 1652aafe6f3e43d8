#include "dynamics/run_batch.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <map>
#include <memory>

#include "dynamics/ensemble/ensemble.hpp"
#include "dynamics/kernel_run.hpp"

namespace absorber::detail {

namespace {

// A thread's work: pull runs from one queue (one state size's runs, or one SUNDIALS run) until
// it is empty.
struct Task {
  const std::vector<long>* queue = nullptr;
  std::atomic<long>* next = nullptr;
  int width = 0;  // 0: a SUNDIALS run
};

}  // namespace

std::vector<SimulationResult> simulate_runs(const std::vector<RunSpec>& runs, int threads, std::vector<std::exception_ptr>* errors) {
  const long n = static_cast<long>(runs.size());
  std::vector<SimulationResult> out(runs.size());
  std::vector<std::exception_ptr> err(runs.size());
  threads = std::max(1, threads);
  // The ensemble's runs are set up here, in order (as simulate() would, so a setup that throws is
  // that run's error); their state sizes group them, the widest (the slowest) first.
  std::vector<std::unique_ptr<KernelRun>> set_up(runs.size());
  std::map<int, std::vector<long>, std::greater<int>> groups;
  std::vector<long> sundials;
  for (long i = 0; i < n; ++i) {
    const RunSpec& r = runs[static_cast<std::size_t>(i)];
    if (!is_ensemble(r.model->scenario().simulation.integrator)) {
      sundials.push_back(i);
      continue;
    }
    try {
      set_up[static_cast<std::size_t>(i)] = std::make_unique<KernelRun>(*r.model, r.design, r.options);
      groups[set_up[static_cast<std::size_t>(i)]->state_size()].push_back(i);
    } catch (...) {
      err[static_cast<std::size_t>(i)] = std::current_exception();
    }
  }
  std::vector<std::vector<long>> singles;
  std::vector<std::atomic<long>> counters(groups.size() + sundials.size());
  std::vector<Task> tasks;
  std::size_t c = 0;
  for (const auto& [size, queue] : groups) {
    const long share = (static_cast<long>(queue.size()) + threads - 1) / threads;
    for (long t = 0; t < std::min<long>(threads, static_cast<long>(queue.size())); ++t) tasks.push_back({&queue, &counters[c], ensemble_width_for(share)});
    ++c;
  }
  singles.reserve(sundials.size());
  for (long i : sundials) {
    singles.push_back({i});
    tasks.push_back({&singles.back(), &counters[c++], 0});
  }
  std::vector<Workspace> workspaces;
  if (!sundials.empty())
    for (int t = 0; t < threads; ++t) workspaces.emplace_back(*runs[static_cast<std::size_t>(sundials.front())].model);
  std::exception_ptr fatal;
  const long n_tasks = static_cast<long>(tasks.size());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (long k = 0; k < n_tasks; ++k) {
    const Task& task = tasks[static_cast<std::size_t>(k)];
    try {
      if (task.width == 0) {
        for (long j; (j = task.next->fetch_add(1)) < static_cast<long>(task.queue->size());) {
          const long i = (*task.queue)[static_cast<std::size_t>(j)];
          const RunSpec& r = runs[static_cast<std::size_t>(i)];
          try {
            out[static_cast<std::size_t>(i)] = simulate(*r.model, workspaces[static_cast<std::size_t>(omp_get_thread_num())], r.design, r.options);
          } catch (const std::bad_alloc&) {
            throw;
          } catch (...) {
            err[static_cast<std::size_t>(i)] = std::current_exception();
          }
        }
        continue;
      }
      simulate_ensemble(
          task.width,
          [&](long* index, std::unique_ptr<KernelRun>* run) {
            const long j = task.next->fetch_add(1);
            if (j >= static_cast<long>(task.queue->size())) return false;
            *index = (*task.queue)[static_cast<std::size_t>(j)];
            *run = std::move(set_up[static_cast<std::size_t>(*index)]);
            return true;
          },
          [&](long i, SimulationResult&& res) { out[static_cast<std::size_t>(i)] = std::move(res); });
    } catch (...) {
#pragma omp critical(absorber_run_batch)
      if (!fatal) fatal = std::current_exception();
    }
  }
  if (fatal) std::rethrow_exception(fatal);
  if (errors) {
    *errors = std::move(err);
  } else {
    for (const std::exception_ptr& e : err)
      if (e) std::rethrow_exception(e);
  }
  return out;
}

}  // namespace absorber::detail
