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
  // The factor the reports print for a rectangular pulse, against the same simulated ratio.
  EXPECT_NEAR(rectangular_residual_factor(T, 2.0 * M_PI / w), free_amplitude(ImpactMode::Pulse, T) / impulsive, 1e-4);
}

// ---- The impact's size as a designer gives it (scenario "impact": impulse_N_s, peak_force_N,
// initial_tip_deflection_m), resolved to the impulse M0 v0 of eq (18) when the scenario is read.
namespace {
Scenario sized(const std::string& key, double value, double mass_kg = 0.05) {
  Scenario s = test_support::quiet_scenario(2.0);
  nlohmann::json j = to_json(s);
  j["impact"].erase("speed_m_s");
  j["impact"][key] = value;
  j["impact"]["mass_kg"] = mass_kg;
  return parse_scenario(j);
}
double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(a), std::abs(b)); }
}  // namespace

// The model: eq (18) takes the impact as its impulse M0 v0 alone (the impactor is not attached
// to the arm after the hit, so its mass enters nowhere else). An impulse equal to m v therefore
// gives the state of the point mass m at v, for any m, to rounding (the speed is I / m).
TEST(ImpactSize, ImpulseEqualsThePointMassAtTheSameMomentum) {
  Scenario point = test_support::quiet_scenario(2.0);
  point.impact.speed_m_s = 200.0;  // 0.05 kg: 10 N s
  for (const double tool_kg : {0.05, 2.0}) {
    const Scenario imp = sized("impulse_N_s", 0.05 * 200.0, tool_kg);
    const Model a = Model::uncalibrated(point), b = Model::uncalibrated(imp);
    const Coefficients ca = compute_coefficients(a, a.default_design()), cb = compute_coefficients(b, b.default_design());
    FlexState xa{0.01, 0.2, 0.3, -1.0}, xb = xa;
    const ImpactOutcome oa = apply_impact(a, ca, JointState{}, xa), ob = apply_impact(b, cb, JointState{}, xb);
    EXPECT_LE(rel(oa.impulse_N_s, ob.impulse_N_s), 1e-15) << tool_kg;
    EXPECT_LE(rel(oa.dphi_rate_m_s, ob.dphi_rate_m_s), 1e-12) << tool_kg;
    EXPECT_LE(rel(oa.dbeta_rate_rad_s, ob.dbeta_rate_rad_s), 1e-12) << tool_kg;
  }
}

// Momentum: the given impulse is the jump of the generalised momentum over the partial velocity of
// the impact point (eq 18, joints held, off the origin so that the couplings act).
TEST(ImpactSize, ImpulseIsTheMomentumJumpOverThePartialVelocity) {
  const Model m = Model::uncalibrated(sized("impulse_N_s", 7.5));
  const Coefficients c = compute_coefficients(m, m.default_design());
  FlexState x{0.01, 0.2, 0.3, -1.0};
  const Eigen::Vector2d before = flexible_momentum(c, x);
  const Eigen::Vector4d partials = impulse_partials(m, 0.0, x);
  apply_impact(m, c, JointState{}, x);
  EXPECT_LE(rel((flexible_momentum(c, x) - before)(0) / partials(2), 7.5), 1e-13);
}

// A half-sine pulse enters as its impulse, 2 F d / pi (the integral of F sin(pi t / d)).
TEST(ImpactSize, ForcePulseIsItsImpulse) {
  nlohmann::json j = to_json(test_support::quiet_scenario(2.0));
  j["impact"].erase("speed_m_s");
  j["impact"]["peak_force_N"] = 2000.0;
  j["impact"]["pulse_duration_s"] = 0.004;
  const Scenario s = parse_scenario(j);
  EXPECT_LE(rel(s.impact.mass_kg * s.impact.speed_m_s, 2.0 * 2000.0 * 0.004 / M_PI), 1e-15);
  const ImpactEquivalents e = impact_equivalents(Model::uncalibrated(s));
  ASSERT_TRUE(e.pulse_shape.has_value());
  EXPECT_EQ(*e.pulse_shape, "half-sine");
  EXPECT_EQ(*e.peak_force_N, 2000.0);
}

