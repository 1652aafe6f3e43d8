#include "absorber/model/scenario.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <fstream>
#include <algorithm>
#include <functional>
#include <set>
#include <sstream>

#include "absorber/core/error.hpp"
#include "absorber/model/absorber_family.hpp"
#include "absorber/model/model.hpp"
#include "core/json_reader.hpp"

namespace absorber {

using nlohmann::json;

std::string to_string(ImpactMode mode) {
  switch (mode) {
    case ImpactMode::JointsLocked: return "joints-locked";
    case ImpactMode::Full: return "full";
    case ImpactMode::Pulse: return "pulse";
  }
  return "?";
}

const std::vector<std::string>& integrator_names() {
  static const std::vector<std::string> names{"cvode-adams",        "erkstep-fehlberg-7-8", "fehlberg-7-8",
                                              "prince-dormand-8-7", "verner-8-7",           "verner-9-8",
                                              "ensemble-verner98"};
  return names;
}

std::string to_string(IntegratorKind kind) { return integrator_names().at(static_cast<std::size_t>(kind)); }

const std::vector<std::string>& absorber_family_names() {
  static const std::vector<std::string> names{"rod-2to1", "tmd", "nes"};
  return names;
}

std::string to_string(AbsorberFamily family) { return absorber_family_names().at(static_cast<std::size_t>(family)); }

namespace {

using detail::ObjectReader;
using detail::show;

auto positive = [](double x) { return x > 0.0; };
auto non_negative = [](double x) { return x >= 0.0; };
const std::string kPositive = "must be > 0";
const std::string kNonNegative = "must be >= 0";

void one_of_two(const ObjectReader& r, const std::string& a, const std::string& b) {
  if (r.has(a) && r.has(b)) throw InputError(r.at(b), "given", "give either " + a + " or " + b + ", not both");
}

void read_arm(ObjectReader& r, ArmParameters& a) {
  r.number("l1_m", a.l1_m, positive, kPositive);
  r.number("s1_m", a.s1_m, positive, kPositive);
  r.number("rho1_kg_m3", a.rho1_kg_m3, positive, kPositive);
  r.number("l2_m", a.l2_m, positive, kPositive);
  r.number("h2_m", a.h2_m, positive, kPositive);
  r.number("b2_m", a.b2_m, positive, kPositive);
  r.number("E2_Pa", a.E2_Pa, positive, kPositive);
  r.number("rho2_kg_m3", a.rho2_kg_m3, positive, kPositive);
  r.number("tip_mass_kg", a.tip_mass_kg, non_negative, kNonNegative);
  auto damping_ok = [](double x) { return x >= 0.0 && x < 1.0; };
  r.number("link_damping_ratio", a.link_damping_ratio, damping_ok, "must be in [0, 1)");
  if (const json* v = r.get("modal_damping_ratios")) {
    const std::string at = r.at("modal_damping_ratios");
    if (!v->is_array()) throw InputError(at, show(*v), "must be an array of damping ratios, one per mode");
    if (v->size() > static_cast<std::size_t>(kMaxModalDampingRatios))
      throw InputError(at, show(*v), "at most " + std::to_string(kMaxModalDampingRatios) + " ratios");
    a.modal_damping_ratios.clear();
    for (std::size_t i = 0; i < v->size(); ++i) {
      const json& x = (*v)[i];
      const std::string ai = at + "/" + std::to_string(i);
      if (!x.is_number()) throw InputError(ai, show(x), "must be a number");
      const double z = x.get<double>();
      if (!std::isfinite(z) || !damping_ok(z)) throw InputError(ai, show(z), "must be in [0, 1)");
      a.modal_damping_ratios.push_back(z);
    }
  }
  r.finish();
}

// Both keys of a pair or neither.
void both_or_neither(const ObjectReader& r, const std::string& a, const std::string& b) {
  if (r.has(a) != r.has(b)) {
    const std::string& given = r.has(a) ? a : b;
    const std::string& missing = r.has(a) ? b : a;
    throw InputError(r.at(given), "given", "needs " + missing + " too (give both or neither)");
  }
}

// A point absorber's keys (family tmd or nes); the rod's keys are unknown here.
void read_point_absorber(ObjectReader& r, AbsorberSettings& a) {
  PointAbsorberDesign& p = a.design.point;
  r.number("m_kg", p.m_kg, positive, kPositive);
  r.number("r_m", p.r_m, positive, kPositive);  // upper bound l2 checked in validate()
  if (a.design.family == AbsorberFamily::Tmd) {
    both_or_neither(r, "frequency_ratio", "damping_ratio");
    both_or_neither(r, "k_N_per_m", "c_N_s_per_m");
    one_of_two(r, "frequency_ratio", "k_N_per_m");
    if (r.has("frequency_ratio")) p.k_N_per_m.reset(), p.c_N_s_per_m.reset();
    if (r.has("k_N_per_m")) p.frequency_ratio.reset(), p.damping_ratio.reset();
    r.number("frequency_ratio", p.frequency_ratio, positive, kPositive);
    r.number("damping_ratio", p.damping_ratio, non_negative, kNonNegative);
    r.number("k_N_per_m", p.k_N_per_m, positive, kPositive);
    r.number("c_N_s_per_m", p.c_N_s_per_m, non_negative, kNonNegative);
  } else {
    r.number("k3_N_per_m3", p.k3_N_per_m3, positive, kPositive);
    r.number("c_N_s_per_m", p.c_N_s_per_m, non_negative, kNonNegative);
  }
}

void read_absorber(ObjectReader& r, AbsorberSettings& a) {
  r.boolean("enabled", a.enabled);
  if (const int f = r.choice("family", absorber_family_names()); f >= 0) a.design.family = static_cast<AbsorberFamily>(f);
  if (!a.design.is_rod()) {
    read_point_absorber(r, a);
    r.finish();
    return;
  }
  r.number("m3_kg", a.design.m3_kg, positive, kPositive);
  r.number("c2_N_m_s_per_rad", a.design.c2_N_m_s_per_rad, non_negative, kNonNegative);
  r.number("rc3_m", a.design.rc3_m, positive, kPositive);
  r.number("r_m", a.design.r_m, positive, kPositive);  // upper bound l2 checked in validate()
  r.number("beta0_rad", a.beta0_rad, [](double x) { return std::abs(x) < 3.14159; }, "must be in (-pi, pi)");
  if (const json* t = r.get("tuning")) {
    ObjectReader tr(*t, r.at("tuning"));
    one_of_two(tr, "frequency_ratio", "k22_N_m_per_rad");
    if (tr.has("k22_N_m_per_rad")) a.tuning = TuningKind::ExplicitStiffness;
    if (tr.has("frequency_ratio")) a.tuning = TuningKind::FrequencyRatio;
    tr.number("frequency_ratio", a.frequency_ratio, positive, kPositive);
    tr.number("k22_N_m_per_rad", a.k22_N_m_per_rad, positive, kPositive);
    tr.finish();
  }
  r.finish();
}

// The impact's size: one kind per object; a kind given replaces the one it overlays.
void read_impact_kind(ObjectReader& r, ImpactSettings& im) {
  const std::vector<std::string>& kinds = impact_kind_keys();
  std::string first;
  for (const std::string& k : kinds) {
    if (!r.has(k)) continue;
    if (first.empty()) {
      first = k;
      continue;
    }
    const json* v = r.get(k);
    throw InputError(r.at(k), v ? show(*v) : "given",
                     "give one impact size, not two (" + first + " is given too; one of speed_m_s, target_peak_m, "
                     "impulse_N_s, peak_force_N, initial_tip_deflection_m)");
  }
  if (!first.empty()) {
    im.target_peak_m.reset();
    im.impulse_N_s.reset();
    im.peak_force_N.reset();
    im.initial_tip_deflection_m.reset();
  }
  r.number("speed_m_s", im.speed_m_s, non_negative, kNonNegative);
  r.number("target_peak_m", im.target_peak_m, positive, kPositive);
  r.number("impulse_N_s", im.impulse_N_s, non_negative, kNonNegative);
  r.number("peak_force_N", im.peak_force_N, non_negative, kNonNegative);
  r.number("initial_tip_deflection_m", im.initial_tip_deflection_m, non_negative, kNonNegative);
}

void read_impact(ObjectReader& r, ImpactSettings& im) {
  r.boolean("enabled", im.enabled);
  // No impact: nothing to calibrate (the default's calibration goes; one given here is refused).
  if (r.has("enabled") && !im.enabled && !r.has("target_peak_m")) im.target_peak_m.reset();
  r.number("time_s", im.time_s, non_negative, kNonNegative);
  r.number("mass_kg", im.mass_kg, positive, kPositive);
  read_impact_kind(r, im);
  r.number("position_m", im.position_m, positive, kPositive);
  if (const json* d = r.get("direction")) {
    if (!d->is_array() || d->size() != 2 || !(*d)[0].is_number() || !(*d)[1].is_number())
      throw InputError(r.at("direction"), show(*d), "must be [x2, y2], two numbers");
    const double x = (*d)[0].get<double>(), y = (*d)[1].get<double>();
    const double n = std::hypot(x, y);
    if (!std::isfinite(n) || n == 0.0) throw InputError(r.at("direction"), show(*d), "must be a non-zero finite vector");
    // Normalised: only the direction is meant, the size is M0 v0. A vector already of unit length
    // (within rounding) is kept as given, so that a scenario read back from to_json is the same
    // to the bit (found by fuzzing: renormalising (0.7071.., 0.7071..) moves its last bit).
    const bool unit = std::abs(n - 1.0) <= 4.0 * std::numeric_limits<double>::epsilon();
    im.direction_x2 = unit ? x : x / n;
    im.direction_y2 = unit ? y : y / n;
  }
  const int mode = r.choice("mode", {"joints-locked", "full", "pulse"});
  if (mode >= 0) im.mode = static_cast<ImpactMode>(mode);
  r.number("pulse_duration_s", im.pulse_duration_s, positive, kPositive);
  r.finish();
}

void read_simulation(ObjectReader& r, SimulationSettings& s) {
  r.number("t_end_s", s.t_end_s, [](double x) { return x > 0.0 && x <= kMaxHorizonS; },
           "must be in (0, " + show(kMaxHorizonS) + "] s (100 times the paper's horizon; the cost grows with it)");
  r.number("rtol", s.rtol, [](double x) { return x >= 1e-13 && x <= 1e-3; }, "must be in [1e-13, 1e-3]");
  // "arkode-erk", the name before issue 11, is still read: it was ERKStep with Fehlberg 7(8).
  std::vector<std::string> names = integrator_names();
  names.push_back("arkode-erk");
  const int k = r.choice("integrator", names);
  if (k >= 0)
    s.integrator = k == static_cast<int>(names.size()) - 1 ? IntegratorKind::ErkStepFehlberg78 : static_cast<IntegratorKind>(k);
  r.integer("samples_per_period", s.samples_per_period, 8, 1000);
  r.finish();
}

void read_metrics(ObjectReader& r, MetricSettings& m) {
  one_of_two(r, "threshold_m", "threshold_relative");
  if (r.has("threshold_m")) m.threshold_relative.reset();
  r.number("threshold_m", m.threshold_m, positive, kPositive);
  r.number("threshold_relative", m.threshold_relative, [](double x) { return x > 0.0 && x <= 1.0; },
           "must be in (0, 1]");
  r.number("residual_window_s", m.residual_window_s, positive, kPositive);
  r.finish();
}

}  // namespace

Scenario parse_scenario(const json& j, const std::string& prefix) {
  Scenario s = default_scenario();
  ObjectReader r(j, prefix);
  r.text("description", s.description);
  const int model = r.choice("model", {"paper", "exact"});
  if (model >= 0) s.model = model == 0 ? "paper" : "exact";
  r.integer("modes", s.modes, 1, kMaxModesAccepted, kModesLimitWhy);
  if (const json* v = r.get("arm")) {
    ObjectReader sub(*v, r.at("arm"));
    read_arm(sub, s.arm);
  }
  const int shape = r.choice("mode_shape", {"tip-mass", "cantilever"});
  if (shape >= 0) s.mode_shape = shape == 0 ? ModeShapeKind::TipMass : ModeShapeKind::Cantilever;
  if (const json* v = r.get("absorber")) {
    ObjectReader sub(*v, r.at("absorber"));
    read_absorber(sub, s.absorber);
  }
  if (const json* v = r.get("impact")) {
    ObjectReader sub(*v, r.at("impact"));
    read_impact(sub, s.impact);
  }
  const int motion = r.choice("motion", {"sec8", "none", "free"});
  if (motion >= 0) s.motion = static_cast<MotionKind>(motion);
  if (const json* tq = r.get("joint_torques_N_m")) {
    if (!tq->is_array() || tq->size() != 2 || !(*tq)[0].is_number() || !(*tq)[1].is_number())
      throw InputError(r.at("joint_torques_N_m"), show(*tq), "must be [tau1, tau2], two numbers");
    s.joint_torques_N_m[0] = (*tq)[0].get<double>();
    s.joint_torques_N_m[1] = (*tq)[1].get<double>();
  }
  if (const json* v = r.get("simulation")) {
    ObjectReader sub(*v, r.at("simulation"));
    read_simulation(sub, s.simulation);
  }
  if (const json* v = r.get("metrics")) {
    ObjectReader sub(*v, r.at("metrics"));
    read_metrics(sub, s.metrics);
  }
  r.finish();
  validate(s, prefix);
  resolve_impact(s, prefix);
  return s;
}

namespace {

// A point absorber's rules: the ranges of its values, and what this version can simulate it in.
void validate_point_absorber(const Scenario& s, const std::string& prefix) {
  const PointAbsorberDesign& p = s.absorber.design.point;
  const std::string at = prefix + "/absorber/";
  if (!(p.m_kg > 0.0) || !std::isfinite(p.m_kg)) throw InputError(at + "m_kg", show(p.m_kg), kPositive);
  if (p.r_m && !(*p.r_m > 0.0 && *p.r_m <= s.arm.l2_m))
    throw InputError(at + "r_m", show(*p.r_m), "must be in (0, l2_m] = (0, " + show(s.arm.l2_m) + "]");
  auto finite_at_least = [&](const std::optional<double>& v, const char* key, double lo, bool strict) {
    if (v && (!std::isfinite(*v) || (strict ? !(*v > lo) : !(*v >= lo))))
      throw InputError(at + key, show(*v), strict ? kPositive : kNonNegative);
  };
  finite_at_least(p.frequency_ratio, "frequency_ratio", 0.0, true);
  finite_at_least(p.damping_ratio, "damping_ratio", 0.0, false);
  finite_at_least(p.k_N_per_m, "k_N_per_m", 0.0, true);
  finite_at_least(p.c_N_s_per_m, "c_N_s_per_m", 0.0, false);
  if (s.absorber.design.family == AbsorberFamily::Nes && (!(p.k3_N_per_m3 > 0.0) || !std::isfinite(p.k3_N_per_m3)))
    throw InputError(at + "k3_N_per_m3", show(p.k3_N_per_m3), kPositive);
  const std::string fam = "\"" + to_string(s.absorber.design.family) + "\"";
  if (s.model != "exact" && s.impact.enabled && s.impact.mode == ImpactMode::Full)
    throw InputError(prefix + "/impact/mode", "\"full\"",
                     "the " + fam + " family in the modal model takes \"joints-locked\" or \"pulse\" impacts (the joint rows "
                     "of eq 18 are the rod's); the exact model (\"model\": \"exact\") takes \"full\" too");
}

}  // namespace

void validate(const Scenario& s, const std::string& prefix) {
  const auto& a = s.absorber.design;
  if (s.absorber.enabled && a.is_rod()) {
    if (!(a.m3_kg > 0.0) || !std::isfinite(a.m3_kg)) throw InputError(prefix + "/absorber/m3_kg", show(a.m3_kg), kPositive);
    if (!(a.rc3_m > 0.0) || !std::isfinite(a.rc3_m)) throw InputError(prefix + "/absorber/rc3_m", show(a.rc3_m), kPositive);
    if (!(a.c2_N_m_s_per_rad >= 0.0) || !std::isfinite(a.c2_N_m_s_per_rad))
      throw InputError(prefix + "/absorber/c2_N_m_s_per_rad", show(a.c2_N_m_s_per_rad), kNonNegative);
    if (!(a.r_m > 0.0 && a.r_m < s.arm.l2_m))
      throw InputError(prefix + "/absorber/r_m", show(a.r_m), "must be in (0, l2_m) = (0, " + show(s.arm.l2_m) + ")");
    if (!std::isfinite(s.absorber.beta0_rad) || std::abs(s.absorber.beta0_rad) >= 3.14159)
      throw InputError(prefix + "/absorber/beta0_rad", show(s.absorber.beta0_rad), "must be in (-pi, pi)");
  }
  if (s.absorber.enabled && !s.absorber.design.is_rod()) validate_point_absorber(s, prefix);
  if (s.motion == MotionKind::Free && s.model != "exact")
    throw InputError(prefix + "/motion", "\"free\"", "free joints need \"model\": \"exact\" (eqs 25-26 have no joint rows)");
  const auto& im = s.impact;
  if (s.motion == MotionKind::Free && im.enabled && im.mode == ImpactMode::JointsLocked)
    throw InputError(prefix + "/impact/mode", "\"joints-locked\"", "with free joints the impact is \"full\" or \"pulse\"");
  if (im.position_m && !(*im.position_m > 0.0 && *im.position_m <= s.arm.l2_m))
    throw InputError(prefix + "/impact/position_m", show(*im.position_m),
                     "must be in (0, l2_m] = (0, " + show(s.arm.l2_m) + "]");
  if (im.enabled && !(im.time_s < s.simulation.t_end_s))
    throw InputError(prefix + "/impact/time_s", show(im.time_s),
                     "must be before the end of the horizon, t_end_s = " + show(s.simulation.t_end_s));
  if (im.enabled && im.mode == ImpactMode::Pulse && !(im.time_s + im.pulse_duration_s < s.simulation.t_end_s))
    throw InputError(prefix + "/impact/pulse_duration_s", show(im.pulse_duration_s),
                     "the pulse must end before t_end_s = " + show(s.simulation.t_end_s));
  if (im.target_peak_m && !im.enabled)
    throw InputError(prefix + "/impact/target_peak_m", show(*im.target_peak_m), "calibration needs an enabled impact");
  if (!(s.metrics.residual_window_s <= s.simulation.t_end_s))
    throw InputError(prefix + "/metrics/residual_window_s", show(s.metrics.residual_window_s),
                     "must be <= t_end_s = " + show(s.simulation.t_end_s));
}

json to_json(const Scenario& s) {
  json j;
  if (!s.description.empty()) j["description"] = s.description;
  j["model"] = s.model;
  j["modes"] = s.modes;
  const auto& a = s.arm;
  j["arm"] = {{"l1_m", a.l1_m},       {"s1_m", a.s1_m},         {"rho1_kg_m3", a.rho1_kg_m3},
              {"l2_m", a.l2_m},       {"h2_m", a.h2_m},         {"b2_m", a.b2_m},
              {"E2_Pa", a.E2_Pa},     {"rho2_kg_m3", a.rho2_kg_m3}, {"tip_mass_kg", a.tip_mass_kg},
              {"link_damping_ratio", a.link_damping_ratio}};
  if (!a.modal_damping_ratios.empty()) j["arm"]["modal_damping_ratios"] = a.modal_damping_ratios;
  j["mode_shape"] = to_string(s.mode_shape);
  const auto& ab = s.absorber;
  if (ab.design.is_rod()) {
    j["absorber"] = {{"enabled", ab.enabled},
                     {"family", to_string(ab.design.family)},
                     {"m3_kg", ab.design.m3_kg},
                     {"c2_N_m_s_per_rad", ab.design.c2_N_m_s_per_rad},
                     {"rc3_m", ab.design.rc3_m},
                     {"r_m", ab.design.r_m},
                     {"beta0_rad", ab.beta0_rad}};
    if (ab.tuning == TuningKind::FrequencyRatio)
      j["absorber"]["tuning"] = {{"frequency_ratio", ab.frequency_ratio}};
    else
      j["absorber"]["tuning"] = {{"k22_N_m_per_rad", ab.k22_N_m_per_rad}};
  } else {
    const PointAbsorberDesign& p = ab.design.point;
    json& a = j["absorber"];
    a = {{"enabled", ab.enabled}, {"family", to_string(ab.design.family)}, {"m_kg", p.m_kg}};
    if (p.r_m) a["r_m"] = *p.r_m;
    if (ab.design.family == AbsorberFamily::Tmd) {
      if (p.frequency_ratio) a["frequency_ratio"] = *p.frequency_ratio;
      if (p.damping_ratio) a["damping_ratio"] = *p.damping_ratio;
      if (p.k_N_per_m) a["k_N_per_m"] = *p.k_N_per_m;
      if (p.c_N_s_per_m) a["c_N_s_per_m"] = *p.c_N_s_per_m;
    } else {
      a["k3_N_per_m3"] = p.k3_N_per_m3;
      if (p.c_N_s_per_m) a["c_N_s_per_m"] = *p.c_N_s_per_m;
    }
  }
  const auto& im = s.impact;
  j["impact"] = {{"enabled", im.enabled}, {"time_s", im.time_s}, {"mass_kg", im.mass_kg}};
  if (im.target_peak_m)
    j["impact"]["target_peak_m"] = *im.target_peak_m;
  else if (im.impulse_N_s)
    j["impact"]["impulse_N_s"] = *im.impulse_N_s;
  else if (im.peak_force_N)
    j["impact"]["peak_force_N"] = *im.peak_force_N;
  else if (im.initial_tip_deflection_m)
    j["impact"]["initial_tip_deflection_m"] = *im.initial_tip_deflection_m;
  else
    j["impact"]["speed_m_s"] = im.speed_m_s;
  if (im.position_m) j["impact"]["position_m"] = *im.position_m;
  j["impact"]["direction"] = {im.direction_x2, im.direction_y2};
  j["impact"]["mode"] = to_string(im.mode);
  j["impact"]["pulse_duration_s"] = im.pulse_duration_s;
  j["motion"] = s.motion == MotionKind::Sec8 ? "sec8" : s.motion == MotionKind::None ? "none" : "free";
  j["joint_torques_N_m"] = {s.joint_torques_N_m[0], s.joint_torques_N_m[1]};
  j["simulation"] = {{"t_end_s", s.simulation.t_end_s},
                     {"rtol", s.simulation.rtol},
                     {"integrator", to_string(s.simulation.integrator)},
                     {"samples_per_period", s.simulation.samples_per_period}};
  j["metrics"] = {{"residual_window_s", s.metrics.residual_window_s}};
  if (s.metrics.threshold_relative)
    j["metrics"]["threshold_relative"] = *s.metrics.threshold_relative;
  else
    j["metrics"]["threshold_m"] = s.metrics.threshold_m;
  return j;
}

Scenario default_scenario() {
  Scenario s;
  s.description = "Table 1 + Sec 8 motion, impact calibrated to an uncontrolled peak of 0.0881 m, exact model (1 mode), "
                  "Sec 8 absorber, 2:1 tuning";
  s.model = "exact";
  s.impact.target_peak_m = kDefaultTargetPeak_m;
  return s;
}

Scenario paper_scenario() {
  Scenario s;
  s.description = "Table 1 + Sec 8 motion + printed impact (0.05 kg at 0.3 m/s) + Sec 8 absorber, 2:1 tuning, eqs (25)-(26)";
  return s;
}

const json& default_scenario_json() {
  static const json j = to_json(default_scenario());
  return j;
}

json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open file");
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  } catch (const json::out_of_range& e) {  // a number beyond double, e.g. 1e400
    throw InputError(path + ": a number is out of range (" + std::string(e.what()) + ")");
  }
}

