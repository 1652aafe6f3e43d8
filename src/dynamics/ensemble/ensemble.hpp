#pragma once
// The ensemble integrator: W designs in the lanes of a SIMD register (W = 8 with AVX-512, 4 with
// AVX2, 1 without), integrated by Verner's 9(8) pair with an embedded error estimate, each lane
// with its own step size, acceptance, controller history and phase (impact, early stop, end); a
// lane whose run ends takes the batch's next design. A lane's numbers do not depend on its
// lane-mates, on the batch's order or on W: every vector operation is lane-local and in one order
// (lane_kernels.hpp), so a run on one lane (simulate()) is bit for bit the same run in a batch.
// No SUNDIALS integrator offers steps per lane, hence this one; ARKStep with the same pair stays
// the kernel's other integrator and the tests' oracle.
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "absorber/dynamics/simulate.hpp"
#include "dynamics/kernel_run.hpp"

namespace absorber::detail {

inline bool is_ensemble(IntegratorKind k) { return k == IntegratorKind::EnsembleVerner98; }

// The widest lane count this CPU runs (8, 4 or 1); ABSORBER_ENSEMBLE_WIDTH=1|4|8 in the
// environment caps it (benchmarks, tests).
int ensemble_width();

struct EnsembleStats {
  long iterations = 0;      // step attempts of the whole register
  long lane_attempts = 0;   // of lanes with a run (the useful share: lane_attempts / lane_slots)
  long lane_slots = 0;      // W per step attempt, summed (registers of several widths add up right)
  long packed_lane_attempts = 0;  // of lanes whose slopes came from a SIMD pack (not one by one)
  long rhs_evaluations = 0;
  int width = 1;            // the widest register's
  double utilisation() const { return lane_slots ? static_cast<double>(lane_attempts) / static_cast<double>(lane_slots) : 0.0; }
};

// next(&index, &run): the batch's next run (false when none is left); done(index, result) as each
// ends, in the order they end. width 0: ensemble_width().
using NextRun = std::function<bool(long* index, std::unique_ptr<KernelRun>* run)>;
using RunDone = std::function<void(long index, SimulationResult&& result)>;
void simulate_ensemble(int width, const NextRun& next, const RunDone& done, EnsembleStats* stats = nullptr);

// designs[i] with options[i] (one options for all when it has one entry), on lanes of `width`.
std::vector<SimulationResult> simulate_batch(const Model& model, const std::vector<std::optional<AbsorberDesign>>& designs,
                                             const std::vector<SimulateOptions>& options, int width = 0,
                                             EnsembleStats* stats = nullptr);

// One run on one lane (the W = 1 path): what simulate() gives with the ensemble integrator.
SimulationResult simulate_one_lane(KernelRun& run);

}  // namespace absorber::detail
