#include "model/families/family.hpp"

#include <cmath>
#include <stdexcept>

#include "absorber/core/error.hpp"
#include "absorber/model/coefficients.hpp"
#include "absorber/model/model.hpp"
#include "core/json_reader.hpp"
#include "model/families/helpers.hpp"

namespace absorber {
namespace families {

using nlohmann::json;

// The registry: owns the families, in the order they were added (the built-ins first, so that
// their ids are the enum's values), with their names for absorber_family_names().
class Registry {
 public:
  static Registry& instance() {
    static Registry r;
    return r;
  }
  AbsorberFamily insert(std::unique_ptr<Family> f) {
    if (!f) throw std::invalid_argument("families::add: no family");
    std::vector<std::string> keys = f->aliases();
    keys.push_back(f->name());
    for (const std::string& k : keys)
      if (lookup(k)) throw std::invalid_argument("families::add: the name " + k + " is taken");
    if (f->variables().empty()) throw std::invalid_argument("families::add: " + f->name() + " has no variables");
    f->id_ = static_cast<AbsorberFamily>(list_.size());
    list_.push_back(f.get());
    names_.push_back(f->name());
    owned_.push_back(std::move(f));
    return list_.back()->id();
  }
  const Family* lookup(const std::string& key) const {
    for (const Family* f : list_) {
      if (f->name() == key) return f;
      for (const std::string& a : f->aliases())
        if (a == key) return f;
    }
    return nullptr;
  }
  const std::vector<const Family*>& list() const { return list_; }
  const std::vector<std::string>& names() const { return names_; }

