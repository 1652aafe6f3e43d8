#pragma once
// The modal-convergence check in two parts: its models (the scenario calibrated with each added
// mode count) do not depend on the design, so a run can build them while it searches and hand
// them in when the optimum is known.
#include <vector>

#include "absorber/search/hardware_checks.hpp"
#include "analysis/model_batch.hpp"

namespace absorber {

// The scenarios modal_convergence() calibrates: the added mode counts up to kMaxModesAccepted, in order.
std::vector<Scenario> modal_check_scenarios(const Model& model, int extra_modes);

// modal_convergence() with those models built already (build_models(modal_check_scenarios(...))).
ModalConvergence modal_convergence(const Model& model, const AbsorberDesign& design, int extra_modes, int threads, ObjectiveKind kind,
                                   const std::vector<detail::ModelOutcome>& built);

}  // namespace absorber
