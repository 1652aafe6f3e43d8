// Mode shape of link 2 with the tip mass.
// References: first roots of 1 + cos cosh + mu bL (cos sinh - sin cosh) = 0 from published
// tables (Karnovsky & Lebed, Formulas for Structural Dynamics, Table 7.6); the boundary
// conditions of the clamped-free beam with a point tip mass; the Rayleigh quotient of an exact
// mode equals its eigenvalue (an invariant).
#include <gtest/gtest.h>

#include <cmath>

#include "absorber/model/model.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/model/mode_shape.hpp"

using namespace absorber;

TEST(ModeShape, FirstEigenvalueMatchesPublishedTable) {
  const double mu[] = {0.0, 0.1, 0.2, 0.5, 1.0};
  const double table[] = {1.875104, 1.722742, 1.616400, 1.419964, 1.247917};
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(first_tip_mass_eigenvalue(mu[i]), table[i], 1e-6) << "mu = " << mu[i];
    EXPECT_NEAR(tip_mass_frequency_equation(first_tip_mass_eigenvalue(mu[i]), mu[i]), 0.0, 1e-12);
  }
}

TEST(ModeShape, BoundaryConditions) {
  const double L = 1.0, mu = 0.3 / (2710 * 0.05 * 0.03 * L);
  const ModeShape m(ModeShapeKind::TipMass, L, mu);
  const double k = m.lambda() / L;
  EXPECT_NEAR(m.u(0.0), 0.0, 1e-14);   // clamped: no deflection
  EXPECT_NEAR(m.du(0.0), 0.0, 1e-14);  // clamped: no slope
  EXPECT_NEAR(m.u(L), 1.0, 1e-14);     // normalisation u1(l2) = 1
  EXPECT_NEAR(m.d2u(L), 0.0, 1e-12);   // free end, no rotary inertia: no moment
  // Shear balances the tip mass inertia: EI u'''(L) = -m_B w^2 u(L), i.e. u'''(L) = -mu L k^4 u(L).
  EXPECT_NEAR(m.d3u(L), -mu * L * std::pow(k, 4) * m.u(L), 1e-10 * std::pow(k, 3));
}

TEST(ModeShape, CantileverShapeIsTheMuZeroMode) {
  const ModeShape c(ModeShapeKind::Cantilever, 1.0, 0.5);
  EXPECT_NEAR(c.lambda(), 1.875104, 1e-6);
  EXPECT_NEAR(c.d3u(1.0), 0.0, 1e-10);  // plain free end: no shear
  EXPECT_NEAR(c.u(1.0), 1.0, 1e-14);
}

TEST(ModeShape, RayleighQuotientOfExactModeIsItsFrequency) {
  // With the strain-energy k11, k11 / (B2 + m_B u(L)^2) = lambda^4 EI / (rho2 L^4) exactly.
  const Model model = build_model([] {
    Scenario s;
    s.impact.enabled = false;
    s.absorber.enabled = false;
    s.simulation.t_end_s = 1.0;
    s.metrics.residual_window_s = 0.5;
    return s;
  }());
  const auto& a = model.scenario().arm;
  const auto& I = model.integrals();
  const double w2 = std::pow(model.mode().lambda() / a.l2_m, 4) * a.flexural_rigidity_N_m2() / a.mass_per_length_kg_m();
  EXPECT_NEAR(I.k11_N_per_m / (I.B2_kg + a.tip_mass_kg), w2, 1e-10 * w2);
  // The paper's printed form E I int(u'''' u) misses the tip-shear boundary term m_B w^2 u(L)^2.
  EXPECT_NEAR(I.k11_N_per_m - I.k11_paper_form_N_per_m, a.tip_mass_kg * w2, 1e-8 * w2);
}

TEST(ModeShape, HigherRootsOfTheFrequencyEquation) {
  // mu = 0: the clamped-free beam, 1.875104, 4.694091, 7.854757 (Euler-Bernoulli textbook values).
  EXPECT_NEAR(tip_mass_eigenvalue(0.0, 1), 1.875104, 1e-6);
  EXPECT_NEAR(tip_mass_eigenvalue(0.0, 2), 4.694091, 1e-6);
  EXPECT_NEAR(tip_mass_eigenvalue(0.0, 3), 7.854757, 1e-6);
  for (int n = 1; n <= 4; ++n) {
    const double l = tip_mass_eigenvalue(0.2, n);
    EXPECT_NEAR(tip_mass_frequency_equation(l, 0.2) / std::cosh(l), 0.0, 1e-12) << n;
    if (n > 1) EXPECT_GT(l, tip_mass_eigenvalue(0.2, n - 1) + 2.0);
  }
  // Each higher mode still satisfies the tip conditions.
  const ModeShape m(ModeShapeKind::TipMass, 1.0, 0.2, 3);
  const double k = m.lambda();
  EXPECT_NEAR(m.d2u(1.0), 0.0, 1e-9 * k * k);
  EXPECT_NEAR(m.d3u(1.0), -0.2 * std::pow(k, 4) * m.u(1.0), 1e-8 * std::pow(k, 3));
}
