#pragma once
// The simulations a report draws beyond the run's own, computed here and handed to the writer
// (report/report.hpp, write_report_data), which only writes: the arm alone (recorded), and with a
// design, as asked: its recorded response, the slow flow damped and undamped, and t_a at beta0 / 10,
// beta0, 10 beta0 for the same impact. A run that fails is kept with its reason.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absorber/analysis/slow_flow.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/model/model.hpp"
#include "model/families/family.hpp"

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
  // The threads the recorded runs share (any number gives the same runs).
  int threads = 1;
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
  // Each linked design's build sheet (its family's, from its recorded run: the largest swing and
  // k22 it ran with), in the same order; none for a run that failed.
  std::vector<std::optional<families::BuildSheet>> linked_build_sheets;
  std::vector<std::string> alternatives;  // the request's
};

ReportRuns run_report_simulations(const Model& model, const std::optional<AbsorberDesign>& design,
                                  const ReportRunsRequest& what);

}  // namespace absorber
