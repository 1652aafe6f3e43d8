#pragma once
// The hardware checks in the report files (search/hardware_checks.hpp): the bare arm and the
// benefit over it, the modal convergence and the damping table, as JSON and as Markdown.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absorber/search/hardware_checks.hpp"

namespace absorber {

// The bare arm of the model's scenario, with the scenario's model, modes and damping ratios.
nlohmann::json bare_arm_json(const Model& model);
nlohmann::json benefit_json(const Benefit& b);
nlohmann::json modal_convergence_json(const ModalConvergence& c);
nlohmann::json damping_sensitivity_json(const std::vector<DampingRow>& rows);

// optimum.md's section "Does it hold for real hardware?" (benefit, modes, damping).
std::string hardware_markdown(const Benefit& benefit, const ModalConvergence* modal,
                              const std::vector<DampingRow>& damping);

}  // namespace absorber
