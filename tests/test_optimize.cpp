// The optimiser on the real kernel, kept small (30 s horizon, swarm 8, 5 iterations).
// References are invariants of the method: the thread count and early stopping change nothing
// (bit for bit), the polish never makes the optimum worse, a Pareto front holds no dominated
// point and only exact values; and a synthetic front with a known knee.
#include <gtest/gtest.h>

#include <map>

#include "absorber/core/error.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/search/landscape.hpp"
#include "absorber/search/optimize.hpp"

#include "optimize_test_helpers.hpp"
#include "test_helpers.hpp"

using namespace absorber;
using namespace absorber::test;


TEST(Optimize, OneAndTwoThreadsGiveTheSameResult) {
  const OptimizeSummary& a = run(1, true);
  const OptimizeSummary& b = run(2, true);
  expect_same_design(a.optimum.design, b.optimum.design);
  EXPECT_EQ(a.optimum.objective, b.optimum.objective);
  ASSERT_EQ(a.pso.history.size(), b.pso.history.size());
  for (std::size_t k = 0; k < a.pso.history.size(); ++k) {
    EXPECT_EQ(a.pso.history[k].best, b.pso.history[k].best);
    EXPECT_EQ(a.pso.history[k].mean, b.pso.history[k].mean);
  }
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (std::size_t i = 0; i < a.evaluations.size(); ++i) EXPECT_EQ(a.evaluations[i].objective, b.evaluations[i].objective);
}

// With two threads the modal check's models and the optimum's runs in them are computed on a
// thread of their own beside the search; with one thread after it, in order. The reference is
// that one-thread run: the same check, number for number, and the same count of simulations.
TEST(Optimize, TheModalCheckOnItsOwnThreadIsTheOneThreadCheck) {
  const OptimizeSummary& a = run(1, true);
  const OptimizeSummary& b = run(2, true);
  ASSERT_TRUE(a.modal_convergence && b.modal_convergence);
  const ModalConvergence &ca = *a.modal_convergence, &cb = *b.modal_convergence;
  ASSERT_EQ(ca.runs.size(), 2u);  // the scenario's mode and one added (small_options)
  ASSERT_EQ(ca.runs.size(), cb.runs.size());
  for (std::size_t i = 0; i < ca.runs.size(); ++i) {
    EXPECT_EQ(ca.runs[i].modes, cb.runs[i].modes);
    EXPECT_TRUE(ca.runs[i].ok);
    EXPECT_EQ(ca.runs[i].ok, cb.runs[i].ok);
    EXPECT_EQ(ca.runs[i].impact_speed_m_s, cb.runs[i].impact_speed_m_s);
    EXPECT_EQ(ca.runs[i].design.objective, cb.runs[i].design.objective);
    EXPECT_EQ(ca.runs[i].design.metrics.residual_deflection_m, cb.runs[i].design.metrics.residual_deflection_m);
    EXPECT_EQ(ca.runs[i].bare_arm.peak_endpoint_deflection_m, cb.runs[i].bare_arm.peak_endpoint_deflection_m);
  }
  EXPECT_EQ(ca.converged, cb.converged);
  EXPECT_EQ(ca.message, cb.message);
  EXPECT_EQ(a.simulations, b.simulations);
}

TEST(Optimize, EarlyStoppingChangesNoOptimum) {
  const OptimizeSummary& on = run(2, true);
  const OptimizeSummary& off = run(2, false);
  EXPECT_GT(on.stopped_early, 0);
  EXPECT_EQ(off.stopped_early, 0);
  expect_same_design(on.optimum.design, off.optimum.design);
  EXPECT_EQ(on.optimum.objective, off.optimum.objective);
  expect_same_design(on.pso_best.design, off.pso_best.design);
  for (std::size_t k = 0; k < on.pso.history.size(); ++k) EXPECT_EQ(on.pso.history[k].best, off.pso.history[k].best);
}

