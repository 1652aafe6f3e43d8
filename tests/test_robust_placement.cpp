// Placement rules of a robust design: impact_position_m's range minus each design's joint
// footprint (exclude_absorber_footprint). References: the closed form of the arc-length map and
// its inverse (arc(p) = p - lower below the footprint, (a - lower) + (p - b) above it), the
// uniform grid's counting bound (N points i / N put within 1 of N x length / L in any interval),
// the footprint's definition |x - r| < b2 / 2 (strikes_joint_housing), an independent path for a
// scenario's run (a model built from the scenario at the design's placed position, run alone),
// and the input rules of docs/bounds.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/impact.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/search/executor.hpp"
#include "absorber/search/optimize.hpp"
#include "absorber/search/robust.hpp"
#include "cli_test_helpers.hpp"
#include "report/opt_report.hpp"

using namespace absorber;

namespace {

// The paper's equations, calibrated to the 0.0881 m peak, a 20 s horizon, the integrator named
// so that two paths compare bit for bit.
nlohmann::json bounds_json(double pos_lower, double pos_upper, bool with_flag, bool flag, const char* integrator = "verner-9-8") {
  nlohmann::json pos = {{"lower", pos_lower}, {"upper", pos_upper}};
  if (with_flag) pos["exclude_absorber_footprint"] = flag;
  return {{"scenario", {{"model", "paper"}, {"impact", {{"target_peak_m", 0.0881}}}, {"simulation", {{"t_end_s", 20.0}, {"integrator", integrator}}}}},
          {"variables", {{"m3_kg", {{"lower", 0.05}, {"upper", 0.3}}}, {"c2_N_m_s_per_rad", {{"lower", 1e-4}, {"upper", 1e-3}}},
                         {"rc3_m", {{"lower", 0.1}, {"upper", 0.5}}}, {"r_m", {{"lower", 0.4}, {"upper", 0.8}}}}},
          {"uncertainty", {{"samples", 6}, {"seed", 5}, {"impact_position_m", pos}, {"impact_speed_scale", {{"lower", 0.8}, {"upper", 1.2}}}}},
          {"robust", {{"statistic", "cvar"}, {"alpha", 0.5}}}};
}

struct Problem {
  OptimizeProblem p;
  Model model;
};

Problem problem(const nlohmann::json& j, int threads = 2) {
  OptimizeProblem p = parse_bounds(j);
  OptimizeOptions& o = p.options;
  o.pso.swarm_size = 4;
  o.pso.iterations = 1;
  o.pso.seed = 2;
  o.polish.max_evaluations = 3;
  o.threads = threads;
  o.companion_runs = false;
  o.uncertainty.validation_samples = 0;
  Model m = build_model(p.scenario);
  return {std::move(p), std::move(m)};
}

// The allowed set's arc length at p: the closed-form inverse of position_on_allowed_set.
double arc_length(double p, double lo, double a, double b) { return p <= a ? p - lo : (a - lo) + (p - b); }

}  // namespace

