// The link's mode count as an uncertain integer of a robust design. References: the closed-form
// frequencies of an integer drawn uniformly from [1, 3] (64 / 3 each) and the stratification of
// a Sobol coordinate (any 1-D projection of the first 2^m points puts one point in each interval
// of width 2^-m: Joe and Kuo 2008), SciPy's unscrambled Sobol points for the seventh dimension,
// an independent path for a scenario's run (the single-run API on a model built from the scenario
// with that mode count and the nominal impulse), and the input rules of docs/search.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/impact.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/search/optimize.hpp"
#include "absorber/search/robust.hpp"
#include "cli_test_helpers.hpp"
#include "report/opt_report.hpp"
#include "test_helpers.hpp"

using namespace absorber;

namespace {

// The exact model, Table 1 and the Sec 8 motion, impact at 10 s calibrated to the 0.0881 m peak
// with one mode, a 20 s horizon; the integrator named so that two runs compare bit for bit.
Scenario exact_scenario() {
  Scenario s;
  s.model = "exact";
  s.modes = 1;
  s.impact.target_peak_m = 0.0881;
  s.simulation.t_end_s = 20.0;
  s.simulation.integrator = IntegratorKind::Verner98;
  return s;
}

const Model& exact_model() {
  static const Model m = build_model(exact_scenario());
  return m;
}

std::array<int, 4> count_modes(const std::vector<ScenarioSample>& s) {
  std::array<int, 4> n{};
  for (const ScenarioSample& x : s) {
    EXPECT_GE(x.modes, 1);
    EXPECT_LE(x.modes, 3);
    if (x.modes >= 1 && x.modes <= 3) ++n[static_cast<std::size_t>(x.modes)];
  }
  return n;
}

nlohmann::json exact_bounds() {
  return {{"scenario", {{"model", "exact"}}},
          {"variables", {{"m3_kg", {{"lower", 0.05}, {"upper", 0.3}}}, {"c2_N_m_s_per_rad", {{"lower", 1e-4}, {"upper", 1e-3}}},
                         {"rc3_m", {{"lower", 0.1}, {"upper", 0.5}}}, {"r_m", {{"lower", 0.2}, {"upper", 0.8}}}}},
          {"uncertainty", {{"samples", 8}, {"modes", {{"lower", 1}, {"upper", 3}}}}}};
}

}  // namespace

TEST(RobustModes, TheDrawMapsTheUnitIntervalOntoTheIntegersEvenly) {
  // floor(lo + u (hi - lo + 1)): each integer of [1, 3] takes a third of [0, 1).
  EXPECT_EQ(draw_mode_count(0.0, 1, 3), 1);
  EXPECT_EQ(draw_mode_count(std::nextafter(1.0 / 3.0, 0.0), 1, 3), 1);
  EXPECT_EQ(draw_mode_count(1.0 / 3.0 + 1e-12, 1, 3), 2);
  EXPECT_EQ(draw_mode_count(2.0 / 3.0 + 1e-12, 1, 3), 3);
  EXPECT_EQ(draw_mode_count(std::nextafter(1.0, 0.0), 1, 3), 3);  // never hi + 1
  EXPECT_EQ(draw_mode_count(0.7, 2, 2), 2);                        // a one-value range
}

TEST(RobustModes, SobolDrawsCoverEachModeCountWithItsFrequency) {
  // K = 64 Sobol points over [1, 3]: 64 / 3 each. One point per interval [j / 64, (j + 1) / 64)
  // (also after the seed's digital shift) leaves each third within 4 / 3 of that; the test allows
  // +-2.
  UncertaintyOptions u;
  u.samples = 64;
  u.seed = 17;
  u.ranges[kUncertainModes] = UncertainRange{1.0, 3.0};
  const Scenario nominal = exact_scenario();
  for (bool all_seven : {false, true}) {
    if (all_seven) {  // the mode count is then the seventh Sobol dimension
      u.ranges[0] = UncertainRange{0.5, 1.5};
      u.ranges[1] = UncertainRange{0.5, 1.0};
      u.ranges[2] = UncertainRange{10.0, 14.0};
      u.ranges[3] = UncertainRange{1e-4, 1e-2};
      u.ranges[4] = UncertainRange{0.0001, 0.01};
      u.ranges[5] = UncertainRange{0.0, 0.01};
    }
    const auto n = count_modes(draw_scenarios(u, nominal, 64, u.seed));
    EXPECT_EQ(n[1] + n[2] + n[3], 64);
    for (int m = 1; m <= 3; ++m) EXPECT_NEAR(n[static_cast<std::size_t>(m)], 64.0 / 3.0, 2.0) << "modes " << m << ", all seven " << all_seven;
  }
}

