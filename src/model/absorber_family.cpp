#include "absorber/model/absorber_family.hpp"

#include <cmath>

#include "absorber/model/coefficients.hpp"
#include "model/families/family.hpp"
#include <stdexcept>

namespace absorber {

TmdTuning den_hartog_tuning(double mu) {
  return {1.0 / (1.0 + mu), std::sqrt(3.0 * mu / (8.0 * std::pow(1.0 + mu, 3)))};
}

TmdTuning warburton_tuning(double mu) {
  return {std::sqrt(1.0 + mu / 2.0) / (1.0 + mu),
          std::sqrt(mu * (1.0 + 3.0 * mu / 4.0) / (4.0 * (1.0 + mu) * (1.0 + mu / 2.0)))};
}

PointAbsorberConstants point_absorber_constants(const Model& model, const AbsorberDesign& design) {
  return point_absorber_constants(model, design, compute_coefficients(model, std::nullopt));
}

// Each point family resolves its own constants (src/model/families/); the rod has none.
PointAbsorberConstants point_absorber_constants(const Model& model, const AbsorberDesign& design, const Coefficients& arm) {
  const families::Family& f = families::of(design);
  std::optional<PointAbsorberConstants> k = f.point_constants(model, design, arm);
  if (!k) throw std::invalid_argument("point_absorber_constants: the family " + f.name() + " is not a point absorber");
  return *k;
}

std::optional<PointAbsorberConstants> point_constants_of(const Model& model, const AbsorberDesign& design) {
  if (families::of(design).kernel() != families::Kernel::PointMass) return std::nullopt;  // no coefficients to compute
  return point_constants_of(model, design, compute_coefficients(model, std::nullopt));
}

std::optional<PointAbsorberConstants> point_constants_of(const Model& model, const AbsorberDesign& design, const Coefficients& arm) {
  return families::of(design).point_constants(model, design, arm);
}

bool has_rod_kernel(const AbsorberDesign& design) { return families::of(design).kernel() == families::Kernel::Rod; }

}  // namespace absorber