TEST(RobustPlacement, TheMapSkipsTheFootprintMonotoneAndMeasurePreserving) {
  const UncertainRange r{0.5, 1.0};
  const double a = 0.55, b = 0.65, L = 0.4;  // L = (1.0 - 0.5) - (0.65 - 0.55)
  EXPECT_NEAR(allowed_length_m(r, std::make_pair(a, b)), L, 1e-15);
  const int n = 10000;
  std::vector<double> p(n);
  for (int i = 0; i < n; ++i) {
    const auto x = position_on_allowed_set(static_cast<double>(i) / n, r, std::make_pair(a, b));
    ASSERT_TRUE(x);
    p[static_cast<std::size_t>(i)] = *x;
    EXPECT_FALSE(*x > a && *x < b) << "u = " << static_cast<double>(i) / n << " lands on the footprint at " << *x;
    EXPECT_GE(*x, r.lower);
    EXPECT_LE(*x, r.upper);
    // Continuous and measure preserving: the allowed arc length at p is u L (closed form).
    EXPECT_NEAR(arc_length(*x, r.lower, a, b), static_cast<double>(i) / n * L, 1e-12);
  }
  for (int i = 1; i < n; ++i) EXPECT_GT(p[static_cast<std::size_t>(i)], p[static_cast<std::size_t>(i) - 1]);
  // The fraction of the grid in an allowed sub-interval is its length / L within 1 / N.
  const std::vector<std::pair<double, double>> parts = {{0.5, 0.55}, {0.65, 1.0}, {0.52, 0.70}, {0.6999, 0.83}, {0.9, 1.0}};
  for (const auto& [lo, hi] : parts) {
    const double allowed = arc_length(hi, r.lower, a, b) - arc_length(std::max(lo, lo <= a ? lo : b), r.lower, a, b);
    const double allowed_in = std::max(0.0, std::min(hi, a) - lo) + std::max(0.0, hi - std::max(lo, b));
    EXPECT_NEAR(allowed, allowed_in, 1e-12);  // the two closed forms of the part's allowed length agree
    const auto in = std::count_if(p.begin(), p.end(), [&](double x) { return x >= lo && x < hi; });
    EXPECT_NEAR(static_cast<double>(in) / n, allowed_in / L, 1.0 / n + 1e-12) << "[" << lo << ", " << hi << ")";
  }
}

TEST(RobustPlacement, EdgeCasesOfTheExcludedInterval) {
  const UncertainRange r{0.5, 1.0};
  // Nothing excluded (no footprint, or one outside the range): the full-range draw, bit for bit.
  for (double u : {0.0, 0.123456789, 0.5, 0.999}) {
    EXPECT_EQ(*position_on_allowed_set(u, r, std::nullopt), r.lower + u * (r.upper - r.lower));
    EXPECT_EQ(*position_on_allowed_set(u, r, std::make_pair(0.2, 0.3)), r.lower + u * (r.upper - r.lower));
  }
  // The contract that matters: with nothing excluded, the map gives draw_scenarios' own positions
  // bit for bit (a moved position would make the evaluator build a model for that scenario).
  {
    UncertaintyOptions u;
    u.ranges[1] = r;
    u.sampling = Sampling::Sobol;
    const auto drawn = draw_scenarios(u, Scenario{}, 16, 7);
    for (const ScenarioSample& x : drawn) {
      ASSERT_TRUE(x.impact_position_u);
      EXPECT_EQ(*position_on_allowed_set(*x.impact_position_u, r, std::nullopt), x.impact_position_m);
    }
  }
  // A footprint across the lower end: the allowed set is [0.55, 1.0], L = 0.45.
  EXPECT_NEAR(allowed_length_m(r, std::make_pair(0.45, 0.55)), 0.45, 1e-15);
  EXPECT_NEAR(*position_on_allowed_set(0.0, r, std::make_pair(0.45, 0.55)), 0.55, 1e-15);
  EXPECT_NEAR(*position_on_allowed_set(0.5, r, std::make_pair(0.45, 0.55)), 0.775, 1e-15);
  // A footprint covering the range: no position (the scenario is not modelled, never NaN).
  EXPECT_FALSE(position_on_allowed_set(0.3, {0.59, 0.61}, std::make_pair(0.585, 0.615)));
  EXPECT_EQ(allowed_length_m({0.59, 0.61}, std::make_pair(0.585, 0.615)), 0.0);
}

