// Scenario parsing and validation: each class of bad input gets one message naming the JSON
// pointer (or flag), the value and the rule. Reference: the rules of docs/scenario.md.
#include <gtest/gtest.h>

#include "absorber/core/error.hpp"
#include "absorber/model/absorber_family.hpp"
#include "absorber/model/model.hpp"
#include "absorber/model/paper.hpp"
#include "absorber/model/scenario.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/search/optimize.hpp"

using namespace absorber;
using nlohmann::json;

namespace {
std::string error_of(const json& j) {
  try {
    parse_scenario(j);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

// The default: the main job's scenario (exact model, impact calibrated to Fig 5's 0.0881 m), Table 1,
// the Sec 8 absorber. Reference: the values docs/scenario.md states.
TEST(Scenario, DefaultRoundTrips) {
  const Scenario s = parse_scenario(default_scenario_json());
  EXPECT_EQ(to_json(s), default_scenario_json());
  EXPECT_EQ(to_json(parse_scenario(json::object())), default_scenario_json());  // an empty file is the default
  EXPECT_EQ(s.model, "exact");
  EXPECT_EQ(s.modes, 1);
  ASSERT_TRUE(s.impact.target_peak_m.has_value());
  EXPECT_EQ(*s.impact.target_peak_m, 0.0881);
  EXPECT_DOUBLE_EQ(s.absorber.design.m3_kg, 0.1);
  EXPECT_DOUBLE_EQ(s.arm.E2_Pa, 71e9);
  EXPECT_EQ(s.arm.link_damping_ratio, 0.0);
  // The paper as printed is one key pair away, and is what the C++ struct starts from.
  const Scenario p = parse_scenario(json::parse(R"({"model": "paper", "impact": {"speed_m_s": 0.3}})"));
  json pj = to_json(p), qj = to_json(paper_scenario());
  pj.erase("description"), qj.erase("description");
  EXPECT_EQ(pj, qj);
  EXPECT_FALSE(p.impact.target_peak_m.has_value());
}

// One default for absorber-sim, Python and the main job: bounds/paper.json's scenario (as
// absorber-opt reads it) is the default to the last bit, before and after calibration.
TEST(Scenario, DefaultIsTheMainJobsScenario) {
  const OptimizeProblem main_job = read_bounds_file(std::string(ABSORBER_SOURCE_DIR) + "/bounds/paper.json");
  json a = to_json(main_job.scenario), b = default_scenario_json();
  a.erase("description"), b.erase("description");
  EXPECT_EQ(a, b);  // model, modes, arm and damping, mode shape, absorber, impact, motion, integrator, metrics
  Scenario quick = default_scenario(), quick_job = main_job.scenario;  // a 20 s horizon keeps the calibration short
  quick.simulation.t_end_s = quick_job.simulation.t_end_s = 20.0;
  const Model m_default = build_model(quick), m_job = build_model(quick_job);
  EXPECT_EQ(m_default.impact_speed_m_s(), m_job.impact_speed_m_s());  // tolerance 0
  EXPECT_EQ(m_default.uncontrolled().peak_endpoint_deflection_m, m_job.uncontrolled().peak_endpoint_deflection_m);
  EXPECT_NEAR(m_default.uncontrolled().peak_endpoint_deflection_m, 0.0881, 1e-3 * 0.0881);  // the calibration's promise
  // The default design is not the main job's optimum but the paper's Sec 8 absorber (its given
  // design, the search's starting point): the first run shows an absorber that is not tuned by
  // the search, and absorber-opt is what finds the optimum. So t_a of the default run is the Sec 8
  // design's, asserted as such, not the optimum's.
  const AbsorberDesign d = default_scenario().absorber.design, sec8 = paper_sec8_design();
  EXPECT_EQ(d.m3_kg, sec8.m3_kg);
  EXPECT_EQ(d.c2_N_m_s_per_rad, sec8.c2_N_m_s_per_rad);
  EXPECT_EQ(d.rc3_m, sec8.rc3_m);
  EXPECT_EQ(d.r_m, sec8.r_m);
}

TEST(Scenario, PartialFileOverlaysTheDefault) {
  const Scenario s = parse_scenario(json::parse(R"({"impact": {"speed_m_s": 60}, "arm": {"tip_mass_kg": 0.5}})"));
  EXPECT_FALSE(s.impact.target_peak_m.has_value());  // a speed replaces the default's calibration
  EXPECT_EQ(s.impact.speed_m_s, 60.0);
  EXPECT_EQ(s.arm.tip_mass_kg, 0.5);
  EXPECT_DOUBLE_EQ(s.arm.l2_m, 1.0);
  EXPECT_EQ(s.model, "exact");
  // No impact: the default's calibration goes with it (a calibration given with it is refused).
  EXPECT_FALSE(parse_scenario(json::parse(R"({"impact": {"enabled": false}})")).impact.target_peak_m.has_value());
  EXPECT_EQ(error_of(json::parse(R"({"impact": {"enabled": false, "target_peak_m": 0.05}})")),
            "/impact/target_peak_m = 0.05: calibration needs an enabled impact");
  Scenario t = default_scenario();
  apply_override(t, "impact.enabled=false");
  EXPECT_FALSE(t.impact.enabled || t.impact.target_peak_m.has_value());
}

TEST(Scenario, BadInputNamesPointerValueAndRule) {
  EXPECT_EQ(error_of(json::parse(R"({"arm": {"l3_m": 1}})")).rfind("/arm/l3_m = 1: unknown key", 0), 0u);
  EXPECT_EQ(error_of(json::parse(R"({"arm": {"l1_m": "long"}})")), "/arm/l1_m = \"long\": must be a number");
  EXPECT_EQ(error_of(json::parse(R"({"absorber": {"m3_kg": null}})")), "/absorber/m3_kg = null: a value is required");
  EXPECT_EQ(error_of(json::parse(R"({"absorber": {"m3_kg": -1}})")), "/absorber/m3_kg = -1: must be > 0");
  EXPECT_EQ(error_of(json::parse(R"({"arm": {"l2_m": 0}})")), "/arm/l2_m = 0: must be > 0");
  EXPECT_EQ(error_of(json::parse(R"({"absorber": {"r_m": 1.2}})")), "/absorber/r_m = 1.2: must be in (0, l2_m) = (0, 1)");
  EXPECT_EQ(error_of(json::parse(R"({"impact": {"speed_m_s": 1, "target_peak_m": 0.1}})")),
            "/impact/target_peak_m = 0.1: give one impact size, not two (speed_m_s is given too; one of speed_m_s, "
            "target_peak_m, impulse_N_s, peak_force_N, initial_tip_deflection_m)");
  EXPECT_EQ(error_of(json::parse(R"({"motion": "wave"})")), "/motion = \"wave\": must be one of \"sec8\", \"none\", \"free\"");
  EXPECT_EQ(error_of(json::parse(R"([1, 2])")), "/ = [1,2]: must be a JSON object");
  EXPECT_EQ(error_of(json::parse(R"({"impact": {"time_s": 200}})")),
            "/impact/time_s = 200: must be before the end of the horizon, t_end_s = 100");
}

// A scenario built in code is held to the parser's mode range too: Model::uncalibrated() (which
// build_model() calls first) refuses 7 modes with the rule (it once ran the kernel past its
// arrays). Reference: kMaxModesAccepted, the parser's bound.
TEST(Scenario, AModeCountOutsideTheRangeIsRefusedInCodeToo) {
  for (int modes : {0, kMaxModesAccepted + 1, 7}) {
    Scenario s = parse_scenario(default_scenario_json());
    s.model = "exact";
    s.modes = modes;
    try {
      (void)Model::uncalibrated(s);
      ADD_FAILURE() << modes << " modes accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("/modes = " + std::to_string(modes) + ": must be in [1, " + std::to_string(kMaxModesAccepted) + "]", 0), 0u) << e.what();
    }
  }
  Scenario ok = parse_scenario(default_scenario_json());
  ok.model = "exact";
  ok.modes = kMaxModesAccepted;
  EXPECT_EQ(Model::uncalibrated(ok).scenario().modes, kMaxModesAccepted);
}

TEST(Scenario, OverridesAreChecked) {
  Scenario s = parse_scenario(default_scenario_json());
  apply_override(s, "m3_kg=0.0507");
  apply_override(s, "c2=0.0009");
  EXPECT_DOUBLE_EQ(s.absorber.design.m3_kg, 0.0507);
  EXPECT_DOUBLE_EQ(s.absorber.design.c2_N_m_s_per_rad, 0.0009);
  auto msg = [&](const std::string& a) {
    try {
      apply_override(s, a);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(msg("m3_kg=nan"), "--set m3_kg = nan: must be a finite number");
  EXPECT_EQ(msg("m3_kg="), "--set m3_kg = \"\": a value is required");
  EXPECT_EQ(msg("r_m=2"), "--set r_m = 2: must be in (0, l2_m) = (0, 1)");
  EXPECT_EQ(msg("mass=1").rfind("--set = mass: unknown name", 0), 0u);
  EXPECT_EQ(msg("m3_kg=abc"), "--set m3_kg = abc: must be a number");
}

// The integrator names round-trip, and the former "arkode-erk" still reads as what it
// was (ERKStep, Fehlberg 7(8)).
TEST(Scenario, IntegratorNames) {
  for (const std::string& name : integrator_names()) {
    const Scenario s = parse_scenario({{"simulation", {{"integrator", name}}}});
    EXPECT_EQ(to_string(s.simulation.integrator), name);
  }
  EXPECT_EQ(parse_scenario({{"simulation", {{"integrator", "arkode-erk"}}}}).simulation.integrator,
            IntegratorKind::ErkStepFehlberg78);
  EXPECT_EQ(Scenario{}.simulation.integrator, IntegratorKind::EnsembleVerner98);  // the default (docs/scenario.md)
}

// --set on a TMD's tuning. Reference: Warburton's closed form (absorber_family.hpp) for
// the ratio not given, and the pair read back from to_json as given.
TEST(Scenario, TmdTuningOverrides) {
  Scenario s = parse_scenario(nlohmann::json{{"absorber", {{"family", "tmd"}, {"m_kg", 0.05}}}});
  apply_override(s, "frequency_ratio=0.9");
  apply_override(s, "damping_ratio=0.1");
  ASSERT_TRUE(s.absorber.design.point.frequency_ratio && s.absorber.design.point.damping_ratio);
  EXPECT_EQ(*s.absorber.design.point.frequency_ratio, 0.9);
  EXPECT_EQ(*s.absorber.design.point.damping_ratio, 0.1);
  // One alone: the other is Warburton's at this design's mu.
  Scenario w = parse_scenario(nlohmann::json{{"absorber", {{"family", "tmd"}, {"m_kg", 0.05}}}});
  apply_override(w, "damping_ratio=0.12");
  const PointAbsorberConstants k = point_absorber_constants(Model::uncalibrated(w), w.absorber.design);
  EXPECT_EQ(*w.absorber.design.point.damping_ratio, 0.12);
  EXPECT_NEAR(*w.absorber.design.point.frequency_ratio, warburton_tuning(k.mu).frequency_ratio, 1e-15);
  // The scenario reads back (the pair is complete) and names the family.
  EXPECT_EQ(to_json(parse_scenario(to_json(w))), to_json(w));
  EXPECT_THROW(apply_override(w, "m3_kg=0.1"), InputError);  // a rod variable on a tmd
}
