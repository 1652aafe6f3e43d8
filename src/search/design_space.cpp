// The design space: each family's variables, the box, design <-> vector.
#include "absorber/search/optimize.hpp"

#include <deque>
#include <mutex>

#include "absorber/model/paper.hpp"
#include "model/families/family.hpp"

namespace absorber {

const std::array<const char*, 4>& variable_names(AbsorberFamily family) {
  static const std::array<const char*, 4> rod{"m3_kg", "c2_N_m_s_per_rad", "rc3_m", "r_m"};
  static const std::array<const char*, 4> tmd{"m_kg", "r_m", "frequency_ratio", "damping_ratio"};
  static const std::array<const char*, 4> nes{"m_kg", "r_m", "k3_N_per_m3", "c_N_s_per_m"};
  switch (family) {
    case AbsorberFamily::Tmd: return tmd;
    case AbsorberFamily::Nes: return nes;
    case AbsorberFamily::Rod2to1: return rod;
  }
  // A family added through the registry (four variables: DesignBounds' limit): its own names,
  // which live as long as the family does. A deque: the references handed out stay valid.
  static std::deque<std::array<const char*, 4>> added;
  static std::mutex guard;
  const std::lock_guard<std::mutex> lock(guard);
  const auto k = static_cast<std::size_t>(family) - 3;
  const auto& all = families::all();
  while (added.size() <= k) {
    const std::size_t id = added.size() + 3;
    std::array<const char*, 4> names = rod;
    if (id < all.size() && all[id]->variables().size() == 4)
      for (std::size_t i = 0; i < 4; ++i) names[i] = all[id]->variables()[i].name.c_str();
    added.push_back(names);
  }
  return added[k];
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

// Design <-> vector and the resolved constants are the family's (src/model/families/).
AbsorberDesign DesignBounds::to_design(const std::vector<double>& x, const AbsorberDesign& base) const {
  return families::get(family).to_design(x, base);
}

std::vector<double> design_vector(const AbsorberDesign& d) { return families::of(d).to_vector(d); }

AbsorberDesign resolve_design(const Model& model, const AbsorberDesign& d) { return families::of(d).resolve(model, d); }

AbsorberDesign to_design(const std::vector<double>& x) { return {x[0], x[1], x[2], x[3]}; }
std::vector<double> to_vector(const AbsorberDesign& d) { return {d.m3_kg, d.c2_N_m_s_per_rad, d.rc3_m, d.r_m}; }
double added_mass_kg(const AbsorberDesign& d) { return families::of(d).added_mass_kg(d); }

}  // namespace absorber