namespace {

// `--set arm.tip_mass_kg=0.5`: any scenario key by its dotted path. The value is read as JSON
// (a number, true, "exact", [0.002, 0.01]) or else as a string; the scenario is then read again
// from its JSON, so every rule of the file applies, and an error names the flag.
void apply_dotted_override(Scenario& s, const std::string& name, const std::string& value) {
  json j = to_json(s);
  json::json_pointer ptr;
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t dot = name.find('.', start);
    const std::string part = name.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw InputError("--set " + name, value, "a dotted name needs a key between its dots");
    ptr /= part;
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (j.contains(ptr.parent_pointer()) && !j.at(ptr.parent_pointer()).is_object())
    throw InputError("--set " + name, value, ptr.parent_pointer().to_string() + " is not an object in the scenario");
  json v = json::parse(value, nullptr, false);
  if (v.is_discarded()) v = value;
  // An impact size replaces the scenario's (speed, calibration, impulse, ...), as in a file.
  const std::vector<std::string>& kinds = impact_kind_keys();
  if (ptr.parent_pointer().to_string() == "/impact" && std::find(kinds.begin(), kinds.end(), ptr.back()) != kinds.end() &&
      j.contains("impact") && j["impact"].is_object())
    for (const std::string& k : kinds) j["impact"].erase(k);
  if (ptr.to_string() == "/impact/enabled" && v == false && j.contains("impact") && j["impact"].is_object())
    j["impact"].erase("target_peak_m");  // no impact, nothing to calibrate
  j[ptr] = v;
  try {
    s = parse_scenario(j);
  } catch (const InputError& e) {
    if (e.where() == ptr.to_string()) throw InputError("--set " + name, value, e.rule());
    throw InputError(std::string(e.what()) + " (found after --set " + name + "=" + value + ")");
  }
}

}  // namespace

