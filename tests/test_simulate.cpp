// The simulation kernel end to end.
// References: closed forms of the linear uncontrolled arm (period 2 pi / omega_phi and free
// amplitude h_phi / (m11 omega_phi)), the two SUNDIALS integrators against each other (an
// independent method), determinism, and the calibration target.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "absorber/core/error.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/report/summary.hpp"
#include "test_helpers.hpp"

using namespace absorber;

TEST(Simulate, LinearArmPeriodAndAmplitude) {
  const Model m = build_model(test_support::quiet_scenario(2.5));
  Workspace ws(m);
  SimulateOptions o;
  o.record = true;
  const SimulationResult r = simulate(m, ws, std::nullopt, o);
  ASSERT_TRUE(r.ok) << r.failure;
  const double w = r.coefficients.omega_phi_rad_s;
  // Upward zero crossings after the impact, linearly interpolated.
  std::vector<double> up;
  const auto& t = r.response.t_s;
  const auto& d = r.response.endpoint_deflection_m;
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i - 1] > 0.51 && d[i - 1] < 0 && d[i] >= 0) up.push_back(t[i - 1] + (t[i] - t[i - 1]) * -d[i - 1] / (d[i] - d[i - 1]));
  ASSERT_GT(up.size(), 20u);
  const double period = (up.back() - up.front()) / (up.size() - 1);
  EXPECT_NEAR(period, 2 * std::numbers::pi / w, 1e-5 * period);
  const double amplitude = 0.05 * 0.3 / (r.coefficients.m11_kg * w);  // u1(l2) = 1
  EXPECT_NEAR(r.metrics.peak_endpoint_deflection_m, amplitude, 1e-5 * amplitude);
}

TEST(Simulate, IntegratorsAgreeOnTheCalibratedScenario) {
  // Two different methods (Adams-Moulton multistep, explicit Runge-Kutta) at tight tolerances.
  Metrics got[2];
  for (int k = 0; k < 2; ++k) {
    Scenario s;
    s.impact.target_peak_m = 0.0881;
    s.simulation.t_end_s = 40.0;
    s.simulation.integrator = static_cast<IntegratorKind>(k);
    s.simulation.rtol = k == 0 ? 1e-10 : 1e-8;
    const Model m = build_model(s);
    Workspace ws(m);
    const SimulationResult r = simulate(m, ws);
    ASSERT_TRUE(r.ok) << r.failure;
    got[k] = r.metrics;
  }
  EXPECT_NEAR(got[0].peak_endpoint_deflection_m / got[1].peak_endpoint_deflection_m, 1.0, 1e-5);
  EXPECT_NEAR(got[0].max_abs_beta_rad / got[1].max_abs_beta_rad, 1.0, 1e-4);
  EXPECT_NEAR(got[0].residual_deflection_m / got[1].residual_deflection_m, 1.0, 1e-3);
  EXPECT_NEAR(got[0].reductions[0].time_s, got[1].reductions[0].time_s, 1e-3);
}

TEST(Simulate, CalibrationHitsItsTarget) {
  Scenario s;
  s.impact.target_peak_m = 0.0881;
  s.simulation.t_end_s = 30.0;
  const Model m = build_model(s);
  EXPECT_TRUE(m.calibrated());
  EXPECT_NEAR(m.uncontrolled().peak_endpoint_deflection_m / 0.0881, 1.0, 1e-3);
  Workspace ws(m);
  const SimulationResult r = simulate(m, ws, std::nullopt);  // an independent run at the resolved speed
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.metrics.peak_endpoint_deflection_m / 0.0881, 1.0, 1e-3);
  EXPECT_GT(m.impact_speed_m_s(), 100.0);  // what the paper's peak needs with Table 1
  EXPECT_NE(scenario_statement(m).find("CALIBRATED"), std::string::npos);
}