TEST(RobustPlacement, ADesignsPlacedImpactsNeverStrikeItsHousing) {
  // The footprint is |x - r| < b2 / 2 (b2 = 0.03 m): for u on a fine grid the placed position is
  // never on the housing, also at the footprint's ends where r +- b2/2 rounds.
  Scenario sc;
  UncertaintyOptions u;
  u.ranges[1] = UncertainRange{0.5, 1.0};
  u.exclude_absorber_footprint = true;
  for (double r : {0.5, 0.515, 0.6, 0.7, 0.985, 1.0}) {
    const AbsorberDesign d{0.1, 0.0005, 0.2, r};
    ScenarioSample s;
    int on = 0;
    for (int i = 0; i < 4096; ++i) {
      s.impact_position_u = i / 4096.0;
      const auto p = placed_impact_position_m(s, u, d, sc.arm);
      ASSERT_TRUE(p) << r;
      on += strikes_joint_housing(*p, d, sc.arm) ? 1 : 0;
      EXPECT_GE(*p, 0.5);
      EXPECT_LE(*p, 1.0);
    }
    EXPECT_EQ(on, 0) << "r = " << r;
  }
  // The flag off: the drawn position, whatever the design.
  u.exclude_absorber_footprint = false;
  ScenarioSample s;
  s.impact_position_m = 0.6;
  s.impact_position_u = 0.2;
  EXPECT_EQ(*placed_impact_position_m(s, u, AbsorberDesign{0.1, 0.0005, 0.2, 0.6}, sc.arm), 0.6);
}

TEST(RobustPlacement, FlagOffOrFootprintOutsideTheRangeIsTodaysRunBitForBit) {
  // Without the key, with the key false, and with the flag on but every footprint (r <= 0.8,
  // b2 / 2 = 0.015) below the range [0.9, 1.0]: the same optimum and statistic, bit for bit. The
  // last one runs the placement path (its own models, the threads) instead of the executor's.
  // Both on a single-run integrator and on the ensemble (the placement path's other branch).
  for (const char* integrator : {"verner-9-8", "ensemble-verner98"}) {
    const Problem none = problem(bounds_json(0.9, 1.0, false, false, integrator));
    const Problem off = problem(bounds_json(0.9, 1.0, true, false, integrator));
    const Problem on = problem(bounds_json(0.9, 1.0, true, true, integrator));
    EXPECT_FALSE(off.p.options.uncertainty.exclude_absorber_footprint);
    EXPECT_TRUE(on.p.options.uncertainty.exclude_absorber_footprint);
    const OptimizeSummary a = optimize(none.model, none.p.options);
    const OptimizeSummary b = optimize(off.model, off.p.options);
    const OptimizeSummary c = optimize(on.model, on.p.options);
    for (const OptimizeSummary* s : {&b, &c}) {
      EXPECT_EQ(design_vector(s->optimum.design), design_vector(a.optimum.design)) << integrator;
      EXPECT_EQ(s->optimum.objective, a.optimum.objective) << integrator;
      ASSERT_TRUE(s->optimum.robust && a.optimum.robust);
      EXPECT_EQ(s->optimum.robust->values, a.optimum.robust->values) << integrator;
    }
  }
}

