// Secs 5-7: the slow flow against the equations it approximates, its invariant (66), its
// equilibria (70)-(71), its independence of the bookkeeping epsilon, and the activation threshold
// against direct simulation.
#include <gtest/gtest.h>

#include <cmath>

#include "absorber/dynamics/simulate.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/analysis/slow_flow.hpp"
#include "absorber/report/summary.hpp"

using namespace absorber;

namespace {

// The Sec 8 design on eqs (25)-(26), impact calibrated to an uncontrolled peak (in metres).
Model sec8_model(double target_peak_m, MotionKind motion = MotionKind::Sec8, double t_end_s = 100.0) {
  Scenario s;
  s.model = "paper";
  s.motion = motion;
  s.impact.target_peak_m = target_peak_m;
  s.absorber.design = paper_sec8_design();
  s.simulation.t_end_s = t_end_s;
  s.simulation.rtol = 1e-9;
  return build_model(s);
}

// Envelopes of a full run on the slow flow's sample grid: a1 = hypot(phi1 - static, phi1' / w_phi)
// in metres, a2 = hypot(beta, beta' / w_beta).
struct Envelopes {
  std::vector<double> t, a1, a2;
};
Envelopes full_envelopes(const SimulationResult& r, const SlowFlowParameters& p) {
  Envelopes e;
  const Response& R = r.response;
  for (std::size_t i = 0; i < R.t_s.size(); ++i) {
    const SlowForcing f = slow_forcing(p, R.t_s[i]);
    e.t.push_back(R.t_s[i]);
    e.a1.push_back(std::hypot(R.phi1_m[i] - f.x_static * p.l2_m, R.phi1_rate_m_s[i] / r.omega_phi_rad_s) * p.metres_per_x / p.l2_m);
    e.a2.push_back(std::hypot(R.beta_rad[i], R.beta_rate_rad_s[i] / r.omega_beta_rad_s));
  }
  return e;
}

SimulationResult recorded(const Model& m) {
  Workspace ws(m);
  SimulateOptions o;
  o.record = true;
  return simulate(m, ws, m.default_design(), o);
}

// The slow flow's amplitudes at time t, linear between its samples (uniform grid from 0; the
// amplitudes vary over seconds, the grid is 0.01 s).
std::pair<double, double> amplitudes_at(const SlowFlowResult& r, double t, double dt) {
  const auto k = static_cast<std::size_t>(std::floor(t / dt));
  const ModalSample &a = r.samples.at(k), &b = r.samples.at(k + 1);
  const double f = (t - a.t_s) / (b.t_s - a.t_s);
  return {a.a1_m + f * (b.a1_m - a.a1_m), a.a2_rad + f * (b.a2_rad - a.a2_rad)};
}

}  // namespace

// Eq (66): without damping E = a1^2 + v a2^2 is constant (the joint-motion terms only turn the
// phases). Reference: the invariant itself.
TEST(SlowFlow, UndampedInvariantHolds) {
  const Model m = sec8_model(0.005);
  SlowFlowOptions o;
  o.undamped = true;
  o.rtol = 1e-12;
  const SlowFlowResult r = run_slow_flow(m, m.default_design(), o);
  ASSERT_TRUE(r.ok) << r.failure;
  EXPECT_LT(r.max_relative_energy_change, 1e-9);
  // ...while the energy really moves between the modes (Fig 7): a1 falls below half its start.
  double a1_min = 1e9;
  for (const auto& s : r.samples)
    if (s.t_s > 10.0) a1_min = std::min(a1_min, s.a1_m);
  EXPECT_LT(a1_min, 0.5 * r.activation.link_amplitude_m);
}

// With damping E falls (Fig 8); reference: dE/dt = -eta11 a1^2 - v eta22 a2^2 <= 0 from (56)-(57).
TEST(SlowFlow, DampedEnergyDecaysMonotonically) {
  const Model m = sec8_model(0.005);
  const SlowFlowResult r = run_slow_flow(m, m.default_design());
  ASSERT_TRUE(r.ok) << r.failure;
  double prev = HUGE_VAL;
  for (const auto& s : r.samples) {
    if (s.t_s <= 10.0) continue;
    EXPECT_LE(s.energy, prev * (1.0 + 1e-9)) << "t = " << s.t_s;
    prev = s.energy;
  }
  EXPECT_LT(r.samples.back().energy, 0.9 * r.energy_after_impact);
}

