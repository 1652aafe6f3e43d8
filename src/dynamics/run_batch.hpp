#pragma once
// Independent single runs of any models, designs and options as one batch: what simulate()
// gives for each, bit for bit, on `threads` threads. On the ensemble integrator the runs of one
// state size share registers (a lane's run is the run alone, ensemble.hpp), the wider state sizes
// (more modes: the slowest runs) handed out first; on a SUNDIALS integrator one run a thread at a
// time. The checks after a search (the bare-arm calibrations, the modal and damping checks, the
// report's recorded runs) are such batches.
#include <exception>
#include <optional>
#include <vector>

#include "absorber/dynamics/simulate.hpp"
#include "absorber/model/model.hpp"

namespace absorber::detail {

struct RunSpec {
  const Model* model = nullptr;  // outlives the call
  std::optional<AbsorberDesign> design;
  SimulateOptions options;
};

// out[i] = simulate(*runs[i].model, ws, runs[i].design, runs[i].options). A run whose setup
// throws leaves its exception in errors[i] (errors sized like runs) or, with no errors vector,
// the first such exception (by index) is rethrown after the batch. An exception inside a register
// (a lost allocation) ends the batch.
// The register width for a thread's share of a batch: a step of W = 8 costs about 1.5 of W = 4
// and 2.5 of W = 1 (bench/README.md), so a few runs go on narrower lanes (the lanes give the
// same numbers at any width).
inline int ensemble_width_for(long runs_per_thread) { return runs_per_thread <= 1 ? 1 : runs_per_thread <= 4 ? 4 : 8; }

std::vector<SimulationResult> simulate_runs(const std::vector<RunSpec>& runs, int threads,
                                            std::vector<std::exception_ptr>* errors = nullptr);

}  // namespace absorber::detail
