// A linear tuned mass damper: a point mass m at x2 = r on a linear spring k and damper c, tuned by
// its frequency and damping ratios (Warburton's optimum for an impulse when none is given) or
// by k and c directly. Its kernel is the point-mass one (src/dynamics/dynamics.hpp).
#include <cmath>
#include <cstdio>

#include "absorber/model/model.hpp"
#include "model/families/family.hpp"
#include "model/families/helpers.hpp"

namespace absorber::families {
namespace {

using nlohmann::json;

class Tmd final : public PointFamily {
 public:
  std::string name() const override { return "tmd"; }
  std::string bounds_file() const override { return "bounds/tmd.json"; }
  const std::vector<Variable>& variables() const override {
    // The default box is bounds/tmd.json's.
    static const std::vector<Variable> v{{"m_kg", "kg", 0.05, 0.3, false, "m"},
                                         {"r_m", "m", 0.2, 1.0, false, "r"},
                                         {"frequency_ratio", "1", 0.7, 1.2, false, "f"},
                                         {"damping_ratio", "1", 0.01, 0.5, true, "zeta"}};
    return v;
  }
  AbsorberDesign to_design(const std::vector<double>& x, const AbsorberDesign& base) const override {
    AbsorberDesign d = base;
    d.family = id();
    PointAbsorberDesign& p = d.point;
    p.m_kg = x[0];
    p.r_m = x[1];
    p.frequency_ratio = x[2];
    p.damping_ratio = x[3];
    p.k_N_per_m.reset();
    p.c_N_s_per_m.reset();
    return d;
  }
  std::vector<double> to_vector(const AbsorberDesign& d) const override {
    const PointAbsorberDesign& p = d.point;
    return {p.m_kg, p.r_m.value_or(0.0), p.frequency_ratio.value_or(0.0), p.damping_ratio.value_or(0.0)};
  }
  // Warburton's and Den Hartog's tunings at the design's own m and r (a design without its r
  // set has none: its position is the model's, not the search's).
  std::vector<std::pair<std::string, AbsorberDesign>> reference_tunings(const Model& model, const AbsorberDesign& d) const override {
    if (!d.point.r_m) return {};
    const PointAbsorberConstants k = point_absorber_constants(model, d);
    std::vector<std::pair<std::string, AbsorberDesign>> out;
    for (const auto& [tname, t] : {std::pair<const char*, TmdTuning>{"warburton", k.warburton}, {"den-hartog", k.den_hartog}}) {
      AbsorberDesign x = d;
      x.point.frequency_ratio = t.frequency_ratio;
      x.point.damping_ratio = t.damping_ratio;
      out.emplace_back(tname, x);
    }
    return out;
  }
  AbsorberDesign resolve(const Model& model, const AbsorberDesign& d) const override {
    AbsorberDesign out = d;
    const PointAbsorberConstants k = point_absorber_constants(model, d);
    out.point.r_m = k.r_m;
    if (!d.point.k_N_per_m) {
      out.point.frequency_ratio = k.frequency_ratio;
      out.point.damping_ratio = k.damping_ratio;
    }
    return out;
  }

  void read(detail::ObjectReader& r, AbsorberSettings& a) const override {
    PointAbsorberDesign& p = a.design.point;
    read_mass(r, p);
    both_or_neither(r, "frequency_ratio", "damping_ratio");
    both_or_neither(r, "k_N_per_m", "c_N_s_per_m");
    one_of_two(r, "frequency_ratio", "k_N_per_m");
    if (r.has("frequency_ratio")) p.k_N_per_m.reset(), p.c_N_s_per_m.reset();
    if (r.has("k_N_per_m")) p.frequency_ratio.reset(), p.damping_ratio.reset();
    r.number("frequency_ratio", p.frequency_ratio, positive, kPositive);
    r.number("damping_ratio", p.damping_ratio, non_negative, kNonNegative);
    r.number("k_N_per_m", p.k_N_per_m, positive, kPositive);
    r.number("c_N_s_per_m", p.c_N_s_per_m, non_negative, kNonNegative);
  }
  json to_json(const AbsorberSettings& ab) const override {
    const PointAbsorberDesign& p = ab.design.point;
    json a = mass_json(ab);
    if (p.frequency_ratio) a["frequency_ratio"] = *p.frequency_ratio;
    if (p.damping_ratio) a["damping_ratio"] = *p.damping_ratio;
    if (p.k_N_per_m) a["k_N_per_m"] = *p.k_N_per_m;
    if (p.c_N_s_per_m) a["c_N_s_per_m"] = *p.c_N_s_per_m;
    return a;
  }

