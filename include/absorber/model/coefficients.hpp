#pragma once
// Coefficients of eqs (25)-(26) for one design, and the nondimensional ones of eqs (28)-(29), (64).
#include <optional>

#include "absorber/model/model.hpp"

namespace absorber {

// A coefficient that depends on q2 as c0 + ccos cos(q2) + csin sin(q2) (b1, b6, b9, b10).
struct TrigCoefficient {
  double c0 = 0.0, ccos = 0.0, csin = 0.0;
  double at(double cos_q2, double sin_q2) const { return c0 + ccos * cos_q2 + csin * sin_q2; }
  double at(double q2) const;
};

struct Coefficients {
  bool has_absorber = false;
  AbsorberDesign design;  // meaningful when has_absorber
  // Mode-shape values at the mounting point r and at the tip.
  double u1r = 0.0, beta_r_per_m = 0.0, B1r_per_m = 0.0, u1_tip = 1.0;
  double m11_kg = 0.0, c11_N_s_per_m = 0.0, k11_N_per_m = 0.0;
  double m22_kg_m2 = 1.0, c22_N_m_s_per_rad = 0.0, k22_N_m_per_rad = 0.0;
  double Izz3_kg_m2 = 0.0;
  TrigCoefficient b1, b6, b9, b10;
  double b2 = 0.0, b3 = 0.0, b4 = 0.0, b5 = 0.0, b7 = 0.0, b8 = 0.0, b11 = 0.0;
  double omega_phi_rad_s = 0.0;   // sqrt(k11 / m11), m11 with the absorber
  double omega_beta_rad_s = 0.0;  // sqrt(k22 / m22)
};

// nullopt design = arm without absorber (m3 = 0: every b with an m3 factor vanishes); so is a
// point design (tmd, nes), whose own constants are point_absorber_constants (absorber_family.hpp).
Coefficients compute_coefficients(const Model& model, const std::optional<AbsorberDesign>& design);

// Eqs (28)-(29): d1..d12 (d1, d6, d9, d10 depend on q2), eta11, eta22, omega_phi_beta; v of eq (64).
struct NondimensionalCoefficients {
  TrigCoefficient d1, d6, d9, d10;
  double d2 = 0, d3 = 0, d4 = 0, d5 = 0, d7 = 0, d8 = 0, d11 = 0, d12 = 0;
  double eta11 = 0, eta22 = 0, omega_phi_beta = 0, v = 0;
};
NondimensionalCoefficients nondimensional(const Coefficients& c, double l2_m);

}  // namespace absorber