TEST(RobustPlacement, EveryScenarioOfTheOptimumIsOffItsFootprintAndRunsThere) {
  // The range [0.5, 1.0] overlaps every footprint of r in [0.4, 0.8]. The optimum's runs: none on
  // its housing, none not modelled, each the single run of a model built from its scenario at the
  // optimum's placed position (the independent path), to 1e-12.
  const Problem pr = problem(bounds_json(0.5, 1.0, true, true));
  const OptimizeSummary s = optimize(pr.model, pr.p.options);
  ASSERT_TRUE(s.robust && s.optimum.robust);
  const UncertaintyOptions& u = pr.p.options.uncertainty;
  const ArmParameters& arm = pr.model.scenario().arm;
  const AbsorberDesign& d = s.optimum.design;
  EXPECT_EQ(s.optimum.robust->failed(), 0);
  EXPECT_EQ(impacts_on_joint_housing(s.robust->scenarios, u, d, arm), 0);
  ASSERT_EQ(s.robust->optimum_runs.size(), s.robust->scenarios.size());
  int moved = 0;
  Workspace ws(pr.model);
  for (std::size_t k = 0; k < s.robust->scenarios.size(); ++k) {
    const ScenarioSample& x = s.robust->scenarios[k];
    ASSERT_TRUE(x.impact_position_u);
    const auto p = placed_impact_position_m(x, u, d, arm);
    ASSERT_TRUE(p);
    EXPECT_FALSE(strikes_joint_housing(*p, d, arm)) << k;
    moved += *p != x.impact_position_m ? 1 : 0;
    ScenarioSample at = x;
    at.impact_position_m = *p;
    Scenario sc = apply_sample(pr.model.scenario(), pr.model.impact_speed_m_s(), at);
    sc.metrics.threshold_relative.reset();
    sc.metrics.threshold_m = pr.model.threshold_m();
    const Model alone = build_model(sc);
    const DesignEvaluation e = evaluate_design(alone, ws, d, HUGE_VAL, {false, pr.p.options.objective, pr.p.options.constraints});
    const DesignEvaluation& got = s.robust->optimum_runs[k];
    EXPECT_EQ(got.status, e.status) << k;
    EXPECT_NEAR(got.metrics.attenuation.time_s, e.metrics.attenuation.time_s, 1e-12 * std::max(1.0, e.metrics.attenuation.time_s)) << k;
    EXPECT_NEAR(got.metrics.peak_endpoint_deflection_m, e.metrics.peak_endpoint_deflection_m, 1e-12) << k;
  }
  EXPECT_GT(moved, 0);  // some scenario's position is not the full-range draw: the rule acted
}

TEST(RobustPlacement, AFootprintCoveringTheRangeIsNotModelledWithTheReason) {
  // The range [0.59, 0.61] inside the footprint of r = 0.6 (0.585 to 0.615): every scenario of
  // that design is not modelled, with the reason, and its rank finite; r = 0.7 is modelled in all.
  const Problem pr = problem(bounds_json(0.59, 0.61, true, true));
  const UncertaintyOptions& u = pr.p.options.uncertainty;
  const auto samples = draw_scenarios(u, pr.model.scenario(), u.samples, u.seed);
  const std::vector<Model> models = build_scenario_models(pr.model, samples);
  RobustBatchEvaluator ev(models, 2, {false, ObjectiveKind::AttenuationTime, {}}, {RobustStatistic::Mean, 0.9},
                          footprint_placement(pr.model, u, samples));
  const auto e = ev.evaluate({AbsorberDesign{0.1, 0.0005, 0.2, 0.6}, AbsorberDesign{0.1, 0.0005, 0.2, 0.7}});
  ASSERT_TRUE(e[0].robust && e[1].robust);
  EXPECT_EQ(e[0].robust->failed(), u.samples);
  EXPECT_NE(e[0].reason.find("covers the whole impact_position_m range"), std::string::npos) << e[0].reason;
  EXPECT_TRUE(std::isfinite(e[0].objective));
  EXPECT_FALSE(e[0].feasible);
  EXPECT_EQ(e[1].robust->failed(), 0);
  EXPECT_EQ(e[1].status, EvaluationStatus::Exact);
}

TEST(RobustPlacement, TheSameOptimumOnOneAndTwoThreads) {
  const Problem one = problem(bounds_json(0.5, 1.0, true, true), 1);
  const Problem two = problem(bounds_json(0.5, 1.0, true, true), 2);
  const OptimizeSummary a = optimize(one.model, one.p.options);
  const OptimizeSummary b = optimize(two.model, two.p.options);
  EXPECT_EQ(design_vector(a.optimum.design), design_vector(b.optimum.design));
  EXPECT_EQ(a.optimum.objective, b.optimum.objective);
  ASSERT_TRUE(a.optimum.robust && b.optimum.robust);
  EXPECT_EQ(a.optimum.robust->values, b.optimum.robust->values);
}

