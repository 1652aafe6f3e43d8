// The exact-kinematics model against independent references:
// - its second-order Taylor coefficients, computed numerically from its own Lagrange residual,
//   against the paper's printed m11, k11, m22, b1..b11: equal where the paper is complete, and
//   where it is not, different by exactly the terms the exact kinematics adds (formulas below);
// - energy conservation (Lagrange's equations of a conservative system);
// - Euler-Bernoulli frequencies with the tip mass (roots of the frequency equation), exactly
//   with the exact shapes and from above (Rayleigh-Ritz) with cantilever shapes;
// - the momentum balance of eq (18) with its own mass matrix;
// - small-amplitude envelopes against the paper model within 1 %.
#include <gtest/gtest.h>

#include <cmath>

#include "absorber/model/coefficients.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "dynamics/exact_model.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "test_helpers.hpp"

using namespace absorber;

namespace {

Scenario exact_scenario(double t_end = 3.0) {
  Scenario s = test_support::quiet_scenario(t_end);
  s.model = "exact";
  return s;
}

struct Taylor {
  const ExactArm& arm;
  double q2;
  // Residual component `comp` with every argument zero but the named ones.
  double F(int comp, std::initializer_list<std::pair<const char*, double>> args) const {
    JointState j;
    j.q2 = q2;
    double e[2] = {0, 0}, ed[2] = {0, 0}, edd[2] = {0, 0};
    for (const auto& [name, v] : args) {
      const std::string n = name;
      if (n == "phi") e[0] = v;
      if (n == "beta") e[1] = v;
      if (n == "phid") ed[0] = v;
      if (n == "betad") ed[1] = v;
      if (n == "phidd") edd[0] = v;
      if (n == "betadd") edd[1] = v;
      if (n == "q1d") j.q1_rate = v;
      if (n == "q2d") j.q2_rate = v;
      if (n == "q1dd") j.q1_acc = v;
      if (n == "q2dd") j.q2_acc = v;
    }
    return arm.residual(j, e, ed, edd)(comp);
  }
  static constexpr double h = 1e-4;
  double d1(int c, const char* a) const { return (F(c, {{a, h}}) - F(c, {{a, -h}})) / (2 * h); }
  double d2(int c, const char* a) const { return (F(c, {{a, h}}) - 2 * F(c, {}) + F(c, {{a, -h}})) / (h * h); }
  double mixed(int c, const char* a, const char* b) const {
    return (F(c, {{a, h}, {b, h}}) - F(c, {{a, h}, {b, -h}}) - F(c, {{a, -h}, {b, h}}) + F(c, {{a, -h}, {b, -h}})) / (4 * h * h);
  }
};

}  // namespace

