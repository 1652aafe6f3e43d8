#pragma once
// What a run reports: summary.json, the human-readable summary, response.csv, coefficients.
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>

#include "absorber/dynamics/simulate.hpp"
#include "absorber/analysis/slow_flow.hpp"
#include "absorber/model/paper.hpp"

namespace absorber {

nlohmann::json coefficients_json(const Model& model, const Coefficients& c);
nlohmann::json metrics_json(const Metrics& m);

// summary.json: the keys listed in docs/outputs.md. `activation`: the design's activation estimate
// (activation_at_impact, analysis/slow_flow.hpp), given with a design; the writers compute nothing.
nlohmann::json summary_json(const Model& model, const std::optional<AbsorberDesign>& design,
                            const SimulationResult& result, const std::optional<ActivationEstimate>& activation);

// The slow-flow run (absorber-sim --model slowflow): summary.json's keys with the envelope's
// metrics, plus "slow_flow" (parameters, epsilon, the invariant, the equilibria of eqs 70-71).
nlohmann::json slow_flow_summary_json(const Model& model, const AbsorberDesign& design, const SlowFlowResult& sf);
std::string slow_flow_summary_text(const Model& model, const AbsorberDesign& design, const SlowFlowResult& sf);

// The activation estimate as summary.json reports it (activation_threshold_m, engages,
// first_exchange_time_s, and the details under "activation").
void add_activation_json(nlohmann::json& j, const ActivationEstimate& a);

// A short report for a person.
std::string summary_text(const Model& model, const std::optional<AbsorberDesign>& design,
                         const SimulationResult& result, const std::optional<ActivationEstimate>& activation);

void write_response_csv(std::ostream& out, const Response& r);
void write_modal_amplitudes_csv(std::ostream& out, const SlowFlowResult& r);

// What the scenario is: a sentence every report carries (calibrated or as printed).
std::string scenario_statement(const Model& model);

}  // namespace absorber
