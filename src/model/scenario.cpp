#include "absorber/model/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <fstream>
#include <algorithm>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "absorber/core/error.hpp"
#include "absorber/model/absorber_family.hpp"
#include "absorber/model/model.hpp"
#include "core/json_reader.hpp"
#include "model/families/family.hpp"

namespace absorber {

void PointAbsorberDesign::OwnValues::set(std::string_view name, double value) {
  for (std::size_t i = 0; i < count; ++i)
    if (name == entries[i].name.data()) {
      entries[i].value = value;
      return;
    }
  if (count == kCapacity) throw std::length_error("a point absorber's own design data holds at most " + std::to_string(kCapacity) + " values");
  if (name.empty() || name.size() > kNameLength)
    throw std::length_error("a design value's name must have 1 to " + std::to_string(kNameLength) + " characters: '" + std::string(name) + "'");
  Entry& e = entries[count++];
  std::copy(name.begin(), name.end(), e.name.begin());  // the rest stays zero: equal designs, equal bytes
  e.value = value;
}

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

// absorber_family_names() and to_string(AbsorberFamily) are the family registry's (src/model/families/).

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

// The block's family first (default rod-2to1), then that family's own keys (src/model/families/).
void read_absorber(ObjectReader& r, AbsorberSettings& a) {
  r.boolean("enabled", a.enabled);
  if (const int f = r.choice("family", absorber_family_names()); f >= 0) a.design.family = static_cast<AbsorberFamily>(f);
  families::of(a.design).read(r, a);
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
  // "arkode-erk", the name of an earlier version, is still read: it was ERKStep with Fehlberg 7(8).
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

void validate(const Scenario& s, const std::string& prefix) {
  // The parser reads the same range; a scenario built in code is checked here too (the kernel's
  // arrays are sized for the accepted counts: more would run past them).
  if (s.modes < 1 || s.modes > kMaxModesAccepted)
    throw InputError(prefix + "/modes", std::to_string(s.modes), "must be in [1, " + std::to_string(kMaxModesAccepted) + "]: " + kModesLimitWhy);
  if (s.absorber.enabled) families::of(s.absorber.design).validate(s, prefix);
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
  j["absorber"] = families::of(s.absorber.design).to_json(s.absorber);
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
  // The family's own names first; a name of another family is an error that says so.
  const families::Family& family = families::of(s.absorber.design);
  const auto knows = [&](const families::Family& f) {
    const auto n = f.override_names();
    return std::find(n.begin(), n.end(), name) != n.end();
  };
  const families::Family* other = nullptr;
  for (const families::Family* f : families::all())
    if (!other && f != &family && knows(*f)) other = f;
  if (family.apply_override(s, name, x, value)) {
  } else if (other && name != "speed_m_s") {
    throw InputError("--set " + name, value, "a " + other->noun() + " variable, but the scenario's absorber family is " + family.name());
  } else if (name == "speed_m_s") {
    s.impact.speed_m_s = x;
    s.impact.target_peak_m.reset();
    s.impact.impulse_N_s.reset();
    s.impact.peak_force_N.reset();
    s.impact.initial_tip_deflection_m.reset();
    if (x < 0) throw InputError("--set " + name, value, kNonNegative);
  } else {
    std::string known = "speed_m_s";
    for (const families::Family* f : families::all()) {
      known += "; for " + f->name() + ":";
      for (const std::string& n : f->override_names()) known += (known.back() == ':' ? " " : ", ") + n;
    }
    throw InputError("--set", name,
                     "unknown name (known: " + known + "; any scenario key by its dotted path, e.g. arm.link_damping_ratio=0.005)");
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
  family.after_override(s);
}

}  // namespace absorber