// epsilon is bookkeeping (eqs 30, 33, 49): the flow in metres and radians must not depend on it.
// Reference: the same flow at epsilon 10x apart; the difference is the integrators' (rtol 1e-11).
TEST(SlowFlow, PhysicalResultsDoNotDependOnEpsilon) {
  const Model m = sec8_model(0.005);
  SlowFlowOptions a, b;
  a.epsilon = 0.01;
  b.epsilon = 0.1;
  a.rtol = b.rtol = 1e-11;
  a.sample_interpolant_degree = b.sample_interpolant_degree = 5;
  const SlowFlowResult ra = run_slow_flow(m, m.default_design(), a), rb = run_slow_flow(m, m.default_design(), b);
  ASSERT_TRUE(ra.ok && rb.ok);
  ASSERT_EQ(ra.samples.size(), rb.samples.size());
  double da1 = 0, da2 = 0, a1max = 0, a2max = 0;
  for (std::size_t i = 0; i < ra.samples.size(); ++i) {
    da1 = std::max(da1, std::abs(ra.samples[i].a1_m - rb.samples[i].a1_m));
    da2 = std::max(da2, std::abs(ra.samples[i].a2_rad - rb.samples[i].a2_rad));
    a1max = std::max(a1max, ra.samples[i].a1_m);
    a2max = std::max(a2max, ra.samples[i].a2_rad);
  }
  EXPECT_LT(da1 / a1max, 1e-7);
  EXPECT_LT(da2 / a2max, 1e-7);
  ASSERT_TRUE(ra.first_exchange_time_s && rb.first_exchange_time_s);
  EXPECT_NEAR(*ra.first_exchange_time_s, *rb.first_exchange_time_s, 1e-6);
  EXPECT_NEAR(ra.activation.threshold_m, rb.activation.threshold_m, 1e-15);
}

// The polar form (56)-(61) and the Cartesian form integrate the same flow (after the impact,
// where a1 > 0). Reference: each other.
TEST(SlowFlow, PolarAndCartesianFormsAgree) {
  const Model m = sec8_model(0.003);
  SlowFlowOptions c, p;
  c.rtol = p.rtol = 1e-11;
  p.form = SlowFlowForm::Polar;
  const SlowFlowResult rc = run_slow_flow(m, m.default_design(), c), rp = run_slow_flow(m, m.default_design(), p);
  ASSERT_TRUE(rc.ok) << rc.failure;
  ASSERT_TRUE(rp.ok) << rp.failure;
  double d = 0;
  for (std::size_t i = 0; i < rc.samples.size(); ++i)
    d = std::max({d, std::abs(rc.samples[i].a1_m - rp.samples[i].a1_m) / rc.activation.link_amplitude_m,
                  std::abs(rc.samples[i].a2_rad - rp.samples[i].a2_rad) / 0.04});
  EXPECT_LT(d, 1e-6);
}

TEST(SlowFlow, PolarFormRefusesToStartAtZeroAmplitude) {
  Scenario s;
  s.model = "paper";
  s.motion = MotionKind::None;
  s.impact.enabled = false;
  s.simulation.t_end_s = 1.0;
  s.metrics.residual_window_s = 0.5;
  const Model m = build_model(s);
  SlowFlowOptions o;
  o.form = SlowFlowForm::Polar;
  const SlowFlowResult r = run_slow_flow(m, m.default_design(), o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("singular at a1 = 0"), std::string::npos) << r.failure;
}

// Eqs (34)-(35) integrated directly in scaled variables must be eqs (25)-(26) (our simulate()) in
// other units: this checks d1..d12, eta, the scalings (27), (30), (33). Reference: simulate() at
// rtol 1e-9, an independent code path.
TEST(SlowFlow, ScaledEquationsAreTheEquationsOfMotion) {
  const Model m = sec8_model(0.005, MotionKind::Sec8, 40.0);
  const SimulationResult full = recorded(m);
  ASSERT_TRUE(full.ok);
  for (double eps : {0.01, 0.1}) {
    const ScaledRun sc = integrate_scaled_equations(m, *m.default_design(), eps, full.sample_interval_s, 1e-10);
    ASSERT_TRUE(sc.ok) << sc.failure;
    ASSERT_EQ(sc.t_s.size(), full.response.t_s.size());
    double dphi = 0, dbeta = 0, phimax = 0, betamax = 0;
    for (std::size_t i = 0; i < sc.t_s.size(); ++i) {
      dphi = std::max(dphi, std::abs(sc.phi1_m[i] - full.response.phi1_m[i]));
      dbeta = std::max(dbeta, std::abs(sc.beta_rad[i] - full.response.beta_rad[i]));
      phimax = std::max(phimax, std::abs(full.response.phi1_m[i]));
      betamax = std::max(betamax, std::abs(full.response.beta_rad[i]));
    }
    EXPECT_LT(dphi / phimax, 1e-4) << "epsilon " << eps;
    EXPECT_LT(dbeta / betamax, 1e-4) << "epsilon " << eps;
  }
}

