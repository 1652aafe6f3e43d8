#pragma once
// The hardware checks in the report files (search/hardware_checks.hpp): the bare arm and the
// benefit over it, the modal convergence and the damping table, as JSON and as Markdown.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absorber/search/hardware_checks.hpp"
#include "model/families/family.hpp"

namespace absorber {

// The bare arm of the model's scenario, with the scenario's model, modes and damping ratios.
nlohmann::json bare_arm_json(const Model& model);
// The same for a scenario's bare arm computed elsewhere (absorber-compare's sweeps).
nlohmann::json bare_arm_json(const Scenario& s, const UncontrolledReference& bare, double impact_speed_m_s);
nlohmann::json benefit_json(const Benefit& b);
nlohmann::json modal_convergence_json(const ModalConvergence& c);
nlohmann::json damping_sensitivity_json(const std::vector<DampingRow>& rows);

// optimum.md's section "Does it hold for real hardware?" (benefit, modes, damping).
std::string hardware_markdown(const Benefit& benefit, const ModalConvergence* modal,
                              const std::vector<DampingRow>& damping);

}  // namespace absorber

namespace absorber {

// The parts to make for a design and what they must withstand (optimum.json /optimum/build_sheet,
// summary.json build_sheet): the rod's mass, length 2 rc3, spring k22, damper c2, mounting point,
// swept radius, peak spring torque and largest swing; a point absorber's mass, position, spring
// (k or k3), damper and largest travel. `warnings` names each value that is a mechanical demand:
// a swing over pi rad, a travel over 10 % of the link, a torque over the search's torque limit.
nlohmann::json build_sheet_json(const Model& model, const AbsorberDesign& design, const Metrics& m, double k22_N_m_per_rad,
                                const std::optional<double>& torque_limit_N_m = std::nullopt);
// A family's build sheet as that JSON (the form above's, for the designs a report page links to).
nlohmann::json build_sheet_json(const families::BuildSheet& sheet);
// The build sheet as optimum.md's section: one line per part, the warnings in bold.
std::string build_sheet_markdown(const nlohmann::json& sheet);

}  // namespace absorber
