#pragma once
// The model every algorithm wants: build_model() validates the scenario, builds the model's data
// and adds what needs simulations of the arm without absorber: the impact speed that gives the
// scenario's target peak (when it asks for one) and the uncontrolled reference (the peak and
// t_a that reduction times and relative thresholds refer to).
#include "absorber/model/model.hpp"
#include "absorber/model/scenario.hpp"

namespace absorber {

// Throws InputError (invalid scenario) or SimulationError (the uncontrolled run failed, or the
// calibration did not reach its target within 0.1 %).
Model build_model(const Scenario& scenario);

}  // namespace absorber