// The slow flow against the equations of motion at 3 times the activation threshold (2 mm: the
// absorber engages, the nonlinearity is weak): envelopes over the first two exchanges. The issue
// asks 5 %; measured here 0.04 % (a1) and 0.5 % (a2) (README: it degrades with amplitude).
TEST(SlowFlow, EnvelopesAgreeWithTheEquationsOfMotion) {
  const Model m = sec8_model(0.002);
  SlowFlowOptions o;
  o.rtol = 1e-10;
  o.sample_interval_s = 0.01;
  const SlowFlowResult sf = run_slow_flow(m, m.default_design(), o);
  ASSERT_TRUE(sf.ok);
  ASSERT_TRUE(sf.first_exchange_time_s);
  const SimulationResult full = recorded(m);
  const Envelopes e = full_envelopes(full, sf.parameters);
  const double t_imp = m.scenario().impact.time_s, t_stop = t_imp + 2.2 * *sf.first_exchange_time_s;
  ASSERT_LT(t_stop, 100.0);
  double d1 = 0, d2 = 0, a1max = 0, a2max = 0;
  int compared = 0;
  for (std::size_t i = 0; i < e.t.size(); ++i) {
    const double t = e.t[i];
    // From one sample after the impact: the slow flow's first sample there is up to 0.01 s later.
    if (t <= t_imp + o.sample_interval_s || t > t_stop) continue;
    const auto [a1, a2] = amplitudes_at(sf, t, o.sample_interval_s);
    d1 = std::max(d1, std::abs(e.a1[i] - a1));
    d2 = std::max(d2, std::abs(e.a2[i] - a2));
    a1max = std::max(a1max, e.a1[i]);
    a2max = std::max(a2max, e.a2[i]);
    ++compared;
  }
  ASSERT_GT(compared, 1000);
  EXPECT_LT(d1 / a1max, 0.01);
  EXPECT_LT(d2 / a2max, 0.05);
  // Two exchanges really happened in the window: a1 fell to under half its start.
  EXPECT_GT(a2max, 0.5 * sf.activation.link_amplitude_m / std::sqrt(sf.parameters.nd.v));
}

// Eq (71): at a1 = a2 = 0 the eigenvalues are -zeta11/2, -zeta22/2 (and 0 for gamma); in the
// Cartesian form two pairs with those real parts. Reference: the closed form of eq (71).
TEST(SlowFlow, EquilibriumEigenvaluesAreHalfTheDampings) {
  Scenario s;
  s.model = "paper";
  s.arm.link_damping_ratio = 0.002;
  const Model m = build_model(s);
  const Coefficients c = compute_coefficients(m, m.default_design());
  const SlowFlowParameters p = slow_flow_parameters(m, c);
  for (double gamma : {0.0, 1.0, -2.5}) {
    const EquilibriumAnalysis e = equilibrium_analysis(p, 0.01, gamma, 3.0);
    ASSERT_LT(e.mu1, 0.0);
    ASSERT_LT(e.mu2, 0.0);
    std::vector<double> re;
    for (int i = 0; i < 3; ++i) re.push_back(e.polar_eigenvalues(i).real());
    std::sort(re.begin(), re.end());
    const double lo = std::min(e.mu1, e.mu2), hi = std::max(e.mu1, e.mu2);
    EXPECT_NEAR(re[0], lo, 1e-12);
    EXPECT_NEAR(re[1], hi, 1e-12);
    EXPECT_NEAR(re[2], 0.0, 1e-12);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.polar_eigenvalues(i).imag(), 0.0, 1e-12);
    std::vector<double> rc;
    for (int i = 0; i < 4; ++i) rc.push_back(e.cartesian_eigenvalues(i).real());
    std::sort(rc.begin(), rc.end());
    EXPECT_NEAR(rc[0], lo, 1e-12);
    EXPECT_NEAR(rc[1], lo, 1e-12);
    EXPECT_NEAR(rc[2], hi, 1e-12);
    EXPECT_NEAR(rc[3], hi, 1e-12);
  }
}