TEST(Simulate, DeterministicAcrossWorkspaceReuse) {
  Scenario s = test_support::quiet_scenario(3.0);
  s.motion = MotionKind::Sec8;
  const Model m = build_model(s);
  Workspace ws(m);
  const SimulationResult a = simulate(m, ws), b = simulate(m, ws);
  Workspace other(m);
  const SimulationResult c = simulate(m, other);
  EXPECT_EQ(a.metrics.peak_endpoint_deflection_m, b.metrics.peak_endpoint_deflection_m);
  EXPECT_EQ(a.metrics.peak_endpoint_deflection_m, c.metrics.peak_endpoint_deflection_m);
  EXPECT_EQ(a.rhs_evaluations, c.rhs_evaluations);
}

TEST(Simulate, SingularMassMatrixIsReportedNotNaN) {
  // beta0 = 3 rad with a heavy rod near the tip: det(M) = m11 m22 - b5^2 beta^2 < 0 at once.
  Scenario s = test_support::quiet_scenario(1.0);
  s.absorber.design = {100.0, 0.0, 0.1, 0.95};
  s.absorber.beta0_rad = 3.0;
  const Model m = build_model(s);
  Workspace ws(m);
  const SimulationResult r = simulate(m, ws);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("singular"), std::string::npos) << r.failure;
}

TEST(Simulate, JointMotionAloneGivesMicrometres) {
  // Without impact, the Sec 8 motion drives phi1 through b6, b7 only: ~b7 q_ddot / k11 ~ 1e-6 m.
  Scenario s;
  s.impact.enabled = false;
  s.absorber.enabled = false;
  s.simulation.t_end_s = 20.0;
  const Model m = build_model(s);
  Workspace ws(m);
  const SimulationResult r = simulate(m, ws);
  ASSERT_TRUE(r.ok);
  const Coefficients& c = r.coefficients;
  const double bound = (c.b6.at(0.0) + c.b7) * 0.1 * std::pow(std::numbers::pi / 7, 2) / c.k11_N_per_m;
  EXPECT_GT(r.metrics.peak_endpoint_deflection_m, 0.05 * bound);
  EXPECT_LT(r.metrics.peak_endpoint_deflection_m, 3.0 * bound);
}

// The phase before the impact has its own absolute tolerance. At the calibrated speed
// the impact's amplitude is 1e5 times the joint-driven response before it; with one tolerance for
// both, that response was 11 % off (former kernel) and 3.4e-3 off (ARKStep's Verner 9(8)); the
// phases' own tolerances hold it within 2e-3 on ARKStep and on the default ensemble integrator.
// Reference: the same run at rtol 1e-12.
TEST(Simulate, PhaseBeforeTheImpactIsResolved) {
  auto pre_impact = [](double rtol) {
    Scenario s;
    s.impact.speed_m_s = 523.251;
    s.simulation.t_end_s = 10.5;
    s.simulation.rtol = rtol;
    const SimulationResult r = test_support::recorded_run(build_model(s));
    EXPECT_TRUE(r.ok) << r.failure;
    std::vector<double> d;
    for (std::size_t i = 0; i < r.response.t_s.size() && r.response.t_s[i] < 9.99; ++i) d.push_back(r.response.endpoint_deflection_m[i]);
    return d;
  };
  const std::vector<double> ref = pre_impact(1e-12), run = pre_impact(1e-6);
  ASSERT_EQ(ref.size(), run.size());
  double worst = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    worst = std::max(worst, std::abs(run[i] - ref[i]));
    scale = std::max(scale, std::abs(ref[i]));
  }
  EXPECT_GT(scale, 1e-7);            // there is a joint-driven response to resolve (~2e-6 m)
  EXPECT_LT(worst / scale, 2e-3);    // with one tolerance for both phases: 3.4e-3
}

// A runaway (an absurd impact speed) is a failed simulation with the reason, not 7e80 m or NaN.
TEST(Simulate, RunawayIsAFailureWithItsReason) {
  Scenario s;
  s.impact.speed_m_s = 1e9;
  s.simulation.t_end_s = 12.0;
  try {
    const Model m = build_model(s);
    Workspace ws(m);
    const SimulationResult r = simulate(m, ws);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.failure.find("ten link lengths"), std::string::npos) << r.failure;
  } catch (const SimulationError& e) {  // the uncontrolled reference run of build_model fails first
    EXPECT_NE(std::string(e.what()).find("ten link lengths"), std::string::npos) << e.what();
  }
}
