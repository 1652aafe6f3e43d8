#pragma once
// The simulations a report draws beyond the run's own, computed here and handed to the writer
// (report/report.hpp, write_report_data), which only writes: the arm alone (recorded), and with a
// design, as asked: its recorded response, the slow flow damped and undamped, and t_a at beta0 / 10,
// beta0, 10 beta0 for the same impact. A run that fails is kept with its reason.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absorber/analysis/slow_flow.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/model/model.hpp"
#include "absorber/search/optimize.hpp"

namespace absorber {

struct ReportRunsRequest {
  bool design_response = true;  // false: the run wrote response.csv itself (or has none)
  bool damped_modal = true;     // false: the run wrote modal_amplitudes.csv itself
  bool beta0_sweep = false;
  // Designs the page links to (a front's members, the optimum's neighbours), by the page's id:
  // each one's recorded response, so that selecting it shows how it decays.
  std::vector<std::pair<std::string, AbsorberDesign>> linked;
  // The ids of `linked` the page lists as the designs to compare with the optimum.
  std::vector<std::string> alternatives;
  // The search's torque limit, for the linked designs' build sheets (their warnings).
  std::optional<double> torque_limit_N_m;
};

struct ReportRuns {
  double impact_time_s = 0.0;
  SimulationResult uncontrolled;               // recorded
  bool has_design = false;
  std::optional<SimulationResult> design_response;  // recorded, when asked
  std::optional<SlowFlowResult> modal_damped;       // sampled every 0.01 s, when asked
  std::optional<SlowFlowResult> modal_undamped;
  bool beta0_sweep = false;
  std::vector<std::pair<double, SimulationResult>> beta0_rows;  // (beta0_rad, run), in order
  std::vector<std::string> beta0_notes;  // the points left out, and why
  std::vector<std::pair<std::string, SimulationResult>> linked;  // recorded, in the request's order
  // Each linked design's build sheet (report/hardware_report.hpp) from its recorded run, in the
  // same order; null for a run that failed.
  std::vector<nlohmann::json> linked_build_sheets;
  std::vector<std::string> alternatives;  // the request's
};

// The designs a designer compares with the optimum, added to `what` (ids "e" + evaluation index,
// as the page names evaluations; each at most once in `linked`):
// - the alternatives: the best kAlternatives exactly evaluated, feasible designs that are at
//   least kFlatSpread (search/convergence.hpp's normalised distance) from the optimum and from
//   each other: the other ways of building a good absorber, not the optimum's near copies
//   (those are the scans through the optimum);
// - the swarm's best so far at each iteration (history.csv's best_objective_s: the first
//   evaluation with that objective), at most kHistoryLinks of them evenly over the iterations.
// A multi-objective search links its front instead (the caller does). Sets the torque limit.
inline constexpr std::size_t kAlternatives = 6, kHistoryLinks = 8;
void link_comparison_designs(const OptimizeSummary& s, ReportRunsRequest* what);

ReportRuns run_report_simulations(const Model& model, const std::optional<AbsorberDesign>& design,
                                  const ReportRunsRequest& what);

}  // namespace absorber