// The activation threshold against the equations of motion: at 1.6 times the threshold the
// absorber's amplitude grows by orders of magnitude, at 0.6 times it never exceeds its value at
// the impact. Reference: simulate() (eqs 25-26), which knows nothing of the estimate.
TEST(SlowFlow, ActivationThresholdSeparatesEngagingFromNot) {
  const Model probe = sec8_model(0.002);
  const double th = activation_at_impact(probe, probe.default_design()).threshold_m;
  ASSERT_GT(th, 1e-4);
  for (double f : {1.6, 0.6}) {
    const Model m = sec8_model(f * th);
    const ActivationEstimate a = activation_at_impact(m, m.default_design());
    EXPECT_EQ(a.engages, f > 1.0);
    EXPECT_NEAR(a.threshold_m, th, 1e-3 * th);  // a design property, not of the impact
    const SimulationResult full = recorded(m);
    ASSERT_TRUE(full.ok);
    const SlowFlowParameters p = slow_flow_parameters(m, full.coefficients);
    const Envelopes e = full_envelopes(full, p);
    double a2_at_impact = 0, a2_max = 0;
    for (std::size_t i = 0; i < e.t.size(); ++i) {
      if (e.t[i] <= 10.0) a2_at_impact = e.a2[i];
      else a2_max = std::max(a2_max, e.a2[i]);
    }
    if (f > 1.0)
      EXPECT_GT(a2_max, 10.0 * a2_at_impact) << "factor " << f;
    else
      EXPECT_LT(a2_max, 1.02 * a2_at_impact) << "factor " << f;
  }
}

// The predicted time of the first exchange, ln(2 a2_max / a2_0) / lambda, against the first a1
// minimum of the equations of motion. Measured 0.1-2.2 % over 2-20 mm; asserted 5 %.
TEST(SlowFlow, FirstExchangeTimeMatchesTheEquationsOfMotion) {
  for (double peak : {0.002, 0.005, 0.02}) {
    const Model m = sec8_model(peak);
    const ActivationEstimate a = activation_at_impact(m, m.default_design());
    ASSERT_TRUE(a.first_exchange_time_s) << peak;
    const SimulationResult full = recorded(m);
    const Envelopes e = full_envelopes(full, slow_flow_parameters(m, full.coefficients));
    // The first minimum of a1 below 0.9 peak that a1 then climbs out of by 5 % of the peak: a plain
    // first local minimum would catch the envelope's 1e-9 ripple (integration error, and hypot is
    // not an exact invariant of the nonlinear equations) on its way down.
    double t_min = -1, a_min = HUGE_VAL, t_at = -1;
    for (std::size_t i = 0; i < e.t.size() && t_min < 0; ++i) {
      if (e.t[i] <= 10.0 || e.a1[i] >= 0.9 * peak) continue;
      if (e.a1[i] < a_min) {
        a_min = e.a1[i];
        t_at = e.t[i];
      } else if (e.a1[i] > a_min + 0.05 * peak) {
        t_min = t_at - 10.0;
      }
    }
    ASSERT_GT(t_min, 0.0) << peak;
    EXPECT_NEAR(*a.first_exchange_time_s, t_min, 0.05 * t_min) << "peak " << peak;
  }
}

// The map between the state of eqs (25)-(26) and the modal amplitudes is one-to-one: there and
// back gives the state again (to roundoff), at any time and under joint motion. Reference: identity.
TEST(SlowFlow, MapToAndFromTheStateIsTheIdentity) {
  const Model m = sec8_model(0.005);
  const SlowFlowParameters p = slow_flow_parameters(m, compute_coefficients(m, m.default_design()));
  for (double t : {0.0, 10.0, 37.3}) {
    const SlowForcing f = slow_forcing(p, t);
    const FlexState x{0.003, -0.4, 0.02, 1.5};
    const FlexState y = state_from_modal_amplitudes(p, f, t, modal_amplitudes_from_state(p, f, t, x));
    EXPECT_NEAR(y.phi_m, x.phi_m, 1e-15);
    EXPECT_NEAR(y.phi_rate_m_s, x.phi_rate_m_s, 1e-13);
    EXPECT_NEAR(y.beta_rad, x.beta_rad, 1e-15);
    EXPECT_NEAR(y.beta_rate_rad_s, x.beta_rate_rad_s, 1e-12);
  }
}
