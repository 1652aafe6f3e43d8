// The fast exact model (inertia invariants, floating_frame.hpp) against its oracle, ExactArm's
// automatic differentiation over every mass point: mass matrix, accelerations (which contain every
// generalised force) and energy at random states agree to 1e-10 relative, with prescribed joints and
// with free joints (the whole arm's mass matrix of eq 18 and the impact's partial velocities, which
// are all that the three impact modes use, too), for N = 1, 2, 3 modes,
// with and without the absorber, with the pulse force on and off, and with the rod far out of
// the small-angle range (beta up to 3 rad, slopes up to 0.3), and for the point absorbers (tmd,
// nes: one mass on the beam's normal, strokes up to 0.3 m).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dynamics/exact_model.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/model/model.hpp"
#include "dynamics/floating_frame.hpp"
#include "test_helpers.hpp"

using namespace absorber;

namespace {

struct Case {
  int modes;
  bool absorber;
  ModeShapeKind shape;
  AbsorberFamily family = AbsorberFamily::Rod2to1;
};

Scenario scenario_for(const Case& c) {
  Scenario s = test_support::quiet_scenario();
  s.model = "exact";
  s.modes = c.modes;
  s.mode_shape = c.shape;
  s.arm.link_damping_ratio = 0.01;  // so that the damping matrix is checked as well
  s.absorber.design.c2_N_m_s_per_rad = 0.0007;
  s.impact.direction_x2 = 0.6;  // an oblique pulse: both components of its direction
  s.impact.direction_y2 = 0.8;
  s.impact.position_m = 0.83;
  s.absorber.design.family = c.family;
  s.absorber.design.point.m_kg = 0.07;
  s.absorber.design.point.r_m = 0.77;
  s.absorber.design.point.c_N_s_per_m = 0.3;
  s.absorber.design.point.k3_N_per_m3 = 2e5;
  return s;
}

double rel(double a, double b, double scale) { return std::abs(a - b) / scale; }

void compare(const Case& c, unsigned seed) {
  const Model model = build_model(scenario_for(c));
  const std::optional<AbsorberDesign> design =
      c.absorber ? std::optional<AbsorberDesign>(model.default_design().value()) : std::nullopt;
  const ExactArm oracle(model, design);
  const detail::FloatingFrameArm fast(oracle);
  const int W = oracle.dofs();
  ASSERT_EQ(fast.dofs(), W);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> eta(W), eta_d(W), a_fast(W), a_slow(W);
    for (int i = 0; i < c.modes; ++i) {
      eta[i] = 0.15 * U(rng) / (i + 1);  // tip deflections up to 0.15 m: slopes up to ~0.3
      eta_d[i] = 30.0 * U(rng) / (i + 1);
    }
    const bool point = c.family != AbsorberFamily::Rod2to1;
    eta[W - 1] = (point ? 0.3 : 3.0) * U(rng);  // a stroke [m] or beta [rad]
    eta_d[W - 1] = (point ? 5.0 : 50.0) * U(rng);
    JointState j;
    j.q1 = U(rng);
    j.q2 = U(rng);
    j.q1_rate = 2.0 * U(rng);
    j.q2_rate = 2.0 * U(rng);
    j.q1_acc = 5.0 * U(rng);
    j.q2_acc = 5.0 * U(rng);
    const double pulse = trial % 2 ? 20.0 * U(rng) : 0.0;

    const Eigen::MatrixXd Mo = oracle.flexible_mass_matrix(eta.data());
    std::vector<double> Mf(W * W);
    fast.mass_matrix(eta.data(), Mf.data());
    const double mscale = Mo.cwiseAbs().maxCoeff();
    for (int a = 0; a < W; ++a)
      for (int b = 0; b < W; ++b) EXPECT_LT(rel(Mf[a * W + b], Mo(a, b), mscale), 1e-10) << "M(" << a << "," << b << ")";

    std::string e1, e2;
    ASSERT_TRUE(oracle.accelerations(j, eta.data(), eta_d.data(), pulse, a_slow.data(), &e1)) << e1;
    ASSERT_TRUE(fast.accelerations(j, eta.data(), eta_d.data(), pulse, a_fast.data(), &e2)) << e2;
    double ascale = 0.0;
    for (int a = 0; a < W; ++a) ascale = std::max(ascale, std::abs(a_slow[a]));
    for (int a = 0; a < W; ++a) EXPECT_LT(rel(a_fast[a], a_slow[a], ascale), 1e-10) << "accel " << a << " trial " << trial;

    const double Eo = oracle.energy(eta.data(), eta_d.data()), Ef = fast.energy(eta.data(), eta_d.data());
    EXPECT_LT(rel(Ef, Eo, std::abs(Eo)), 1e-10);

    // Free joints: chi = (q1, q2, eta), the whole arm's mass matrix (that of eq 18), the impact's
    // partial velocities, the accelerations under joint torques, the energy.
    const int n = W + 2;
    std::vector<double> chi(n), chi_d(n), af(n), ao(n), Mf_arm(n * n), hf(n);
    chi[0] = j.q1;
    chi[1] = j.q2;
    chi_d[0] = j.q1_rate;
    chi_d[1] = j.q2_rate;
    for (int i = 0; i < W; ++i) {
      chi[2 + i] = eta[i];
      chi_d[2 + i] = eta_d[i];
    }
    const Eigen::MatrixXd Mo_arm = oracle.arm_mass_matrix(j.q1, j.q2, eta.data());
    fast.arm_mass_matrix(j.q2, eta.data(), Mf_arm.data());
    const double ms = Mo_arm.cwiseAbs().maxCoeff();
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) EXPECT_LT(rel(Mf_arm[a * n + b], Mo_arm(a, b), ms), 1e-10) << "arm M(" << a << "," << b << ")";
    const Eigen::VectorXd ho = oracle.impulse_partials(j.q1, j.q2, eta.data());
    fast.impulse_partials(j.q2, eta.data(), hf.data());
    for (int a = 0; a < n; ++a) EXPECT_LT(rel(hf[a], ho(a), ho.cwiseAbs().maxCoeff()), 1e-10) << "impulse partial " << a;
    const double tau[2] = {3.0 * U(rng), 3.0 * U(rng)};
    ASSERT_TRUE(oracle.free_accelerations(chi.data(), chi_d.data(), tau, pulse, ao.data(), &e1)) << e1;
    ASSERT_TRUE(fast.free_accelerations(chi.data(), chi_d.data(), tau, pulse, af.data(), &e2)) << e2;
    double fscale = 0.0;
    for (int a = 0; a < n; ++a) fscale = std::max(fscale, std::abs(ao[a]));
    for (int a = 0; a < n; ++a) EXPECT_LT(rel(af[a], ao[a], fscale), 1e-10) << "free accel " << a << " trial " << trial;
    const double Fo = oracle.free_energy(chi.data(), chi_d.data()), Ff = fast.free_energy(chi.data(), chi_d.data());
    EXPECT_LT(rel(Ff, Fo, std::abs(Fo)), 1e-10);
  }
}

}  // namespace

TEST(FloatingFrame, AgreesWithTheAutomaticDifferentiationOracle) {
  unsigned seed = 1;
  for (int modes : {1, 2, 3})
    for (bool absorber : {true, false})
      for (ModeShapeKind shape : {ModeShapeKind::TipMass, ModeShapeKind::Cantilever}) {
        SCOPED_TRACE("modes " + std::to_string(modes) + (absorber ? " with" : " without") + " absorber");
        compare({modes, absorber, shape}, seed++);
      }
  for (AbsorberFamily f : {AbsorberFamily::Tmd, AbsorberFamily::Nes})
    for (int modes : {1, 3}) {
      SCOPED_TRACE(to_string(f) + ", modes " + std::to_string(modes));
      compare({modes, true, ModeShapeKind::TipMass, f}, seed++);
    }
}