TEST(ExactModel, TaylorCoefficientsAgainstThePaper) {
  const Model m = build_model(exact_scenario());
  const AbsorberDesign d{0.1, 0.001, 0.2, 0.5};
  const ExactArm arm(m, d);
  const Coefficients c = compute_coefficients(m, d);
  const auto& a = m.scenario().arm;
  const double rho2 = a.mass_per_length_kg_m();
  const double intB1 = integrate(m.rule(), 0.0, a.l2_m, [&](double x) { return m.B1(x); });
  const double tol = 2e-5;  // finite-difference error of the second derivatives
  auto rel = [](double x, double ref, double t) { EXPECT_NEAR(x, ref, t * std::max(1.0, std::abs(ref))); };
  for (double q2 : {0.0, 0.3}) {
    const Taylor T{arm, q2};
    const double cq = std::cos(q2), sq = std::sin(q2);
    // Equal to the printed coefficients.
    rel(T.d1(0, "phi"), c.k11_N_per_m, 1e-9);
    rel(T.d1(1, "betadd"), c.m22_kg_m2, 1e-9);
    rel(-T.mixed(0, "phi", "q2dd"), c.b2, tol);
    rel(-0.5 * T.d2(0, "phid"), c.b3, tol);
    rel(-T.mixed(0, "phi", "phidd"), c.b4, tol);
    rel(-0.5 * T.d2(0, "betad"), c.b5, tol);
    rel(-T.mixed(0, "beta", "betadd"), c.b5, tol);
    rel(-T.mixed(1, "beta", "phidd"), c.b5, tol);
    rel(-0.5 * T.d2(0, "q2d"), c.b8, tol);
    rel(-T.mixed(1, "beta", "q1dd"), c.b10.at(cq, sq), tol);
    rel(-T.mixed(1, "beta", "q2dd"), c.b11, tol);
    // Different, by what the exact kinematics adds:
    // the rod's own rotary inertia I_zz3 about the slope rotation (m11, b6, b7);
    const double izz_br = c.Izz3_kg_m2 * c.beta_r_per_m;
    rel(T.d1(0, "phidd"), c.m11_kg + izz_br * c.beta_r_per_m, 1e-9);
    rel(T.d1(0, "q1dd"), c.b6.at(cq, sq) + izz_br, 1e-9);
    rel(T.d1(0, "q2dd"), c.b7 + izz_br, 1e-9);
    // the foreshortening of the beam and the tip mass under joint 1's acceleration (b1);
    rel(-T.mixed(0, "phi", "q1dd"), c.b1.at(cq, sq) + a.l1_m * sq * (rho2 * intB1 + a.tip_mass_kg * m.B1(a.l2_m)), tol);
    // the tip mass's share of joint 1's centrifugal term (b9: the paper has it in b6, not b9);
    rel(-0.5 * T.d2(0, "q1d"), c.b8 - (c.b9.at(cq, sq) + a.tip_mass_kg * a.l1_m * sq), tol);
    // and terms the paper leaves out altogether: the link's centrifugal stiffness change and the
    // absorber's centrifugal stiffness about the beam axis, both proportional to (q1d + q2d)^2.
    const double centrifugal_phi =
        (T.F(0, {{"phi", 1e-4}, {"q2d", 1.0}}) - T.F(0, {{"phi", -1e-4}, {"q2d", 1.0}})) / 2e-4 - c.k11_N_per_m;
    EXPECT_GT(std::abs(centrifugal_phi), 0.01);
    const double centrifugal_beta =
        (T.F(1, {{"beta", 1e-4}, {"q2d", 1.0}}) - T.F(1, {{"beta", -1e-4}, {"q2d", 1.0}})) / 2e-4 - arm.k22_N_m_per_rad();
    rel(centrifugal_beta, c.m22_kg_m2, 1e-6);  // m22 (q1d + q2d)^2 beta: the rod spins with the arm
  }
}

TEST(ExactModel, FrequenciesWithExactShapesAreTheEulerBernoulliOnes) {
  for (int N = 1; N <= 3; ++N) {
    Scenario s = exact_scenario();
    s.modes = N;
    s.absorber.enabled = false;
    const Model m = build_model(s);
    const ExactArm arm(m, std::nullopt);
    const auto& a = s.arm;
    const double mu = a.tip_mass_kg / (a.mass_per_length_kg_m() * a.l2_m);
    const Eigen::VectorXd w = arm.linear_frequencies_rad_s();
    ASSERT_EQ(w.size(), N);
    for (int n = 1; n <= N; ++n) {
      const double ref = std::pow(tip_mass_eigenvalue(mu, n) / a.l2_m, 2) * std::sqrt(a.flexural_rigidity_N_m2() / a.mass_per_length_kg_m());
      EXPECT_NEAR(w(n - 1) / ref, 1.0, 1e-6) << "N = " << N << ", mode " << n;
    }
  }
}

TEST(ExactModel, CantileverShapesConvergeFromAbove) {
  // Rayleigh-Ritz with the plain cantilever shapes as assumed modes for the beam with the tip mass:
  // each added mode lowers the first frequency toward the exact one, never below it.
  double previous = HUGE_VAL;
  for (int N = 1; N <= 3; ++N) {
    Scenario s = exact_scenario();
    s.modes = N;
    s.mode_shape = ModeShapeKind::Cantilever;
    s.absorber.enabled = false;
    const Model m = build_model(s);
    const double w1 = ExactArm(m, std::nullopt).linear_frequencies_rad_s()(0);
    const auto& a = s.arm;
    const double mu = a.tip_mass_kg / (a.mass_per_length_kg_m() * a.l2_m);
    const double exact = std::pow(tip_mass_eigenvalue(mu, 1) / a.l2_m, 2) * std::sqrt(a.flexural_rigidity_N_m2() / a.mass_per_length_kg_m());
    EXPECT_GE(w1, exact * (1 - 1e-12)) << N;
    EXPECT_LT(w1, previous) << N;
    if (N == 3) EXPECT_NEAR(w1 / exact, 1.0, 1e-4);
    previous = w1;
  }
}

