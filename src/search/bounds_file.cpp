// Bounds files: the scenario, the variables' bounds and the search settings, read with JSON pointers.
#include "absorber/search/algorithm.hpp"
#include "absorber/search/optimize.hpp"

#include <algorithm>
#include <cmath>

#include "absorber/core/error.hpp"
#include "absorber/search/search_rules.hpp"
#include "core/json_reader.hpp"
#include "model/families/family.hpp"

namespace absorber {

// ---- bounds files ----

namespace {

// "objectives": one to three names (one: the single-objective search with that objective, as
// "objective" would); "hypervolume_reference": {name: value}; "mopso": {archive_size, mutation_fraction}.
void parse_objectives(detail::ObjectReader& r, OptimizeOptions& o) {
  using detail::ObjectReader;
  MultiObjectiveOptions& mo = o.multi;
  const auto* list = r.get("objectives");
  if (list) {
    if (!list->is_array() || list->empty() || list->size() > 3)
      throw InputError("/objectives", list->dump(), "an array of one, two or three objective names");
    const std::vector<std::string> allowed = design_objective_names(o.bounds.family);
    std::string names;
    for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
    for (std::size_t k = 0; k < list->size(); ++k) {
      const std::string at = "/objectives/" + std::to_string(k);
      const nlohmann::json& v = (*list)[k];
      if (!v.is_string() || std::find(allowed.begin(), allowed.end(), v.get<std::string>()) == allowed.end())
        throw InputError(at, v.dump(), "one of " + names + " (family " + to_string(o.bounds.family) + ")");
      if (std::find(mo.objectives.begin(), mo.objectives.end(), v.get<std::string>()) != mo.objectives.end())
        throw InputError(at, v.dump(), "named twice");
      mo.objectives.push_back(v.get<std::string>());
    }
    if (mo.objectives.size() == 1) {  // one objective: the single-objective search
      const auto kind = objective_kind(mo.objectives[0]);
      if (!kind) throw InputError("/objectives/0", list->at(0).dump(), "a single objective must be a time or the ratio to the bare arm: one of attenuation_time_s, envelope_attenuation_time_s, decay_integral_s, ratio_to_bare_arm");
      if (r.has("objective") && static_cast<int>(*kind) != static_cast<int>(o.objective))
        throw InputError("/objectives/0", list->at(0).dump(), "differs from /objective");
      o.objective = *kind;
      mo.objectives.clear();
    }
  }
  if (const auto* ref = r.get("hypervolume_reference")) {
    if (mo.objectives.empty()) throw InputError("/hypervolume_reference", ref->dump(), "needs two or three /objectives");
    ObjectReader rr(*ref, "/hypervolume_reference");
    mo.reference.assign(mo.objectives.size(), std::nullopt);
    for (std::size_t k = 0; k < mo.objectives.size(); ++k) {
      if (!rr.has(mo.objectives[k])) continue;
      double v = 0.0;
      rr.number(mo.objectives[k], v, [](double x) { return std::isfinite(x) && x > 0.0; }, "must be > 0");
      mo.reference[k] = v;
    }
    rr.finish();
  }
  if (const auto* m = r.get("mopso")) {
    if (mo.objectives.empty()) throw InputError("/mopso", m->dump(), "needs two or three /objectives");
    ObjectReader mr(*m, "/mopso");
    mr.integer("archive_size", mo.archive_size, 2, 100000);
    mr.number("mutation_fraction", mo.mutation_fraction, [](double x) { return x >= 0.0 && x <= 1.0; }, "must be in [0, 1]");
    mr.finish();
  }
  if (mo.active()) {
    if (r.has("objective")) throw InputError("/objective", r.get("objective")->dump(), "give the times in /objectives with two or more objectives");
    for (std::size_t k = 0; k < mo.objectives.size(); ++k) {
      const std::string& n = mo.objectives[k];
      if ((n == "max_abs_beta_rad" || n == "max_abs_stroke_m") && !o.constraints.max_abs_beta_rad &&
          !(k < mo.reference.size() && mo.reference[k]))
        throw InputError("/hypervolume_reference/" + n, "missing", "needed without /constraints/" + n + " (the default reference)");
      if (n == "max_spring_torque_N_m" && !o.constraints.max_spring_torque_N_m && !(k < mo.reference.size() && mo.reference[k]))
        throw InputError("/hypervolume_reference/" + n, "missing", "needed without /constraints/max_spring_torque_N_m (the default reference)");
    }
  }
}

// "uncertainty": {samples, seed, sampling, validation_samples, validation_seed, and a
// {"lower", "upper"} range for any of kUncertainNames (integers for "modes"), or "scenarios":
// [{name: value, ...}]}; "robust": {statistic, alpha}.
void parse_uncertainty(detail::ObjectReader& r, const Scenario& nominal, OptimizeOptions& o) {
  using detail::ObjectReader;
  const auto* robust = r.get("robust");
  const auto* u = r.get("uncertainty");
  if (robust && !u) throw InputError("/robust", robust->dump(), "needs /uncertainty (the scenarios the statistic is over)");
  if (!u) return;
  UncertaintyOptions& uo = o.uncertainty;
  ObjectReader ur(*u, "/uncertainty");
  int seed = 1, vseed = 1000003;
  ur.integer("seed", seed, 0, 2147483647);
  ur.integer("validation_seed", vseed, 0, 2147483647);
  uo.seed = static_cast<std::uint64_t>(seed);
  uo.validation_seed = static_cast<std::uint64_t>(vseed);
  ur.integer("validation_samples", uo.validation_samples, 0, 4096);
  const int sampling = ur.choice("sampling", {"sobol", "latin-hypercube", "random"});
  if (sampling >= 0) uo.sampling = static_cast<Sampling>(sampling);
  const double l2 = nominal.arm.l2_m;
  for (std::size_t k = 0; k < kUncertainNames.size(); ++k) {
    const std::string name = kUncertainNames[k];
    const auto* v = ur.get(name);
    if (!v) continue;
    const std::string at = "/uncertainty/" + name;
    ObjectReader rr(*v, at);
    UncertainRange range;
    if (!rr.has("lower") || !rr.has("upper")) throw InputError(at, v->dump(), "a range {\"lower\": ..., \"upper\": ...} is required");
    if (name == "modes") {  // the link's mode count: integers the model can run
      const int most = max_link_modes(nominal);
      int lower = 1, upper = 1;
      rr.integer("lower", lower, 1, most, max_link_modes_reason(nominal));
      rr.integer("upper", upper, 1, most, max_link_modes_reason(nominal));
      range = {static_cast<double>(lower), static_cast<double>(upper)};
    } else if (name == "link_damping_ratio") {  // a ratio: 0 (the paper's idealisation) allowed
      auto ratio = [](double x) { return x >= 0.0 && x < 1.0; };
      rr.number("lower", range.lower, ratio, "must be in [0, 1)");
      rr.number("upper", range.upper, ratio, "must be in [0, 1)");
    } else {
      auto positive = [](double x) { return x > 0.0 && std::isfinite(x); };
      rr.number("lower", range.lower, positive, "must be > 0");
      rr.number("upper", range.upper, positive, "must be > 0");
      // Placement rule: impacts only on the bare link, each design's range minus its joint footprint.
      if (name == "impact_position_m") rr.boolean("exclude_absorber_footprint", uo.exclude_absorber_footprint);
    }
    rr.finish();
    if (!(range.lower <= range.upper)) throw InputError(at, v->dump(), "lower must be <= upper");
    if (name == "impact_position_m" && range.upper > l2) throw InputError(at + "/upper", detail::show(range.upper), "must be <= l2_m = " + detail::show(l2));
    if (name == "impact_time_s" && range.upper >= nominal.simulation.t_end_s)
      throw InputError(at + "/upper", detail::show(range.upper), "must be < the horizon t_end_s = " + detail::show(nominal.simulation.t_end_s));
    if (name == "beta0_rad" && range.upper >= 3.14159) throw InputError(at + "/upper", detail::show(range.upper), "must be < pi");
    uo.ranges[k] = range;
  }
  if (const auto* list = ur.get("scenarios")) {
    if (!list->is_array() || list->empty()) throw InputError("/uncertainty/scenarios", list->dump(), "a non-empty array of scenarios");
    for (std::size_t i = 0; i < list->size(); ++i) {
      const std::string at = "/uncertainty/scenarios/" + std::to_string(i);
      ObjectReader sr((*list)[i], at);
      ScenarioSample smp = nominal_sample(nominal);
      auto positive = [](double x) { return x > 0.0 && std::isfinite(x); };
      sr.number("impact_speed_scale", smp.impact_speed_scale, positive, "must be > 0");
      sr.number("impact_position_m", smp.impact_position_m, [&](double x) { return x > 0.0 && x <= l2; }, "must be in (0, l2_m]");
      sr.number("impact_time_s", smp.impact_time_s, [&](double x) { return x >= 0.0 && x < nominal.simulation.t_end_s; },
                "must be in [0, t_end_s)");
      sr.number("beta0_rad", smp.beta0_rad, [](double x) { return std::abs(x) < 3.14159; }, "must be in (-pi, pi)");
      sr.number("tip_mass_kg", smp.tip_mass_kg, [](double x) { return x >= 0.0 && std::isfinite(x); }, "must be >= 0");
      sr.number("link_damping_ratio", smp.link_damping_ratio, [](double x) { return x >= 0.0 && x < 1.0; }, "must be in [0, 1)");
      sr.integer("modes", smp.modes, 1, max_link_modes(nominal), max_link_modes_reason(nominal));
      sr.finish();
      uo.scenarios.push_back(smp);
    }
  }
  const bool ranged = std::any_of(uo.ranges.begin(), uo.ranges.end(), [](const auto& x) { return x.has_value(); });
  if (!uo.scenarios.empty() && ranged) throw InputError("/uncertainty/scenarios", "with ranges", "give ranges or an explicit list, not both");
  if (uo.scenarios.empty()) {
    if (!ranged) throw InputError("/uncertainty", u->dump(), "needs a range of at least one of impact_speed_scale, impact_position_m, impact_time_s, beta0_rad, tip_mass_kg, link_damping_ratio, modes, or scenarios");
    if (!ur.has("samples")) throw InputError("/uncertainty/samples", "missing", "the number of scenarios K is required with ranges");
    const auto* k = ur.get("samples");
    if (k->is_string()) {  // "auto": K doubles from 16 until the validation agrees (robust.hpp)
      if (k->get<std::string>() != "auto") throw InputError("/uncertainty/samples", k->dump(), "a number of scenarios K, or \"auto\"");
      uo.auto_samples = true;
      uo.samples = 16;
      ur.integer("auto_max_samples", uo.auto_max_samples, 16, 4096);
      ur.number("auto_tolerance", uo.auto_tolerance, [](double x) { return x > 0.0 && x < 1.0; }, "must be in (0, 1)");
    } else {
      ur.integer("samples", uo.samples, 1, 4096);
    }
  } else {
    if (ur.has("samples")) ur.integer("samples", uo.samples, static_cast<int>(uo.scenarios.size()), static_cast<int>(uo.scenarios.size()),
                                      "the explicit list's size");
    uo.samples = static_cast<int>(uo.scenarios.size());
  }
  ur.finish();
  if (robust) {
    ObjectReader rr(*robust, "/robust");
    const int st = rr.choice("statistic", {"mean", "worst", "cvar"});
    if (st >= 0) o.robust.statistic = static_cast<RobustStatistic>(st);
    rr.number("alpha", o.robust.alpha, [](double x) { return x >= 0.0 && x < 1.0; }, "must be in [0, 1)");
    rr.finish();
  }
  if (o.multi.active()) throw InputError("/uncertainty", "with /objectives", "a robust multi-objective search is not built: give one objective");
}

}  // namespace

namespace {

// "variables": a range per variable of the family (lower == upper: a fixed variable), read by the
// family (its read_box: the ranges' rules, then its own on the box, e.g. where r_m may reach).
void parse_variables(detail::ObjectReader& r, const Scenario& sc, DesignBounds& bounds) {
  const families::Family& family = families::get(bounds.family);
  const auto* vars = r.get("variables");
  if (!vars) {
    const auto& vs = family.variables();
    std::string names;
    for (std::size_t k = 0; k < vs.size(); ++k) names += (k == 0 ? "" : k + 1 == vs.size() ? " and " : ", ") + vs[k].name;
    throw InputError("/variables", "missing", "the bounds of " + names + " are required (family " + family.name() + ")");
  }
  bounds.ranges.clear();
  for (const families::Range& x : family.read_box(*vars, sc)) bounds.ranges.push_back({x.lower, x.upper});
}

// "pso" and "polish": the swarm's and the polish's settings, by the rules of search_rules.hpp.
void parse_swarm_and_polish(detail::ObjectReader& r, OptimizeOptions& o) {
  using detail::ObjectReader;
  if (const auto* pso = r.get("pso")) {
    ObjectReader pr(*pso, "/pso");
    PsoOptions& po = o.pso;
    pr.integer("swarm_size", po.swarm_size, kSwarmSizeRule.lower, kSwarmSizeRule.upper);
    pr.integer("iterations", po.iterations, kIterationsRule.lower, kIterationsRule.upper);
    auto nonneg = [](double x) { return x >= 0.0; };
    pr.number("cognitive", po.cognitive, nonneg, "must be >= 0");
    pr.number("social", po.social, nonneg, "must be >= 0");
    auto unit = [](double x) { return x >= 0.0 && x <= 1.0; };
    pr.number("inertia_start", po.inertia_start, unit, "must be in [0, 1]");
    pr.number("inertia_end", po.inertia_end, unit, "must be in [0, 1]");
    pr.number("velocity_clamp_fraction", po.velocity_clamp_fraction, [](double x) { return x > 0.0 && x <= 1.0; },
              "must be in (0, 1]");
    pr.integer("stall_iterations", po.stall_iterations, kStallIterationsRule.lower, kStallIterationsRule.upper);
    pr.integer("restarts", o.restarts, kRestartsRule.lower, kRestartsRule.upper);
    // The search's algorithm and a second opinion, by their registered names (algorithm.hpp).
    const std::vector<std::string> algorithms = algorithm_names();
    if (const int a = pr.choice("algorithm", algorithms); a >= 0) o.algorithm = algorithms[static_cast<std::size_t>(a)];
    if (const int a = pr.choice("cross_check", algorithms); a >= 0) o.cross_check = algorithms[static_cast<std::size_t>(a)];
    int seed = static_cast<int>(po.seed);
    pr.integer("seed", seed, 0, 2147483647);
    po.seed = static_cast<std::uint64_t>(seed);
    pr.finish();
  }
  if (const auto* pol = r.get("polish")) {
    ObjectReader pr(*pol, "/polish");
    const int a = pr.choice("algorithm", polish_algorithm_names());
    if (a >= 0) o.polish.algorithm = static_cast<PolishAlgorithm>(a);
    pr.integer("max_evaluations", o.polish.max_evaluations, kPolishEvaluationsRule.lower, kPolishEvaluationsRule.upper);
    pr.number("initial_step_fraction", o.polish.initial_step_fraction, [](double x) { return x > 0.0 && x <= 0.5; },
              "must be in (0, 0.5]");
    pr.number("xtol_rel", o.polish.xtol_rel, [](double x) { return x > 0.0; }, "must be > 0");
    pr.finish();
  }
}

}  // namespace

OptimizeProblem parse_bounds(const nlohmann::json& j) {
  using detail::ObjectReader;
  OptimizeProblem p;
  ObjectReader r(j, "");
  r.text("description", p.description);
  r.get("scenario");
  r.get("family");
  p.scenario = bounds_scenario(j);
  const AbsorberFamily family = p.scenario.absorber.design.family;
  DesignBounds& bounds = p.options.bounds;
  bounds.family = family;
  parse_variables(r, p.scenario, bounds);
  parse_swarm_and_polish(r, p.options);
  r.boolean("early_stopping", p.options.early_stopping);
  if (const int k = r.choice("objective", objective_kind_names()); k >= 0) p.options.objective = static_cast<ObjectiveKind>(k);
  if (const auto* c = r.get("constraints")) {
    ObjectReader cr(*c, "/constraints");
    DesignConstraints& dc = p.options.constraints;
    auto limit = [&](const char* key, std::optional<double>& out) {
      if (!cr.has(key)) return;
      double v = 0.0;
      cr.number(key, v, [](double x) { return x > 0.0 && std::isfinite(x); }, "must be > 0");
      out = v;
    };
    // The absorber's largest coordinate, under the family's own name: the rod's swing
    // (max_abs_beta_rad [rad]), a point absorber's travel (max_abs_stroke_m [m]). One limit in
    // DesignConstraints (the metric is one: Metrics::max_abs_beta_rad holds either); the other
    // family's name is refused so that no angle is read as metres or the reverse.
    const std::string own = families::get(family).coordinate_objective();
    for (const char* key : {"max_abs_beta_rad", "max_abs_stroke_m"})
      if (key != own && cr.has(key))
        throw InputError("/constraints/" + std::string(key), cr.get(key)->dump(),
                         "not a " + to_string(family) + " limit: its largest coordinate is limited by /constraints/" + own);
    limit(own.c_str(), dc.max_abs_beta_rad);
    limit("max_spring_torque_N_m", dc.max_spring_torque_N_m);
    limit("max_added_mass_kg", dc.max_added_mass_kg);
    cr.boolean("rod_fits_on_link", dc.rod_fits_on_link);
    if (cr.has("min_activation_margin"))
      throw InputError("/constraints/min_activation_margin", cr.get("min_activation_margin")->dump(),
                       "not built yet: the activation estimate is computed after the search, not for each candidate");
    cr.finish();
  }
  if (const auto* c = r.get("checks")) {
    // The hardware checks of the optimum (hardware_checks.hpp): more modes, link damping.
    ObjectReader cr(*c, "/checks");
    cr.integer("modal_extra_modes", p.options.modal_check_extra_modes, 0, kMaxModesAccepted - 1);
    cr.boolean("damping_table", p.options.damping_table);
    cr.finish();
  }
  parse_objectives(r, p.options);
  parse_uncertainty(r, p.scenario, p.options);
  r.finish();
  return p;
}

Scenario bounds_scenario(const nlohmann::json& b) {
  nlohmann::json sc = b.contains("scenario") ? b.at("scenario") : nlohmann::json::object();
  // The top-level "family" names the absorber family of the search (as "/scenario/absorber/family" would).
  if (b.is_object() && b.contains("family") && sc.is_object()) {
    const nlohmann::json& f = b.at("family");
    if (sc.contains("absorber") && sc.at("absorber").is_object() && sc.at("absorber").contains("family") &&
        sc.at("absorber").at("family") != f)
      throw InputError("/family", f.dump(), "differs from /scenario/absorber/family = " + sc.at("absorber").at("family").dump());
    if (!sc.contains("absorber")) sc["absorber"] = nlohmann::json::object();
    if (sc.at("absorber").is_object()) sc["absorber"]["family"] = f;
  }
  // Every family's default model is the exact one (the main job's).
  if (sc.is_object() && !sc.contains("model")) sc["model"] = "exact";
  try {
    return parse_scenario(sc, "/scenario");
  } catch (const InputError& e) {
    // A bad top-level family is reported at its own pointer.
    if (b.is_object() && b.contains("family") && e.where() == "/scenario/absorber/family")
      throw InputError("/family", b.at("family").dump(), e.rule());
    throw;
  }
}

nlohmann::json variables_json(const DesignBounds& bounds) {
  const auto& names = variable_names(bounds.family);
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < names.size() && k < bounds.ranges.size(); ++k)
    j[names[k]] = {{"lower", bounds.ranges[k].lower}, {"upper", bounds.ranges[k].upper}};
  return j;
}

OptimizeProblem read_bounds_file(const std::string& path) { return parse_bounds(read_json_file(path)); }

}  // namespace absorber