 private:
  Registry() {
    insert(make_rod_2to1());
    insert(make_tmd());
    insert(make_nes());
    insert(make_tmd_end_stops());
  }
  std::vector<std::unique_ptr<Family>> owned_;
  std::vector<const Family*> list_;
  std::vector<std::string> names_;
};

AbsorberFamily add(std::unique_ptr<Family> family) { return Registry::instance().insert(std::move(family)); }
const std::vector<const Family*>& all() { return Registry::instance().list(); }
const Family* find(const std::string& name_or_alias) { return Registry::instance().lookup(name_or_alias); }
const Family& get(AbsorberFamily id) {
  const auto& l = all();
  const auto k = static_cast<std::size_t>(id);
  if (k >= l.size()) throw std::out_of_range("families::get: no family with id " + std::to_string(k));
  return *l[k];
}

std::vector<Range> Family::default_box() const {
  std::vector<Range> b;
  for (const Variable& v : variables()) b.push_back({v.lower, v.upper});
  return b;
}

json Family::design_json(const AbsorberDesign& d) const {
  json j = {{"family", name()}};
  const std::vector<double> x = to_vector(d);
  const auto& vars = variables();
  for (std::size_t k = 0; k < vars.size(); ++k) j[vars[k].name] = x[k];
  return j;
}

AbsorberDesign Family::design_from_json(const json& j, const AbsorberDesign& base) const {
  std::vector<double> x;
  for (const Variable& v : variables()) x.push_back(j.at(v.name).get<double>());
  return to_design(x, base);
}

std::vector<Range> Family::read_box(const json& variables_block, const Scenario& s) const {
  using detail::ObjectReader;
  const auto& vars = variables();
  std::vector<Range> box(vars.size());
  ObjectReader vr(variables_block, "/variables");
  for (std::size_t k = 0; k < vars.size(); ++k) {
    const std::string& name = vars[k].name;
    const json* v = vr.get(name);
    if (!v) throw InputError("/variables/" + name, "missing", "a range {\"lower\": ..., \"upper\": ...} is required");
    ObjectReader rr(*v, "/variables/" + name);
    const bool can_be_zero = vars[k].may_be_zero;
    auto ok = [&](double x) { return can_be_zero ? x >= 0.0 : x > 0.0; };
    const std::string rule = can_be_zero ? "must be >= 0" : "must be > 0";
    if (!rr.has("lower")) throw InputError("/variables/" + name + "/lower", "missing", "a value is required");
    if (!rr.has("upper")) throw InputError("/variables/" + name + "/upper", "missing", "a value is required");
    rr.number("lower", box[k].lower, ok, rule);
    rr.number("upper", box[k].upper, ok, rule);
    rr.finish();
    if (!(box[k].lower <= box[k].upper))  // equal: a fixed variable, as the search's bounds parser reads it
      throw InputError("/variables/" + name, v->dump(), "lower must be <= upper (equal: a fixed variable)");
  }
  vr.finish();
  check_box(box, s);
  return box;
}

std::string shortest(double v) { return detail::show(v); }

// --- the point absorbers' shared part ---

void PointFamily::read_mass(detail::ObjectReader& r, PointAbsorberDesign& p) const {
  r.number("m_kg", p.m_kg, positive, kPositive);
  r.number("r_m", p.r_m, positive, kPositive);  // upper bound l2 checked in validate()
}

json PointFamily::mass_json(const AbsorberSettings& ab) const {
  const PointAbsorberDesign& p = ab.design.point;
  json a = {{"enabled", ab.enabled}, {"family", name()}, {"m_kg", p.m_kg}};
  if (p.r_m) a["r_m"] = *p.r_m;
  return a;
}

// A point absorber's rules: the ranges of its values, and what this version can simulate it in.
void PointFamily::validate(const Scenario& s, const std::string& prefix) const {
  using detail::show;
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
  validate_spring(p, at);
  std::string fam = "\"";  // appended, not "..." + name(): GCC 12 warns (-Wrestrict) on the sum
  fam += name();
  fam += "\"";
  if (s.model != "exact" && s.impact.enabled && s.impact.mode == ImpactMode::Full)
    throw InputError(prefix + "/impact/mode", "\"full\"",
                     "the " + fam + " family in the modal model takes \"joints-locked\" or \"pulse\" impacts (the joint rows "
                     "of eq 18 are the rod's); the exact model (\"model\": \"exact\") takes \"full\" too");
}

void PointFamily::check_box(const std::vector<Range>& box, const Scenario& s) const {
  // r_m is the second variable of every point family declared here; a family without it says so
  // by overriding this.
  if (!(box[1].upper <= s.arm.l2_m))
    throw InputError("/variables/r_m/upper", detail::show(box[1].upper),
                     "must be <= l2_m = " + detail::show(s.arm.l2_m) + " (the mass must be on link 2)");
}

std::optional<std::string> PointFamily::rejection(const Model& model, const AbsorberDesign& d) const {
  // A point mass on a spring, on the face of the beam opposite the impact: it may sit anywhere
  // on the link, the tip included (the object hits the beam, not the mass).
  const ArmParameters& arm = model.scenario().arm;
  const PointAbsorberDesign& p = d.point;
  if (!(p.m_kg > 0.0) || !std::isfinite(p.m_kg)) return "m_kg = " + std::to_string(p.m_kg) + ": must be > 0";
  const double r = p.r_m.value_or(arm.l2_m);
  if (!(r > 0.0 && r <= arm.l2_m)) return "r_m = " + std::to_string(r) + ": the mass must be on link 2, in (0, l2_m]";
  return reject_spring(p);
}

PointAbsorberConstants PointFamily::common_constants(const Model& model, const AbsorberDesign& design, const Coefficients& arm) const {
  const PointAbsorberDesign& p = design.point;
  PointAbsorberConstants k;
  k.family = design.family;
  k.m_kg = p.m_kg;
  k.r_m = p.r_m.value_or(model.scenario().arm.l2_m);
  k.u1r = model.mode().u(k.r_m);
  k.primary_mass_kg = arm.m11_kg;
  k.primary_omega_rad_s = arm.omega_phi_rad_s;
  k.mu = k.m_kg * k.u1r * k.u1r / k.primary_mass_kg;
  k.warburton = warburton_tuning(k.mu);
  k.den_hartog = den_hartog_tuning(k.mu);
  return k;
}

BuildSheet PointFamily::build_sheet(const Model& model, const AbsorberDesign& d, double travel, double, const std::optional<double>&) const {
  BuildSheet b;
  const double l2 = model.scenario().arm.l2_m;
  const PointAbsorberConstants k = *point_constants(model, d, compute_coefficients(model, std::nullopt));
  b.values = {{"family", name()}, {"mass_kg", k.m_kg}, {"mounting_point_m", k.r_m}, {"c_N_s_per_m", k.c_N_s_per_m},
              {"largest_travel_m", travel}};
  spring_sheet(k, b.values);
  if (travel > 0.1 * l2)
    b.warnings.push_back("the mass travels " + format("%.4g", travel) + " m, more than 10 % of the " + format("%.4g", l2) +
                         " m link: the housing must allow it");
  return b;
}

}  // namespace families

// The registry's public face (scenario.hpp).
const std::vector<std::string>& absorber_family_names() { return families::Registry::instance().names(); }
std::string to_string(AbsorberFamily family) { return families::get(family).name(); }

}  // namespace absorber