TEST(ExactModel, EnergyConservedUndampedWithoutJointMotion) {
  Scenario s = exact_scenario(5.5);
  s.absorber.beta0_rad = 0.5;  // large angles: the exact rotation matters
  s.impact.speed_m_s = 300.0;
  // 1e-12 (measured with ARKStep: its error control takes the 1e-10 literally, 4100 steps, drift
  // 3e-7; ERKStep's wrong first stage made it take 10 000 steps here, test_integrator.cpp). The
  // default ensemble integrator meets the same limit on its quintic recorded grid.
  s.simulation.rtol = 1e-12;
  const Model m = build_model(s);
  const ExactArm arm(m, s.absorber.design);
  const SimulationResult r = test_support::recorded_run(m);
  ASSERT_TRUE(r.ok) << r.failure;
  double e0 = 0, worst = 0;
  for (std::size_t i = 0; i < r.response.t_s.size(); ++i) {
    if (r.response.t_s[i] <= s.impact.time_s) continue;
    const double eta[2] = {r.response.phi1_m[i], r.response.beta_rad[i]};
    const double rate[2] = {r.response.phi1_rate_m_s[i], r.response.beta_rate_rad_s[i]};
    const double e = arm.energy(eta, rate);
    if (e0 == 0) e0 = e;
    worst = std::max(worst, std::abs(e / e0 - 1.0));
  }
  EXPECT_LT(worst, 1e-7);
  EXPECT_GT(r.metrics.max_abs_beta_rad, 0.45);
}

TEST(ExactModel, ImpactMomentumBalance) {
  for (ImpactMode mode : {ImpactMode::JointsLocked, ImpactMode::Full}) {
    Scenario s = exact_scenario();
    s.impact.mode = mode;
    const Model m = build_model(s);
    const ExactArm arm(m, s.absorber.design);
    JointState j;
    j.q1 = 0.05;
    j.q2 = 0.1;
    const double eta[2] = {0.01, 0.3};
    double rate[2] = {0.2, -1.0};
    const double before[2] = {rate[0], rate[1]};
    const ImpactOutcome out = arm.apply_impact(j, eta, rate);
    const Eigen::Vector2d d(rate[0] - before[0], rate[1] - before[1]);
    if (mode == ImpactMode::JointsLocked) {
      const Eigen::Vector2d residual = arm.flexible_mass_matrix(eta) * d - out.h.tail(2);
      EXPECT_LT(residual.cwiseAbs().maxCoeff(), 1e-14);
    } else {
      Eigen::VectorXd dchi(4);
      dchi << out.dq1_rate_rad_s, out.dq2_rate_rad_s, d(0), d(1);
      const Eigen::VectorXd residual = arm.arm_mass_matrix(j.q1, j.q2, eta) * dchi - out.h;
      EXPECT_LT(residual.cwiseAbs().maxCoeff(), 1e-13);
    }
    // At rest, undeformed: the partial velocities of the tip are the paper's (l1 cos q2 + l2, l2, 1, 0).
    const double zero[2] = {0, 0};
    const Eigen::VectorXd h = arm.impulse_partials(0.0, 0.1, zero);
    EXPECT_NEAR(h(0), std::cos(0.1) + 1.0, 1e-14);
    EXPECT_NEAR(h(1), 1.0, 1e-14);
    EXPECT_NEAR(h(2), 1.0, 1e-14);
    EXPECT_NEAR(h(3), 0.0, 1e-14);
  }
}

TEST(ExactModel, SmallAmplitudeEnvelopesMatchThePaperModel) {
  // Impact at 3 m/s (peak ~0.5 mm): beta stays near beta0 = 1e-3 rad. Envelope: max |delta| per
  // 0.25 s window after the impact.
  std::vector<double> env[2];
  for (int k = 0; k < 2; ++k) {
    Scenario s;
    s.model = k == 0 ? "paper" : "exact";
    s.impact.speed_m_s = 3.0;
    s.simulation.t_end_s = 20.0;
    s.metrics.residual_window_s = 1.0;
    const SimulationResult r = test_support::recorded_run(build_model(s));
    ASSERT_TRUE(r.ok) << r.failure;
    EXPECT_LT(r.metrics.max_abs_beta_rad, 0.05);
    env[k].assign(40, 0.0);
    for (std::size_t i = 0; i < r.response.t_s.size(); ++i) {
      const double t = r.response.t_s[i] - 10.0;
      if (t < 0 || t >= 10.0) continue;
      double& e = env[k][static_cast<std::size_t>(t / 0.25)];
      e = std::max(e, std::abs(r.response.endpoint_deflection_m[i]));
    }
  }
  for (std::size_t w = 0; w < env[0].size(); ++w) EXPECT_NEAR(env[1][w] / env[0][w], 1.0, 0.01) << "window " << w;
}