// A tip deflection: the impulse whose bare-arm first-mode amplitude at the tip is it, so the modal
// coordinate's amplitude phi1_dot / omega is the deflection over the mode shape at the tip
// (closed form; joints held, arm at rest). Then the simulated free vibration (no damping, no
// joint motion, 1 mm: linear) swings to that tip deflection.
TEST(ImpactSize, TipDeflectionGivesThatFirstModeAmplitude) {
  for (const double d : {0.001, 0.0881}) {
    Scenario s = sized("initial_tip_deflection_m", d);
    s.absorber.enabled = false;
    const Model m = Model::uncalibrated(s);
    const Coefficients c = compute_coefficients(m, std::nullopt);
    FlexState x;
    const ImpactOutcome out = apply_impact(m, c, JointState{}, x);
    const double u_tip = m.mode().u(s.arm.l2_m);
    EXPECT_LE(rel(out.dphi_rate_m_s / c.omega_phi_rad_s, d / u_tip), 1e-12) << d;
    EXPECT_LE(rel(impact_equivalents(m).tip_deflection_m, d), 1e-12) << d;
  }
  Scenario s = sized("initial_tip_deflection_m", 0.001);
  s.absorber.enabled = false;
  const Model m = build_model(s);
  Workspace ws(m);
  const SimulationResult r = simulate(m, ws, std::nullopt);
  ASSERT_TRUE(r.ok) << r.failure;
  EXPECT_NEAR(r.metrics.residual_deflection_m, 0.001, 1e-3 * 0.001);  // 32 samples a period + the parabola
}

// The finite-pulse factor against an independent integration: an undamped oscillator (period T)
// driven by the half-sine by RK4 with 20000 steps per pulse, its residual amplitude over the
// impulse's I / (m omega).
TEST(ImpactSize, HalfSineResidualFactorAgainstIntegration) {
  const double T = 0.0277, w = 2.0 * M_PI / T;
  for (const double d : {0.1 * T, 0.5 * T, 1.8 * T}) {
    const int n = 20000;
    const double h = d / n;
    double x = 0.0, v = 0.0;
    auto f = [&](double t) { return std::sin(M_PI * t / d); };  // F = 1, m = 1
    for (int i = 0; i < n; ++i) {
      const double t = i * h;
      const double k1x = v, k1v = f(t) - w * w * x;
      const double k2x = v + 0.5 * h * k1v, k2v = f(t + 0.5 * h) - w * w * (x + 0.5 * h * k1x);
      const double k3x = v + 0.5 * h * k2v, k3v = f(t + 0.5 * h) - w * w * (x + 0.5 * h * k2x);
      const double k4x = v + h * k3v, k4v = f(t + h) - w * w * (x + h * k3x);
      x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    const double amplitude = std::hypot(x, v / w), impulsive = (2.0 * d / M_PI) / w;
    EXPECT_NEAR(half_sine_residual_factor(d, T), amplitude / impulsive, 1e-8) << d / T;
  }
  EXPECT_NEAR(half_sine_residual_factor(1e-9, 0.0277), 1.0, 1e-12);
}

// Every size reads back from to_json as given (the speed resolved to the same bits), and a bad
// one names its pointer, value and rule.
TEST(ImpactSize, RoundTripAndBadInput) {
  for (const char* key : {"impulse_N_s", "peak_force_N", "initial_tip_deflection_m"}) {
    const Scenario s = sized(key, 0.02);
    const Scenario again = parse_scenario(to_json(s));
    EXPECT_EQ(to_json(again), to_json(s)) << key;
    EXPECT_EQ(again.impact.speed_m_s, s.impact.speed_m_s) << key;
    EXPECT_TRUE(to_json(s)["impact"].contains(key)) << key;
  }
  auto error = [](const std::string& text) {
    try {
      parse_scenario(nlohmann::json::parse(text));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error(R"({"impact": {"impulse_N_s": -1}})"), "/impact/impulse_N_s = -1: must be >= 0");
  EXPECT_EQ(error(R"({"impact": {"initial_tip_deflection_m": -0.01}})"), "/impact/initial_tip_deflection_m = -0.01: must be >= 0");
  EXPECT_EQ(error(R"({"impact": {"impulse_N_s": 3, "peak_force_N": 5}})"),
            "/impact/peak_force_N = 5: give one impact size, not two (impulse_N_s is given too; one of speed_m_s, "
            "target_peak_m, impulse_N_s, peak_force_N, initial_tip_deflection_m)");
  EXPECT_EQ(error(R"({"impact": {"initial_tip_deflection_m": 0.01, "direction": [1, 0]}})"),
            "/impact/direction = [1.0,0.0]: an initial tip deflection needs an impact across the link (a y2 component)");
  // --set of a size replaces the scenario's (here the default's calibration).
  Scenario s = default_scenario();
  apply_override(s, "impact.impulse_N_s=26");
  EXPECT_FALSE(s.impact.target_peak_m.has_value());
  EXPECT_EQ(s.impact.speed_m_s, 26.0 / 0.05);
}
