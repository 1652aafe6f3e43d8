// absorber-compare's bare arm, damping axis and travel budgets, on the small problem of
// test_compare.cpp (the three bounds files, a 30 s horizon, swarm 4, 2 iterations, 5 polish
// steps). References: absorber-sim --no-absorber on the same scenario (an independent path: the
// program parses, calibrates and simulates the bare arm itself), invariants of the study (a
// design-point entry of the damping axis is the optimum itself; non-binding budgets change
// nothing), and an independent re-simulation of every budgeted optimum (its measured travel).
// The damped bare arm's t_a against the closed form of a damped oscillator is in
// test_hardware_checks.cpp (DampedBareArmMatchesTheClosedFormOfADampedOscillator).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/search/compare.hpp"
#include "compare_test_helpers.hpp"
#include "cli_test_helpers.hpp"
#include "model/families/family.hpp"
#include "report/comparison_report.hpp"
#include "test_helpers.hpp"

namespace absorber {
namespace {


ComparisonOptions small_options() {
  ComparisonOptions o;
  o.impact_peaks_m = {0.0881};
  o.payload_factors = {1.0};
  o.added_masses_kg = {0.05};
  o.energy_horizon_s = 5.0;
  o.threads = 2;
  return o;
}

// absorber-sim --no-absorber on bounds/paper.json's scenario with the small problem's horizon.
nlohmann::json bare_arm_by_the_program(double link_damping_ratio) {
  const fs::path d = temp_dir("bare");
  const std::string args = "--bounds " + std::string(ABSORBER_SOURCE_DIR) + "/bounds/paper.json --no-absorber --set simulation.t_end_s=30 " +
                           "--set arm.link_damping_ratio=" + std::to_string(link_damping_ratio) + " --quiet --out " + (d / "o").string();
  const CliRun r = run_program(ABSORBER_SIM, args);
  EXPECT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "o" / "summary.json"));
  fs::remove_all(d);
  return j;
}

void expect_same_bare_arm(const UncontrolledReference& b, const nlohmann::json& sim) {
  EXPECT_NEAR(b.peak_endpoint_deflection_m, sim.at("peak_endpoint_deflection_m").get<double>(), 1e-6 * b.peak_endpoint_deflection_m);
  EXPECT_NEAR(b.attenuation_time_s, sim.at("attenuation_time_s").get<double>(), 1e-6 * std::max(1.0, b.attenuation_time_s));
  EXPECT_EQ(b.censored, sim.at("censored").get<bool>());
  EXPECT_NEAR(b.residual_deflection_m, sim.at("residual_deflection_m").get<double>(), 1e-6 * b.peak_endpoint_deflection_m);
}

TEST(CompareAxes, TheBareArmRowAndTheDampingAxisAreTheProgramsBareArm) {
  ComparisonOptions o = small_options();
  o.link_damping_ratios = {0.0, 0.005};
  const ComparisonResult r = compare_families(test::small_comparison_problem(), o);
  const nlohmann::json sim0 = bare_arm_by_the_program(0.0), sim5 = bare_arm_by_the_program(0.005);
  {
    SCOPED_TRACE("the headline's bare arm (undamped)");
    expect_same_bare_arm(r.bare_arm, sim0);
  }
  ASSERT_EQ(r.bare_damping.size(), 2u);
  ASSERT_TRUE(r.bare_damping[1].ok) << r.bare_damping[1].failure;
  {
    SCOPED_TRACE("the damping axis's bare arm at 0.5 %");
    expect_same_bare_arm(r.bare_damping[1].bare_arm, sim5);
  }
  // With 0.5 % the bare arm settles within the 30 s (undamped it does not): the axis is not flat.
  EXPECT_FALSE(r.bare_damping[1].bare_arm.censored);
  EXPECT_TRUE(r.bare_damping[0].bare_arm.censored);
  const double bare5 = sim5.at("attenuation_time_s").get<double>();
  for (const FamilyComparison& fc : r.families) {
    SCOPED_TRACE(to_string(fc.family));
    ASSERT_EQ(fc.optimum.status, EvaluationStatus::Exact) << fc.optimum.reason;
    ASSERT_EQ(fc.damping.size(), 2u);
    ASSERT_EQ(fc.damping_rerun.size(), 2u);
    // The undamped bare arm is censored: the headline benefit is a bound ("ratio at most").
    EXPECT_EQ(fc.benefit.bound, "ratio at most");
    EXPECT_NEAR(fc.benefit.ratio_to_bare_arm, fc.optimum.metrics.attenuation.time_s / sim0.at("attenuation_time_s").get<double>(), 1e-6);
    // 0 % is the design scenario: its entry is the optimum, and the re-run as built is the payload
    // sweep's 1x point (the same built absorber in the same scenario).
    ASSERT_TRUE(fc.damping[0].ok && fc.damping_rerun[0].ok && fc.payload[0].ok);
    EXPECT_EQ(fc.damping[0].attenuation_time_s, fc.optimum.metrics.attenuation.time_s);
    EXPECT_NEAR(fc.damping_rerun[0].attenuation_time_s, fc.payload[0].attenuation_time_s, 1e-9);
    // At 0.5 % each ratio is t_a over the program's bare-arm t_a.
    for (const ComparisonPoint* p : {&fc.damping[1], &fc.damping_rerun[1]}) {
      ASSERT_TRUE(p->ok) << p->failure;
      ASSERT_TRUE(p->benefit.has_value());
      EXPECT_NEAR(p->benefit->ratio_to_bare_arm, p->attenuation_time_s / bare5, 1e-6);
      EXPECT_EQ(p->benefit->worse_than_bare_arm, !p->censored && p->attenuation_time_s > bare5);
    }
  }
  // The files: the bare arm in optimum.json's layout, the damping axis as JSON and CSV, and a
  // plain warning in comparison.md exactly where a family is worse than the bare arm.
  const fs::path d = temp_dir("compare-axes");
  write_comparison((d / "c").string(), r);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "c" / "comparison.json"));
  EXPECT_EQ(j.at("bare_arm").at("modes").get<int>(), 1);
  EXPECT_EQ(j.at("bare_arm").at("model").get<std::string>(), "exact");
  EXPECT_EQ(j.at("damping_axis").at("bare_arm").size(), 2u);
  EXPECT_EQ(j.at("families")[0].at("damping_axis").size(), 2u);
  EXPECT_TRUE(fs::exists(d / "c" / "damping_sweep.csv"));
  std::stringstream md;
  md << std::ifstream(d / "c" / "comparison.md").rdbuf();
  bool any_worse = false;
  for (const FamilyComparison& fc : r.families)
    for (const auto* sweep : {&fc.damping, &fc.damping_rerun})
      for (const ComparisonPoint& p : *sweep) any_worse = any_worse || (p.benefit && p.benefit->worse_than_bare_arm);
  EXPECT_EQ(md.str().find("worse than the bare arm**") != std::string::npos, any_worse) << md.str();
  fs::remove_all(d);
}

