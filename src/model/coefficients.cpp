#include "absorber/model/coefficients.hpp"
#include "absorber/model/absorber_family.hpp"

#include <cmath>

namespace absorber {

double TrigCoefficient::at(double q2) const { return at(std::cos(q2), std::sin(q2)); }

Coefficients compute_coefficients(const Model& model, const std::optional<AbsorberDesign>& design) {
  const Scenario& s = model.scenario();
  const ArmParameters& arm = s.arm;
  const ModeIntegrals& I = model.integrals();
  const double l1 = arm.l1_m, l2 = arm.l2_m, mB = arm.tip_mass_kg, uL = I.u1_tip;

  Coefficients c;
  c.u1_tip = uL;
  c.k11_N_per_m = I.k11_N_per_m;
  c.m11_kg = I.B2_kg + mB * uL * uL;
  // Terms of the arm alone (no m3 factor) in b6, b7, b9.
  c.b6 = {I.B3_kg_m + mB * uL * l2, l1 * I.B4_kg + mB * uL * l1, 0.0};
  c.b7 = I.B3_kg_m + mB * uL * l2;
  c.b9 = {0.0, 0.0, l1 * I.B4_kg};

  if (design && has_rod_kernel(*design)) {  // a point absorber (tmd, nes): the link's own coefficients
    const AbsorberDesign& d = *design;
    const double m3 = d.m3_kg, rc = d.rc3_m, r = d.r_m;
    c.has_absorber = true;
    c.design = d;
    c.u1r = model.mode().u(r);
    c.beta_r_per_m = model.mode().du(r);  // eq (22)
    c.B1r_per_m = model.B1(r);
    const double ur = c.u1r, br = c.beta_r_per_m, B1r = c.B1r_per_m;
    // Eqs (25)-(26) as printed; rod of length 2 rc3 (docs/model.md).
    c.m11_kg += m3 * (ur * ur + br * br * rc * rc);
    c.b1 = {m3 * rc * (br * br * r - B1r), m3 * l1 * br * br * rc, m3 * l1 * B1r};
    c.b2 = m3 * rc * (br * br * r - B1r);
    c.b3 = m3 * br * rc * (ur * br - B1r);
    c.b4 = 2.0 * m3 * br * rc * (ur * br - B1r);
    c.b5 = m3 * ur * rc;
    c.b6.c0 += m3 * (ur * r + br * rc * rc);
    c.b6.ccos += m3 * l1 * ur;
    c.b6.csin += -m3 * l1 * br * rc;
    c.b7 += m3 * (ur * r + br * rc * rc);
    c.b8 = m3 * rc * (ur - br * r);
    c.b9.csin += m3 * l1 * ur;
    c.b9.ccos += m3 * l1 * br * rc;
    c.b10 = {m3 * rc * r, m3 * rc * l1, 0.0};
    c.b11 = m3 * rc * r;
    c.Izz3_kg_m2 = m3 * (2.0 * rc) * (2.0 * rc) / 12.0;
    c.m22_kg_m2 = c.Izz3_kg_m2 + m3 * rc * rc;
    c.c22_N_m_s_per_rad = d.c2_N_m_s_per_rad;
  }
  c.omega_phi_rad_s = std::sqrt(c.k11_N_per_m / c.m11_kg);
  c.c11_N_s_per_m = 2.0 * arm.damping_ratio(0) * std::sqrt(c.k11_N_per_m * c.m11_kg);
  if (c.has_absorber) {
    // 2:1 tuning to this model's own linear omega_phi (m11 includes the absorber).
    if (s.absorber.tuning == TuningKind::FrequencyRatio) {
      const double wb = c.omega_phi_rad_s / s.absorber.frequency_ratio;
      c.k22_N_m_per_rad = c.m22_kg_m2 * wb * wb;
    } else {
      c.k22_N_m_per_rad = s.absorber.k22_N_m_per_rad;
    }
    c.omega_beta_rad_s = std::sqrt(c.k22_N_m_per_rad / c.m22_kg_m2);
  }
  return c;
}

NondimensionalCoefficients nondimensional(const Coefficients& c, double l2) {
  NondimensionalCoefficients n;
  const double m11 = c.m11_kg, m22 = c.m22_kg_m2, wb = c.omega_beta_rad_s;
  auto scaled = [](const TrigCoefficient& t, double f) { return TrigCoefficient{t.c0 * f, t.ccos * f, t.csin * f}; };
  n.d1 = scaled(c.b1, 1.0 / m11);
  n.d2 = c.b2 / m11;
  n.d3 = c.b3 * l2 / m11;
  n.d4 = l2 * c.b4 / m11;
  n.d5 = c.b5 / (m11 * l2);
  n.d6 = scaled(c.b6, 1.0 / (m11 * l2));
  n.d7 = c.b7 / (m11 * l2);
  n.d8 = c.b8 / (m11 * l2);
  n.d9 = scaled(c.b9, 1.0 / (m11 * l2));
  if (c.has_absorber) {
    n.d10 = scaled(c.b10, 1.0 / m22);
    n.d11 = c.b11 / m22;
    n.d12 = l2 * c.b5 / m22;
    n.eta11 = c.c11_N_s_per_m / (m11 * wb);
    n.eta22 = c.c22_N_m_s_per_rad / (m22 * wb);
    n.omega_phi_beta = c.omega_phi_rad_s / wb;
    // Eq (64), the second form: 2 m22 / (m11 l2^2 omega_phi_beta^3) (equal to 2 d5 / (w^3 d12)).
    n.v = 2.0 * m22 / (m11 * l2 * l2 * std::pow(n.omega_phi_beta, 3));
  }
  return n;
}

}  // namespace absorber
