// A nonlinear energy sink: a point mass m at x2 = r on a purely cubic spring (force k3 z^3) and a
// damper c; no linear frequency, so no tuning ratio. Its kernel is the point-mass one.
#include <cmath>
#include <cstdio>

#include "absorber/model/model.hpp"
#include "model/families/family.hpp"
#include "model/families/helpers.hpp"

namespace absorber::families {
namespace {

using nlohmann::json;

class Nes final : public PointFamily {
 public:
  std::string name() const override { return "nes"; }
  std::string bounds_file() const override { return "bounds/nes.json"; }
  const std::vector<Variable>& variables() const override {
    // The default box is bounds/nes.json's.
    static const std::vector<Variable> v{{"m_kg", "kg", 0.05, 0.3, false, "m"},
                                         {"r_m", "m", 0.2, 1.0, false, "r"},
                                         {"k3_N_per_m3", "N/m^3", 1e4, 1e6, false, "k3"},
                                         {"c_N_s_per_m", "N s/m", 0.005, 10.0, true, "c"}};
    return v;
  }
  AbsorberDesign to_design(const std::vector<double>& x, const AbsorberDesign& base) const override {
    AbsorberDesign d = base;
    d.family = id();
    PointAbsorberDesign& p = d.point;
    p.m_kg = x[0];
    p.r_m = x[1];
    p.k3_N_per_m3 = x[2];
    p.c_N_s_per_m = x[3];
    return d;
  }
  std::vector<double> to_vector(const AbsorberDesign& d) const override {
    const PointAbsorberDesign& p = d.point;
    return {p.m_kg, p.r_m.value_or(0.0), p.k3_N_per_m3, p.c_N_s_per_m.value_or(kNesDefaultDamping_N_s_per_m)};
  }
  AbsorberDesign resolve(const Model& model, const AbsorberDesign& d) const override {
    AbsorberDesign out = d;
    const PointAbsorberConstants k = point_absorber_constants(model, d);
    out.point.r_m = k.r_m;
    out.point.c_N_s_per_m = k.c_N_s_per_m;
    return out;
  }

  void read(detail::ObjectReader& r, AbsorberSettings& a) const override {
    PointAbsorberDesign& p = a.design.point;
    read_mass(r, p);
    r.number("k3_N_per_m3", p.k3_N_per_m3, positive, kPositive);
    r.number("c_N_s_per_m", p.c_N_s_per_m, non_negative, kNonNegative);
  }
  json to_json(const AbsorberSettings& ab) const override {
    const PointAbsorberDesign& p = ab.design.point;
    json a = mass_json(ab);
    a["k3_N_per_m3"] = p.k3_N_per_m3;
    if (p.c_N_s_per_m) a["c_N_s_per_m"] = *p.c_N_s_per_m;
    return a;
  }

  std::vector<std::string> override_names() const override { return {"m_kg", "r_m", "k3_N_per_m3", "c_N_s_per_m"}; }
  bool apply_override(Scenario& s, const std::string& name, double x, const std::string&) const override {
    PointAbsorberDesign& p = s.absorber.design.point;
    if (name == "m_kg") p.m_kg = x;
    else if (name == "r_m") p.r_m = x;
    else if (name == "k3_N_per_m3") p.k3_N_per_m3 = x;
    else if (name == "c_N_s_per_m") p.c_N_s_per_m = x;
    else return false;
    return true;
  }

  std::vector<std::string> tunings() const override { return {"nes"}; }
  std::optional<PointAbsorberConstants> point_constants(const Model& model, const AbsorberDesign& design,
                                                        const Coefficients& arm) const override {
    const PointAbsorberDesign& p = design.point;
    PointAbsorberConstants k = common_constants(model, design, arm);
    k.tuning = "nes";
    k.k3_N_per_m3 = p.k3_N_per_m3;
    k.c_N_s_per_m = p.c_N_s_per_m.value_or(kNesDefaultDamping_N_s_per_m);
    return k;
  }

  void constants_json(const PointAbsorberConstants& k, json& a) const override { a["k3_N_per_m3"] = k.k3_N_per_m3; }
  std::string design_line(const PointAbsorberConstants& k) const override {
    char buf[512];
    std::snprintf(buf, sizeof buf, "  design: nes, m = %.6g kg at r = %.6g m (mu = %.4g); k3 = %.6g N/m^3, c = %.6g N s/m\n", k.m_kg,
                  k.r_m, k.mu, k.k3_N_per_m3, k.c_N_s_per_m);
    return buf;
  }
  std::string built_text(double, const std::optional<PointAbsorberConstants>& k) const override {
    if (!k) return "-";
    return "k3 = " + format("%.4g", k->k3_N_per_m3) + " N/m^3, c = " + format("%.4g", k->c_N_s_per_m) + " N s/m (mu = " +
           format("%.3g", k->mu) + ")";
  }

 protected:
  void validate_spring(const PointAbsorberDesign& p, const std::string& at) const override {
    if (!(p.k3_N_per_m3 > 0.0) || !std::isfinite(p.k3_N_per_m3)) throw InputError(at + "k3_N_per_m3", detail::show(p.k3_N_per_m3), kPositive);
  }
  std::optional<std::string> reject_spring(const PointAbsorberDesign& p) const override {
    if (!(p.k3_N_per_m3 > 0.0 && std::isfinite(p.k3_N_per_m3))) return "k3_N_per_m3 = " + std::to_string(p.k3_N_per_m3) + ": must be > 0";
    return std::nullopt;
  }
  void spring_sheet(const PointAbsorberConstants& k, json& j) const override { j["k3_N_per_m3"] = k.k3_N_per_m3; }
};

}  // namespace

std::unique_ptr<Family> make_nes() { return std::make_unique<Nes>(); }

}  // namespace absorber::families
