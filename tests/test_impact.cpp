// The impact, eq (18). References: the momentum balance itself (generalised momentum after minus
// before equals h, in each mode), the partial velocities of the endpoint for a perpendicular
// tip impact (closed form), and for the finite pulse the closed-form residual amplitude of an
// undamped oscillator after a rectangular pulse, 2 |sin(w T / 2)| / (w T) of the impulsive one.
#include <gtest/gtest.h>

#include <cmath>

#include "absorber/dynamics/impact.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "test_helpers.hpp"

using namespace absorber;

namespace {
Model model_with(ImpactMode mode, double pulse_s = 0.05, bool absorber = true) {
  Scenario s = test_support::quiet_scenario(2.0);
  s.impact.mode = mode;
  s.impact.pulse_duration_s = pulse_s;
  s.absorber.enabled = absorber;
  return build_model(s);
}
}  // namespace

TEST(Impact, PartialVelocitiesOfThePerpendicularTipImpact) {
  const Model m = model_with(ImpactMode::JointsLocked);
  const double q2 = 0.1;
  const Eigen::Vector4d h = impulse_partials(m, q2, FlexState{});
  EXPECT_NEAR(h(0), std::cos(q2) * 1.0 + 1.0, 1e-15);  // l1 cos q2 + l2
  EXPECT_NEAR(h(1), 1.0, 1e-15);                       // l2
  EXPECT_NEAR(h(2), 1.0, 1e-15);                       // u1(l2)
  EXPECT_EQ(h(3), 0.0);
}

TEST(Impact, JointsLockedMomentumJumpEqualsH) {
  const Model m = model_with(ImpactMode::JointsLocked);
  const Coefficients c = compute_coefficients(m, m.default_design());
  FlexState x{0.01, 0.2, 0.3, -1.0};  // off the origin so that the b4 and b5 couplings act
  const Eigen::Vector2d before = flexible_momentum(c, x);
  const ImpactOutcome out = apply_impact(m, c, JointState{}, x);
  const Eigen::Vector2d jump = flexible_momentum(c, x) - before;
  EXPECT_NEAR(jump(0), out.h(2), 1e-14);
  EXPECT_NEAR(jump(1), out.h(3), 1e-14);
  EXPECT_NEAR(out.impulse_N_s, 0.05 * 0.3, 1e-15);
  EXPECT_NE(out.dbeta_rate_rad_s, 0.0);  // the coupling -b5 beta passes part of it to the absorber
}

TEST(Impact, FullEq18MomentumJumpEqualsH) {
  const Model m = model_with(ImpactMode::Full);
  const Coefficients c = compute_coefficients(m, m.default_design());
  FlexState x{0.01, 0.2, 0.3, -1.0};
  JointState j;
  j.q2 = 0.1;
  const FlexState before = x;
  const ImpactOutcome out = apply_impact(m, c, j, x);
  const Eigen::Vector4d dchi(out.dq1_rate_rad_s, out.dq2_rate_rad_s, x.phi_rate_m_s - before.phi_rate_m_s,
                             x.beta_rate_rad_s - before.beta_rate_rad_s);
  const Eigen::Vector4d residual = arm_mass_matrix(m, c, j.q2, before) * dchi - out.h;
  EXPECT_LT(residual.cwiseAbs().maxCoeff(), 1e-14);
  // Kelvin's theorem: a constraint can only lower the energy a given impulse imparts, so the
  // impact with free joints imparts at least as much as with joints locked.
  FlexState y = before;
  const Model ml = model_with(ImpactMode::JointsLocked);
  const Coefficients cl = compute_coefficients(ml, ml.default_design());
  const ImpactOutcome locked = apply_impact(ml, cl, j, y);
  const Eigen::Matrix4d M = arm_mass_matrix(m, c, j.q2, before);
  const double e_free = 0.5 * dchi.dot(M * dchi);
  const Eigen::Vector2d dl(locked.dphi_rate_m_s, locked.dbeta_rate_rad_s);
  const double e_locked = 0.5 * dl.dot(flexible_mass_matrix(cl, before) * dl);
  EXPECT_GT(e_free, e_locked);
  EXPECT_NEAR(e_free, 0.5 * out.h.dot(M.ldlt().solve(out.h)), 1e-12 * e_free);
}

TEST(Impact, ArmMassMatrixIsSymmetricPositiveDefinite) {
  const Model m = model_with(ImpactMode::Full);
  const Coefficients c = compute_coefficients(m, m.default_design());
  const Eigen::Matrix4d M = arm_mass_matrix(m, c, 0.3, FlexState{0.001, 0, 0.01, 0});
  EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(M).eigenvalues().minCoeff(), 0.0);
}

namespace {
// Amplitude of the free vibration after the impact, no absorber, no joint motion.
double free_amplitude(ImpactMode mode, double pulse_s) {
  const Model m = model_with(mode, pulse_s, false);
  Workspace ws(m);
  const SimulationResult r = simulate(m, ws, std::nullopt);
  EXPECT_TRUE(r.ok) << r.failure;
  return r.metrics.residual_deflection_m;  // the last 0.5 s: after any pulse
}
}  // namespace

TEST(Impact, ShortPulseEqualsImpulse) {
  const double impulsive = free_amplitude(ImpactMode::JointsLocked, 0.05);
  EXPECT_NEAR(free_amplitude(ImpactMode::Pulse, 1e-5) / impulsive, 1.0, 1e-4);
}

TEST(Impact, RectangularPulseAmplitudeClosedForm) {
  const Model m = model_with(ImpactMode::Pulse, 0.05, false);
  const double w = compute_coefficients(m, std::nullopt).omega_phi_rad_s, T = 0.05;
  const double impulsive = free_amplitude(ImpactMode::JointsLocked, T);
  const double expected = 2.0 * std::abs(std::sin(w * T / 2.0)) / (w * T);
  EXPECT_NEAR(free_amplitude(ImpactMode::Pulse, T) / impulsive, expected, 1e-4);
}
