#include "absorber/model/absorber_family.hpp"
#include "analysis/report_runs.hpp"

#include <cmath>
#include <cstdio>
#include <exception>

#include "absorber/analysis/calibration.hpp"
#include "dynamics/run_batch.hpp"

namespace absorber {

ReportRuns run_report_simulations(const Model& model, const std::optional<AbsorberDesign>& design,
                                  const ReportRunsRequest& what) {
  ReportRuns out;
  Workspace ws(model);
  SimulateOptions rec;
  rec.record = true;
  // The recorded runs are independent: one batch (the arm alone, the linked designs, the design's
  // response), each run's result what simulate() gives it alone.
  std::vector<detail::RunSpec> runs{{&model, std::nullopt, rec}};
  for (const auto& l : what.linked) runs.push_back({&model, l.second, rec});
  const bool response = design && what.design_response;
  if (response) runs.push_back({&model, design, rec});
  std::vector<SimulationResult> recorded = detail::simulate_runs(runs, what.threads);
  out.uncontrolled = std::move(recorded.front());
  out.impact_time_s = model.scenario().impact.time_s;
  for (std::size_t k = 0; k < what.linked.size(); ++k) {
    const auto& [id, d] = what.linked[k];
    out.linked.emplace_back(id, std::move(recorded[1 + k]));
    const SimulationResult& r = out.linked.back().second;
    if (r.ok) out.linked_build_sheets.push_back(families::of(d).build_sheet(model, d, r.metrics.max_abs_beta_rad, r.k22_N_m_per_rad, what.torque_limit_N_m));
    else out.linked_build_sheets.emplace_back();
  }
  out.alternatives = what.alternatives;
  if (!design) return out;
  out.has_design = true;
  if (response) out.design_response = std::move(recorded.back());
  if (!has_rod_kernel(*design)) return out;  // the slow flow and beta0 are the rod's
  SlowFlowOptions so;
  so.sample_interval_s = 0.01;
  so.sample_interpolant_degree = 5;
  for (bool undamped : {false, true}) {
    if (!undamped && !what.damped_modal) continue;
    so.undamped = undamped;
    (undamped ? out.modal_undamped : out.modal_damped) = run_slow_flow(model, design, so);
  }
  out.beta0_sweep = what.beta0_sweep;
  if (!what.beta0_sweep) return out;
  const double b0 = model.scenario().absorber.beta0_rad;
  for (double f : {0.1, 1.0, 10.0}) {
    // 10 beta0 can leave (-pi, pi), where beta0 means nothing: that point is left out and said so
    // (it used to end the run with exit 2, naming a beta0 the user never gave).
    char b0_text[32];
    std::snprintf(b0_text, sizeof b0_text, "%.4g", f * b0);
    if (std::abs(f * b0) >= 3.14159) {
      out.beta0_notes.push_back(std::string("beta0 = ") + b0_text + " rad (" + (f < 1 ? "0.1" : "10") +
                                " x the scenario's) is outside (-pi, pi): not simulated");
      continue;
    }
    Scenario s = model.scenario();
    s.absorber.beta0_rad = f * b0;
    s.impact.target_peak_m.reset();
    s.impact.speed_m_s = model.impact_speed_m_s();  // the same impact, not recalibrated
    try {
      const Model m = build_model(s);
      out.beta0_rows.emplace_back(f * b0, simulate(m, ws, design));
    } catch (const std::exception& e) {
      out.beta0_notes.push_back(std::string("beta0 = ") + b0_text + " rad: " + e.what());
    }
  }
  return out;
}

}  // namespace absorber
