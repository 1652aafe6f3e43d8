// The absorber families as types (src/model/families/): the registry, the round trips of a
// design through its vector, its report JSON and its scenario JSON, and a toy family registered
// here, found by name and simulated through the whole kernel path without an edit elsewhere.
// References: the bounds files (the default boxes), the older per-family code of optimize.cpp
// (variable_names, design_vector, parse_bounds: an independent implementation of the same
// rules) and exact identities.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/search/optimize.hpp"
#include "core/json_reader.hpp"
#include "model/families/family.hpp"
#include "report/opt_report.hpp"
#include "report/report.hpp"
#include "test_helpers.hpp"

namespace absorber {
namespace {

using nlohmann::json;

const std::string kBounds = std::string(ABSORBER_SOURCE_DIR) + "/bounds/";

// A design inside the family's default box, every variable at its own fraction of the box (so
// that no two variables share a value and a swapped pair would show).
std::vector<double> inside_box(const families::Family& f) {
  std::vector<double> x;
  const auto box = f.default_box();
  for (std::size_t k = 0; k < box.size(); ++k) x.push_back(box[k].lower + (0.2 + 0.15 * static_cast<double>(k)) * (box[k].upper - box[k].lower));
  return x;
}

// The toy: a TMD fixed at the tip of link 2, so three variables (no r_m). It reuses the TMD's
// tuning and the point-mass kernel: what a new family written in one file looks like.
class TipTmd final : public families::PointFamily {
 public:
  std::string name() const override { return "tmd-at-tip"; }
  std::vector<std::string> aliases() const override { return {"tip-tmd"}; }
  std::string bounds_file() const override { return "bounds/tmd.json"; }
  const std::vector<families::Variable>& variables() const override {
    static const std::vector<families::Variable> v{{"m_kg", "kg", 0.01, 0.2, false, "m"},
                                                   {"frequency_ratio", "1", 0.8, 1.1, false, "f"},
                                                   {"damping_ratio", "1", 0.0, 0.3, true, "zeta"}};
    return v;
  }
  AbsorberDesign to_design(const std::vector<double>& x, const AbsorberDesign& base) const override {
    AbsorberDesign d = base;
    d.family = id();
    d.point = PointAbsorberDesign{};
    d.point.m_kg = x[0];
    d.point.frequency_ratio = x[1];
    d.point.damping_ratio = x[2];
    return d;
  }
  std::vector<double> to_vector(const AbsorberDesign& d) const override {
    return {d.point.m_kg, d.point.frequency_ratio.value_or(0.0), d.point.damping_ratio.value_or(0.0)};
  }
  void read(detail::ObjectReader& r, AbsorberSettings& a) const override {
    r.number("m_kg", a.design.point.m_kg, [](double x) { return x > 0.0; }, "must be > 0");
    r.number("frequency_ratio", a.design.point.frequency_ratio, [](double x) { return x > 0.0; }, "must be > 0");
    r.number("damping_ratio", a.design.point.damping_ratio, [](double x) { return x >= 0.0; }, "must be >= 0");
  }
  json to_json(const AbsorberSettings& a) const override {
    json j = mass_json(a);
    j["frequency_ratio"] = a.design.point.frequency_ratio.value_or(0.0);
    j["damping_ratio"] = a.design.point.damping_ratio.value_or(0.0);
    return j;
  }
  void check_box(const std::vector<families::Range>&, const Scenario&) const override {}  // no r_m: at the tip
  std::vector<std::string> override_names() const override { return {"m_kg", "frequency_ratio", "damping_ratio"}; }
  bool apply_override(Scenario& s, const std::string& n, double x, const std::string&) const override {
    PointAbsorberDesign& p = s.absorber.design.point;
    if (n == "m_kg") p.m_kg = x;
    else if (n == "frequency_ratio") p.frequency_ratio = x;
    else if (n == "damping_ratio") p.damping_ratio = x;
    else return false;
    return true;
  }
  std::optional<PointAbsorberConstants> point_constants(const Model& model, const AbsorberDesign& d,
                                                        const Coefficients& arm) const override {
    AbsorberDesign tmd = d;  // the TMD's own tuning at r = l2
    tmd.family = AbsorberFamily::Tmd;
    tmd.point.r_m.reset();
    auto k = families::get(AbsorberFamily::Tmd).point_constants(model, tmd, arm);
    k->family = id();
    return k;
  }
  std::string built_text(double, const std::optional<PointAbsorberConstants>&) const override { return "-"; }

