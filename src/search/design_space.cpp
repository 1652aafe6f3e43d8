// The design space: each family's variables, the box, design <-> vector.
#include "absorber/search/optimize.hpp"

#include "absorber/model/paper.hpp"

namespace absorber {

const std::array<const char*, 4>& variable_names(AbsorberFamily family) {
  static const std::array<const char*, 4> rod{"m3_kg", "c2_N_m_s_per_rad", "rc3_m", "r_m"};
  static const std::array<const char*, 4> tmd{"m_kg", "r_m", "frequency_ratio", "damping_ratio"};
  static const std::array<const char*, 4> nes{"m_kg", "r_m", "k3_N_per_m3", "c_N_s_per_m"};
  switch (family) {
    case AbsorberFamily::Tmd: return tmd;
    case AbsorberFamily::Nes: return nes;
    case AbsorberFamily::Rod2to1: break;
  }
  return rod;
}

const char* variable_unit(const std::string& name) {
  if (name == "m3_kg" || name == "m_kg") return "kg";
  if (name == "c2_N_m_s_per_rad") return "N m s/rad";
  if (name == "rc3_m" || name == "r_m") return "m";
  if (name == "k3_N_per_m3") return "N/m^3";
  if (name == "c_N_s_per_m") return "N s/m";
  return "1";
}

Box DesignBounds::box() const {
  if (family != AbsorberFamily::Rod2to1)
    return {{point[0].lower, point[1].lower, point[2].lower, point[3].lower},
            {point[0].upper, point[1].upper, point[2].upper, point[3].upper}};
  return {{m3_kg.lower, c2_N_m_s_per_rad.lower, rc3_m.lower, r_m.lower},
          {m3_kg.upper, c2_N_m_s_per_rad.upper, rc3_m.upper, r_m.upper}};
}

AbsorberDesign DesignBounds::to_design(const std::vector<double>& x, const AbsorberDesign& base) const {
  if (family == AbsorberFamily::Rod2to1) return absorber::to_design(x);
  AbsorberDesign d = base;
  d.family = family;
  PointAbsorberDesign& p = d.point;
  p.m_kg = x[0];
  p.r_m = x[1];
  if (family == AbsorberFamily::Tmd) {
    p.frequency_ratio = x[2];
    p.damping_ratio = x[3];
    p.k_N_per_m.reset();
    p.c_N_s_per_m.reset();
  } else {
    p.k3_N_per_m3 = x[2];
    p.c_N_s_per_m = x[3];
  }
  return d;
}

std::vector<double> design_vector(const AbsorberDesign& d) {
  if (d.is_rod()) return to_vector(d);
  const PointAbsorberDesign& p = d.point;
  const double r = p.r_m.value_or(0.0);
  if (d.family == AbsorberFamily::Tmd) return {p.m_kg, r, p.frequency_ratio.value_or(0.0), p.damping_ratio.value_or(0.0)};
  return {p.m_kg, r, p.k3_N_per_m3, p.c_N_s_per_m.value_or(kNesDefaultDamping_N_s_per_m)};
}

AbsorberDesign resolve_design(const Model& model, const AbsorberDesign& d) {
  if (d.is_rod()) return d;
  AbsorberDesign out = d;
  const PointAbsorberConstants k = point_absorber_constants(model, d);
  out.point.r_m = k.r_m;
  if (d.family == AbsorberFamily::Tmd && !d.point.k_N_per_m) {
    out.point.frequency_ratio = k.frequency_ratio;
    out.point.damping_ratio = k.damping_ratio;
  }
  if (d.family == AbsorberFamily::Nes) out.point.c_N_s_per_m = k.c_N_s_per_m;
  return out;
}

AbsorberDesign to_design(const std::vector<double>& x) { return {x[0], x[1], x[2], x[3]}; }
std::vector<double> to_vector(const AbsorberDesign& d) { return {d.m3_kg, d.c2_N_m_s_per_rad, d.rc3_m, d.r_m}; }
double added_mass_kg(const AbsorberDesign& d) { return d.is_rod() ? d.m3_kg : d.point.m_kg; }

}  // namespace absorber
