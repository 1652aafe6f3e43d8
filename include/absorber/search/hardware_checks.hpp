#pragma once
// Does an answer hold for real hardware? Three checks every result carries (docs/model.md,
// "Structural damping" and "How many modes"):
//   - the bare arm: the same scenario without absorber, and the benefit over it;
//   - modal convergence: the design re-run with more beam modes, each calibrated to the same target;
//   - damping sensitivity: the design and the bare arm over a range of link damping ratios.
#include <string>
#include <vector>

#include "absorber/model/model.hpp"
#include "absorber/search/objective.hpp"

namespace absorber {

// The design against the bare arm in the same scenario. Censored times are lower bounds: the
// ratio and the time saved are then bounds too (`bound` says which way), or undetermined when
// neither settles within the horizon (the residuals decide `worse_than_bare_arm` then).
struct Benefit {
  double ratio_to_bare_arm = 0.0;  // t_a / t_a of the bare arm
  double time_saved_s = 0.0;       // t_a of the bare arm - t_a
  std::string bound;               // "exact", "ratio at most" (bare arm censored), "ratio at least"
                                   // (design censored), "undetermined" (both censored)
  bool worse_than_bare_arm = false;
  std::string message;             // one sentence for a designer, with the numbers
};
Benefit benefit_over_bare_arm(const Model& model, const Metrics& design);

// One re-run of a design with `modes` beam modes (model "exact"; the paper's equations have one).
struct ModalRun {
  int modes = 1;
  std::string model;
  bool ok = false;
  std::string failure;             // when !ok: why (calibration, simulation)
  double impact_speed_m_s = 0.0;   // as calibrated for these modes
  DesignEvaluation design;         // exact run, no early stop
  UncontrolledReference bare_arm;  // the bare arm with these modes
};

// t_a changes by less than this fraction between the scenario's modes and each added mode, or
// by less than half a period of the link's first mode: t_a is the last time an oscillation reaches
// the threshold, so a small change of amplitude moves it by up to half a period at once, and
// changes below that are the metric's resolution, not the physics.
inline constexpr double kModalConvergenceTolerance = 0.02;

struct ModalConvergence {
  std::vector<ModalRun> runs;  // the scenario's own modes first, then each added one
  double tolerance_relative = kModalConvergenceTolerance;
  double tolerance_s = 0.0;    // max(tolerance_relative t_a, half a link period) of the first run
  bool converged = false;      // every run settles and its t_a is within the tolerance of the first
  std::vector<int> skipped_modes;  // over kMaxModesAccepted: not run (said in the message)
  std::string message;
};

// The design with the scenario's modes and `extra_modes` more (the same target peak when the
// scenario is calibrated, else the same impact speed); the runs in parallel on `threads`.
ModalConvergence modal_convergence(const Model& model, const AbsorberDesign& design, int extra_modes, int threads,
                                   ObjectiveKind kind = ObjectiveKind::AttenuationTime);

// The link damping ratios of the damping table: from the paper's idealisation (0) to a bolted
// aluminium link (2 %); docs/model.md gives the sources.
inline const std::vector<double>& damping_table_ratios() {
  static const std::vector<double> r{0.0, 0.001, 0.002, 0.005, 0.01, 0.02};
  return r;
}

struct DampingRow {
  double link_damping_ratio = 0.0;  // every mode's
  bool ok = false;
  std::string failure;
  DesignEvaluation design;
  UncontrolledReference bare_arm;
  Benefit benefit;
};

// The design and the bare arm with every mode's damping ratio set to each of `ratios` (the same
// target peak or impact speed as the scenario); runs in parallel on `threads`.
std::vector<DampingRow> damping_sensitivity(const Model& model, const AbsorberDesign& design, const std::vector<double>& ratios,
                                            int threads, ObjectiveKind kind = ObjectiveKind::AttenuationTime);

}  // namespace absorber