 protected:
  void validate_spring(const PointAbsorberDesign&, const std::string&) const override {}
  void spring_sheet(const PointAbsorberConstants& k, json& j) const override { j["k_N_per_m"] = k.k_N_per_m; }
};

TEST(FamilyRegistry, ListsTheBuiltInThreeInTheEnumsOrderWithTheirVariables) {
  const auto& all = families::all();
  ASSERT_GE(all.size(), 3u);
  // Then tmd-end-stops (registered at start-up, no enum value); the toy of the last test may
  // already be registered (same binary): it comes after them.
  EXPECT_EQ(all.size(), 4u + (families::find("tmd-at-tip") ? 1u : 0u));
  ASSERT_NE(families::find("tmd-end-stops"), nullptr);
  EXPECT_EQ(static_cast<int>(families::find("tmd-end-stops")->id()), 3);
  const AbsorberFamily ids[3] = {AbsorberFamily::Rod2to1, AbsorberFamily::Tmd, AbsorberFamily::Nes};
  const char* names[3] = {"rod-2to1", "tmd", "nes"};
  for (int f = 0; f < 3; ++f) {
    const families::Family& fam = *all[static_cast<std::size_t>(f)];
    EXPECT_EQ(fam.id(), ids[f]);
    EXPECT_EQ(fam.name(), names[f]);
    EXPECT_EQ(families::find(names[f]), &fam);
    EXPECT_EQ(&families::get(ids[f]), &fam);
    EXPECT_EQ(to_string(ids[f]), names[f]);
    EXPECT_EQ(absorber_family_names()[static_cast<std::size_t>(f)], names[f]);
    // Four variables each, named as optimize.cpp's older table names them.
    ASSERT_EQ(fam.variables().size(), 4u);
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(fam.variables()[k].name, variable_names(ids[f])[k]);
    // The first is the added mass, the mass objective's name.
    EXPECT_EQ(fam.mass_objective(), f == 0 ? "m3_kg" : "m_kg");
  }
  EXPECT_EQ(families::find("no-such-family"), nullptr);
  EXPECT_THROW(families::get(static_cast<AbsorberFamily>(99)), std::out_of_range);
}

TEST(FamilyRegistry, DefaultBoxesAreTheBoundsFilesAndReadBoxAgreesWithParseBounds) {
  // The rod's default box is DesignBounds' default (the paper's), the point families' their files'.
  const Box rod = DesignBounds{}.box();
  const auto rod_box = families::get(AbsorberFamily::Rod2to1).default_box();
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(rod_box[k].lower, rod.lower[k]);
    EXPECT_EQ(rod_box[k].upper, rod.upper[k]);
  }
  for (const char* file : {"paper.json", "tmd.json", "nes.json"}) {
    const json j = read_json_file(kBounds + file);
    const OptimizeProblem p = parse_bounds(j);
    const families::Family& fam = families::get(p.options.bounds.family);
    const Box b = p.options.bounds.box();
    const auto box = fam.read_box(j.at("variables"), p.scenario);  // the family's reading of the same block
    ASSERT_EQ(box.size(), 4u) << file;
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(box[k].lower, b.lower[k]) << file << " " << k;
      EXPECT_EQ(box[k].upper, b.upper[k]) << file << " " << k;
      if (std::string(file) != "paper.json") {  // the point families' defaults are their files'
        EXPECT_EQ(fam.default_box()[k].lower, b.lower[k]) << file << " " << k;
        EXPECT_EQ(fam.default_box()[k].upper, b.upper[k]) << file << " " << k;
      }
    }
  }
  // A bad range names its pointer, as parse_bounds does.
  json bad = read_json_file(kBounds + "tmd.json");
  bad["variables"]["r_m"]["upper"] = 1.5;  // beyond l2 = 1 m
  try {
    families::get(AbsorberFamily::Tmd).read_box(bad.at("variables"), parse_scenario(json::object()));
    FAIL() << "r_m beyond the link was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/variables/r_m/upper");
    EXPECT_EQ(test_support::bounds_error_at(bad), "/variables/r_m/upper");
  }
}