void apply_override(Scenario& s, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) throw InputError("--set", assignment, "must be name=value");
  const std::string name = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  if (value.empty()) throw InputError("--set " + name, "\"\"", "a value is required");
  if (name.find('.') != std::string::npos) return apply_dotted_override(s, name, value);
  double x = 0.0;
  std::size_t used = 0;
  try {
    x = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size()) throw InputError("--set " + name, value, "must be a number");
  if (!std::isfinite(x)) throw InputError("--set " + name, value, "must be a finite number");
  auto& d = s.absorber.design;
  PointAbsorberDesign& p = d.point;
  const bool point = !d.is_rod();
  if (point && name == "m_kg") {
    p.m_kg = x;
  } else if (point && name == "r_m") {
    p.r_m = x;
  } else if (point && d.family == AbsorberFamily::Tmd && (name == "frequency_ratio" || name == "damping_ratio")) {
    // One of the pair alone: the other stays as the tuning in force gives it (Warburton's if the
    // scenario gives none), made explicit below so that the scenario reads back as a pair.
    if (p.k_N_per_m) throw InputError("--set " + name, value, "the scenario's TMD is tuned by k_N_per_m and c_N_s_per_m; set those");
    (name == "frequency_ratio" ? p.frequency_ratio : p.damping_ratio) = x;
  } else if (point && d.family == AbsorberFamily::Tmd && (name == "k_N_per_m" || name == "c_N_s_per_m")) {
    if (!p.k_N_per_m) throw InputError("--set " + name, value, "give k_N_per_m and c_N_s_per_m in the scenario file (a pair)");
    (name == "k_N_per_m" ? p.k_N_per_m : p.c_N_s_per_m) = x;
  } else if (point && d.family == AbsorberFamily::Nes && name == "k3_N_per_m3") {
    p.k3_N_per_m3 = x;
  } else if (point && d.family == AbsorberFamily::Nes && name == "c_N_s_per_m") {
    p.c_N_s_per_m = x;
  } else if (point && (name == "m3_kg" || name == "c2" || name == "c2_N_m_s_per_rad" || name == "rc3_m" || name == "beta0_rad")) {
    throw InputError("--set " + name, value, "a rod variable, but the scenario's absorber family is " + to_string(d.family));
  } else if (name == "m3_kg") {
    d.m3_kg = x;
  } else if (name == "c2" || name == "c2_N_m_s_per_rad") {
    d.c2_N_m_s_per_rad = x;
  } else if (name == "rc3_m") {
    d.rc3_m = x;
  } else if (name == "r_m") {
    d.r_m = x;
  } else if (name == "beta0_rad") {
    s.absorber.beta0_rad = x;
  } else if (name == "speed_m_s") {
    s.impact.speed_m_s = x;
    s.impact.target_peak_m.reset();
    s.impact.impulse_N_s.reset();
    s.impact.peak_force_N.reset();
    s.impact.initial_tip_deflection_m.reset();
    if (x < 0) throw InputError("--set " + name, value, kNonNegative);
  } else {
    throw InputError("--set", name,
                     "unknown name (known: m3_kg, c2, c2_N_m_s_per_rad, rc3_m, r_m, beta0_rad, speed_m_s; for tmd and nes: "
                     "m_kg, r_m, frequency_ratio, damping_ratio, k_N_per_m, c_N_s_per_m, k3_N_per_m3; any scenario key by its "
                     "dotted path, e.g. arm.link_damping_ratio=0.005)");
  }
  // A design value asks for the absorber; the impact speed and beta0 do not turn it on.
  if (name != "speed_m_s" && name != "beta0_rad") s.absorber.enabled = true;
  try {
    validate(s);
  } catch (const InputError& e) {
    // The rule broken by this value is said on its flag; one broken elsewhere keeps its own pointer.
    const std::string field = name == "c2" ? "c2_N_m_s_per_rad" : name;
    const std::string& w = e.where();
    if (w.size() >= field.size() && w.compare(w.size() - field.size(), field.size(), field) == 0)
      throw InputError("--set " + name, value, e.rule());
    throw InputError(std::string(e.what()) + " (found after --set " + assignment + ")");
  }
  if (point && d.family == AbsorberFamily::Tmd && !p.k_N_per_m && (p.frequency_ratio || p.damping_ratio)) {
    const PointAbsorberConstants k = point_absorber_constants(Model::uncalibrated(s), d);  // data only: no simulation
    p.frequency_ratio = k.frequency_ratio;
    p.damping_ratio = k.damping_ratio;
  }
}

}  // namespace absorber