TEST(Sampling, SobolSeventhDimensionIsJoeKuos) {
  // Reference: scipy.stats.qmc.Sobol(d=7, scramble=False).random(16)[:, 6] (new-joe-kuo-6.21201:
  // s = 4, a = 4, m = 1 3 5 13), the mode count's dimension when all seven ranges are given.
  const auto p = sobol_points(16, 7, 0);
  const double d7[16] = {0.0, 0.5, 0.25, 0.75, 0.375, 0.875, 0.125, 0.625, 0.4375, 0.9375, 0.1875, 0.6875, 0.0625, 0.5625, 0.3125, 0.8125};
  for (int i = 0; i < 16; ++i) EXPECT_EQ(p[static_cast<std::size_t>(i)][6], d7[i]) << i;
}

TEST(RobustModes, AScenarioWithTwoModesIsTheSingleTwoModeRunWithTheNominalImpulse) {
  const Model& m = exact_model();
  std::vector<ScenarioSample> list(2, nominal_sample(m.scenario()));
  list[1].modes = 2;
  const std::vector<Model> models = build_scenario_models(m, list);
  ASSERT_EQ(models.size(), 2u);
  EXPECT_EQ(models[1].scenario().modes, 2);
  // The impulse is the nominal one, not recalibrated for two modes.
  EXPECT_FALSE(models[1].calibrated());
  EXPECT_EQ(models[1].calibration_iterations(), 0);
  EXPECT_EQ(models[1].impact_speed_m_s(), m.impact_speed_m_s());
  EXPECT_EQ(impact_equivalents(models[1]).impulse_N_s, impact_equivalents(m).impulse_N_s);

  const AbsorberDesign d{0.1, 0.0005, 0.2, 0.6};
  RobustBatchEvaluator ev(models, 2, {false, ObjectiveKind::AttenuationTime, {}}, {RobustStatistic::Worst, 0.9});
  const std::vector<DesignEvaluation> runs = ev.runs(d);
  ASSERT_EQ(runs.size(), 2u);
  ASSERT_EQ(runs[1].status, EvaluationStatus::Exact) << runs[1].reason;

  // The independent path: the scenario written by hand, two modes, the nominal speed and
  // threshold, one simulate() call.
  Scenario two = exact_scenario();
  two.modes = 2;
  two.impact.target_peak_m.reset();
  two.impact.speed_m_s = m.impact_speed_m_s();
  two.metrics.threshold_m = m.threshold_m();
  const Model m2 = build_model(two);
  Workspace ws(m2);
  const SimulationResult r = simulate(m2, ws, d);
  ASSERT_TRUE(r.ok) << r.failure;
  EXPECT_EQ(runs[1].metrics.attenuation.time_s, r.metrics.attenuation.time_s);  // the same integrator: bit for bit
  EXPECT_EQ(runs[1].metrics.attenuation.censored, r.metrics.attenuation.censored);
  EXPECT_EQ(runs[1].metrics.peak_endpoint_deflection_m, r.metrics.peak_endpoint_deflection_m);
  // And the second mode changes the answer (the scenario is not the one-mode run again).
  Workspace ws1(m);
  const SimulationResult r1 = simulate(m, ws1, d);
  ASSERT_TRUE(r1.ok) << r1.failure;
  EXPECT_EQ(runs[0].metrics.attenuation.time_s, r1.metrics.attenuation.time_s);
  EXPECT_NE(r.metrics.peak_endpoint_deflection_m, r1.metrics.peak_endpoint_deflection_m);
}

TEST(RobustModes, BoundsFileModesRangeIsParsedAndBadOnesNamed) {
  nlohmann::json b = exact_bounds();
  const OptimizeProblem p = parse_bounds(b);
  ASSERT_TRUE(p.options.uncertainty.ranges[kUncertainModes]);
  EXPECT_EQ(p.options.uncertainty.ranges[kUncertainModes]->lower, 1.0);
  EXPECT_EQ(p.options.uncertainty.ranges[kUncertainModes]->upper, 3.0);
  const auto error_at = test_support::bounds_error_at;
  auto with_range = [&](const nlohmann::json& lower, const nlohmann::json& upper) {
    nlohmann::json j = exact_bounds();
    j["uncertainty"]["modes"] = {{"lower", lower}, {"upper", upper}};
    return j;
  };
  EXPECT_EQ(error_at(with_range(1, 4)), "/uncertainty/modes/upper");    // the exact model accepts 3 (kMaxModesAccepted)
  EXPECT_EQ(error_at(with_range(0, 2)), "/uncertainty/modes/lower");    // at least one mode
  EXPECT_EQ(error_at(with_range(1.5, 2)), "/uncertainty/modes/lower");  // an integer
  EXPECT_EQ(error_at(with_range(3, 2)), "/uncertainty/modes");          // lower <= upper
  // The message names the value and the rule.
  try {
    parse_bounds(with_range(1, 4));
    ADD_FAILURE() << "accepted 4 modes";
  } catch (const InputError& e) {
    EXPECT_EQ(e.value(), "4");
    EXPECT_NE(e.rule().find("[1, 3]"), std::string::npos) << e.rule();
  }
  // The paper's equations have one mode.
  nlohmann::json paper = with_range(1, 2);
  paper["scenario"]["model"] = "paper";
  EXPECT_EQ(error_at(paper), "/uncertainty/modes/upper");
  paper["uncertainty"]["modes"]["upper"] = 1;
  EXPECT_EQ(error_at(paper), "no error");
  // An explicit list's mode count.
  nlohmann::json listed = exact_bounds();
  listed["uncertainty"] = {{"scenarios", {{{"modes", 2}}, {{"impact_speed_scale", 0.5}}}}};
  const OptimizeProblem lp = parse_bounds(listed);
  ASSERT_EQ(lp.options.uncertainty.scenarios.size(), 2u);
  EXPECT_EQ(lp.options.uncertainty.scenarios[0].modes, 2);
  EXPECT_EQ(lp.options.uncertainty.scenarios[1].modes, 1);  // the nominal's
  listed["uncertainty"]["scenarios"][0]["modes"] = 4;
  EXPECT_EQ(error_at(listed), "/uncertainty/scenarios/0/modes");
  // Drawn for a model changed after the file was read (--model paper): refused when drawn.
  UncertaintyOptions u = p.options.uncertainty;
  Scenario as_paper = p.scenario;
  as_paper.model = "paper";
  try {
    draw_scenarios(u, as_paper, 8, u.seed);
    ADD_FAILURE() << "drew 3 modes for the paper model";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/uncertainty/modes/upper");
  }
}