TEST(FamilyRegistry, DesignVectorJsonAndScenarioRoundTripsAreIdentities) {
  for (const families::Family* fam : families::all()) {
    const std::vector<double> x = inside_box(*fam);
    AbsorberDesign base;
    base.family = fam->id();
    const AbsorberDesign d = fam->to_design(x, base);
    EXPECT_EQ(d.family, fam->id()) << fam->name();
    EXPECT_EQ(fam->to_vector(d), x) << fam->name();  // exact: values are copied, never computed
    // The report's JSON and back.
    EXPECT_EQ(fam->to_vector(fam->design_from_json(fam->design_json(d), base)), x) << fam->name();
    // The scenario's JSON and back (parse_scenario reads every key of to_json's output, over the
    // default scenario: so the round trip starts from it).
    Scenario s = default_scenario();
    s.absorber.design = d;
    const Scenario back = parse_scenario(to_json(s));
    EXPECT_EQ(back.absorber.design.family, fam->id()) << fam->name();
    EXPECT_EQ(fam->to_vector(back.absorber.design), x) << fam->name();
    EXPECT_EQ(to_json(back), to_json(s)) << fam->name();
    // The added mass is the first variable.
    EXPECT_EQ(fam->added_mass_kg(d), x[0]) << fam->name();
    // The older per-family code of optimize.cpp gives the same vector (built-in families only).
    if (static_cast<int>(fam->id()) < 3) {
      EXPECT_EQ(design_vector(d), x) << fam->name();
    }
  }
}

