// Coefficients of eqs (25)-(29), (64).
// References: identities of the printed formulas (b4 = 2 b3, eq 64's two forms of v), the rod
// inertia of docs/model.md (I_zz3 = m3 (2 rc3)^2 / 12), the 2:1 tuning rule, and B1 against an
// independent trapezoid integration of a finite-difference slope.
#include <gtest/gtest.h>

#include <cmath>

#include "absorber/model/coefficients.hpp"
#include "absorber/analysis/calibration.hpp"
#include "test_helpers.hpp"

using namespace absorber;

namespace {
const Model& default_model() {
  static const Model m = build_model(test_support::quiet_scenario(1.0));
  return m;
}
}  // namespace

TEST(Coefficients, WithoutAbsorberOnlyTheArmRemains) {
  const Model& m = default_model();
  const Coefficients c = compute_coefficients(m, std::nullopt);
  EXPECT_FALSE(c.has_absorber);
  EXPECT_DOUBLE_EQ(c.m11_kg, m.integrals().B2_kg + m.scenario().arm.tip_mass_kg);
  for (double b : {c.b1.c0, c.b1.ccos, c.b1.csin, c.b2, c.b3, c.b4, c.b5, c.b8, c.b10.c0, c.b11}) EXPECT_EQ(b, 0.0);
  // b7 = B3 + m_B l2 (u1(l2) = 1); b6 at q2 = 0 adds l1 (B4 + m_B).
  const auto& a = m.scenario().arm;
  EXPECT_NEAR(c.b7, m.integrals().B3_kg_m + a.tip_mass_kg * a.l2_m, 1e-14);
  EXPECT_NEAR(c.b6.at(0.0), c.b7 + a.l1_m * (m.integrals().B4_kg + a.tip_mass_kg), 1e-13);
}

TEST(Coefficients, PrintedIdentitiesAndTuning) {
  const Model& m = default_model();
  const AbsorberDesign d{0.1, 0.001, 0.2, 0.5};
  const Coefficients c = compute_coefficients(m, d);
  EXPECT_DOUBLE_EQ(c.b4, 2.0 * c.b3);
  EXPECT_NEAR(c.Izz3_kg_m2, 0.1 * 0.4 * 0.4 / 12.0, 1e-16);
  EXPECT_NEAR(c.m22_kg_m2, 4.0 / 3.0 * 0.1 * 0.04, 1e-16);
  EXPECT_NEAR(c.omega_beta_rad_s, c.omega_phi_rad_s / 2.0, 1e-12 * c.omega_phi_rad_s);
  EXPECT_NEAR(c.k22_N_m_per_rad, c.m22_kg_m2 * std::pow(c.omega_phi_rad_s / 2.0, 2), 1e-12 * c.k22_N_m_per_rad);
  EXPECT_NEAR(c.b5, 0.1 * m.mode().u(0.5) * 0.2, 1e-16);
  EXPECT_NEAR(c.b11, 0.1 * 0.2 * 0.5, 1e-16);
  EXPECT_NEAR(c.b10.at(0.0), 0.1 * 0.2 * (0.5 + 1.0), 1e-15);

  const NondimensionalCoefficients n = nondimensional(c, 1.0);
  EXPECT_NEAR(n.omega_phi_beta, 2.0, 1e-12);
  EXPECT_NEAR(n.v, 2.0 * n.d5 / (std::pow(n.omega_phi_beta, 3) * n.d12), 1e-12 * n.v);  // eq (64), both forms
  EXPECT_NEAR(n.eta22, 0.001 / (c.m22_kg_m2 * c.omega_beta_rad_s), 1e-15);
}

TEST(Coefficients, ExplicitStiffnessDetunes) {
  Scenario s = test_support::quiet_scenario(1.0);
  s.absorber.tuning = TuningKind::ExplicitStiffness;
  s.absorber.k22_N_m_per_rad = 50.0;
  const Model m = build_model(s);
  const Coefficients c = compute_coefficients(m, s.absorber.design);
  EXPECT_DOUBLE_EQ(c.k22_N_m_per_rad, 50.0);
  EXPECT_NEAR(c.omega_beta_rad_s, std::sqrt(50.0 / c.m22_kg_m2), 1e-12);
}

TEST(Coefficients, B1AgainstIndependentTrapezoid) {
  const Model& m = default_model();
  const int n = 200000;
  const double r = 0.6, h = r / n, e = 1e-6;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double x = i * h;
    const double slope = (m.mode().u(x + e) - m.mode().u(x - e)) / (2 * e);  // central difference
    sum += (i == 0 || i == n ? 0.5 : 1.0) * slope * slope;
  }
  EXPECT_NEAR(m.B1(r), sum * h, 1e-7);
}