// Every design the study reports under a budget is within it or marked infeasible.
void expect_within_budget_or_infeasible(const std::vector<ComparisonPoint>& ps, double limit, const std::string& what) {
  for (const ComparisonPoint& p : ps) {
    SCOPED_TRACE(what + " at x = " + std::to_string(p.x));
    if (!p.ok) continue;
    if (p.infeasible.empty()) EXPECT_LE(p.max_abs_coordinate, limit);
    else EXPECT_TRUE(p.max_abs_coordinate > limit || p.infeasible.find("no design within") != std::string::npos) << p.infeasible;
  }
}

TEST(CompareAxes, EveryReportedDesignMeetsItsBudgetOrIsInfeasible) {
  const ComparisonProblem problem = test::small_comparison_problem();
  ComparisonOptions free = small_options();
  const ComparisonResult unbudgeted = compare_families(problem, free);
  // Budgets that never bind change nothing: the same optima, bit for bit.
  ComparisonOptions loose = free;
  loose.max_stroke_m = 1e3;
  loose.max_swing_rad = 1e6;
  const ComparisonResult same = compare_families(problem, loose);
  for (std::size_t f = 0; f < unbudgeted.families.size(); ++f) {
    EXPECT_EQ(same.families[f].optimum.objective, unbudgeted.families[f].optimum.objective);
    EXPECT_TRUE(same.families[f].infeasible.empty());
  }

  ComparisonOptions o = free;
  o.max_stroke_m = 0.02;
  o.max_swing_rad = 1.0;
  o.link_damping_ratios = {0.005};
  o.budget_strokes_m = {0.005, 0.05};
  o.budget_swings_rad = {0.5};
  const ComparisonResult r = compare_families(problem, o);
  bool bites_travel = false, bites_swing = false;
  for (std::size_t f = 0; f < r.families.size(); ++f) {
    const FamilyComparison& fc = r.families[f];
    SCOPED_TRACE(to_string(fc.family));
    ASSERT_TRUE(fc.budget.has_value());
    const double limit = *fc.budget;
    EXPECT_EQ(limit, fc.budget_unit == "m" ? 0.02 : 1.0);
    // Whether the budget bites: without it the optimum travels or swings farther.
    ASSERT_EQ(unbudgeted.families[f].optimum.status, EvaluationStatus::Exact);
    (fc.budget_unit == "m" ? bites_travel : bites_swing) |= unbudgeted.families[f].optimum.metrics.max_abs_beta_rad > limit;
    // The optimum, measured independently: a fresh model of the design scenario and one full run.
    ASSERT_NE(fc.optimum.status, EvaluationStatus::Failed) << fc.optimum.reason;
    Scenario s = r.scenario;
    s.absorber = problem.families[f].scenario.absorber;
    const Model m = build_model(s);
    Workspace ws(m);
    const SimulationResult run = simulate(m, ws, fc.optimum.design, SimulateOptions{});
    ASSERT_TRUE(run.ok) << run.failure;
    if (fc.infeasible.empty()) EXPECT_LE(run.metrics.max_abs_beta_rad, limit);
    else EXPECT_FALSE(fc.optimum.feasible && run.metrics.max_abs_beta_rad <= limit) << fc.infeasible;
    expect_within_budget_or_infeasible(fc.mass, limit, "mass sweep");
    expect_within_budget_or_infeasible(fc.impact, limit, "impact sweep");
    expect_within_budget_or_infeasible(fc.payload, limit, "payload sweep");
    expect_within_budget_or_infeasible(fc.damping, limit, "damping axis");
    expect_within_budget_or_infeasible(fc.damping_rerun, limit, "damping axis, re-run");
    // The budget sweep: one point per budget of the family's kind, each within its own budget.
    const std::vector<double>& budgets = fc.budget_unit == "m" ? o.budget_strokes_m : o.budget_swings_rad;
    ASSERT_EQ(fc.budget_sweep.size(), budgets.size());
    for (std::size_t i = 0; i < budgets.size(); ++i) {
      EXPECT_EQ(fc.budget_sweep[i].x, budgets[i]);
      expect_within_budget_or_infeasible({fc.budget_sweep[i]}, budgets[i], "budget sweep");
    }
  }
  // The budgets bit (the 50 g TMD travels ~0.2 m, the rod swings ~4.7 rad without them): the
  // checks above were not vacuous.
  EXPECT_TRUE(bites_travel);
  EXPECT_TRUE(bites_swing);
  // The files name the budget and every verdict.
  const fs::path d = temp_dir("compare-budget");
  write_comparison((d / "c").string(), r);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "c" / "comparison.json"));
  EXPECT_EQ(j.at("budget").at("max_stroke_m").get<double>(), 0.02);
  for (std::size_t f = 0; f < r.families.size(); ++f)
    EXPECT_EQ(j.at("families")[f].at("budget").at("meets_budget").get<bool>(), r.families[f].infeasible.empty());
  EXPECT_TRUE(fs::exists(d / "c" / "budget_sweep.csv"));
  fs::remove_all(d);
}