TEST(RobustPlacement, TheFilesStateTheRule) {
  // optimum.json's range carries the flag; scenarios.csv lists each scenario's u and the optimum's
  // own position (the placed one, off its footprint).
  Problem pr = problem(bounds_json(0.5, 1.0, true, true));
  pr.p.options.companion_runs = true;
  pr.p.options.modal_check_extra_modes = 0;
  pr.p.options.damping_table = false;
  const OptimizeSummary s = optimize(pr.model, pr.p.options);
  ASSERT_TRUE(s.robust);
  const fs::path dir = temp_dir("robust-placement-files");
  write_optimizer_reports(dir.string(), pr.model, s);
  nlohmann::json j;
  std::ifstream(dir / "optimum.json") >> j;
  EXPECT_EQ(j.at("robust").at("ranges").at("impact_position_m").at("exclude_absorber_footprint"), true);
  std::ifstream csv(dir / "scenarios.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_NE(header.find(",impact_position_u,robust_optimum_impact_position_m,nominal_optimum_impact_position_m"), std::string::npos) << header;
  std::vector<std::string> names;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  const auto col = static_cast<std::size_t>(std::find(names.begin(), names.end(), "robust_optimum_impact_position_m") - names.begin());
  std::size_t row = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> v;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) v.push_back(c);
    ASSERT_GT(v.size(), col);
    const double p = std::stod(v[col]);
    const auto expected = placed_impact_position_m(s.robust->scenarios[row], pr.p.options.uncertainty, s.optimum.design, pr.model.scenario().arm);
    ASSERT_TRUE(expected);
    EXPECT_NEAR(p, *expected, 1e-3 * *expected);  // the file's 4 significant digits
    EXPECT_FALSE(strikes_joint_housing(*expected, s.optimum.design, pr.model.scenario().arm));
    ++row;
  }
  EXPECT_EQ(row, s.robust->scenarios.size());
  std::ifstream md(dir / "optimum.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("minus the design's own joint footprint"), std::string::npos);
  fs::remove_all(dir);
}

TEST(RobustPlacement, ANonBooleanFlagExitsWithStatusTwo) {
  const fs::path dir = temp_dir("robust-placement-bad");
  nlohmann::json b = bounds_json(0.5, 1.0, true, true);
  b["uncertainty"]["impact_position_m"]["exclude_absorber_footprint"] = "yes";
  const std::string path = write(dir, "bounds.json", b.dump());
  const CliRun r = run_program(ABSORBER_OPT, "--bounds " + path + " --out " + (dir / "o").string() + " --quiet --no-report");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("/uncertainty/impact_position_m/exclude_absorber_footprint"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"yes\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("must be true or false"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "o" / "optimum.json"));
  // The flag belongs to impact_position_m's range alone.
  b = bounds_json(0.5, 1.0, false, false);
  b["uncertainty"]["impact_speed_scale"]["exclude_absorber_footprint"] = true;
  try {
    parse_bounds(b);
    ADD_FAILURE() << "the flag on impact_speed_scale was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("/uncertainty/impact_speed_scale"), std::string::npos) << e.where();
  }
  fs::remove_all(dir);
}

TEST(RobustPlacement, RefusedWithAnExecutorOfAnotherKind) {
  // Under mpirun the search's runs go through OptimizeOptions::executor; each design's own models
  // are not built on the ranks, so the flag is refused there naming it (docs/search.md).
  Problem pr = problem(bounds_json(0.5, 1.0, true, true));
  const SearchModels sm = search_models(pr.model, pr.p.options);
  const OptimizeOptions held = pr.p.options;
  pr.p.options.executor = std::make_shared<ThreadExecutor>(sm, held);
  try {
    optimize(pr.model, pr.p.options);
    ADD_FAILURE() << "the flag ran with an executor";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/uncertainty/impact_position_m/exclude_absorber_footprint");
    EXPECT_NE(e.rule().find("mpirun"), std::string::npos) << e.rule();
  }
}