TEST(Optimize, PolishNeverWorseAndOptimumWithinBounds) {
  const OptimizeSummary& s = run(2, true);
  EXPECT_LE(s.optimum.objective, s.pso_best.objective);
  EXPECT_GE(s.polish_gain_s, 0.0);
  EXPECT_EQ(s.optimum.status, EvaluationStatus::Exact);
  EXPECT_TRUE(s.optimum.residual_exact);
  const Box b = s.options.bounds.box();
  const auto x = to_vector(s.optimum.design);
  for (int j = 0; j < 4; ++j) {
    EXPECT_GE(x[j], b.lower[j]);
    EXPECT_LE(x[j], b.upper[j]);
  }
  // The absorber shortens t_a against the uncontrolled arm (censored at the horizon).
  EXPECT_TRUE(calibrated_model().uncontrolled().censored);
  EXPECT_LT(s.optimum.metrics.attenuation.time_s, 20.0);
}

TEST(Optimize, ParetoFrontsHoldExactNonDominatedPoints) {
  const OptimizeSummary& s = run(2, true);
  for (int which = 0; which < 2; ++which) {
    const auto& front = which == 0 ? s.pareto_mass : s.pareto_residual;
    ASSERT_FALSE(front.empty());
    int knees = 0;
    for (const auto& p : front) {
      const auto& e = s.evaluations[p.evaluation];
      EXPECT_EQ(e.status, EvaluationStatus::Exact);
      if (which == 1) EXPECT_TRUE(e.residual_exact);
      knees += p.knee;
      const double other = which == 0 ? e.design.m3_kg : e.metrics.residual_deflection_m;
      EXPECT_EQ(p.other, other);
      EXPECT_EQ(p.objective_s, e.objective);
      // No exact evaluation of the same set dominates it.
      for (const auto& q : s.evaluations) {
        if (q.status != EvaluationStatus::Exact || (which == 1 && !q.residual_exact)) continue;
        const double qo = which == 0 ? q.design.m3_kg : q.metrics.residual_deflection_m;
        const bool dominates = q.objective <= e.objective && qo <= other && (q.objective < e.objective || qo < other);
        EXPECT_FALSE(dominates);
      }
    }
    EXPECT_EQ(knees, 1);
  }
}

TEST(Optimize, SyntheticParetoFrontAndKnee) {
  const auto f = pareto_front({{1, 5}, {2, 3}, {3, 4}, {4, 1}, {2, 3}, {5, 0.5}, {6, 0.5}});
  ASSERT_EQ(f.size(), 4u);
  const double expect[4][2] = {{1, 5}, {2, 3}, {4, 1}, {5, 0.5}};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(f[k].objective_s, expect[k][0]);
    EXPECT_EQ(f[k].other, expect[k][1]);
  }
  // Farthest below the chord from (1, 5) to (5, 0.5) in span-normalised coordinates: (2, 3).
  EXPECT_TRUE(f[1].knee);
  EXPECT_FALSE(f[0].knee || f[2].knee || f[3].knee);
}

TEST(Optimize, NothingToAttenuateWithThePrintedImpact) {
  Scenario sc;
  sc.simulation.t_end_s = 30.0;
  const Model m = build_model(sc);
  const OptimizeSummary s = optimize(m, small_options(2, true));
  EXPECT_TRUE(s.nothing_to_attenuate);
  EXPECT_TRUE(s.evaluations.empty());
  EXPECT_EQ(s.optimum.metrics.attenuation.time_s, 0.0);
  EXPECT_FALSE(s.absorber_engages(sc.absorber.beta0_rad));  // 5e-5 m does not drive it
  EXPECT_NE(s.BriefReport().find("Nothing to attenuate"), std::string::npos);
}

TEST(Optimize, InvalidOptionsAreRejected) {
  OptimizeOptions o = small_options(0, true);
  std::string e;
  EXPECT_FALSE(o.IsValid(&e));
  EXPECT_EQ(e, "OptimizeOptions::threads = 0: must be >= 1");
  EXPECT_THROW(optimize(calibrated_model(), o), InputError);
  o = small_options(1, true);
  o.bounds.range("r_m") = {0.8, 0.2};
  EXPECT_FALSE(o.IsValid(&e));
  EXPECT_EQ(e, "OptimizeOptions::bounds.r_m = 0.8..0.2: must be finite with lower <= upper (equal: a fixed variable)");
}

