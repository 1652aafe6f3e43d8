#pragma once
// Damping against amplitude: the effective damping ratio of the link's mode as a function of its
// amplitude, from the decay of the mode's energy envelope (a log decrement over sliding windows).
// A linear absorber (a TMD) gives a flat curve; a nonlinear one shows where it engages (the NES's
// energy threshold, the 2:1 rod's activation threshold) as a change of zeta_eff with amplitude.
//
// The measure. The link mode's energy E = (k11 q^2 + m11 q'^2) / 2 (q the link's modal coordinate,
// phi1) is averaged over each cycle of q, from one upward zero crossing to the next. For a linear
// damped mode q = a e^(-zeta w t) cos(w_d t), E = e^(-2 zeta w t) P(t) with P periodic in the
// cycle, so the ratio of two cycle means n cycles apart is exactly e^(2 delta n), delta the
// logarithmic decrement, whatever the phase, the weighting of q against q' or the sampling phase.
// Over a window of n cycles,
//   delta = ln(E_k / E_{k+n}) / (2 n),   zeta_eff = delta / sqrt(4 pi^2 + delta^2)
// (the exact inversion of delta = 2 pi zeta / sqrt(1 - zeta^2) of a linear mode; for small delta
// it is ln(E_k / E_{k+n}) / (4 pi n)). The window's amplitude is the geometric mean of its two
// cycles' (the centre of an exponential decay), as the tip amplitude the energy corresponds to,
// |u1(l2)| sqrt(2 E / k11). Windows slide by one cycle.
//
// Why the energy and not the tip's peaks: the energy of the mode is phase free (a cycle mean, not
// one sample at a peak), counts the velocity as well as the deflection, and is what an absorber
// takes; a nonlinear absorber moves the peaks of the deflection but not the energy's balance.
//
// The start: the cycles begin at the first upward zero crossing after start_time_s (the impact),
// and the first skip_cycles are left out (the impulse's transient). The end: at the first cycle
// whose amplitude is below floor_fraction of the largest so far (the noise floor: the joints'
// forced response, the integrator's tolerance), or at the run's end (the curve is then censored:
// what the run holds is reported). A mode that does not decay gives zeta_eff ~ 0; a window where
// the link's energy grows (an absorber giving energy back) gives zeta_eff < 0, reported as such.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absorber/dynamics/simulate.hpp"

namespace absorber {

struct EffectiveDampingOptions {
  int window_cycles = 3;         // n: cycles between a window's two cycle means
  int skip_cycles = 1;           // cycles after the start left out (the impulse's transient)
  double floor_fraction = 1e-3;  // the noise floor: amplitude below this fraction of the largest
  double start_time_s = 0.0;     // the first cycle starts at the first upward zero crossing after it
  bool IsValid(std::string* error) const;
};

struct DampingPoint {
  double time_s = 0.0;       // the window's centre
  double amplitude_m = 0.0;  // the tip amplitude of the link mode's energy at the centre
  double energy_J = 0.0;     // the link mode's energy at the centre
  double zeta_eff = 0.0;
};

struct EffectiveDampingCurve {
  std::vector<DampingPoint> points;  // in time order
  int cycles = 0;                    // whole cycles analysed (above the floor)
  int window_cycles = 0;             // n of the windows
  bool reached_floor = false;        // false: the run (or the link's zero crossings) ended first
  double floor_m = 0.0;              // the floor's amplitude
  std::string note;                  // why there are no points (empty when there are)
};

// The curve of a sampled link mode: q [m] and its rate, the mode's stiffness and mass (E), and
// the tip's mode-shape value (amplitude = |tip_per_q| sqrt(2 E / k)). Times increasing.
EffectiveDampingCurve effective_damping(const std::vector<double>& t_s, const std::vector<double>& q_m,
                                        const std::vector<double>& q_rate_m_s, double k_N_per_m, double m_kg,
                                        double tip_per_q, const EffectiveDampingOptions& options);
// A recorded run's (SimulateOptions::record): phi1 with the run's own k11, m11 and u1(l2).
EffectiveDampingCurve effective_damping(const SimulationResult& run, const EffectiveDampingOptions& options);

// The first window whose amplitude is at or below `fraction` of the curve's first window's
// (fraction 1: the first window); nullopt when the curve never gets there.
std::optional<DampingPoint> damping_at_fraction(const EffectiveDampingCurve& c, double fraction);

// The fractions of the first window's amplitude a summary states (50 %, 10 %, 1 %).
const std::vector<double>& damping_summary_fractions();

// The curve as comparison.json and summary.json report it: "windows", "cycles", "window_cycles",
// "reached_floor", "floor_m", "first" and "last" (a window's time_s, amplitude_m, energy_J,
// zeta_eff), "at_fraction_of_first" (per fraction its window or null), "zeta_eff_min",
// "zeta_eff_max"; "note" when there is no window; with_points: "points" (every window).
nlohmann::json to_json(const EffectiveDampingCurve& c, bool with_points);

}  // namespace absorber