TEST(RobustModes, BadModesRangeExitsWithStatusTwo) {
  const fs::path dir = temp_dir("robust-modes");
  nlohmann::json b = exact_bounds();
  b["uncertainty"]["modes"]["upper"] = 5;
  const std::string path = write(dir, "bounds.json", b.dump());
  const CliRun r = run_program(ABSORBER_OPT, "--bounds " + path + " --out " + (dir / "o").string() + " --quiet --no-report");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("/uncertainty/modes/upper"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("5"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "o" / "optimum.json"));
  fs::remove_all(dir);
}

TEST(RobustModes, TheScenarioFilesListEachScenariosModeCount) {
  // A tiny robust search over one or two modes (the search's and the validation's scenarios
  // drawn), its files written: scenarios.csv and validation.csv carry the drawn mode count in the
  // column named modes, and optimum.json gives the range as integers.
  const Model& m = exact_model();
  OptimizeOptions o;
  o.pso.swarm_size = 3;
  o.pso.iterations = 1;
  o.pso.seed = 2;
  o.polish.max_evaluations = 2;
  o.threads = 2;
  o.companion_runs = true;
  o.modal_check_extra_modes = 0;
  o.damping_table = false;
  o.uncertainty.samples = 4;
  o.uncertainty.seed = 3;
  o.uncertainty.ranges[kUncertainModes] = UncertainRange{1.0, 2.0};
  o.uncertainty.validation_samples = 4;
  o.robust = {RobustStatistic::Mean, 0.9};
  const OptimizeSummary s = optimize(m, o);
  ASSERT_TRUE(s.robust);
  const fs::path dir = temp_dir("robust-modes-files");
  write_optimizer_reports(dir.string(), m, s);
  auto column = [](const fs::path& file) {
    std::ifstream in(file);
    std::string header, line;
    std::getline(in, header);
    std::vector<std::string> names;
    std::stringstream hs(header);
    for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
    const auto at = std::find(names.begin(), names.end(), "modes") - names.begin();
    std::vector<int> v;
    while (std::getline(in, line)) {
      std::stringstream ls(line);
      std::string c;
      for (long k = 0; k <= at && std::getline(ls, c, ','); ++k) {
      }
      v.push_back(std::stoi(c));
    }
    return std::make_pair(static_cast<std::size_t>(at) < names.size(), v);
  };
  auto expect_listed = [&](const char* file, const std::vector<ScenarioSample>& samples) {
    const auto [found, v] = column(dir / file);
    ASSERT_TRUE(found) << file;
    ASSERT_EQ(v.size(), samples.size()) << file;
    for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(v[i], samples[i].modes) << file << " row " << i;
  };
  expect_listed("scenarios.csv", s.robust->scenarios);
  ASSERT_EQ(s.robust->validation.size(), 4u);
  expect_listed("validation.csv", s.robust->validation);
  // Both counts drawn (four points of [1, 2], a Sobol coordinate: two each).
  int two = 0;
  for (const ScenarioSample& x : s.robust->scenarios) two += x.modes == 2 ? 1 : 0;
  EXPECT_EQ(two, 2);
  std::ifstream j(dir / "optimum.json");
  const nlohmann::json opt = nlohmann::json::parse(j);
  EXPECT_EQ(opt.at("robust").at("ranges").at("modes"), (nlohmann::json{{"lower", 1}, {"upper", 2}}));
  EXPECT_TRUE(opt.at("robust").at("ranges").at("modes").at("upper").is_number_integer());
  fs::remove_all(dir);
}