// The optimiser on each point family, from the shipped bounds files.
TEST(OptimizeFamilies, TmdSearchIsNoWorseThanWarburtonsDesigns) {
  // Reference: Warburton's tuning is the textbook design for an impulse. The search over
  // bounds/tmd.json (the full file: 100 s, swarm 20, 30 iterations, ~2 s) must find a t_a no worse
  // than the Warburton design at the optimum's own mass and position, and than the scenario's
  // default (Warburton, 50 g at the tip), both evaluated exactly in the same run.
  OptimizeProblem p = read_bounds_file(std::string(ABSORBER_SOURCE_DIR) + "/bounds/tmd.json");
  p.options.threads = 2;
  p.options.modal_check_extra_modes = 0;  // the hardware checks have their own tests (test_hardware_checks)
  const Model model = build_model(p.scenario);
  const OptimizeSummary s = optimize(model, p.options);
  ASSERT_EQ(s.optimum.status, EvaluationStatus::Exact);
  EXPECT_EQ(s.optimum.design.family, AbsorberFamily::Tmd);
  ASSERT_EQ(s.classical_tunings.size(), 2u);
  EXPECT_EQ(s.classical_tunings[0].first, "warburton");
  EXPECT_LE(s.optimum.objective, s.classical_tunings[0].second.objective);
  EXPECT_LE(s.optimum.objective, s.scenario_design.objective);
  // The design lies in the box of the file.
  const Box b = p.options.bounds.box();
  const std::vector<double> x = design_vector(s.optimum.design);
  for (int k = 0; k < 4; ++k) {
    EXPECT_GE(x[k], b.lower[k]);
    EXPECT_LE(x[k], b.upper[k]);
  }
}

TEST(OptimizeFamilies, NesSearchRunsAndBeatsItsDefault) {
  // Invariant of the method: the optimum is never worse than a design the search evaluated
  // exactly, here the scenario's own NES (k3 = 1e5, c = 0.05, 50 g at the tip). Short run.
  OptimizeProblem p = read_bounds_file(std::string(ABSORBER_SOURCE_DIR) + "/bounds/nes.json");
  p.options.threads = 2;
  p.options.modal_check_extra_modes = 0;
  p.options.pso.iterations = 5;
  p.options.polish.max_evaluations = 10;
  const Model model = build_model(p.scenario);
  const OptimizeSummary s = optimize(model, p.options);
  ASSERT_EQ(s.optimum.status, EvaluationStatus::Exact);
  EXPECT_EQ(s.optimum.design.family, AbsorberFamily::Nes);
  EXPECT_LE(s.optimum.objective, s.scenario_design.objective);
  EXPECT_TRUE(s.classical_tunings.empty());
}

TEST(OptimizeFamilies, BoundsFileNamesTheFamilyAndItsVariables) {
  nlohmann::json j = {{"family", "tmd"},
                      {"variables", {{"m3_kg", {{"lower", 0.05}, {"upper", 0.3}}}}}};
  try {
    parse_bounds(j);
    FAIL() << "rod variables were accepted for a tmd search";
  } catch (const InputError& e) {
    // The first missing variable of the family, by its pointer.
    EXPECT_EQ(e.where(), "/variables/m_kg");
  }
  j = {{"family", "nes"}, {"scenario", {{"absorber", {{"family", "tmd"}}}}}};
  try {
    parse_bounds(j);
    FAIL() << "two different families were accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/family");
  }
}

