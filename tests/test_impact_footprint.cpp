// An impact within the rod's joint footprint (|x_P - r| < b2 / 2) is simulated, not rejected: the
// object strikes the joint housing, fixed to the beam, and the impulse enters the beam at x_P.
// References: the closed forms of that model (the generalised momentum jump M dv = h, the energy
// jump h.v + 1/2 h^T M^-1 h, and the rod's rate jump through the coupling -b5 beta), and the
// continuity of the simulated response as x_P crosses the footprint's edge (the same model just
// outside, where impacts were always simulated).
#include <gtest/gtest.h>

#include <cmath>

#include "absorber/analysis/calibration.hpp"
#include "absorber/dynamics/impact.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/search/objective.hpp"
#include "dynamics/exact_model.hpp"
#include "test_helpers.hpp"

using namespace absorber;

namespace {

// Table 1 with the paper's motion, the impact calibrated to the 0.0881 m peak (the robust
// search's nominal), 30 s horizon; the impact point given.
Model model_hit_at(const std::string& kind, double xp_m, double t_end_s = 30.0) {
  Scenario s;
  s.model = kind;
  s.impact.target_peak_m = 0.0881;
  s.impact.position_m = xp_m;
  s.simulation.t_end_s = t_end_s;
  return build_model(s);
}

AbsorberDesign rod_at(double r_m) { return AbsorberDesign{0.1, 0.0005, 0.2, r_m}; }

}  // namespace

TEST(Footprint, AnImpactOnTheJointIsSimulatedInBothModels) {
  const AbsorberDesign d = rod_at(0.6);
  for (const char* kind : {"paper", "exact"}) {
    const Model m = model_hit_at(kind, 0.6, 15.0);
    EXPECT_TRUE(impact_on_joint_housing(m, d)) << kind;
    EXPECT_FALSE(design_rejection(m, d).has_value()) << kind << ": " << design_rejection(m, d).value_or("");
    Workspace ws(m);
    const SimulationResult r = simulate(m, ws, d);
    ASSERT_TRUE(r.ok) << kind << ": " << r.failure;
    // The impulse moved the link: its peak is of the calibrated order (0.0881 m at the tip for a
    // tip impact; u1(0.6) ~ 0.3 of it here), not zero.
    EXPECT_GT(r.metrics.peak_endpoint_deflection_m, 0.005) << kind;
  }
  // The footprint is b2 wide: 1 mm outside it is not on the housing.
  const Model out = model_hit_at("paper", 0.6 + 0.5 * 0.03 + 0.001, 15.0);
  EXPECT_FALSE(impact_on_joint_housing(out, d));
}

TEST(Footprint, MomentumAndEnergyJumpsOnTheHousingAreTheModelsClosedForms) {
  const AbsorberDesign d = rod_at(0.6);
  const Model m = model_hit_at("paper", 0.6);
  const Coefficients c = compute_coefficients(m, d);
  const FlexState before{0.004, -0.05, 0.3, 0.7};  // beta off zero: the coupling -b5 beta acts
  FlexState x = before;
  const ImpactOutcome out = apply_impact(m, c, JointState{}, x);
  // h: the beam's partial velocity at x_P (perpendicular impact: u1(x_P), minus the axial
  // shortening's x-part which a perpendicular impulse does not see), none on beta.
  EXPECT_NEAR(out.h(2), out.impulse_N_s * m.mode().u(0.6), 1e-15);
  EXPECT_EQ(out.h(3), 0.0);
  const Eigen::Matrix2d M = flexible_mass_matrix(c, before);
  const Eigen::Vector2d dv(x.phi_rate_m_s - before.phi_rate_m_s, x.beta_rate_rad_s - before.beta_rate_rad_s);
  const Eigen::Vector2d hII = out.h.tail<2>();
  EXPECT_LT((M * dv - hII).cwiseAbs().maxCoeff(), 1e-14);
  // The rod moves with its joint: m21 dphi + m22 dbeta = 0, so dbeta = b5 beta dphi / m22.
  EXPECT_NEAR(dv(1), c.b5 * before.beta_rad * dv(0) / c.m22_kg_m2, 1e-12 * std::abs(dv(1)));
  EXPECT_NE(dv(1), 0.0);
  // Energy: T(v + dv) - T(v) = h.v + 1/2 h^T M^-1 h (the potential does not jump).
  const Eigen::Vector2d v(before.phi_rate_m_s, before.beta_rate_rad_s);
  const double jump = flexible_energy(c, x) - flexible_energy(c, before);
  const double closed = hII.dot(v) + 0.5 * hII.dot(M.ldlt().solve(hII));
  EXPECT_NEAR(jump, closed, 1e-12 * std::abs(closed));
}

