// The design space: each family's variables, the box, design <-> vector.
#include "absorber/search/optimize.hpp"

#include <deque>
#include <mutex>
#include <stdexcept>

#include "absorber/model/paper.hpp"
#include "model/families/family.hpp"

namespace absorber {

const std::vector<const char*>& variable_names(AbsorberFamily family) {
  // The family's own names (they live as long as the family, i.e. the program), cached per id
  // so that the references handed out stay valid; a deque: growing it moves no element.
  static std::deque<std::vector<const char*>> cache;
  static std::mutex guard;
  const std::lock_guard<std::mutex> lock(guard);
  const auto k = static_cast<std::size_t>(family);
  const families::Family& f = families::get(family);  // std::out_of_range for an unknown id
  while (cache.size() <= k) cache.emplace_back();
  if (cache[k].empty())
    for (const families::Variable& v : f.variables()) cache[k].push_back(v.name.c_str());
  return cache[k];
}

const char* variable_unit(const std::string& name) {
  if (name == "m3_kg" || name == "m_kg") return "kg";
  if (name == "c2_N_m_s_per_rad") return "N m s/rad";
  if (name == "rc3_m" || name == "r_m") return "m";
  if (name == "k3_N_per_m3") return "N/m^3";
  if (name == "c_N_s_per_m") return "N s/m";
  return "1";
}

DesignBounds DesignBounds::defaults(AbsorberFamily family) {
  DesignBounds b;
  b.family = family;
  b.ranges.clear();
  for (const families::Range& r : families::get(family).default_box()) b.ranges.push_back({r.lower, r.upper});
  return b;
}

const VariableRange& DesignBounds::range(const std::string& name) const {
  const auto& names = variable_names(family);
  for (std::size_t k = 0; k < names.size() && k < ranges.size(); ++k)
    if (name == names[k]) return ranges[k];
  throw std::invalid_argument("DesignBounds::range: the family " + to_string(family) + " has no variable " + name);
}

VariableRange& DesignBounds::range(const std::string& name) {
  return const_cast<VariableRange&>(static_cast<const DesignBounds&>(*this).range(name));
}

Box DesignBounds::box() const {
  Box b;
  for (const VariableRange& r : ranges) {
    b.lower.push_back(r.lower);
    b.upper.push_back(r.upper);
  }
  return b;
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
