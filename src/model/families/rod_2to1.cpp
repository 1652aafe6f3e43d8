// The paper's absorber: a rod of mass m3 on a torsional spring and damper at x2 = r on link 2,
// tuned 2:1 to the link's mode (the internal resonance of Sec 6). Its kernel is eqs (25)-(26).
#include <algorithm>
#include <cmath>

#include "absorber/model/model.hpp"
#include "model/families/family.hpp"
#include "model/families/helpers.hpp"

namespace absorber::families {
namespace {

using detail::show;
using nlohmann::json;

class Rod2to1 final : public Family {
 public:
  std::string name() const override { return "rod-2to1"; }
  std::string noun() const override { return "rod"; }
  Kernel kernel() const override { return Kernel::Rod; }
  bool own_columns() const override { return true; }
  bool files_name_family() const override { return false; }
  std::string bounds_file() const override { return "bounds/paper.json"; }
  const std::vector<Variable>& variables() const override {
    // The four of Sec 8, in its order; the default box is the paper's search box.
    static const std::vector<Variable> v{{"m3_kg", "kg", 0.05, 0.3, false, "m3"},
                                         {"c2_N_m_s_per_rad", "N m s/rad", 0.0001, 0.001, true, "c2"},
                                         {"rc3_m", "m", 0.1, 0.5, false, "rc3"},
                                         {"r_m", "m", 0.2, 0.8, false, "r"}};
    return v;
  }
  AbsorberDesign to_design(const std::vector<double>& x, const AbsorberDesign& base) const override {
    // The rod's design is its four numbers alone (the scenario's other settings are not kept:
    // what the search has always done).
    (void)base;
    return {x[0], x[1], x[2], x[3]};
  }
  std::vector<double> to_vector(const AbsorberDesign& d) const override { return {d.m3_kg, d.c2_N_m_s_per_rad, d.rc3_m, d.r_m}; }
  double added_mass_kg(const AbsorberDesign& d) const override { return d.m3_kg; }

  void read(detail::ObjectReader& r, AbsorberSettings& a) const override {
    r.number("m3_kg", a.design.m3_kg, positive, kPositive);
    r.number("c2_N_m_s_per_rad", a.design.c2_N_m_s_per_rad, non_negative, kNonNegative);
    r.number("rc3_m", a.design.rc3_m, positive, kPositive);
    r.number("r_m", a.design.r_m, positive, kPositive);  // upper bound l2 checked in validate()
    r.number("beta0_rad", a.beta0_rad, [](double x) { return std::abs(x) < 3.14159; }, "must be in (-pi, pi)");
    if (const json* t = r.get("tuning")) {
      detail::ObjectReader tr(*t, r.at("tuning"));
      one_of_two(tr, "frequency_ratio", "k22_N_m_per_rad");
      if (tr.has("k22_N_m_per_rad")) a.tuning = TuningKind::ExplicitStiffness;
      if (tr.has("frequency_ratio")) a.tuning = TuningKind::FrequencyRatio;
      tr.number("frequency_ratio", a.frequency_ratio, positive, kPositive);
      tr.number("k22_N_m_per_rad", a.k22_N_m_per_rad, positive, kPositive);
      tr.finish();
    }
  }
  json to_json(const AbsorberSettings& ab) const override {
    json j = {{"enabled", ab.enabled},
              {"family", name()},
              {"m3_kg", ab.design.m3_kg},
              {"c2_N_m_s_per_rad", ab.design.c2_N_m_s_per_rad},
              {"rc3_m", ab.design.rc3_m},
              {"r_m", ab.design.r_m},
              {"beta0_rad", ab.beta0_rad}};
    if (ab.tuning == TuningKind::FrequencyRatio)
      j["tuning"] = {{"frequency_ratio", ab.frequency_ratio}};
    else
      j["tuning"] = {{"k22_N_m_per_rad", ab.k22_N_m_per_rad}};
    return j;
  }
  void validate(const Scenario& s, const std::string& prefix) const override {
    const auto& a = s.absorber.design;
    if (!(a.m3_kg > 0.0) || !std::isfinite(a.m3_kg)) throw InputError(prefix + "/absorber/m3_kg", show(a.m3_kg), kPositive);
    if (!(a.rc3_m > 0.0) || !std::isfinite(a.rc3_m)) throw InputError(prefix + "/absorber/rc3_m", show(a.rc3_m), kPositive);
    if (!(a.c2_N_m_s_per_rad >= 0.0) || !std::isfinite(a.c2_N_m_s_per_rad))
      throw InputError(prefix + "/absorber/c2_N_m_s_per_rad", show(a.c2_N_m_s_per_rad), kNonNegative);
    if (!(a.r_m > 0.0 && a.r_m < s.arm.l2_m))
      throw InputError(prefix + "/absorber/r_m", show(a.r_m), "must be in (0, l2_m) = (0, " + show(s.arm.l2_m) + ")");
    if (!std::isfinite(s.absorber.beta0_rad) || std::abs(s.absorber.beta0_rad) >= 3.14159)
      throw InputError(prefix + "/absorber/beta0_rad", show(s.absorber.beta0_rad), "must be in (-pi, pi)");
  }
  json design_json(const AbsorberDesign& d) const override {
    return {{"m3_kg", d.m3_kg}, {"c2_N_m_s_per_rad", d.c2_N_m_s_per_rad}, {"rc3_m", d.rc3_m}, {"r_m", d.r_m}};
  }
  void check_box(const std::vector<Range>& box, const Scenario& s) const override {
    if (!(box[3].upper < s.arm.l2_m))
      throw InputError("/variables/r_m/upper", show(box[3].upper),
                       "must be < l2_m = " + show(s.arm.l2_m) + " (the joint must be on link 2)");
  }

