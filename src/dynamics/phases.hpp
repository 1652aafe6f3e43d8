#pragma once
// The intervals a run integrates between its discontinuities, one helper for every integration
// here (the full model and the slow flow): [0, t_imp) before the impact, the pulse when the impact
// is a force pulse of finite duration, and the rest to t_end. An integrator restarts at each.
#include <vector>

namespace absorber::detail {

struct RunPhase {
  double begin_s = 0.0, end_s = 0.0;  // may be empty (begin >= end): skipped, but its impact happens
  bool before_impact = false;         // the phase that ends at the impact
  bool starts_with_impact = false;    // the impact (velocity jump or pulse start) happens at begin_s
  bool pulse = false;                 // the pulse force acts throughout
};

// impact false: one phase [0, t_end). pulse_duration_s > 0: the pulse is a phase of its own;
// 0: the impact is impulsive.
inline std::vector<RunPhase> run_phases(bool impact, double impact_time_s, double pulse_duration_s, double t_end_s) {
  if (!impact) return {{0.0, t_end_s, false, false, false}};
  if (pulse_duration_s > 0.0)
    return {{0.0, impact_time_s, true, false, false},
            {impact_time_s, impact_time_s + pulse_duration_s, false, true, true},
            {impact_time_s + pulse_duration_s, t_end_s, false, false, false}};
  return {{0.0, impact_time_s, true, false, false}, {impact_time_s, t_end_s, false, true, false}};
}

}  // namespace absorber::detail
