#pragma once
// Independent single runs of any models, designs and options as one batch: what simulate()
// gives for each, bit for bit, on `threads` threads. On the ensemble integrator the runs of one
// state size and absorber family share registers (a lane's run is the run alone, ensemble.hpp;
// a register's SIMD right-hand side takes one family's arms), the wider state sizes (more modes:
// the slowest runs) handed out first; on a SUNDIALS integrator one run a thread at a
// time. Every batch of runs goes through run_batch(): the search's designs (search/ensemble_batch),
// the checks after a search (the bare-arm calibrations, the modal and damping checks, the
// report's recorded runs).
#include <exception>
#include <functional>
#include <optional>
#include <vector>

#include "absorber/dynamics/simulate.hpp"
#include "absorber/model/model.hpp"
#include "dynamics/ensemble/ensemble.hpp"

namespace absorber::detail {

struct RunSpec {
  const Model* model = nullptr;  // outlives the call
  std::optional<AbsorberDesign> design;
  SimulateOptions options;
};

// What fixes a run's state size before it is set up (its model, the absorber's family or none,
// tracked energies): runs of one shape share a register without being set up to find out.
struct RunShape {
  const Model* model = nullptr;
  std::optional<AbsorberFamily> family;  // nullopt: the bare arm
  bool track_energy = false;
};
inline RunShape shape_of(const Model& model, const std::optional<AbsorberDesign>& design, const SimulateOptions& options) {
  return {&model, design ? std::optional<AbsorberFamily>(design->family) : std::nullopt, options.track_energy};
}

// A batch's items 0..count-1. shape(i) is asked up front, on the calling thread; the rest on the
// worker threads, so a large batch sets its runs up in parallel and holds only those on lanes.
// spec(i), once: what item i runs (nullopt: nothing; the caller has its outcome already).
// A throw from spec, the run's setup, a SUNDIALS run or done() is that item's failed(), never the
// batch's (a search that ran for minutes does not end over one design); only a lost allocation,
// or an exception inside a register, ends the batch (rethrown after it).
struct BatchItems {
  long count = 0;
  std::function<RunShape(long i)> shape;
  std::function<std::optional<RunSpec>(long i)> spec;
  std::function<void(long i, SimulationResult&& result)> done;
  std::function<void(long i, std::exception_ptr error)> failed;
};

// The register width for a thread's share of a batch: a step of W = 8 costs about 1.5 of W = 4
// and 2.5 of W = 1 (bench/README.md), so a few runs go on narrower lanes (the lanes give the
// same numbers at any width).
constexpr int ensemble_width_for(long runs_per_thread) { return runs_per_thread <= 1 ? 1 : runs_per_thread <= 4 ? 4 : 8; }

// The registers of a batch's kinds (a state size and family each, `runs[g]` runs of kind g) on
// `threads` threads: plan[g] = {registers, width}. With enough kinds to give every thread a full
// register, one per 8 of a kind's runs (up to one per thread, refilled from the kind's queue), so
// a kind's few runs share one register instead of one-lane registers on every thread; else each
// kind on every thread, as wide as a thread's share of it.
struct RegisterPlan {
  long registers = 0;
  int width = 1;
};
std::vector<RegisterPlan> plan_registers(const std::vector<long>& runs, int threads);

// workspaces: the SUNDIALS runs' (one per thread; kept by callers that run many batches, made
// here when missing; a workspace holds no model data). stats: the registers', summed.
void run_batch(const BatchItems& items, int threads, std::vector<Workspace>* workspaces = nullptr, EnsembleStats* stats = nullptr);

// out[i] = simulate(*runs[i].model, ws, runs[i].design, runs[i].options). A run that throws
// leaves its exception in errors[i] (errors sized like runs) or, with no errors vector, the
// first such exception (by index) is rethrown after the batch.
std::vector<SimulationResult> simulate_runs(const std::vector<RunSpec>& runs, int threads,
                                            std::vector<std::exception_ptr>* errors = nullptr);

}  // namespace absorber::detail
