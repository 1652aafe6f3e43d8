#include "absorber/model/absorber_family.hpp"
#include "analysis/report_runs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "absorber/analysis/calibration.hpp"
#include "absorber/search/convergence.hpp"
#include "report/hardware_report.hpp"

namespace absorber {

namespace {

void link(const OptimizeSummary& s, std::size_t e, ReportRunsRequest* what) {
  if (e >= s.evaluations.size()) return;
  const std::string id = "e" + std::to_string(e);
  for (const auto& l : what->linked)
    if (l.first == id) return;
  what->linked.emplace_back(id, s.evaluations[e].design);
}

}  // namespace

void link_comparison_designs(const OptimizeSummary& s, ReportRunsRequest* what) {
  what->torque_limit_N_m = s.options.constraints.max_spring_torque_N_m;
  if (s.multi) return;
  const Box box = s.options.bounds.box();
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < s.evaluations.size(); ++i)
    if (s.evaluations[i].status == EvaluationStatus::Exact && s.evaluations[i].feasible) order.push_back(i);
  // Stable: equal objectives keep the evaluations' order (deterministic).
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.evaluations[a].objective < s.evaluations[b].objective; });
  std::vector<std::vector<double>> kept{design_vector(s.optimum.design)};
  for (std::size_t i : order) {
    if (what->alternatives.size() >= kAlternatives) break;
    const std::vector<double> x = design_vector(s.evaluations[i].design);
    bool apart = true;
    for (const auto& k : kept) apart = apart && normalised_distance(x, k, box.lower, box.upper) >= kFlatSpread;
    if (!apart) continue;
    kept.push_back(x);
    what->alternatives.push_back("e" + std::to_string(i));
    link(s, i, what);
  }
  // The best so far of each iteration, the distinct ones, then thinned evenly.
  std::vector<std::size_t> best;
  for (const PsoIteration& h : s.pso.history)
    for (std::size_t i = 0; i < s.evaluations.size(); ++i)
      if (s.evaluations[i].objective == h.best) {
        if (best.empty() || best.back() != i) best.push_back(i);
        break;
      }
  const std::size_t n = best.size(), keep = std::min(n, kHistoryLinks);
  for (std::size_t k = 0; k < keep; ++k) link(s, best[keep < 2 ? n - 1 : k * (n - 1) / (keep - 1)], what);
}

ReportRuns run_report_simulations(const Model& model, const std::optional<AbsorberDesign>& design,
                                  const ReportRunsRequest& what) {
  ReportRuns out;
  Workspace ws(model);
  SimulateOptions rec;
  rec.record = true;
  out.uncontrolled = simulate(model, ws, std::nullopt, rec);
  out.impact_time_s = model.scenario().impact.time_s;
  for (const auto& [id, d] : what.linked) {
    out.linked.emplace_back(id, simulate(model, ws, d, rec));
    const SimulationResult& r = out.linked.back().second;
    out.linked_build_sheets.push_back(r.ok ? build_sheet_json(model, d, r.metrics, r.k22_N_m_per_rad, what.torque_limit_N_m) : nlohmann::json());
  }
  out.alternatives = what.alternatives;
  if (!design) return out;
  out.has_design = true;
  if (what.design_response) out.design_response = simulate(model, ws, design, rec);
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
    // (issue 12: it used to end the run with exit 2, naming a beta0 the user never gave).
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
