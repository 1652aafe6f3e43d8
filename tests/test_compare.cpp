// absorber-compare's study on a small problem: the three bounds files with a 30 s
// horizon, swarm 4, 2 iterations, 5 polish steps. References: invariants of the study itself
// (a sweep point that is the design case reproduces the optimum; the built absorber is the tuned
// one), the TMD's linearity (its relative decay does not depend on the impact level), and the
// energy balance (a damper cannot take more than the input), and an undamped bare arm's link mode
// keeping its energy (zeta_eff ~ 0 at every amplitude).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absorber/core/error.hpp"
#include "absorber/search/compare.hpp"
#include "compare_test_helpers.hpp"
#include "model/families/family.hpp"
#include "report/comparison_report.hpp"

namespace absorber {
namespace {

TEST(Compare, SweepsReproduceTheDesignCaseAndTheTmdIsLinear) {
  ComparisonOptions o;
  o.impact_peaks_m = {0.002, 0.0881};
  o.payload_factors = {1.0, 2.0};
  o.added_masses_kg = {0.05};
  o.energy_horizon_s = 10.0;
  o.threads = 2;
  // ARKStep, whose rounding amplification by the end stops the tolerance below was measured on;
  // on the ensemble the as-built spring's rounding moves t_a by 8e-6 s (its error class: 3e-5 s).
  ComparisonProblem problem = test::small_comparison_problem();
  for (OptimizeProblem& q : problem.families) q.scenario.simulation.integrator = IntegratorKind::Verner98;
  const ComparisonResult r = compare_families(problem, o);
  ASSERT_EQ(r.families.size(), families::all().size());
  for (const FamilyComparison& fc : r.families) {
    SCOPED_TRACE(to_string(fc.family));
    ASSERT_EQ(fc.optimum.status, EvaluationStatus::Exact) << fc.optimum.reason;
    ASSERT_TRUE(fc.energy_ok) << fc.energy_failure;
    ASSERT_EQ(fc.payload.size(), 2u);
    ASSERT_EQ(fc.impact.size(), 2u);
    ASSERT_EQ(fc.mass.size(), 1u);
    // Payload 1x is the design case with the absorber as built (the rod's k22 and the TMD's k, c
    // made explicit): the optimum's t_a, to rounding.
    ASSERT_TRUE(fc.payload[0].ok) << fc.payload[0].failure;
    // With end stops the contacts amplify the rounding of the as-built spring (k = m w^2 made
    // explicit, then w = sqrt(k / m) back): measured 4.6e-8 s on 1.64 s, so 1e-6 of t_a there.
    const bool stops = fc.family == families::find("tmd-end-stops")->id();
    EXPECT_NEAR(fc.payload[0].attenuation_time_s, fc.optimum.metrics.attenuation.time_s,
                stops ? 1e-6 * fc.optimum.metrics.attenuation.time_s : 1e-9);
    // The mass sweep's search ran with the mass pinned: its optimum has that mass.
    ASSERT_TRUE(fc.mass[0].design.has_value());
    EXPECT_NEAR(added_mass_kg(*fc.mass[0].design), 0.05, 1e-9 * 0.05);
    // The absorber's damper's share: non-decreasing, in [0, 1] (the joints' work on the arm is
    // ~1e-9 of the impact's here), and no more than all dampers'.
    double last = 0.0;
    for (const EnergySharePoint& e : fc.energy) {
      EXPECT_GE(e.absorber_share, last - 1e-9);
      EXPECT_LE(e.absorber_share, e.all_dampers_share + 1e-9);
      EXPECT_LE(e.all_dampers_share, 1.0 + 1e-6);
      last = e.absorber_share;
    }
    EXPECT_GT(fc.absorber_share_at_end, 0.5);
  }
  // The impact level equal to the design's peak recalibrates to the same speed (0.1 %): the TMD's
  // time to 10 % of the peak is its optimum's. And a linear absorber's relative decay does not
  // depend on the level: 2 mm and 8.81 cm agree to 2 % (the exact model's geometric terms).
  const FamilyComparison& tmd = r.families[1];
  ASSERT_TRUE(tmd.impact[0].ok && tmd.impact[1].ok);
  EXPECT_NEAR(tmd.impact[1].reduction_10_s, tmd.optimum.metrics.reductions[2].time_s, 0.01 * tmd.impact[1].reduction_10_s);
  EXPECT_NEAR(tmd.impact[0].reduction_10_s, tmd.impact[1].reduction_10_s, 0.02 * tmd.impact[1].reduction_10_s);
  // The rod's activation threshold is known (slow flow) and the page's sentences name a winner.
  ASSERT_TRUE(r.rod_activation.has_value());
  EXPECT_TRUE(r.rod_activation->failure.empty()) << r.rod_activation->failure;
  EXPECT_GT(r.rod_activation->threshold_m, 0.0);
  const std::vector<std::string> f = comparison_findings(r);
  ASSERT_EQ(f.size(), 6u);  // impact, payload, mass, energy, damping against amplitude, linear response
  EXPECT_NE(f[0].find("fastest is"), std::string::npos);
  EXPECT_EQ(f[4].rfind("Damping against amplitude", 0), 0u) << f[4];
  EXPECT_EQ(f[5].rfind("Linear frequency response", 0), 0u) << f[5];

  // The TMD's linear frequency response in the exact model on the undamped link of paper.json:
  // every damping's curve passes through Den Hartog's fixed points, whose amplitude is that of the
  // locked system, 1 / |1 - g^2 (1 + mu)| (Den Hartog, Mechanical Vibrations, Sec 3.3).
  ASSERT_TRUE(r.families[1].linear_response.has_value());
  const LinearResponse& lin = *r.families[1].linear_response;
  ASSERT_TRUE(lin.curve.ok) << lin.curve.failure;
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_NEAR(lin.measured[i], lin.den_hartog[i].amplitude, 1e-3 * lin.den_hartog[i].amplitude) << "fixed point " << i + 1;
  EXPECT_FALSE(r.families[2].linear_response.has_value());  // the nes has no linear spring

  // Damping against amplitude. The bare arm of paper.json has no damper at all (link damping 0):
  // its link mode keeps its energy, so zeta_eff ~ 0 at every amplitude (the joints' work on the
  // arm is ~1e-9 of the impact's), and the run ends before any floor.
  const EffectiveDampingCurve& bare = r.bare_arm_amplitude_damping;
  ASSERT_GT(bare.points.size(), 100u) << bare.note;
  EXPECT_FALSE(bare.reached_floor);
  for (const DampingPoint& p : bare.points) EXPECT_NEAR(p.zeta_eff, 0.0, 1e-4) << "bare arm at " << p.amplitude_m << " m";
  std::size_t windows = bare.points.size();
  for (const FamilyComparison& fc : r.families) {
    SCOPED_TRACE(to_string(fc.family));
    ASSERT_FALSE(fc.amplitude_damping.points.empty()) << fc.amplitude_damping.note;
    // Each optimum's damper takes more than half the impact's energy (above): the link mode's
    // energy falls over the curve, so its windows' damping is positive on average.
    const auto& pts = fc.amplitude_damping.points;
    EXPECT_LT(pts.back().energy_J, pts.front().energy_J);
    double sum = 0.0;
    for (const DampingPoint& p : pts) sum += p.zeta_eff;
    EXPECT_GT(sum, 0.0);
    windows += fc.amplitude_damping.points.size();
  }

  // The files: every number written, nothing as NaN.
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("absorber-compare-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  write_comparison(d.string(), r);
  for (const char* name : {"comparison.json", "comparison.md", "impact_sweep.csv", "payload_sweep.csv", "mass_sweep.csv",
                           "energy_share.csv", "damping_vs_amplitude.csv", "linear_frequency_response.csv", "report.html"}) {
    std::ifstream in(d / name);
    ASSERT_TRUE(in) << name;
    std::stringstream ss;
    ss << in.rdbuf();
    if (std::string(name) != "report.html")  // its base64 images may spell anything
      EXPECT_EQ(ss.str().find("nan"), std::string::npos) << name;
  }
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "comparison.json"));
  EXPECT_EQ(j.at("families").size(), families::all().size());
  EXPECT_EQ(j.at("families")[1].at("payload_sweep")[0].at("attenuation_time_s").get<double>(), tmd.payload[0].attenuation_time_s);
  // damping_vs_amplitude.csv: one row per window of every curve; comparison.json's summaries.
  std::ifstream csv(d / "damping_vs_amplitude.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "family,time_s,amplitude_m,energy_J,zeta_eff");
  std::size_t rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, windows);
  EXPECT_EQ(j.at("bare_arm").at("damping_vs_amplitude").at("windows").get<std::size_t>(), bare.points.size());
  EXPECT_EQ(j.at("families")[1].at("damping_vs_amplitude").at("first").at("zeta_eff").get<double>(),
            tmd.amplitude_damping.points.front().zeta_eff);
  std::filesystem::remove_all(d);
}

TEST(Compare, RefusesFilesThatDescribeDifferentScenarios) {
  ComparisonProblem p = test::small_comparison_problem();
  p.families[2].scenario.arm.tip_mass_kg = 0.5;  // the nes's
  ComparisonOptions o;
  try {
    compare_families(p, o);
    FAIL() << "different scenarios were compared";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one scenario"), std::string::npos) << e.what();
  }
  o.added_mass_kg = -1.0;
  EXPECT_THROW(compare_families(test::small_comparison_problem(), o), InputError);
}

}  // namespace
}  // namespace absorber