  std::vector<std::string> override_names() const override {
    return {"m_kg", "r_m", "frequency_ratio", "damping_ratio", "k_N_per_m", "c_N_s_per_m"};
  }
  bool apply_override(Scenario& s, const std::string& name, double x, const std::string& value) const override {
    PointAbsorberDesign& p = s.absorber.design.point;
    if (name == "m_kg") {
      p.m_kg = x;
    } else if (name == "r_m") {
      p.r_m = x;
    } else if (name == "frequency_ratio" || name == "damping_ratio") {
      // One of the pair alone: the other stays as the tuning in force gives it (Warburton's if the
      // scenario gives none), made explicit by after_override() so that the scenario reads back as a pair.
      if (p.k_N_per_m) throw InputError("--set " + name, value, "the scenario's TMD is tuned by k_N_per_m and c_N_s_per_m; set those");
      (name == "frequency_ratio" ? p.frequency_ratio : p.damping_ratio) = x;
    } else if (name == "k_N_per_m" || name == "c_N_s_per_m") {
      if (!p.k_N_per_m) throw InputError("--set " + name, value, "give k_N_per_m and c_N_s_per_m in the scenario file (a pair)");
      (name == "k_N_per_m" ? p.k_N_per_m : p.c_N_s_per_m) = x;
    } else {
      return false;
    }
    return true;
  }
  void after_override(Scenario& s) const override {
    AbsorberDesign& d = s.absorber.design;
    PointAbsorberDesign& p = d.point;
    if (!p.k_N_per_m && (p.frequency_ratio || p.damping_ratio)) {
      const PointAbsorberConstants k = point_absorber_constants(Model::uncalibrated(s), d);  // data only: no simulation
      p.frequency_ratio = k.frequency_ratio;
      p.damping_ratio = k.damping_ratio;
    }
  }

  std::vector<std::string> tunings() const override { return {"warburton", "frequency_ratio", "explicit"}; }
  std::optional<PointAbsorberConstants> point_constants(const Model& model, const AbsorberDesign& design,
                                                        const Coefficients& arm) const override {
    const PointAbsorberDesign& p = design.point;
    PointAbsorberConstants k = common_constants(model, design, arm);
    if (p.k_N_per_m) {
      k.tuning = "explicit";
      k.k_N_per_m = *p.k_N_per_m;
      k.c_N_s_per_m = p.c_N_s_per_m.value_or(0.0);
      k.omega_absorber_rad_s = std::sqrt(k.k_N_per_m / k.m_kg);
      k.frequency_ratio = k.omega_absorber_rad_s / k.primary_omega_rad_s;
      k.damping_ratio = k.c_N_s_per_m / (2.0 * k.m_kg * k.omega_absorber_rad_s);
      return k;
    }
    // Warburton's tuning where the design gives none (one of the pair alone: the other is his).
    TmdTuning t = k.warburton;
    k.tuning = "warburton";
    if (p.frequency_ratio || p.damping_ratio) {
      t = {p.frequency_ratio.value_or(t.frequency_ratio), p.damping_ratio.value_or(t.damping_ratio)};
      k.tuning = "frequency_ratio";
    }
    k.frequency_ratio = t.frequency_ratio;
    k.damping_ratio = t.damping_ratio;
    k.omega_absorber_rad_s = t.frequency_ratio * k.primary_omega_rad_s;
    k.k_N_per_m = k.m_kg * k.omega_absorber_rad_s * k.omega_absorber_rad_s;
    k.c_N_s_per_m = 2.0 * t.damping_ratio * k.m_kg * k.omega_absorber_rad_s;
    return k;
  }

  void constants_json(const PointAbsorberConstants& k, json& a) const override {
    a["frequency_ratio"] = k.frequency_ratio;
    a["damping_ratio"] = k.damping_ratio;
    a["k_N_per_m"] = k.k_N_per_m;
    a["omega_absorber_rad_s"] = k.omega_absorber_rad_s;
    a["warburton"] = {{"frequency_ratio", k.warburton.frequency_ratio}, {"damping_ratio", k.warburton.damping_ratio}};
    a["den_hartog"] = {{"frequency_ratio", k.den_hartog.frequency_ratio}, {"damping_ratio", k.den_hartog.damping_ratio}};
  }
  // Named by the family the constants are of (k.family): a family built on the TMD, such as
  // tmd-end-stops, reuses the line under its own name and adds its own below.
  std::string design_line(const PointAbsorberConstants& k) const override {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "  design: %s, m = %.6g kg at r = %.6g m (mu = %.4g); f = %.4g, zeta = %.4g (%s); k = %.6g N/m, c = %.6g N s/m\n",
                  get(k.family).name().c_str(), k.m_kg, k.r_m, k.mu, k.frequency_ratio, k.damping_ratio, k.tuning.c_str(),
                  k.k_N_per_m, k.c_N_s_per_m);
    return buf;
  }
  AbsorberDesign as_built(const AbsorberDesign& design, const PointAbsorberConstants& k) const override {
    AbsorberDesign out = design;
    PointAbsorberDesign& d = out.point;
    d.k_N_per_m = k.k_N_per_m;
    d.c_N_s_per_m = k.c_N_s_per_m;
    d.frequency_ratio.reset();
    d.damping_ratio.reset();
    return out;
  }
  std::string built_text(double, const std::optional<PointAbsorberConstants>& k) const override {
    if (!k) return "-";
    return "k = " + format("%.4g", k->k_N_per_m) + " N/m, c = " + format("%.4g", k->c_N_s_per_m) + " N s/m (mu = " +
           format("%.3g", k->mu) + ")";
  }

 protected:
  void validate_spring(const PointAbsorberDesign&, const std::string&) const override {}
  void spring_sheet(const PointAbsorberConstants& k, json& j) const override {
    j["k_N_per_m"] = k.k_N_per_m;
    j["frequency_ratio"] = k.frequency_ratio;
    j["damping_ratio"] = k.damping_ratio;
  }
};

}  // namespace

std::unique_ptr<Family> make_tmd() { return std::make_unique<Tmd>(); }

}  // namespace absorber::families
