// A tuned mass damper in a housing: the TMD of tmd.cpp (the same variables, tunings and spring)
// whose mass meets end stops at z = +-gap_m. The contact is a linear spring-dashpot on the
// penetration (the point-mass kernel's end-stop law, src/dynamics/end_stops.hpp) whose damping
// gives the stated coefficient of restitution. Everything the TMD already knows is asked of the
// TMD family itself (delegation, not a copy); this file adds the stops' keys, rules and constants.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <numbers>

#include "absorber/model/model.hpp"
#include "model/families/family.hpp"
#include "model/families/helpers.hpp"

namespace absorber::families {

double stop_contact_restitution(double zeta, double rate_limit_ratio) {
  // The contact in units of its own frequency omega_c = sqrt(k / m) and of the entry speed:
  // x'' = -x - 2 zeta clamp(x', +-r x), x(0) = 0, x'(0) = 1, until x is back to 0; e = -x'(end).
  // The law is homogeneous, so this one run is every contact. RK4, 4000 steps per half period.
  const double r = rate_limit_ratio, h = std::numbers::pi / 4000.0;
  auto a = [&](double x, double v) { return -x - 2.0 * zeta * std::clamp(v, -r * x, r * x); };
  double x = 0.0, v = 1.0;
  for (int i = 0; i < 40000; ++i) {
    const double k1x = v, k1v = a(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = a(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = a(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = a(x + h * k3x, v + h * k3v);
    const double x1 = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x), v1 = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (x1 <= 0.0) return -(v + x / (x - x1) * (v1 - v));  // near x = 0 the force is ~0: v is ~linear
    x = x1, v = v1;
  }
  return 0.0;  // never left (an overdamped contact): no rebound
}

double stop_damping_ratio_for_restitution(double e, double rate_limit_ratio) {
  if (e >= 1.0) return 0.0;
  // Cached: the answer depends on e alone (r is the family's constant), and a search asks for one e.
  static std::mutex guard;
  static std::map<std::pair<double, double>, double> cache;
  const std::lock_guard<std::mutex> lock(guard);
  if (auto it = cache.find({e, rate_limit_ratio}); it != cache.end()) return it->second;
  // Secant from the plain spring-dashpot's closed form, e = exp(-zeta pi / sqrt(1 - zeta^2)), which
  // the rate limit changes by O(zeta / r) (measured: 2 % at e = 0.5, r = 20).
  const double l = std::log(e);
  double z0 = -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l), z1 = 1.05 * z0;
  double f0 = stop_contact_restitution(z0, rate_limit_ratio) - e, f1 = stop_contact_restitution(z1, rate_limit_ratio) - e;
  for (int i = 0; i < 30 && std::abs(f1) > 1e-13 && f1 != f0; ++i) {
    const double z2 = z1 - f1 * (z1 - z0) / (f1 - f0);
    z0 = z1, f0 = f1;
    z1 = z2, f1 = stop_contact_restitution(z1, rate_limit_ratio) - e;
  }
  cache[{e, rate_limit_ratio}] = z1;
  return z1;
}

namespace {

using nlohmann::json;

// The family's own design data (PointAbsorberDesign::own), by the names of its scenario keys.
constexpr const char* kGap = "gap_m";
constexpr const char* kRestitution = "restitution";
constexpr const char* kStiffness = "stop_stiffness_N_per_m";
// Defaults a designer is expected to replace by the housing's own numbers (docs/scenario.md).
constexpr double kDefaultGap_m = 0.02;
constexpr double kDefaultRestitution = 0.5;
// The contact stiffness over the TMD spring's when none is given: the contact's frequency is then
// 20 x the absorber's, so a contact lasts 1/40 of the absorber's period. Chosen by measurement
// (docs/architecture.md, "End stops").
constexpr double kDefaultStiffnessRatio = 400.0;
// The dashpot's rate limit over the contact's frequency (the law in src/dynamics/end_stops.hpp).
constexpr double kRateLimitRatio = 20.0;

// The same design seen as a plain TMD (what the TMD family's operations read).
AbsorberDesign as_tmd(const AbsorberDesign& d) {
  AbsorberDesign t = d;
  t.family = AbsorberFamily::Tmd;
  return t;
}

class TmdEndStops final : public PointFamily {
 public:
  // Its own instance of the TMD family, not the registered one: the registry asks for variables()
  // while it is being built. Every design handed to it is marked as a TMD (as_tmd), so what it
  // resolves through the registry is the TMD's.
  TmdEndStops() : tmd_(make_tmd()) {}
  std::string name() const override { return "tmd-end-stops"; }
  std::string noun() const override { return "tmd-end-stops"; }
  std::string bounds_file() const override { return "bounds/tmd-end-stops.json"; }
  const std::vector<Variable>& variables() const override { return tmd().variables(); }
  AbsorberDesign to_design(const std::vector<double>& x, const AbsorberDesign& base) const override {
    AbsorberDesign d = tmd().to_design(x, base);
    d.family = id();
    return d;
  }
  std::vector<double> to_vector(const AbsorberDesign& d) const override { return tmd().to_vector(d); }
  AbsorberDesign resolve(const Model& model, const AbsorberDesign& d) const override {
    AbsorberDesign out = tmd().resolve(model, as_tmd(d));
    out.family = id();
    return out;
  }

  void read(detail::ObjectReader& r, AbsorberSettings& a) const override {
    tmd().read(r, a);
    PointAbsorberDesign& p = a.design.point;
    const auto own = [&](const char* key, const std::function<bool(double)>& ok, const std::string& rule) {
      std::optional<double> v;
      r.number(key, v, ok, rule);
      if (v) p.own.set(key, *v);
    };
    own(kGap, positive, kPositive);
    own(kRestitution, [](double e) { return e > 0.0 && e <= 1.0; }, "must be in (0, 1]");
    own(kStiffness, positive, kPositive);
  }
  json to_json(const AbsorberSettings& ab) const override {
    json a = tmd().to_json(ab);
    a["family"] = name();
    const PointAbsorberDesign& p = ab.design.point;
    a[kGap] = p.own.get(kGap).value_or(kDefaultGap_m);
    a[kRestitution] = p.own.get(kRestitution).value_or(kDefaultRestitution);
    if (const auto k = p.own.get(kStiffness)) a[kStiffness] = *k;
    return a;
  }
  void validate(const Scenario& s, const std::string& prefix) const override {
    PointFamily::validate(s, prefix);
    const PointAbsorberDesign& p = s.absorber.design.point;
    const std::string at = prefix + "/absorber/";
    if (const auto g = p.own.get(kGap); g && !(*g > 0.0 && std::isfinite(*g))) throw InputError(at + kGap, shortest(*g), kPositive);
    if (const auto e = p.own.get(kRestitution); e && !(*e > 0.0 && *e <= 1.0))
      throw InputError(at + kRestitution, shortest(*e), "must be in (0, 1]");
    if (const auto k = p.own.get(kStiffness); k && !(*k > 0.0 && std::isfinite(*k))) throw InputError(at + kStiffness, shortest(*k), kPositive);
  }

  std::vector<std::string> override_names() const override {
    std::vector<std::string> n = tmd().override_names();
    n.insert(n.end(), {kGap, kRestitution, kStiffness});
    return n;
  }
  bool apply_override(Scenario& s, const std::string& name, double x, const std::string& value) const override {
    PointAbsorberDesign& p = s.absorber.design.point;
    if (name == kGap || name == kRestitution || name == kStiffness) p.own.set(name, x);
    else return tmd().apply_override(s, name, x, value);
    return true;
  }
  void after_override(Scenario& s) const override {
    // The TMD's tuning pair made explicit, on the design seen as a TMD.
    Scenario t = s;
    t.absorber.design.family = AbsorberFamily::Tmd;
    tmd().after_override(t);
    s.absorber.design.point = t.absorber.design.point;
  }

  std::vector<std::string> tunings() const override { return tmd().tunings(); }
  std::optional<PointAbsorberConstants> point_constants(const Model& model, const AbsorberDesign& design,
                                                        const Coefficients& arm) const override {
    std::optional<PointAbsorberConstants> k = tmd().point_constants(model, as_tmd(design), arm);
    k->family = id();
    const PointAbsorberDesign& p = design.point;
    k->stop_gap_m = p.own.get(kGap).value_or(kDefaultGap_m);
    k->stop_restitution = p.own.get(kRestitution).value_or(kDefaultRestitution);
    k->stop_stiffness_N_per_m = p.own.get(kStiffness).value_or(kDefaultStiffnessRatio * k->k_N_per_m);
    // The contact joins the mass and the arm's mode at r: over so short a contact it is a two-body
    // impact of the reduced mass m M / (m + M), M = m11 / u1(r)^2 the mode's mass there, = m / (1 + mu).
    const double reduced_mass_kg = k->m_kg / (1.0 + k->mu);
    k->stop_damping_N_s_per_m = 2.0 * stop_damping_ratio_for_restitution(k->stop_restitution, kRateLimitRatio) *
                                std::sqrt(k->stop_stiffness_N_per_m * reduced_mass_kg);
    k->stop_rate_limit_1_per_s = kRateLimitRatio * std::sqrt(k->stop_stiffness_N_per_m / reduced_mass_kg);
    return k;
  }

  void constants_json(const PointAbsorberConstants& k, json& a) const override {
    tmd().constants_json(k, a);
    a["gap_m"] = k.stop_gap_m;
    a["restitution"] = k.stop_restitution;
    a["stop_stiffness_N_per_m"] = k.stop_stiffness_N_per_m;
    a["stop_damping_N_s_per_m"] = k.stop_damping_N_s_per_m;
    a["stop_rate_limit_1_per_s"] = k.stop_rate_limit_1_per_s;
  }
  std::string design_line(const PointAbsorberConstants& k) const override {
    // The TMD's line (named by k.family, this family) and the stops' own.
    const std::string line = tmd().design_line(k);
    char buf[256];
    std::snprintf(buf, sizeof buf, "          stops at +-%.4g m, restitution %.3g (contact k = %.4g N/m, c = %.4g N s/m)\n", k.stop_gap_m,
                  k.stop_restitution, k.stop_stiffness_N_per_m, k.stop_damping_N_s_per_m);
    return line + buf;
  }
  AbsorberDesign as_built(const AbsorberDesign& design, const PointAbsorberConstants& k) const override {
    AbsorberDesign out = tmd().as_built(as_tmd(design), k);
    out.family = id();
    out.point.own.set(kGap, k.stop_gap_m);
    out.point.own.set(kRestitution, k.stop_restitution);
    out.point.own.set(kStiffness, k.stop_stiffness_N_per_m);
    return out;
  }
  std::string built_text(double k22, const std::optional<PointAbsorberConstants>& k) const override {
    if (!k) return "-";
    return tmd().built_text(k22, k) + ", stops at +-" + format("%.3g", k->stop_gap_m) + " m (e = " + format("%.2g", k->stop_restitution) + ")";
  }

 protected:
  void validate_spring(const PointAbsorberDesign&, const std::string&) const override {}
  const Family& tmd() const { return *tmd_; }
  void spring_sheet(const PointAbsorberConstants& k, json& j) const override {
    j["k_N_per_m"] = k.k_N_per_m;
    j["frequency_ratio"] = k.frequency_ratio;
    j["damping_ratio"] = k.damping_ratio;
    j["stop_gap_m"] = k.stop_gap_m;
    j["stop_restitution"] = k.stop_restitution;
    j["stop_stiffness_N_per_m"] = k.stop_stiffness_N_per_m;
  }

 private:
  std::unique_ptr<Family> tmd_;
};

}  // namespace

std::unique_ptr<Family> make_tmd_end_stops() { return std::make_unique<TmdEndStops>(); }

}  // namespace absorber::families
