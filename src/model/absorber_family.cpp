#include "absorber/model/absorber_family.hpp"

#include <cmath>

#include "absorber/model/coefficients.hpp"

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

PointAbsorberConstants point_absorber_constants(const Model& model, const AbsorberDesign& design, const Coefficients& arm) {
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
  if (design.family == AbsorberFamily::Nes) {
    k.tuning = "nes";
    k.k3_N_per_m3 = p.k3_N_per_m3;
    k.c_N_s_per_m = p.c_N_s_per_m.value_or(kNesDefaultDamping_N_s_per_m);
    return k;
  }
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

}  // namespace absorber