TEST(FamilyRegistry, AToyFamilyIsFoundReadAndSimulatedThroughTheKernel) {
  const AbsorberFamily id = families::find("tmd-at-tip") ? families::find("tmd-at-tip")->id() : families::add(std::make_unique<TipTmd>());
  EXPECT_EQ(static_cast<int>(id), 4);  // after the built-in three and tmd-end-stops
  const families::Family* toy = families::find("tmd-at-tip");
  ASSERT_NE(toy, nullptr);
  EXPECT_EQ(families::find("tip-tmd"), toy);  // by its alias
  EXPECT_EQ(to_string(id), "tmd-at-tip");
  EXPECT_EQ(absorber_family_names().back(), "tmd-at-tip");
  // Its variables and box are what it declares (three, no r_m).
  ASSERT_EQ(toy->variables().size(), 3u);
  EXPECT_EQ(toy->variables()[1].name, "frequency_ratio");
  EXPECT_EQ(toy->default_box()[0].lower, 0.01);
  EXPECT_EQ(toy->default_box()[2].upper, 0.3);
  EXPECT_EQ(toy->mass_objective(), "m_kg");
  // Taking a built-in's name is refused.
  EXPECT_THROW(families::add(std::make_unique<TipTmd>()), std::invalid_argument);

  // A scenario file names it; its keys are its own (r_m is not one of them).
  Scenario s = test_support::quiet_scenario(3.0);
  json j = to_json(s);
  j["absorber"] = {{"family", "tmd-at-tip"}, {"m_kg", 0.05}, {"frequency_ratio", 0.95}, {"damping_ratio", 0.08}};
  const Scenario st = parse_scenario(j);
  EXPECT_EQ(st.absorber.design.family, id);
  EXPECT_EQ(toy->to_vector(st.absorber.design), (std::vector<double>{0.05, 0.95, 0.08}));
  j["absorber"]["r_m"] = 0.5;
  EXPECT_THROW(parse_scenario(j), InputError);
  // --set reaches it too.
  Scenario so = st;
  apply_override(so, "damping_ratio=0.1");
  EXPECT_EQ(so.absorber.design.point.damping_ratio.value_or(0.0), 0.1);

  // Simulated: the TMD's kernel with the TMD's constants at the tip, so every number of the run
  // is the TMD's at r = l2 with the same m, f and zeta, to the bit (the same operations).
  Scenario tmd_s = st;
  tmd_s.absorber.design.family = AbsorberFamily::Tmd;
  const Model toy_model = build_model(st), tmd_model = build_model(tmd_s);
  Workspace w1(toy_model), w2(tmd_model);
  const SimulationResult a = simulate(toy_model, w1, toy_model.default_design(), SimulateOptions{});
  const SimulationResult b = simulate(tmd_model, w2, tmd_model.default_design(), SimulateOptions{});
  ASSERT_TRUE(a.ok && b.ok) << a.failure << b.failure;
  ASSERT_TRUE(a.point_absorber.has_value());
  EXPECT_EQ(a.point_absorber->family, id);
  EXPECT_EQ(a.point_absorber->k_N_per_m, b.point_absorber->k_N_per_m);
  EXPECT_EQ(a.metrics.peak_endpoint_deflection_m, b.metrics.peak_endpoint_deflection_m);
  EXPECT_EQ(a.metrics.max_abs_beta_rad, b.metrics.max_abs_beta_rad);
  EXPECT_EQ(a.metrics.residual_deflection_m, b.metrics.residual_deflection_m);
  // And the stroke is not zero: the absorber moved (a run that cannot fail would be no test).
  EXPECT_GT(a.metrics.max_abs_beta_rad, 1e-6);
  // The objective's rules come from the family: a zero mass is rejected with its name.
  AbsorberDesign zero = st.absorber.design;
  zero.point.m_kg = 0.0;
  const auto why = design_rejection(toy_model, zero);
  ASSERT_TRUE(why.has_value());
  EXPECT_EQ(why->rfind("m_kg", 0), 0u) << *why;
}

