#include "dynamics/run_batch.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <tuple>

#include "dynamics/kernel_run.hpp"

namespace absorber::detail {

namespace {

constexpr long kWidest = ensemble_width_for(std::numeric_limits<long>::max());  // the widest register

using ShapeKey = std::tuple<std::uintptr_t, int, bool>;
ShapeKey key_of(const RunShape& s) {
  return {reinterpret_cast<std::uintptr_t>(s.model), s.family ? static_cast<int>(*s.family) : -1, s.track_energy};
}

// f() for item i, where what it throws is the item's failure; a lost allocation is the batch's.
template <class F>
void guarded(const BatchItems& items, long i, const F& f) {
  try {
    f();
  } catch (const std::bad_alloc&) {
    throw;
  } catch (...) {
    items.failed(i, std::current_exception());
  }
}

// Item i's run, set up on the thread that asks: nullptr when there is nothing to run or its setup
// threw (failed() was told).
std::unique_ptr<KernelRun> set_up(const BatchItems& items, long i) {
  std::unique_ptr<KernelRun> run;
  guarded(items, i, [&] {
    if (std::optional<RunSpec> r = items.spec(i)) run = std::make_unique<KernelRun>(*r->model, r->design, r->options);
  });
  return run;
}

// body(k, thread) for k in [0, n), one at a time (runs differ in length by orders of magnitude).
// Nothing may leave an OpenMP region: the first exception is rethrown after the loop.
template <class Body>
void parallel_for(long n, int threads, const Body& body) {
  if (n <= 0) return;
  if (n == 1) return body(0, 0);
  std::exception_ptr fatal;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (long k = 0; k < n; ++k) {
    try {
      body(k, omp_get_thread_num());
    } catch (...) {
#pragma omp critical(absorber_run_batch)
      if (!fatal) fatal = std::current_exception();
    }
  }
  if (fatal) std::rethrow_exception(fatal);
}

// One register kind's items (a state size and an absorber family: lanes of another family than
// the register's first fall back to one-by-one right-hand sides, ensemble/exact_lanes.hpp), in
// index order, pulled by every thread its lanes refill.
struct Group {
  std::vector<long> queue;
  std::atomic<long> next{0};
};
// By state size, widest first (the slowest runs), then family and tracked energies.
using GroupKey = std::tuple<int, int, bool>;
struct WidestFirst {
  bool operator()(const GroupKey& a, const GroupKey& b) const {
    return std::get<0>(a) != std::get<0>(b) ? std::get<0>(a) > std::get<0>(b) : a < b;
  }
};
using Groups = std::map<GroupKey, Group, WidestFirst>;

// The ensemble's items by state size and family. A shape's state size comes from its first item
// that sets up, kept as that item's run (ready[i]); those first items are set up in parallel.
Groups group_by_kind(const BatchItems& items, int threads, std::map<ShapeKey, std::vector<long>>& shapes,
                     std::vector<std::unique_ptr<KernelRun>>& ready) {
  struct Probe {
    const ShapeKey* key;
    const std::vector<long>* items;
    std::size_t tried = 0;
    int size = 0;
  };
  std::vector<Probe> probes;
  for (const auto& [key, of_shape] : shapes) probes.push_back({&key, &of_shape});
  for (;;) {
    std::vector<Probe*> round;
    for (Probe& p : probes)
      if (p.size == 0 && p.tried < p.items->size()) round.push_back(&p);
    if (round.empty()) break;
    parallel_for(static_cast<long>(round.size()), threads, [&](long k, int) {
      const long i = (*round[static_cast<std::size_t>(k)]->items)[round[static_cast<std::size_t>(k)]->tried];
      ready[static_cast<std::size_t>(i)] = set_up(items, i);
    });
    for (Probe* p : round) {
      const long i = (*p->items)[p->tried++];
      if (ready[static_cast<std::size_t>(i)]) p->size = ready[static_cast<std::size_t>(i)]->state_size();
    }
  }
  Groups groups;
  for (const Probe& p : probes)  // the items before the first that set up are done (nothing to run, or failed)
    if (p.size) {
      Group& g = groups[{p.size, std::get<1>(*p.key), std::get<2>(*p.key)}];
      g.queue.insert(g.queue.end(), p.items->begin() + static_cast<long>(p.tried) - 1, p.items->end());
    }
  for (auto& [key, g] : groups) std::sort(g.queue.begin(), g.queue.end());
  return groups;
}

// One register's work: refill its lanes from a group until the group is empty.
void run_lanes(const BatchItems& items, Group& g, int state_size, int width, std::vector<std::unique_ptr<KernelRun>>& ready, EnsembleStats* stats) {
  simulate_ensemble(
      width,
      [&](long* index, std::unique_ptr<KernelRun>* run) {
        for (long j; (j = g.next.fetch_add(1)) < static_cast<long>(g.queue.size());) {
          const long i = g.queue[static_cast<std::size_t>(j)];
          std::unique_ptr<KernelRun> r = ready[static_cast<std::size_t>(i)] ? std::move(ready[static_cast<std::size_t>(i)]) : set_up(items, i);
          if (!r) continue;
          if (r->state_size() != state_size) {  // a RunShape that does not fix the state size: the caller's bug, this item's failure
            guarded(items, i, [] { throw std::logic_error("run_batch: a run's state size differs from its shape's"); });
            continue;
          }
          *index = i;
          *run = std::move(r);
          return true;
        }
        return false;
      },
      [&](long i, SimulationResult&& res) { guarded(items, i, [&] { items.done(i, std::move(res)); }); }, stats);
}

}  // namespace

std::vector<RegisterPlan> plan_registers(const std::vector<long>& runs, int threads) {
  threads = std::max(1, threads);
  long full = 0;
  for (long n : runs) full += (n + kWidest - 1) / kWidest;
  std::vector<RegisterPlan> plan;
  for (long n : runs) {
    const long registers = full >= threads ? std::min<long>(threads, (n + kWidest - 1) / kWidest) : std::min<long>(threads, n);
    const long share = full >= threads ? registers : threads;  // the runs each register starts with
    plan.push_back({registers, ensemble_width_for(share > 0 ? (n + share - 1) / share : 0)});
  }
  return plan;
}

void run_batch(const BatchItems& items, int threads, std::vector<Workspace>* workspaces, EnsembleStats* stats) {
  threads = std::max(1, threads);
  std::map<ShapeKey, std::vector<long>> shapes;
  std::vector<long> sundials;
  const Model* sundials_model = nullptr;
  for (long i = 0; i < items.count; ++i) {
    const RunShape s = items.shape(i);
    if (is_ensemble(s.model->scenario().simulation.integrator)) {
      shapes[key_of(s)].push_back(i);
    } else {
      sundials.push_back(i);
      sundials_model = s.model;
    }
  }
  std::vector<std::unique_ptr<KernelRun>> ready(static_cast<std::size_t>(items.count));
  Groups groups = group_by_kind(items, threads, shapes, ready);
  // A thread's task: a register on one group (as wide as a thread's share of it), or one SUNDIALS run.
  struct Task {
    Group* group = nullptr;
    int state_size = 0, width = 0;
    long item = -1;
  };
  std::vector<Task> tasks;
  std::vector<long> runs;
  for (const auto& [key, g] : groups) runs.push_back(static_cast<long>(g.queue.size()));
  const std::vector<RegisterPlan> plan = plan_registers(runs, threads);
  std::size_t at = 0;
  for (auto& [key, g] : groups) {
    for (long t = 0; t < plan[at].registers; ++t) tasks.push_back({&g, std::get<0>(key), plan[at].width});
    ++at;
  }
  for (long i : sundials) tasks.push_back({nullptr, 0, 0, i});
  std::vector<Workspace> own;
  std::vector<Workspace>& ws = workspaces ? *workspaces : own;
  if (sundials_model)
    while (ws.size() < static_cast<std::size_t>(threads)) ws.emplace_back(*sundials_model);
  std::vector<EnsembleStats> task_stats(tasks.size());
  parallel_for(static_cast<long>(tasks.size()), threads, [&](long k, int thread) {
    const Task& task = tasks[static_cast<std::size_t>(k)];
    if (task.group) return run_lanes(items, *task.group, task.state_size, task.width, ready, &task_stats[static_cast<std::size_t>(k)]);
    guarded(items, task.item, [&] {
      if (std::optional<RunSpec> r = items.spec(task.item))
        items.done(task.item, simulate(*r->model, ws[static_cast<std::size_t>(thread)], r->design, r->options));
    });
  });
  if (stats) {
    *stats = EnsembleStats{};
    for (const EnsembleStats& s : task_stats) {
      stats->iterations += s.iterations;
      stats->lane_attempts += s.lane_attempts;
      stats->lane_slots += s.lane_slots;
      stats->packed_lane_attempts += s.packed_lane_attempts;
      stats->rhs_evaluations += s.rhs_evaluations;
      stats->width = std::max(stats->width, s.width);
    }
  }
}

std::vector<SimulationResult> simulate_runs(const std::vector<RunSpec>& runs, int threads, std::vector<std::exception_ptr>* errors) {
  std::vector<SimulationResult> out(runs.size());
  std::vector<std::exception_ptr> err(runs.size());
  BatchItems items;
  items.count = static_cast<long>(runs.size());
  items.shape = [&](long i) {
    const RunSpec& r = runs[static_cast<std::size_t>(i)];
    return shape_of(*r.model, r.design, r.options);
  };
  items.spec = [&](long i) { return std::optional<RunSpec>(runs[static_cast<std::size_t>(i)]); };
  items.done = [&](long i, SimulationResult&& r) { out[static_cast<std::size_t>(i)] = std::move(r); };
  items.failed = [&](long i, std::exception_ptr e) { err[static_cast<std::size_t>(i)] = std::move(e); };
  run_batch(items, threads, nullptr);
  if (errors) {
    *errors = std::move(err);
  } else {
    for (const std::exception_ptr& e : err)
      if (e) std::rethrow_exception(e);
  }
  return out;
}

}  // namespace absorber::detail
