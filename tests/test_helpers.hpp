#pragma once
// Small scenario builders shared by the tests (short horizons keep the suite fast).
#include "absorber/model/model.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/model/scenario.hpp"
#include "absorber/core/error.hpp"
#include "absorber/search/optimize.hpp"

namespace absorber::test_support {

// No joint motion, no damping anywhere, impact at t = 0.5 s, horizon t_end.
inline Scenario quiet_scenario(double t_end = 3.0) {
  Scenario s;
  s.motion = MotionKind::None;
  s.impact.time_s = 0.5;
  s.simulation.t_end_s = t_end;
  s.metrics.residual_window_s = 0.5;
  s.absorber.design.c2_N_m_s_per_rad = 0.0;
  return s;
}

// One run of the scenario's design with the response recorded.
inline SimulationResult recorded_run(const Model& m) {
  Workspace ws(m);
  SimulateOptions o;
  o.record = true;
  return simulate(m, ws, m.default_design(), o);
}

// Where parse_bounds() reports a bounds file's error (its JSON pointer), or "no error".
inline std::string bounds_error_at(const nlohmann::json& j) {
  try {
    parse_bounds(j);
  } catch (const InputError& e) {
    return e.where();
  }
  return "no error";
}

}  // namespace absorber::test_support