namespace absorber {
namespace {

TEST(Compare, OneAndTwoThreadsGiveTheSameStudy) {
  // Every sweep point is written to its own slot and each search is deterministic: the study is
  // the same bit for bit with 1 and 2 threads.
  ComparisonOptions o;
  o.impact_peaks_m = {0.0881};
  o.payload_factors = {1.5};
  o.added_masses_kg = {0.05};
  o.energy_horizon_s = 5.0;
  o.threads = 1;
  const ComparisonResult a = compare_families(test::small_comparison_problem(), o);
  o.threads = 2;
  // Progress: one call per step, counted 1, 2, ... up to the planned steps (closed form for these
  // options: each family's one search, the recorded runs, three sweeps; no damping axis or budgets),
  // the simulations never falling and, at the last step, the study's own count.
  std::vector<OptimizeProgress> steps;
  o.progress = [&steps](const OptimizeProgress& p) { steps.push_back(p); };
  const ComparisonResult b = compare_families(test::small_comparison_problem(), o);
  const int planned = static_cast<int>(families::all().size()) + 1 + 3;
  ASSERT_EQ(steps.size(), static_cast<std::size_t>(planned));
  for (std::size_t k = 0; k < steps.size(); ++k) {
    EXPECT_EQ(steps[k].phase, "compare");
    EXPECT_EQ(steps[k].iteration, static_cast<int>(k) + 1);
    EXPECT_EQ(steps[k].iterations, planned);
    EXPECT_TRUE(std::isnan(steps[k].best_objective_s));
    if (k > 0) EXPECT_GE(steps[k].evaluations, steps[k - 1].evaluations);
  }
  EXPECT_EQ(steps.back().evaluations, b.simulations);
  for (std::size_t f = 0; f < 3; ++f) {
    EXPECT_EQ(a.families[f].optimum.objective, b.families[f].optimum.objective);
    EXPECT_EQ(a.families[f].impact[0].reduction_10_s, b.families[f].impact[0].reduction_10_s);
    EXPECT_EQ(a.families[f].payload[0].attenuation_time_s, b.families[f].payload[0].attenuation_time_s);
    EXPECT_EQ(a.families[f].absorber_share_at_end, b.families[f].absorber_share_at_end);
  }
  EXPECT_EQ(comparison_findings(a), comparison_findings(b));
}

}  // namespace
}  // namespace absorber