  std::vector<std::string> override_names() const override { return {"m3_kg", "c2", "c2_N_m_s_per_rad", "rc3_m", "r_m", "beta0_rad"}; }
  bool apply_override(Scenario& s, const std::string& n, double x, const std::string&) const override {
    AbsorberDesign& d = s.absorber.design;
    if (n == "m3_kg") d.m3_kg = x;
    else if (n == "c2" || n == "c2_N_m_s_per_rad") d.c2_N_m_s_per_rad = x;
    else if (n == "rc3_m") d.rc3_m = x;
    else if (n == "r_m") d.r_m = x;
    else if (n == "beta0_rad") s.absorber.beta0_rad = x;
    else return false;
    return true;
  }

  std::optional<std::string> rejection(const Model& model, const AbsorberDesign& d) const override {
    const ArmParameters& arm = model.scenario().arm;
    auto num = [](double v) { return std::to_string(v); };
    if (!(d.m3_kg > 0.0) || !std::isfinite(d.m3_kg)) return "m3_kg = " + num(d.m3_kg) + ": must be > 0";
    if (!(d.rc3_m > 0.0) || !std::isfinite(d.rc3_m)) return "rc3_m = " + num(d.rc3_m) + ": must be > 0";
    if (!(d.c2_N_m_s_per_rad >= 0.0) || !std::isfinite(d.c2_N_m_s_per_rad))
      return "c2_N_m_s_per_rad = " + num(d.c2_N_m_s_per_rad) + ": must be >= 0";
    if (!(d.r_m > 0.0 && d.r_m < arm.l2_m)) return "r_m = " + num(d.r_m) + ": the joint must be on link 2, in (0, l2_m)";
    // The rod (length 2 rc3) stands on the beam's face: it must reach beyond half the beam's height.
    if (!(2.0 * d.rc3_m > 0.5 * arm.h2_m))
      return "rc3_m = " + num(d.rc3_m) + ": the rod (2 rc3 long) must be longer than half the beam height";
    // No rule on the impact point: one within the joint's footprint (|xp - r| < b2 / 2) strikes
    // the joint housing, fixed to the beam there, and enters the beam at xp like any other
    // (impact.cpp); the rod moves with its joint through the mass matrix.
    return std::nullopt;
  }

  double fit_violation(const ArmParameters& arm, const AbsorberDesign& d) const override {
    const double l2 = arm.l2_m;
    return std::max({0.0, 2.0 * d.rc3_m - d.r_m, d.r_m + 2.0 * d.rc3_m - l2}) / l2;
  }

  std::string coordinate_objective() const override { return "max_abs_beta_rad"; }
  std::string coordinate_unit_text() const override { return " rad"; }
  std::string coordinate_label() const override { return "max abs(beta) [rad]"; }
  std::string coordinate_symbol() const override { return "beta"; }
  std::string coordinate_unit() const override { return "rad"; }
  std::vector<std::string> objective_names() const override {
    return {"m3_kg", "residual_deflection_m", "max_abs_beta_rad", "max_spring_torque_N_m"};
  }

  BuildSheet build_sheet(const Model&, const AbsorberDesign& d, double swing, double k22,
                         const std::optional<double>& torque_limit) const override {
    BuildSheet b;
    const double torque = k22 * swing;
    b.values = {{"family", name()},
                {"rod_mass_kg", d.m3_kg},
                {"rod_length_m", 2.0 * d.rc3_m},
                {"centroid_from_joint_m", d.rc3_m},
                {"mounting_point_m", d.r_m},
                {"k22_N_m_per_rad", k22},
                {"c2_N_m_s_per_rad", d.c2_N_m_s_per_rad},
                {"swept_radius_m", 2.0 * d.rc3_m},
                {"largest_swing_rad", swing},
                {"peak_spring_torque_N_m", torque}};
    if (swing > M_PI)
      b.warnings.push_back("the rod swings through " + format("%.4g", swing) +
                           " rad, more than half a turn: the spring and its stops must allow it");
    if (torque_limit && torque > *torque_limit)
      b.warnings.push_back("peak spring torque " + format("%.4g", torque) + " N m is over the limit " + format("%.4g", *torque_limit) +
                           " N m");
    return b;
  }
  std::string built_text(double k22, const std::optional<PointAbsorberConstants>&) const override {
    return "k22 = " + format("%.4g", k22) + " N m/rad";
  }
};

}  // namespace

std::unique_ptr<Family> make_rod_2to1() { return std::make_unique<Rod2to1>(); }

}  // namespace absorber::families