TEST(Objective, TheCliffOfTheMainJobIsAnExchangeBeatsOnlyTheIntegralIsContinuous) {
  // The cliff's case, exact model, calibrated, m3 = 0.05, c2 = 0.001, rc3 = 0.1: between
  // r = 0.7417 and 0.742 m t_a jumps by 0.26 s (measured 2026-12-14: 5.9185 -> 6.1776 s). The
  // envelope's time jumps too (5.922 -> 6.178 s): a beat of the energy exchange, not a crest, moves
  // across the threshold there, and every "last time above" measure jumps with it. The decay
  // integral changes by 1.5e-4 of itself.
  Scenario s;
  s.model = "exact";
  s.impact.target_peak_m = 0.0881;
  const Model model = build_model(s);
  Workspace ws(model);
  auto at = [&](double r) { return simulate(model, ws, AbsorberDesign{0.05, 0.001, 0.1, r}).metrics; };
  const Metrics a = at(0.7417), b = at(0.742);
  EXPECT_GT(b.attenuation.time_s - a.attenuation.time_s, 0.2);
  EXPECT_GT(b.envelope_attenuation.time_s - a.envelope_attenuation.time_s, 0.2);
  EXPECT_LT(std::abs(b.decay_integral_m2_s - a.decay_integral_m2_s), 1e-3 * a.decay_integral_m2_s);
}

TEST(Objective, EachKindIsMinimisedAndNamedInTheBoundsFile) {
  for (ObjectiveKind k : {ObjectiveKind::EnvelopeAttenuationTime, ObjectiveKind::DecayIntegral}) {
    SCOPED_TRACE(to_string(k));
    OptimizeOptions o = small_options(2, true);
    o.objective = k;
    o.companion_runs = false;  // the objective alone is under test
    const OptimizeSummary s = optimize(calibrated_model(), o);
    const double thr = calibrated_model().threshold_m();
    // The optimum's objective is its measure (exact re-run) and no exact evaluation beats it.
    const Metrics& m = s.optimum.metrics;
    EXPECT_DOUBLE_EQ(s.optimum.objective, k == ObjectiveKind::DecayIntegral ? m.decay_integral_m2_s / (thr * thr)
                                                                            : m.envelope_attenuation.time_s);
    for (const DesignEvaluation& e : s.evaluations)
      if (e.status == EvaluationStatus::Exact) EXPECT_LE(s.optimum.objective, e.objective + 1e-9);
    // Early stopping changes nothing here either.
    o.early_stopping = false;
    const OptimizeSummary off = optimize(calibrated_model(), o);
    EXPECT_EQ(off.optimum.objective, s.optimum.objective);
  }
  nlohmann::json b = {{"variables",
                       {{"m3_kg", {{"lower", 0.05}, {"upper", 0.3}}},
                        {"c2_N_m_s_per_rad", {{"lower", 0.0001}, {"upper", 0.001}}},
                        {"rc3_m", {{"lower", 0.1}, {"upper", 0.5}}},
                        {"r_m", {{"lower", 0.2}, {"upper", 0.8}}}}},
                      {"objective", "decay_integral_s"}};
  EXPECT_EQ(parse_bounds(b).options.objective, ObjectiveKind::DecayIntegral);
  b["objective"] = "t_a";
  try {
    parse_bounds(b);
    FAIL() << "an unknown objective was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/objective");
  }
}

TEST(Landscape, NearestJumpOfASyntheticScan) {
  // A smooth ramp with one step of 0.3 s between x = 0.52 and 0.53: found there, signed, at its
  // distance from the centre; the ramp's own steps (0.01 s) are not jumps.
  Scan1D s;
  s.center = 0.5;
  s.fine = true;
  for (int i = 0; i <= 10; ++i) {
    s.x.push_back(0.45 + 0.01 * i);
    DesignEvaluation e;
    e.metrics.attenuation.time_s = 6.0 + 0.01 * i + (s.x.back() > 0.525 ? 0.3 : 0.0);
    s.points.push_back(e);
  }
  const auto j = nearest_jump(s);
  ASSERT_TRUE(j.has_value());
  EXPECT_NEAR(j->at, 0.525, 1e-12);
  EXPECT_NEAR(j->distance, 0.025, 1e-12);
  EXPECT_NEAR(j->size_s, 0.31, 1e-12);
  for (auto& e : s.points) e.metrics.attenuation.time_s = 6.0;
  EXPECT_FALSE(nearest_jump(s).has_value());
}

