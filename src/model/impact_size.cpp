// The impact's size as a designer gives it (an impulse, a force pulse, a tip deflection), resolved
// to the impulse M0 v0 that eq (18) applies: here, once, when the scenario is read.
#include <cmath>
#include <limits>

#include "absorber/core/error.hpp"
#include "absorber/model/model.hpp"
#include "absorber/model/scenario.hpp"
#include "core/json_reader.hpp"

namespace absorber {

using detail::show;

const std::vector<std::string>& impact_kind_keys() {
  static const std::vector<std::string> keys{"speed_m_s", "target_peak_m", "impulse_N_s", "peak_force_N",
                                             "initial_tip_deflection_m"};
  return keys;
}

void resolve_impact(Scenario& s, const std::string& prefix) {
  ImpactSettings& im = s.impact;
  const int given = im.target_peak_m.has_value() + im.impulse_N_s.has_value() + im.peak_force_N.has_value() +
                    im.initial_tip_deflection_m.has_value();
  if (given > 1)
    throw InputError(prefix + "/impact", "given", "give one impact size, not two (target_peak_m, impulse_N_s, peak_force_N, "
                                                  "initial_tip_deflection_m)");
  auto check = [&](const std::optional<double>& v, const char* key) {
    if (v && !(std::isfinite(*v) && *v >= 0.0)) throw InputError(prefix + "/impact/" + key, show(*v), "must be >= 0");
  };
  check(im.impulse_N_s, "impulse_N_s");
  check(im.peak_force_N, "peak_force_N");
  check(im.initial_tip_deflection_m, "initial_tip_deflection_m");
  double impulse = 0.0;
  if (im.impulse_N_s) {
    impulse = *im.impulse_N_s;
  } else if (im.peak_force_N) {
    impulse = half_sine_impulse_N_s(*im.peak_force_N, im.pulse_duration_s);
  } else if (im.initial_tip_deflection_m) {
    impulse = *im.initial_tip_deflection_m * impulse_per_tip_deflection_N_s_per_m(Model::uncalibrated(s));
    if (!std::isfinite(impulse))
      throw InputError(prefix + "/impact/direction", show(nlohmann::json{im.direction_x2, im.direction_y2}),
                       "an initial tip deflection needs an impact across the link (a y2 component)");
  } else {
    return;  // speed_m_s as given, or calibrated from target_peak_m
  }
  im.speed_m_s = impulse / im.mass_kg;
}

double half_sine_impulse_N_s(double peak_force_N, double duration_s) { return 2.0 * peak_force_N * duration_s / 3.14159265358979323846; }

double impulse_per_tip_deflection_N_s_per_m(const Model& model) {
  // The bare arm's first mode at rest: an impulse I across the link at xp gives phi1_dot = I u(xp) / m11
  // (eq 18, joints held), hence a tip amplitude u(l2) phi1_dot / omega; this is I over that amplitude.
  const Scenario& s = model.scenario();
  const double m11 = model.integrals().B2_kg + s.arm.tip_mass_kg * model.integrals().u1_tip * model.integrals().u1_tip;
  const double omega = std::sqrt(model.integrals().k11_N_per_m / m11);
  const double across = s.impact.direction_y2 * model.mode().u(model.impact_position_m());
  return across == 0.0 ? std::numeric_limits<double>::infinity() : m11 * omega / (std::abs(across) * model.integrals().u1_tip);
}

}  // namespace absorber
