// Invariant: without damping and joint motion, eqs (25)-(26) conserve
// E = T + 1/2 k11 phi^2 + 1/2 k22 beta^2 (they are Lagrange's equations of that T and V).
// The absorber starts at 0.05 rad and the impact is large enough for the quadratic couplings
// to move energy between link and absorber, so the check covers the nonlinear terms.
#include <gtest/gtest.h>

#include <cmath>

#include "absorber/dynamics/impact.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "test_helpers.hpp"

using namespace absorber;

namespace {
double energy_drift(IntegratorKind kind) {
  Scenario s = test_support::quiet_scenario(10.5);
  s.absorber.beta0_rad = 0.05;
  s.impact.speed_m_s = 300.0;  // peak ~5 cm: the couplings are far from negligible
  s.simulation.integrator = kind;
  s.simulation.rtol = 1e-10;
  const Model m = build_model(s);
  Workspace ws(m);
  SimulateOptions o;
  o.record = true;
  const SimulationResult r = simulate(m, ws, m.default_design(), o);
  EXPECT_TRUE(r.ok) << r.failure;
  const Response& x = r.response;
  double e0 = 0, worst = 0, beta_max = 0;
  for (std::size_t i = 0; i < x.t_s.size(); ++i) {
    if (x.t_s[i] <= s.impact.time_s) continue;
    const double e = flexible_energy(r.coefficients, {x.phi1_m[i], x.phi1_rate_m_s[i], x.beta_rad[i], x.beta_rate_rad_s[i]});
    if (e0 == 0) e0 = e;
    worst = std::max(worst, std::abs(e - e0));
    beta_max = std::max(beta_max, std::abs(x.beta_rad[i]));
  }
  EXPECT_GT(beta_max, 0.1) << "the absorber must take part for this to test the couplings";
  return worst / e0;
}
}  // namespace

TEST(Energy, ConservedUndampedWithoutJointMotionCvode) { EXPECT_LT(energy_drift(IntegratorKind::CvodeAdams), 1e-6); }
TEST(Energy, ConservedUndampedWithoutJointMotionErkStep) {
  EXPECT_LT(energy_drift(IntegratorKind::ErkStepFehlberg78), 1e-6);
}
// The recorded response comes from ARKStep's Lagrange interpolant here: it is checked too.
TEST(Energy, ConservedUndampedWithoutJointMotionEveryArkStepTable) {
  for (IntegratorKind k : {IntegratorKind::Fehlberg78, IntegratorKind::PrinceDormand87, IntegratorKind::Verner87,
                           IntegratorKind::Verner98})
    EXPECT_LT(energy_drift(k), 1e-6) << to_string(k);
}
