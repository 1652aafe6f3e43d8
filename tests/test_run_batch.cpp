// Independent single runs as one batch (dynamics/run_batch.hpp), the search's batches of
// evaluations over it (search/ensemble_batch.hpp), and many calibrations in lock
// step (analysis/model_batch.hpp): each result is the run alone, bit for bit (the ensemble's
// invariant: a lane's numbers do not depend on its lane-mates, the width or the thread count),
// whatever the mix of models and state sizes; and a calibrated model's uncontrolled reference is
// a fresh bare-arm run at its resolved speed (the reference is the best secant iterate's run,
// not run again).
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "analysis/model_batch.hpp"
#include "absorber/search/objective.hpp"
#include "dynamics/kernel_run.hpp"
#include "dynamics/run_batch.hpp"
#include "search/ensemble_batch.hpp"

namespace absorber {
namespace {

std::uint64_t bit_pattern(double x) { return std::bit_cast<std::uint64_t>(x); }

// Short horizons: the impact at 10 s, the residual window of 5 s after it.
Scenario short_scenario(const std::string& model, int modes, bool calibrated) {
  Scenario s = default_scenario();
  s.model = model;
  s.modes = modes;
  s.simulation.t_end_s = 16.0;
  s.metrics.residual_window_s = 5.0;
  s.simulation.integrator = IntegratorKind::EnsembleVerner98;  // the lanes (the tests that want SUNDIALS say so)
  if (!calibrated) {
    s.impact.target_peak_m.reset();
    s.impact.speed_m_s = 120.0;
  }
  return s;
}

void expect_same(const SimulationResult& a, const SimulationResult& b, std::size_t i) {
  ASSERT_EQ(a.ok, b.ok) << "run " << i;
  EXPECT_EQ(bit_pattern(a.metrics.peak_endpoint_deflection_m), bit_pattern(b.metrics.peak_endpoint_deflection_m)) << "run " << i;
  EXPECT_EQ(bit_pattern(a.metrics.attenuation.time_s), bit_pattern(b.metrics.attenuation.time_s)) << "run " << i;
  EXPECT_EQ(bit_pattern(a.metrics.residual_deflection_m), bit_pattern(b.metrics.residual_deflection_m)) << "run " << i;
  EXPECT_EQ(bit_pattern(a.metrics.max_abs_beta_rad), bit_pattern(b.metrics.max_abs_beta_rad)) << "run " << i;
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations) << "run " << i;
  EXPECT_EQ(a.steps, b.steps) << "run " << i;
  ASSERT_EQ(a.response.t_s.size(), b.response.t_s.size()) << "run " << i;
  for (std::size_t k = 0; k < a.response.t_s.size(); ++k)
    ASSERT_EQ(bit_pattern(a.response.endpoint_deflection_m[k]), bit_pattern(b.response.endpoint_deflection_m[k])) << "run " << i << " sample " << k;
}

// The batch's runs with the references simulate() gives each alone (a fresh workspace per
// SUNDIALS run's model, as a lone caller would have).
std::vector<SimulationResult> alone(const std::vector<detail::RunSpec>& runs) {
  std::vector<SimulationResult> out;
  for (const auto& r : runs) {
    Workspace ws(*r.model);
    out.push_back(simulate(*r.model, ws, r.design, r.options));
  }
  return out;
}

TEST(SimulateRuns, EveryRunOfAMixedBatchIsTheRunAlone) {
  // Three state sizes on the ensemble and a SUNDIALS model, recorded and not, in one batch: the
  // 3-mode runs (state size 8) go on W = 4 registers, the one 2-mode run (6) on W = 1, the 1-mode
  // and paper runs (4: eleven of them) on W = 8, with 1 and 2 threads (ensemble_width_for of a
  // thread's share): every width and both integrators in one batch. The reference: simulate() of
  // each run alone (the ensemble's invariant: a lane's numbers do not depend on its lane-mates or
  // the width; a SUNDIALS run is simulate() itself, with the same integrator).
  const Model m1 = Model::uncalibrated(short_scenario("exact", 1, false));
  const Model m2 = Model::uncalibrated(short_scenario("exact", 2, false));
  const Model m3 = Model::uncalibrated(short_scenario("exact", 3, false));
  const Model mp = Model::uncalibrated(short_scenario("paper", 1, false));
  Scenario sv = short_scenario("exact", 1, false);
  sv.simulation.integrator = IntegratorKind::Verner98;
  const Model ms = Model::uncalibrated(sv);
  SimulateOptions rec;
  rec.record = true;
  const AbsorberDesign d = m1.scenario().absorber.design;
  AbsorberDesign d2 = d;
  d2.m3_kg = 0.2;
  d2.r_m = 0.7;
  // The state sizes the widths above assume.
  EXPECT_EQ(detail::KernelRun(m3, d, {}).state_size(), 8);
  EXPECT_EQ(detail::KernelRun(m3, std::nullopt, {}).state_size(), 8);
  EXPECT_EQ(detail::KernelRun(m2, d2, {}).state_size(), 6);
  EXPECT_EQ(detail::KernelRun(m1, d2, {}).state_size(), 4);
  EXPECT_EQ(detail::KernelRun(mp, d2, {}).state_size(), 4);
  std::vector<detail::RunSpec> runs{{&m3, d, {}}, {&m2, d2, rec}, {&mp, d2, rec}, {&m3, std::nullopt, rec}, {&ms, d, {}},
                                    {&m3, d2, {}}, {&ms, std::nullopt, rec}, {&m1, d2, {}}};
  for (int k = 0; k < 9; ++k) {
    AbsorberDesign dk = d;
    dk.c2_N_m_s_per_rad *= 1.0 + 0.3 * k;
    dk.r_m = 0.3 + 0.05 * k;
    runs.push_back({&mp, dk, k % 3 == 0 ? rec : SimulateOptions{}});
  }
  const std::vector<SimulationResult> ref = alone(runs);
  for (int threads : {1, 2}) {
    const std::vector<SimulationResult> batch = detail::simulate_runs(runs, threads);
    ASSERT_EQ(batch.size(), runs.size());
    for (std::size_t i = 0; i < runs.size(); ++i) expect_same(batch[i], ref[i], i);
  }
  EXPECT_TRUE(ref[4].ok && ref[6].ok);  // the SUNDIALS runs ran (not two equal failures)
  // The registers' counts summed over the batch: each ensemble run's steps are attempted on some
  // lane, so the lane attempts are at least their sum (rejected attempts add to it), and a register
  // never has more runs than lanes.
  std::vector<SimulationResult> got(runs.size());
  detail::BatchItems items;
  items.count = static_cast<long>(runs.size());
  items.shape = [&](long i) { return detail::shape_of(*runs[i].model, runs[i].design, runs[i].options); };
  items.spec = [&](long i) { return std::optional<detail::RunSpec>(runs[i]); };
  items.done = [&](long i, SimulationResult&& r) { got[i] = std::move(r); };
  items.failed = [](long i, std::exception_ptr) { ADD_FAILURE() << "run " << i; };
  detail::EnsembleStats st;
  detail::run_batch(items, 1, nullptr, &st);
  long steps = 0;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (runs[i].model != &ms) steps += ref[i].steps;
  EXPECT_GE(st.lane_attempts, steps);
  EXPECT_LE(st.lane_attempts, st.width * st.iterations);
  EXPECT_LE(st.lane_slots, st.width * st.iterations);  // each register at most the widest
  EXPECT_LE(st.lane_attempts, st.lane_slots);
  EXPECT_EQ(st.width, std::min(8, detail::ensemble_width()));  // the state size 4's register
  // The nine paper-model rods share a register's SIMD pack (one kind), so some attempts were packed,
  // and the batch's sum over its tasks carries that count (0 if the sum dropped it).
  if (detail::ensemble_width() > 1) EXPECT_GT(st.packed_lane_attempts, 0);
  EXPECT_LE(st.packed_lane_attempts, st.lane_attempts);
}

// The register plan (run_batch.hpp's rule, counted by hand). A step of W = 8 costs about 2.5 of
// W = 1 and 1.5 of W = 4 (bench/README.md), so four kinds of 3 runs on 2 threads cost 4 x 1.67
// steps on one W = 4 register each, against 8 x 1.67 on two per kind; a lone kind of 2 runs keeps
// a one-lane register on each thread (the wall time of one run).
TEST(RunBatch, AKindsFewRunsShareOneRegisterWhenTheKindsFillTheThreads) {
  const auto plan = [](const std::vector<long>& runs, int threads) {
    std::vector<std::pair<long, int>> out;
    for (const detail::RegisterPlan& p : detail::plan_registers(runs, threads)) out.push_back({p.registers, p.width});
    return out;
  };
  using P = std::vector<std::pair<long, int>>;
  EXPECT_EQ(plan({3, 3, 3, 3}, 2), (P{{1, 4}, {1, 4}, {1, 4}, {1, 4}}));  // a polish round of four families
  EXPECT_EQ(plan({140, 140}, 2), (P{{2, 8}, {2, 8}}));                    // a swarm's batches: every thread on each
  EXPECT_EQ(plan({2}, 2), (P{{2, 1}}));                                   // one kind, fewer runs than 8 per thread
  EXPECT_EQ(plan({5}, 2), (P{{2, 4}}));
  EXPECT_EQ(plan({9, 1}, 2), (P{{2, 8}, {1, 1}}));                        // 2 + 1 full registers: one each
  EXPECT_EQ(plan({1}, 1), (P{{1, 1}}));
  EXPECT_EQ(plan({20, 3}, 1), (P{{1, 8}, {1, 4}}));
}

TEST(RunBatch, AnItemThatThrowsIsThatItemsErrorAndTheOthersRunAlone) {
  // Items 0 (the first of its shape, so the next one fixes the shape's state size) and 3 throw in
  // their setup, item 5 (a SUNDIALS run) too, item 6 in done(); item 2 has nothing to run. Every
  // other item's result is simulate() of its run alone, bit for bit (the reference, as above).
  const Model m1 = Model::uncalibrated(short_scenario("exact", 1, false));
  const Model mp = Model::uncalibrated(short_scenario("paper", 1, false));
  Scenario sv = short_scenario("paper", 1, false);
  sv.simulation.integrator = IntegratorKind::Verner98;
  const Model ms = Model::uncalibrated(sv);
  const AbsorberDesign d = m1.scenario().absorber.design;
  AbsorberDesign d2 = d;
  d2.r_m = 0.7;
  const std::vector<detail::RunSpec> runs{{&m1, d, {}},  {&m1, d2, {}}, {&mp, d, {}}, {&mp, d2, {}}, {&mp, d, {}},
                                          {&ms, d, {}},  {&m1, std::nullopt, {}}, {&ms, d2, {}}, {&m1, d, {}}};
  const std::vector<SimulationResult> ref = alone(runs);
  const auto throws_in_setup = [](long i) { return i == 0 || i == 3 || i == 5; };
  for (int threads : {1, 2}) {
    std::vector<SimulationResult> got(runs.size());
    std::vector<std::string> error(runs.size());
    std::vector<int> calls(runs.size(), 0);
    detail::BatchItems items;
    items.count = static_cast<long>(runs.size());
    items.shape = [&](long i) { return detail::shape_of(*runs[i].model, runs[i].design, runs[i].options); };
    items.spec = [&](long i) -> std::optional<detail::RunSpec> {
      ++calls[i];
      if (throws_in_setup(i)) throw std::runtime_error("setup " + std::to_string(i));
      if (i == 2) return std::nullopt;
      return runs[i];
    };
    items.done = [&](long i, SimulationResult&& r) {
      if (i == 6) throw std::runtime_error("done 6");
      got[i] = std::move(r);
    };
    items.failed = [&](long i, std::exception_ptr e) {
      try {
        std::rethrow_exception(e);
      } catch (const std::exception& x) {
        error[i] = x.what();
      }
    };
    detail::run_batch(items, threads);
    for (std::size_t i = 0; i < runs.size(); ++i) {
      EXPECT_EQ(calls[i], 1) << "item " << i << ": spec() once";
      if (throws_in_setup(static_cast<long>(i))) {
        EXPECT_EQ(error[i], "setup " + std::to_string(i));
      } else if (i == 6) {
        EXPECT_EQ(error[i], "done 6");
      } else if (i == 2) {
        EXPECT_TRUE(error[i].empty());
        EXPECT_EQ(got[i].steps, 0);  // never run
      } else {
        EXPECT_TRUE(error[i].empty()) << error[i];
        expect_same(got[i], ref[i], i);
      }
    }
  }
}

TEST(EvaluateRequests, EveryDesignIsEvaluateDesignAlone) {
  // The search's batches (detail::evaluate_requests) over models on both integrators, with
  // cutoffs (early stops) and a design the rod family rejects: each evaluation is
  // evaluate_design() of that request alone (the reference; the lanes' invariant as above).
  const Model me = Model::uncalibrated(short_scenario("exact", 1, false));
  Scenario sv = short_scenario("paper", 1, false);
  sv.simulation.integrator = IntegratorKind::Verner98;
  const Model ms = Model::uncalibrated(sv);
  std::vector<AbsorberDesign> designs;
  for (int k = 0; k < 6; ++k) {
    AbsorberDesign dk = me.scenario().absorber.design;
    dk.c2_N_m_s_per_rad *= 1.0 + 0.5 * k;
    dk.r_m = 0.35 + 0.1 * k;
    designs.push_back(dk);
  }
  designs[4].r_m = 50.0;  // off the link
  std::vector<detail::EnsembleRequest> req;
  for (std::size_t k = 0; k < designs.size(); ++k)
    for (const Model* m : {&me, &ms}) req.push_back({m, &designs[k], k % 2 ? 0.5 : HUGE_VAL});
  const EvaluationOptions options;
  for (int threads : {1, 2}) {
    std::vector<Workspace> ws;
    for (int t = 0; t < threads; ++t) ws.emplace_back(me);
    std::vector<DesignEvaluation> got;
    detail::evaluate_requests(req, options, ws, got);
    ASSERT_EQ(got.size(), req.size());
    for (std::size_t i = 0; i < req.size(); ++i) {
      Workspace lone(*req[i].model);
      const DesignEvaluation ref = evaluate_design(*req[i].model, lone, *req[i].design, req[i].cutoff, options);
      EXPECT_EQ(got[i].status, ref.status) << i;
      EXPECT_EQ(got[i].reason, ref.reason) << i;
      EXPECT_EQ(bit_pattern(got[i].objective), bit_pattern(ref.objective)) << i;
      EXPECT_EQ(bit_pattern(got[i].metrics.attenuation.time_s), bit_pattern(ref.metrics.attenuation.time_s)) << i;
      EXPECT_EQ(got[i].rhs_evaluations, ref.rhs_evaluations) << i;
    }
    EXPECT_EQ(got[8].status, EvaluationStatus::Rejected);
    EXPECT_EQ(got[9].status, EvaluationStatus::Rejected);
    EXPECT_EQ(got[2].status, EvaluationStatus::LowerBound);  // a cutoff of 0.5 s stops any design early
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
      EXPECT_EQ(bit_pattern(m.impact_speed_m_s()), bit_pattern(alone.impact_speed_m_s())) << i;
      EXPECT_EQ(m.calibration_iterations(), alone.calibration_iterations()) << i;
      EXPECT_EQ(bit_pattern(m.uncontrolled().peak_endpoint_deflection_m), bit_pattern(alone.uncontrolled().peak_endpoint_deflection_m)) << i;
      EXPECT_EQ(bit_pattern(m.uncontrolled().attenuation_time_s), bit_pattern(alone.uncontrolled().attenuation_time_s)) << i;
      EXPECT_EQ(bit_pattern(m.uncontrolled().residual_deflection_m), bit_pattern(alone.uncontrolled().residual_deflection_m)) << i;
      EXPECT_EQ(m.uncontrolled().censored, alone.uncontrolled().censored) << i;
      if (sc[i].metrics.threshold_relative) continue;
      // The reference against a bare-arm run of its own at the resolved speed (what build_model ran before).
      Workspace ws(m);
      SimulateOptions o;
      o.reference_peak_m = 0.0;
      const SimulationResult fresh = simulate(m.with_calibration(m.impact_speed_m_s(), m.calibration_iterations(), {}), ws, std::nullopt, o);
      EXPECT_EQ(bit_pattern(fresh.metrics.peak_endpoint_deflection_m), bit_pattern(m.uncontrolled().peak_endpoint_deflection_m)) << i;
      EXPECT_EQ(bit_pattern(fresh.metrics.attenuation.time_s), bit_pattern(m.uncontrolled().attenuation_time_s)) << i;
      EXPECT_EQ(bit_pattern(fresh.metrics.residual_deflection_m), bit_pattern(m.uncontrolled().residual_deflection_m)) << i;
    }
    // The calibrated scenarios reach the target within the 0.1 % build_model promises.
    EXPECT_NEAR(built[0].model->uncontrolled().peak_endpoint_deflection_m, kDefaultTargetPeak_m, 1e-3 * kDefaultTargetPeak_m);
    ASSERT_TRUE(built.back().error);
    EXPECT_THROW(std::rethrow_exception(built.back().error), InputError);
  }
}

}  // namespace
}  // namespace absorber