TEST(ExactModel, FreeJointsConserveEnergyAndAngularMomentum) {
  // Free joints, no torque, no damping, no gravity: T + V is conserved, and so is the angular
  // momentum about joint 1, p_q1 = (M chi_dot)_q1, because q1 is cyclic (turning the whole arm
  // changes nothing). The impact is the full eq (18).
  Scenario s = exact_scenario(3.5);
  s.motion = MotionKind::Free;
  s.impact.mode = ImpactMode::Full;
  s.impact.speed_m_s = 300.0;
  s.absorber.beta0_rad = 0.3;
  s.simulation.rtol = 1e-10;
  const Model m = build_model(s);
  const SimulationResult r = test_support::recorded_run(m);
  ASSERT_TRUE(r.ok) << r.failure;
  EXPECT_NE(r.impact.dq1_rate_rad_s, 0.0);
  // The recorded response holds phi1 and beta only, so the invariants are checked on the full
  // state, integrated here from the same impact with fixed-step RK4 (an independent integrator).
  const ExactArm arm(m, s.absorber.design);
  const int n = arm.dofs() + 2;
  std::vector<double> chi(n, 0.0), v(n, 0.0);
  chi[n - 1] = 0.3;
  const double tau[2] = {0.0, 0.0};
  const Eigen::VectorXd h = 1.5 * arm.impulse_partials(0.0, 0.0, chi.data() + 2);
  const Eigen::VectorXd dv = arm.arm_mass_matrix(0.0, 0.0, chi.data() + 2).ldlt().solve(h);
  for (int i = 0; i < n; ++i) v[i] = dv(i);
  auto momentum = [&](const std::vector<double>& c, const std::vector<double>& w) {
    return (arm.arm_mass_matrix(c[0], c[1], c.data() + 2) * Eigen::Map<const Eigen::VectorXd>(w.data(), n))(0);
  };
  const double e0 = arm.free_energy(chi.data(), v.data()), p0 = momentum(chi, v);
  auto deriv = [&](const std::vector<double>& c, const std::vector<double>& w, std::vector<double>& dc, std::vector<double>& dw) {
    std::string err;
    ASSERT_TRUE(arm.free_accelerations(c.data(), w.data(), tau, 0.0, dw.data(), &err)) << err;
    dc = w;
  };
  const double dt = 2e-5;  // ~220 steps per link period: RK4's drift is far below the tolerance
  std::vector<double> k1c(n), k1v(n), k2c(n), k2v(n), k3c(n), k3v(n), k4c(n), k4v(n), tc(n), tv(n);
  double worst_e = 0, worst_p = 0;
  for (int step = 0; step < 10000; ++step) {  // 0.2 s
    deriv(chi, v, k1c, k1v);
    for (int i = 0; i < n; ++i) tc[i] = chi[i] + 0.5 * dt * k1c[i], tv[i] = v[i] + 0.5 * dt * k1v[i];
    deriv(tc, tv, k2c, k2v);
    for (int i = 0; i < n; ++i) tc[i] = chi[i] + 0.5 * dt * k2c[i], tv[i] = v[i] + 0.5 * dt * k2v[i];
    deriv(tc, tv, k3c, k3v);
    for (int i = 0; i < n; ++i) tc[i] = chi[i] + dt * k3c[i], tv[i] = v[i] + dt * k3v[i];
    deriv(tc, tv, k4c, k4v);
    for (int i = 0; i < n; ++i) {
      chi[i] += dt / 6 * (k1c[i] + 2 * k2c[i] + 2 * k3c[i] + k4c[i]);
      v[i] += dt / 6 * (k1v[i] + 2 * k2v[i] + 2 * k3v[i] + k4v[i]);
    }
    if (step % 100 == 0) {
      worst_e = std::max(worst_e, std::abs(arm.free_energy(chi.data(), v.data()) / e0 - 1.0));
      worst_p = std::max(worst_p, std::abs(momentum(chi, v) / p0 - 1.0));
    }
  }
  EXPECT_LT(worst_e, 1e-7);
  EXPECT_LT(worst_p, 1e-7);
  EXPECT_GT(std::abs(chi[0]), 1e-3);  // the arm did turn
}

TEST(ExactModel, FreeJointsNeedTheExactModelAndAFullImpact) {
  Scenario s = exact_scenario();
  s.motion = MotionKind::Free;
  EXPECT_THROW(validate(s), InputError);  // joints-locked impact with free joints
  s.impact.mode = ImpactMode::Full;
  s.model = "paper";
  EXPECT_THROW(validate(s), InputError);
}
