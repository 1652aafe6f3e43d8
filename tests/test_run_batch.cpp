// Independent single runs as one batch (dynamics/run_batch.hpp) and many calibrations in lock
// step (analysis/model_batch.hpp): each result is the run alone, bit for bit (the ensemble's
// invariant: a lane's numbers do not depend on its lane-mates, the width or the thread count),
// whatever the mix of models and state sizes; and a calibrated model's uncontrolled reference is
// a fresh bare-arm run at its resolved speed (the reference is the best secant iterate's run,
// not run again).
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "analysis/model_batch.hpp"
#include "dynamics/run_batch.hpp"

namespace absorber {
namespace {

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// Short horizons: the impact at 10 s, the residual window of 5 s after it.
Scenario short_scenario(const std::string& model, int modes, bool calibrated) {
  Scenario s = default_scenario();
  s.model = model;
  s.modes = modes;
  s.simulation.t_end_s = 16.0;
  s.metrics.residual_window_s = 5.0;
  if (!calibrated) {
    s.impact.target_peak_m.reset();
    s.impact.speed_m_s = 120.0;
  }
  return s;
}

void expect_same(const SimulationResult& a, const SimulationResult& b, std::size_t i) {
  ASSERT_EQ(a.ok, b.ok) << "run " << i;
  EXPECT_EQ(bits(a.metrics.peak_endpoint_deflection_m), bits(b.metrics.peak_endpoint_deflection_m)) << "run " << i;
  EXPECT_EQ(bits(a.metrics.attenuation.time_s), bits(b.metrics.attenuation.time_s)) << "run " << i;
  EXPECT_EQ(bits(a.metrics.residual_deflection_m), bits(b.metrics.residual_deflection_m)) << "run " << i;
  EXPECT_EQ(bits(a.metrics.max_abs_beta_rad), bits(b.metrics.max_abs_beta_rad)) << "run " << i;
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations) << "run " << i;
  EXPECT_EQ(a.steps, b.steps) << "run " << i;
  ASSERT_EQ(a.response.t_s.size(), b.response.t_s.size()) << "run " << i;
  for (std::size_t k = 0; k < a.response.t_s.size(); ++k)
    ASSERT_EQ(bits(a.response.endpoint_deflection_m[k]), bits(b.response.endpoint_deflection_m[k])) << "run " << i << " sample " << k;
}

TEST(SimulateRuns, EveryRunOfAMixedBatchIsTheRunAlone) {
  // Three state sizes (1 and 2 modes of the exact model with and without absorber, the paper
  // model), recorded and not, in one batch.
  const Model m1 = Model::uncalibrated(short_scenario("exact", 1, false));
  const Model m2 = Model::uncalibrated(short_scenario("exact", 2, false));
  const Model mp = Model::uncalibrated(short_scenario("paper", 1, false));
  SimulateOptions rec;
  rec.record = true;
  const AbsorberDesign d = m1.scenario().absorber.design;
  AbsorberDesign d2 = d;
  d2.m3_kg = 0.2;
  d2.r_m = 0.7;
  const std::vector<detail::RunSpec> runs{{&m1, d, {}},          {&m2, std::nullopt, {}}, {&mp, d2, rec}, {&m1, std::nullopt, rec},
                                          {&m2, d2, {}},         {&m1, d2, {}},           {&mp, d, {}},   {&m1, d, rec},
                                          {&m2, d, rec},         {&mp, std::nullopt, {}}};
  Workspace ws(m1);
  std::vector<SimulationResult> alone;
  for (const auto& r : runs) alone.push_back(simulate(*r.model, ws, r.design, r.options));
  for (int threads : {1, 2}) {
    const std::vector<SimulationResult> batch = detail::simulate_runs(runs, threads);
    ASSERT_EQ(batch.size(), runs.size());
    for (std::size_t i = 0; i < runs.size(); ++i) expect_same(batch[i], alone[i], i);
  }
}

TEST(BuildModels, EveryModelIsBuildModelsAndItsReferenceAFreshRun) {
  std::vector<Scenario> sc{short_scenario("exact", 1, true), short_scenario("paper", 1, false), short_scenario("exact", 2, true),
                           short_scenario("exact", 1, true)};
  sc[3].metrics.threshold_relative = 0.1;  // a relative threshold: the reference's t_a needs a second run
  sc[3].arm.link_damping_ratio = 0.005;
  Scenario bad = short_scenario("exact", 1, true);
  bad.impact.enabled = false;  // a calibration without an impact: build_model() throws InputError
  sc.push_back(bad);
  for (int threads : {1, 2}) {
    const std::vector<detail::ModelOutcome> built = detail::build_models(sc, threads);
    ASSERT_EQ(built.size(), sc.size());
    for (std::size_t i = 0; i + 1 < sc.size(); ++i) {
      ASSERT_TRUE(built[i].model) << "scenario " << i;
      const Model alone = build_model(sc[i]);
      const Model& m = *built[i].model;
      EXPECT_EQ(bits(m.impact_speed_m_s()), bits(alone.impact_speed_m_s())) << i;
      EXPECT_EQ(m.calibration_iterations(), alone.calibration_iterations()) << i;
      EXPECT_EQ(bits(m.uncontrolled().peak_endpoint_deflection_m), bits(alone.uncontrolled().peak_endpoint_deflection_m)) << i;
      EXPECT_EQ(bits(m.uncontrolled().attenuation_time_s), bits(alone.uncontrolled().attenuation_time_s)) << i;
      EXPECT_EQ(bits(m.uncontrolled().residual_deflection_m), bits(alone.uncontrolled().residual_deflection_m)) << i;
      EXPECT_EQ(m.uncontrolled().censored, alone.uncontrolled().censored) << i;
      if (sc[i].metrics.threshold_relative) continue;
      // The reference against a bare-arm run of its own at the resolved speed (what build_model ran before).
      Workspace ws(m);
      SimulateOptions o;
      o.reference_peak_m = 0.0;
      const SimulationResult fresh = simulate(m.with_calibration(m.impact_speed_m_s(), m.calibration_iterations(), {}), ws, std::nullopt, o);
      EXPECT_EQ(bits(fresh.metrics.peak_endpoint_deflection_m), bits(m.uncontrolled().peak_endpoint_deflection_m)) << i;
      EXPECT_EQ(bits(fresh.metrics.attenuation.time_s), bits(m.uncontrolled().attenuation_time_s)) << i;
      EXPECT_EQ(bits(fresh.metrics.residual_deflection_m), bits(m.uncontrolled().residual_deflection_m)) << i;
    }
    // The calibrated scenarios reach the target within the 0.1 % build_model promises.
    EXPECT_NEAR(built[0].model->uncontrolled().peak_endpoint_deflection_m, kDefaultTargetPeak_m, 1e-3 * kDefaultTargetPeak_m);
    ASSERT_TRUE(built.back().error);
    EXPECT_THROW(std::rethrow_exception(built.back().error), InputError);
  }
}

}  // namespace
}  // namespace absorber