TEST(Landscape, TheMainJobsOptimumIsOnACliffAndTheGridHasItsShape) {
  // The cliff (Objective.TheCliff... above): 1 mm in r crosses it, so the worst of the
  // 24 neighbours is > 2 % above the design (measured 2026-12-14: 6.32 s against 5.918 s).
  Scenario sc;
  sc.model = "exact";
  sc.impact.target_peak_m = 0.0881;
  const Model model = build_model(sc);
  DesignBounds b;
  LandscapeOptions lo;
  lo.threads = 2;
  const AbsorberDesign d{0.05, 0.001, 0.1, 0.741};
  const LocalRobustness r = local_robustness(model, b, d, lo);
  ASSERT_EQ(r.neighbours.size(), 24u);
  EXPECT_EQ(r.failed, 0);
  EXPECT_TRUE(r.on_cliff);
  EXPECT_GT(r.worst_attenuation_time_s, 1.02 * r.center_attenuation_time_s);
  EXPECT_GE(r.worst_attenuation_time_s, r.mean_attenuation_time_s);
  // A 3 x 3 grid over (m3, r) on a shorter horizon: the points in row-major order at the axes.
  Scenario s30 = sc;
  s30.simulation.t_end_s = 30.0;
  const Model m30 = build_model(s30);
  lo.objective = ObjectiveKind::DecayIntegral;
  const Landscape2D g = landscape_grid(m30, b, d, 0, 3, 3, lo);
  ASSERT_EQ(g.points.size(), 9u);
  EXPECT_EQ(g.xa.front(), b.range("m3_kg").lower);
  EXPECT_EQ(g.xb.back(), b.range("r_m").upper);
  EXPECT_EQ(g.points[1 * 3 + 2].design.m3_kg, g.xa[1]);
  EXPECT_EQ(g.points[1 * 3 + 2].design.r_m, g.xb[2]);
  EXPECT_EQ(g.points[4].design.c2_N_m_s_per_rad, d.c2_N_m_s_per_rad);
  const double thr = m30.threshold_m();
  EXPECT_DOUBLE_EQ(g.points[4].objective, g.points[4].metrics.decay_integral_m2_s / (thr * thr));
}

TEST(Optimize, ActiveBoundsListExactlyTheVariablesOnABoundWithAnExactStepInward) {
  // Invariant of the definition: a variable is listed iff it lies within 1e-3 of its range from
  // a bound, and its inward run differs from the optimum in that variable alone, by 1 % of the range.
  const OptimizeSummary& s = run(2, true);
  const Box box = s.options.bounds.box();
  const std::vector<double> x = design_vector(s.optimum.design);
  std::size_t expected = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    const double range = box.upper[k] - box.lower[k];
    expected += (std::abs(x[k] - box.lower[k]) <= kActiveBoundTolerance * range) + (std::abs(x[k] - box.upper[k]) <= kActiveBoundTolerance * range);
  }
  ASSERT_EQ(s.active_bounds.size(), expected);
  EXPECT_GT(expected, 0u);  // this small problem ends on bounds too, so the checks below run
  for (const ActiveBound& a : s.active_bounds) {
    SCOPED_TRACE(a.variable);
    std::size_t k = 0;
    while (variable_names(s.options.bounds.family)[k] != a.variable) ++k;
    const std::vector<double> xi = design_vector(a.inward.design);
    const double range = box.upper[k] - box.lower[k];
    EXPECT_NEAR(a.step, 0.01 * range, 1e-15);
    EXPECT_NEAR(xi[k], a.bound + (a.upper ? -a.step : a.step), 1e-12 * range);
    for (std::size_t m = 0; m < 4; ++m)
      if (m != k) EXPECT_EQ(xi[m], x[m]);
    ASSERT_EQ(a.inward.status, EvaluationStatus::Exact);
    EXPECT_DOUBLE_EQ(a.objective_change, a.inward.objective - s.optimum.objective);
  }
}