TEST(Footprint, ExactModelMomentumJumpOnTheHousingEqualsH) {
  const AbsorberDesign d = rod_at(0.6);
  const Model m = model_hit_at("exact", 0.6);
  const ExactArm arm(m, d);
  const int n = arm.dofs();
  std::vector<double> eta(static_cast<std::size_t>(n), 0.0), rate(static_cast<std::size_t>(n), 0.0);
  eta[0] = 0.004;
  eta[static_cast<std::size_t>(n - 1)] = 0.3;  // beta
  rate[0] = -0.05;
  const std::vector<double> before = rate;
  const ImpactOutcome out = arm.apply_impact(JointState{}, eta.data(), rate.data());
  Eigen::VectorXd dv(n);
  for (int i = 0; i < n; ++i) dv(i) = rate[static_cast<std::size_t>(i)] - before[static_cast<std::size_t>(i)];
  const Eigen::VectorXd residual = arm.flexible_mass_matrix(eta.data()) * dv - out.h.tail(n);
  EXPECT_LT(residual.cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_EQ(out.h(n + 1), 0.0);  // no partial velocity on beta: the rod is not struck on its body
  EXPECT_NE(dv(n - 1), 0.0);     // yet it moves with its joint, through the mass matrix
  // Energy: h.v + 1/2 h^T M^-1 h, with the exact model's own energy function.
  const Eigen::MatrixXd M = arm.flexible_mass_matrix(eta.data());
  const Eigen::VectorXd hf = out.h.tail(n);
  const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(before.data(), n);
  const double closed = hf.dot(v) + 0.5 * hf.dot(M.ldlt().solve(hf));
  EXPECT_NEAR(arm.energy(eta.data(), rate.data()) - arm.energy(eta.data(), before.data()), closed, 1e-10 * std::abs(closed));
}

TEST(Footprint, ResponseIsContinuousAcrossTheFootprintsEdge) {
  // The old rule refused |x_P - r| < b2 / 2. Just inside and just outside the edge must give the
  // same response to O(eps): the same impulse at points 2 eps apart.
  const AbsorberDesign d = rod_at(0.6);
  const double edge = 0.6 - 0.5 * 0.03, eps = 1e-5;
  for (const char* kind : {"paper", "exact"}) {
    const Model in = model_hit_at(kind, edge + eps), out = model_hit_at(kind, edge - eps);
    ASSERT_TRUE(impact_on_joint_housing(in, d));
    ASSERT_FALSE(impact_on_joint_housing(out, d));
    Workspace wi(in), wo(out);
    const SimulationResult a = simulate(in, wi, d), b = simulate(out, wo, d);
    ASSERT_TRUE(a.ok && b.ok) << kind;
    const double ta = a.metrics.attenuation.time_s, tb = b.metrics.attenuation.time_s;
    EXPECT_NEAR(ta, tb, 1e-3 * tb) << kind;
    EXPECT_NEAR(a.metrics.peak_endpoint_deflection_m, b.metrics.peak_endpoint_deflection_m, 1e-3 * b.metrics.peak_endpoint_deflection_m) << kind;
    EXPECT_NEAR(a.metrics.decay_integral_m2_s, b.metrics.decay_integral_m2_s, 1e-3 * b.metrics.decay_integral_m2_s) << kind;
    EXPECT_NEAR(a.impact.dphi_rate_m_s, b.impact.dphi_rate_m_s, 1e-3 * std::abs(b.impact.dphi_rate_m_s)) << kind;
  }
}
