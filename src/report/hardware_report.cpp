#include "report/hardware_report.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "model/families/family.hpp"

namespace absorber {

using nlohmann::json;

namespace {

std::string hardware_num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

json bare_json(const UncontrolledReference& b) {
  return {{"attenuation_time_s", b.attenuation_time_s},
          {"censored", b.censored},
          {"peak_endpoint_deflection_m", b.peak_endpoint_deflection_m},
          {"residual_deflection_m", b.residual_deflection_m}};
}

json run_json(const DesignEvaluation& e) {
  const Metrics& m = e.metrics;
  return {{"attenuation_time_s", m.attenuation.time_s},
          {"censored", m.attenuation.censored},
          {"peak_endpoint_deflection_m", m.peak_endpoint_deflection_m},
          {"residual_deflection_m", m.residual_deflection_m}};
}

std::string time_cell(double t, bool censored) { return hardware_num(t) + (censored ? " (censored)" : ""); }

}  // namespace

json bare_arm_json(const Model& model) { return bare_arm_json(model.scenario(), model.uncontrolled(), model.impact_speed_m_s()); }

json bare_arm_json(const Scenario& s, const UncontrolledReference& bare, double impact_speed_m_s) {
  const int modes = link_modes(s);
  json j = bare_json(bare);
  json z = json::array();
  for (int i = 0; i < modes; ++i) z.push_back(s.arm.damping_ratio(i));
  j["model"] = s.model;
  j["modes"] = modes;
  j["modal_damping_ratios"] = z;
  j["impact_speed_m_s"] = impact_speed_m_s;
  return j;
}

json benefit_json(const Benefit& b) {
  return {{"ratio_to_bare_arm", b.ratio_to_bare_arm},
          {"time_saved_s", b.time_saved_s},
          {"bound", b.bound},
          {"worse_than_bare_arm", b.worse_than_bare_arm},
          {"message", b.message}};
}

json modal_convergence_json(const ModalConvergence& c) {
  json runs = json::array();
  for (const ModalRun& r : c.runs) {
    json j = {{"modes", r.modes}, {"model", r.model}, {"ok", r.ok}, {"impact_speed_m_s", r.impact_speed_m_s}};
    if (r.ok) {
      j.update(run_json(r.design));
      j["bare_arm"] = bare_json(r.bare_arm);
    } else {
      j["failure"] = r.failure;
    }
    runs.push_back(j);
  }
  return {{"converged", c.converged},
          {"tolerance_relative", c.tolerance_relative},
          {"tolerance_s", c.tolerance_s},
          {"runs", runs},
          {"skipped_modes", c.skipped_modes},
          {"message", c.message}};
}

json damping_sensitivity_json(const std::vector<DampingRow>& rows) {
  json a = json::array();
  for (const DampingRow& r : rows) {
    json j = {{"link_damping_ratio", r.link_damping_ratio}, {"ok", r.ok}};
    if (r.ok) {
      j["design"] = run_json(r.design);
      j["bare_arm"] = bare_json(r.bare_arm);
      j["benefit"] = benefit_json(r.benefit);
    } else {
      j["failure"] = r.failure;
    }
    a.push_back(j);
  }
  return a;
}

std::string hardware_markdown(const Benefit& b, const ModalConvergence* modal, const std::vector<DampingRow>& damping) {
  std::ostringstream os;
  os << "## Does it hold for real hardware?\n\n";
  os << "**Against the bare arm** (the same scenario without absorber): " << b.message << " Ratio t_a / t_a(bare arm) = "
     << hardware_num(b.ratio_to_bare_arm) << " (" << b.bound << ").\n\n";
  if (modal) os << "**Beam modes**: " << modal->message << "\n\n";
  if (!damping.empty()) {
    os << "**Structural damping of the link** (every mode's damping ratio; the search ran at the scenario's own, "
          "the paper's idealisation is 0):\n\n";
    os << "| link damping ratio | t_a with the absorber [s] | t_a of the bare arm [s] | ratio | verdict |\n|---|---|---|---|---|\n";
    for (const DampingRow& r : damping) {
      os << "| " << hardware_num(100.0 * r.link_damping_ratio) << " % | ";
      if (!r.ok) {
        os << "failed: " << r.failure << " | | | |\n";
        continue;
      }
      os << time_cell(r.design.metrics.attenuation.time_s, r.design.metrics.attenuation.censored) << " | "
         << time_cell(r.bare_arm.attenuation_time_s, r.bare_arm.censored) << " | " << hardware_num(r.benefit.ratio_to_bare_arm) << " | "
         << (r.benefit.worse_than_bare_arm ? "**worse than the bare arm**" : "better") << " |\n";
    }
    os << "\n";
  }
  return os.str();
}

}  // namespace absorber

namespace absorber {

nlohmann::json build_sheet_json(const Model& model, const AbsorberDesign& d, const Metrics& m, double k22, const std::optional<double>& torque_limit) {
  // The family lists its parts and its mechanical demands (src/model/families/).
  return build_sheet_json(families::of(d).build_sheet(model, d, m.max_abs_beta_rad, k22, torque_limit));
}

nlohmann::json build_sheet_json(const families::BuildSheet& b) {
  json j = b.values;
  j["warnings"] = b.warnings;
  return j;
}

std::string build_sheet_markdown(const json& sheet) {
  std::ostringstream os;
  os << "## Build sheet\n\n| part | value |\n|---|---|\n";
  for (auto it = sheet.begin(); it != sheet.end(); ++it) {
    if (it.key() == "warnings") continue;
    os << "| " << it.key() << " | " << (it.value().is_number() ? hardware_num(it.value().get<double>()) : it.value().get<std::string>()) << " |\n";
  }
  os << "\n";
  for (const auto& w : sheet.at("warnings")) os << "**Mechanical demand**: " << w.get<std::string>() << ".\n\n";
  return os.str();
}

}  // namespace absorber