TEST(Optimize, AConstrainedOptimumSatisfiesEveryConstraint) {
  // The small problem's unconstrained optimum turns the rod by ~4.7 rad; limit it to 3 rad, its
  // spring torque to 500 N m (the box's heavy rods reach ~400 N m at 1-3 rad), and require the rod
  // to fit on the link: the optimum found is feasible
  // (each violation 0, checked from its own metrics), and it is no better than the unconstrained.
  OptimizeOptions o = small_options(2, true);
  o.constraints.max_abs_beta_rad = 3.0;
  o.constraints.max_spring_torque_N_m = 500.0;
  o.constraints.rod_fits_on_link = true;
  o.companion_runs = false;
  const OptimizeSummary s = optimize(calibrated_model(), o);
  ASSERT_TRUE(s.optimum.feasible) << s.optimum.violations.total();
  EXPECT_LE(s.optimum.metrics.max_abs_beta_rad, 3.0);
  EXPECT_LE(s.optimum.k22_N_m_per_rad * s.optimum.metrics.max_abs_beta_rad, 500.0);
  const AbsorberDesign& d = s.optimum.design;
  EXPECT_GE(d.r_m - 2.0 * d.rc3_m, 0.0);
  EXPECT_LE(d.r_m + 2.0 * d.rc3_m, calibrated_model().scenario().arm.l2_m);
  EXPECT_GE(s.optimum.objective, run(2, true).optimum.objective);
  long infeasible = 0;
  for (const DesignEvaluation& e : s.evaluations) infeasible += e.feasible ? 0 : 1;
  EXPECT_GT(infeasible, 0);  // the constraints bit: some candidates were infeasible
  // A mass limit below the box's lower bound: nothing is feasible, and the summary says so.
  o.constraints = {};
  o.constraints.max_added_mass_kg = 0.01;
  const OptimizeSummary none = optimize(calibrated_model(), o);
  EXPECT_FALSE(none.optimum.feasible);
  EXPECT_GT(none.optimum.violations.mass, 0.0);
}

TEST(Optimize, AConstrainedSearchIsTheSameWithOneAndTwoThreads) {
  // The feasibility ranking is computed per design inside the batch, so the batch contract (the
  // result does not depend on how the batch is evaluated) carries over: bit for bit.
  OptimizeOptions o = small_options(1, true);
  o.constraints.max_abs_beta_rad = 3.0;
  o.constraints.rod_fits_on_link = true;
  o.companion_runs = false;
  const OptimizeSummary a = optimize(calibrated_model(), o);
  o.threads = 2;
  const OptimizeSummary b = optimize(calibrated_model(), o);
  expect_same_design(a.optimum.design, b.optimum.design);
  EXPECT_EQ(a.optimum.objective, b.optimum.objective);
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (std::size_t i = 0; i < a.evaluations.size(); ++i) {
    EXPECT_EQ(a.evaluations[i].objective, b.evaluations[i].objective);
    EXPECT_EQ(a.evaluations[i].violations.total(), b.evaluations[i].violations.total());
  }
}

// The progress a run reports: per phase, "best" is the best so far. Reference: an invariant of a
// minimisation's record (the best so far never rises); the polish starts from the PSO's best, so
// its first best is not above it.
TEST(Optimize, ProgressBestNeverRisesWithinAPhase) {
  OptimizeOptions o = small_options(2, true);
  o.companion_runs = false;
  std::vector<OptimizeProgress> seen;
  const OptimizeSummary s = optimize(calibrated_model(), o, [&](const OptimizeProgress& p) { seen.push_back(p); });
  std::map<std::string, double> last;
  int polish_steps = 0;
  for (const OptimizeProgress& p : seen) {
    if (last.count(p.phase)) EXPECT_LE(p.best_objective_s, last[p.phase]) << p.phase << " step " << p.iteration;
    last[p.phase] = p.best_objective_s;
    if (p.phase == "polish") {
      ++polish_steps;
      EXPECT_LE(p.best_objective_s, s.pso.best_f);
    }
  }
  EXPECT_EQ(polish_steps, s.polish_evaluations);
  ASSERT_TRUE(last.count("polish"));
  EXPECT_EQ(last["polish"], std::min(s.pso.best_f, [&] {
              double b = s.pso.best_f;
              for (std::size_t i = static_cast<std::size_t>(s.pso.evaluations); i < s.evaluations.size(); ++i)
                b = std::min(b, s.evaluations[i].objective);
              return b;
            }()));
}