// The toy of three variables searched by optimize() from a bounds file: the design space is the
// family's (three ranges), the search counts swarm x (iterations + 1) evaluations (the PSO's
// budget: one initial swarm, then one batch per iteration; no stall stop, no polish) and every
// design it ran lies in the box (the PSO clamps its particles to the box).
TEST(FamilyRegistry, AToyFamilyOfThreeVariablesIsSearchedFromABoundsFile) {
  const AbsorberFamily id = families::find("tmd-at-tip") ? families::find("tmd-at-tip")->id() : families::add(std::make_unique<TipTmd>());
  const families::Family& toy = families::get(id);
  Scenario s = test_support::quiet_scenario(3.0);
  s.impact.target_peak_m = 0.0881;  // the paper's impact (as tests/test_optimize.cpp's): something to attenuate
  json sc = to_json(s);
  sc["absorber"] = {{"family", "tmd-at-tip"}, {"m_kg", 0.05}, {"frequency_ratio", 0.95}, {"damping_ratio", 0.08}};
  json b = {{"scenario", sc},
            {"variables",
             {{"m_kg", {{"lower", 0.02}, {"upper", 0.1}}},
              {"frequency_ratio", {{"lower", 0.85}, {"upper", 1.05}}},
              {"damping_ratio", {{"lower", 0.02}, {"upper", 0.2}}}}},
            {"pso", {{"swarm_size", 6}, {"iterations", 2}, {"seed", 3}}},
            {"polish", {{"max_evaluations", 0}}}};
  OptimizeProblem p = parse_bounds(b);
  ASSERT_EQ(p.options.bounds.family, id);
  ASSERT_EQ(p.options.bounds.ranges.size(), 3u);
  EXPECT_EQ(p.options.bounds.range("frequency_ratio").lower, 0.85);  // read by name, exact
  EXPECT_THROW(p.options.bounds.range("r_m"), std::invalid_argument);  // not one of its variables

  // The bounds file's round trip: variables_json() writes the block parse_bounds() reads back.
  json again = b;
  again["variables"] = variables_json(p.options.bounds);
  EXPECT_EQ(again["variables"], b["variables"]);
  const OptimizeProblem q = parse_bounds(again);
  ASSERT_EQ(q.options.bounds.ranges.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(q.options.bounds.ranges[k].lower, p.options.bounds.ranges[k].lower) << k;
    EXPECT_EQ(q.options.bounds.ranges[k].upper, p.options.bounds.ranges[k].upper) << k;
  }
  // A missing variable is named at its pointer; r_m, the other point families' second variable,
  // is not one of the toy's.
  json missing = b;
  missing["variables"].erase("damping_ratio");
  EXPECT_EQ(test_support::bounds_error_at(missing), "/variables/damping_ratio");
  json extra = b;
  extra["variables"]["r_m"] = {{"lower", 0.2}, {"upper", 0.5}};
  EXPECT_EQ(test_support::bounds_error_at(extra), "/variables/r_m");

  std::string why;
  ASSERT_TRUE(p.options.IsValid(&why)) << why;
  p.options.companion_runs = false;
  p.options.threads = 2;
  const Model model = build_model(p.scenario);
  const OptimizeSummary r = optimize(model, p.options);
  ASSERT_FALSE(r.nothing_to_attenuate);  // else no search runs (and nothing below could fail)
  EXPECT_EQ(r.pso.evaluations, 6 * (2 + 1));
  EXPECT_EQ(r.evaluations.size(), 6u * (2 + 1));
  EXPECT_EQ(r.polish_evaluations, 0);
  const Box box = p.options.bounds.box();
  ASSERT_EQ(box.dim(), 3u);
  for (const DesignEvaluation& e : r.evaluations) {
    ASSERT_EQ(e.design.family, id);
    const std::vector<double> x = toy.to_vector(e.design);
    ASSERT_EQ(x.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_GE(x[k], box.lower[k]) << k;
      EXPECT_LE(x[k], box.upper[k]) << k;
    }
  }
  // The optimum is one of the designs it ran, so in the box too, and the summary names its
  // three variables (the point families' text layout).
  const std::vector<double> best = toy.to_vector(r.optimum.design);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_TRUE(best[k] >= box.lower[k] && best[k] <= box.upper[k]) << k;
  EXPECT_NE(r.BriefReport().find("optimum (tmd-at-tip): m_kg = "), std::string::npos) << r.BriefReport();

  // Its reports: the final swarm's parallel coordinates have one axis per variable, three here
  // (the figure once drew exactly four axes).
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "absorber-test-toy-family-report";
  std::filesystem::remove_all(dir);
  write_optimizer_reports(dir.string(), model, r);
  ReportOptions ro;
  ro.export_format = "svg";
  const ReportOutcome out = write_report(dir.string(), ro);
  if (!out.gnuplot_found) GTEST_SKIP() << "gnuplot not found: " << out.note;
  std::ifstream in(dir / "figures" / "swarm.svg");
  ASSERT_TRUE(in) << "no figures/swarm.svg; " << out.note;
  std::stringstream svg;
  svg << in.rdbuf();
  for (const char* name : {"m_kg", "frequency_ratio", "damping_ratio"})
    EXPECT_NE(svg.str().find(name), std::string::npos) << name;  // each variable's axis label
  EXPECT_EQ(svg.str().find("r_m"), std::string::npos);          // and no fourth
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace absorber