TEST(CompareAxes, BoundsFilesLimitEachFamilysOwnCoordinate) {
  const std::string dir = std::string(ABSORBER_SOURCE_DIR) + "/bounds/";
  nlohmann::json tmd = nlohmann::json::parse(std::ifstream(dir + "tmd.json"));
  nlohmann::json rod = nlohmann::json::parse(std::ifstream(dir + "paper.json"));
  tmd["constraints"] = {{"max_abs_stroke_m", 0.05}};
  EXPECT_EQ(parse_bounds(tmd).options.constraints.max_abs_beta_rad, 0.05);
  // An angle is not a travel: each family's limit goes by its own name.
  tmd["constraints"] = {{"max_abs_beta_rad", 3.0}};
  EXPECT_EQ(test_support::bounds_error_at(tmd), "/constraints/max_abs_beta_rad");
  rod["constraints"] = {{"max_abs_stroke_m", 0.05}};
  EXPECT_EQ(test_support::bounds_error_at(rod), "/constraints/max_abs_stroke_m");
  tmd["constraints"] = {{"max_abs_stroke_m", -0.05}};
  EXPECT_EQ(test_support::bounds_error_at(tmd), "/constraints/max_abs_stroke_m");
  rod["constraints"] = {{"max_abs_beta_rad", 1.5}};
  EXPECT_EQ(parse_bounds(rod).options.constraints.max_abs_beta_rad, 1.5);
}

TEST(CompareAxesCli, BadBudgetAndDampingFlagsAreRefused) {
  struct Bad {
    const char* args;
    const char* message;
  };
  const Bad bad[] = {
      {"--max-stroke-m 0", "--max-stroke-m = 0: must be > 0 m (a travel)"},
      {"--max-swing-rad -1", "--max-swing-rad = -1: must be > 0 rad (a swing)"},
      {"--max-stroke-m abc", "--max-stroke-m"},
      {"--damping-ratios 0 1.5", "--damping-ratios = 1.5: must be in [0, 1)"},
      {"--budget-sweep --budget-strokes-m 0.01 0", "--budget-strokes-m = 0: must be > 0 m (a travel)"},
      {"--budget-swings-rad 1", "--budget-swings-rad = given: needs --budget-sweep"},
      {"--no-damping-axis --damping-ratios 0.01", "--no-damping-axis = given: conflicts with --damping-ratios"},
  };
  for (const Bad& b : bad) expect_compare_refuses(b.args, b.message);
}

}  // namespace
}  // namespace absorber
