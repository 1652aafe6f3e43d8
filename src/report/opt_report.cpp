#include "convergence_report.hpp"
#include "absorber/dynamics/impact.hpp"
#include "report/opt_report.hpp"
#include "report/opt_report_detail.hpp"
#include "report/hardware_report.hpp"
#include "model/families/family.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "core/atomic_file.hpp"
#include "absorber/report/summary.hpp"

namespace absorber {

using nlohmann::json;

namespace opt_report_detail {

std::string objective_formula(ObjectiveKind k) {
  switch (k) {
    case ObjectiveKind::EnvelopeAttenuationTime:
      return "envelope_attenuation_time_s: the last time the link mode's energy envelope hypot(delta, delta'/omega_phi) "
             "is at or above the threshold when it falls below it for good; T (1 + residual / threshold) when censored "
             "(T = horizon - impact time); 100 T for a failed or rejected design";
    case ObjectiveKind::DecayIntegral:
      return "decay_integral_s: the integral of the envelope's square after the impact over threshold^2 (seconds at the "
             "threshold's amplitude); 100 T max(1, (uncontrolled peak / threshold)^2) for a failed or rejected design";
    case ObjectiveKind::RatioToBareArm:
      return "ratio_to_bare_arm: the attenuation_time_s objective over the bare arm's in the same scenario (below 1 the "
             "absorber helps); 100 T / (the bare arm's) for a failed or rejected design";
    default:
      return "attenuation_time_s: t_a when the response falls below the threshold for good; T (1 + residual / threshold) "
             "when censored (T = horizon - impact time); 100 T for a failed or rejected design";
  }
}


std::string opt_num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

}  // namespace opt_report_detail

using opt_report_detail::opt_num;
using opt_report_detail::objective_formula;
using opt_report_detail::robust_counts;
using opt_report_detail::RobustCounts;

json design_json(const AbsorberDesign& d) { return families::of(d).design_json(d); }

json local_robustness_json(const LocalRobustness& r, AbsorberFamily family) {
  json steps = json::array();
  const int n = static_cast<int>(variable_names(family).size());
  for (int k = 0; k < n; ++k) steps.push_back(local_step_text(family, k));
  return {{"neighbourhood", steps},
          {"points", "the " + std::to_string(2 * n) + " one-at-a-time +-steps and the " + std::to_string(1L << n) +
                         " corners of the box of steps, exact runs"},
          {"neighbours", static_cast<long>(r.neighbours.size())},
          {"center_attenuation_time_s", r.center_attenuation_time_s},
          {"worst_attenuation_time_s", r.worst_attenuation_time_s},
          {"mean_attenuation_time_s", r.mean_attenuation_time_s},
          {"worst_objective", r.worst_objective},
          {"mean_objective", r.mean_objective},
          {"failed", r.failed},
          {"on_cliff", r.on_cliff},
          {"cliff_rule", "the worst neighbour's t_a exceeds the design's by more than 2 %, or a neighbour fails"}};
}

std::string local_robustness_sentence(const LocalRobustness& r, AbsorberFamily family) {
  std::ostringstream os;
  os.precision(4);
  os << "Within ";
  const int n = static_cast<int>(variable_names(family).size());
  for (int k = 0; k < n; ++k) os << (k ? ", " : "") << local_step_text(family, k);
  os << " (" << r.neighbours.size() << " neighbours) t_a is at worst " << r.worst_attenuation_time_s << " s and on average " << r.mean_attenuation_time_s
     << " s against the design's " << r.center_attenuation_time_s << " s";
  if (r.failed) os << "; " << r.failed << " neighbour(s) failed or were rejected";
  if (r.on_cliff)
    os << ": the design sits on a cliff (a small manufacturing error costs " << (r.worst_attenuation_time_s - r.center_attenuation_time_s)
       << " s); the envelope or integral objective, or a robust statistic, chooses a design that does not.";
  else
    os << ": no cliff within the tolerances.";
  return os.str();
}

json scans_json(const std::vector<Scan1D>& scans) {
  json a = json::array();
  for (const Scan1D& sc : scans) {
    if (!sc.fine) continue;
    json j = {{"variable", sc.name}, {"center", sc.center}, {"window", {sc.x.front(), sc.x.back()}}, {"points", sc.x.size()}};
    if (const auto jump = nearest_jump(sc))
      j["nearest_jump"] = {{"at", jump->at}, {"distance", jump->distance}, {"t_a_change_s", jump->size_s}};
    else
      j["nearest_jump"] = nullptr;
    a.push_back(j);
  }
  return a;
}

void write_scans_csv(const std::string& path, const std::vector<Scan1D>& scans, const Model& model) {
  const double thr = model.threshold_m();
  write_file_atomically(path, [&](std::ostream& o) {
    o << "variable,scan,x,status,attenuation_time_s,censored,envelope_attenuation_time_s,decay_integral_s,objective\n";
    for (const Scan1D& sc : scans)
      for (std::size_t i = 0; i < sc.x.size(); ++i) {
        const DesignEvaluation& e = sc.points[i];
        o << sc.name << "," << (sc.fine ? "fine" : "coarse") << "," << opt_num(sc.x[i]) << "," << to_string(e.status) << ",";
        if (e.status == EvaluationStatus::Exact)
          o << opt_num(e.metrics.attenuation.time_s) << "," << (e.metrics.attenuation.censored ? 1 : 0) << ","
            << opt_num(e.metrics.envelope_attenuation.time_s) << "," << opt_num(e.metrics.decay_integral_m2_s / (thr * thr)) << ","
            << opt_num(e.objective) << "\n";
        else
          o << ",,,,\n";
      }
  });
}

json evaluation_json(const DesignEvaluation& e) {
  json j = {{"design", design_json(e.design)}, {"status", to_string(e.status)}, {"objective_s", e.objective}};
  if (e.status == EvaluationStatus::Rejected || e.status == EvaluationStatus::Failed) {
    j["reason"] = e.reason;
    return j;
  }
  const Metrics& m = e.metrics;
  j["attenuation_time_s"] = m.attenuation.time_s;
  j["censored"] = m.attenuation.censored;
  j["residual_deflection_m"] = m.residual_deflection_m;
  j["residual_exact"] = e.residual_exact;
  j["peak_endpoint_deflection_m"] = m.peak_endpoint_deflection_m;
  j[families::of(e.design).coordinate_objective()] = m.max_abs_beta_rad;
  j["reduction_times_s"] = metrics_json(m)["reduction_times_s"];
  j["envelope_attenuation_time_s"] = m.envelope_attenuation.time_s;
  j["envelope_censored"] = m.envelope_attenuation.censored;
  j["decay_integral_m2_s"] = m.decay_integral_m2_s;
  return j;
}

// The multi-objective search: objectives, reference point, hypervolume, knee, and
// (pareto.json) the archive with exact values.
json multi_objective_json(const OptimizeSummary& s, bool with_archive) {
  const MultiObjectiveSummary& m = *s.multi;
  json j;
  j["objectives"] = m.objectives;
  j["algorithm"] =
      "MOPSO (Coello Coello et al. 2004) with leaders by hypervolume contribution (crowding distance, Raquel and Naval 2005, while no "
      "member is inside the reference box), Deb's constrained domination" +
      std::string(m.polished_ends.empty() ? "" : "; the front's ends polished with NLopt");
  j["archive_capacity"] = s.options.multi.archive_size;
  j["mutation_fraction"] = s.options.multi.mutation_fraction;
  j["settled_stop"] = m.early_stopping;
  j["reference_point"] = json::object();
  for (std::size_t k = 0; k < m.objectives.size(); ++k) j["reference_point"][m.objectives[k]] = m.reference[k];
  j["hypervolume"] = m.hypervolume;
  j["polished_ends"] = json::array();
  for (const FrontEndPolish& p : m.polished_ends)
    j["polished_ends"].push_back({{"objective", p.objective}, {"start", p.start}, {"end", p.end}, {"evaluations", p.evaluations}, {"result", p.result}});
  j["archive_size"] = m.archive.size();
  j["feasible_in_archive"] = std::count(m.feasible.begin(), m.feasible.end(), true);
  auto member = [&](std::size_t a) {
    const DesignEvaluation& e = s.evaluations[m.archive[a]];
    json r = evaluation_json(e);
    r["evaluation"] = m.archive[a];
    r["objectives"] = json::object();
    for (std::size_t k = 0; k < m.objectives.size(); ++k) r["objectives"][m.objectives[k]] = m.values[a][k];
    r["feasible"] = static_cast<bool>(m.feasible[a]);
    r["knee"] = m.knee && *m.knee == a;
    return r;
  };
  j["knee"] = m.knee ? member(*m.knee) : json(nullptr);
  if (with_archive) {
    j["archive"] = json::array();
    for (std::size_t a = 0; a < m.archive.size(); ++a) j["archive"].push_back(member(a));
  }
  return j;
}

json robust_stats_json(const DesignEvaluation& e) {
  if (!e.robust) return nullptr;
  const RobustStats& r = *e.robust;
  const int modelled = static_cast<int>(r.values.size()) - r.failed();
  return {{"statistic_s", r.statistic}, {"mean_s", r.mean}, {"median_s", r.median}, {"worst_s", r.worst}, {"best_s", r.best},
          {"spread_s", r.spread}, {"censored", r.censored},
          {"censored_share", modelled > 0 ? static_cast<double>(r.censored) / modelled : 0.0},
          {"failed_or_rejected", r.failed()}, {"not_modelled", r.not_modelled}, {"scenarios", r.values.size()}};
}

RobustCounts opt_report_detail::robust_counts(const Model& model, const OptimizeSummary& s) {
  const OptimizeSummary::Robust& rb = *s.robust;
  const ArmParameters& arm = model.scenario().arm;
  RobustCounts c;
  c.robust_search_housing = impacts_on_joint_housing(rb.scenarios, s.options.uncertainty, s.optimum.design, arm);
  if (rb.validation.empty()) return c;
  c.robust_validation_housing = impacts_on_joint_housing(rb.validation, s.options.uncertainty, s.optimum.design, arm);
  c.nominal_validation_housing = impacts_on_joint_housing(rb.validation, s.options.uncertainty, rb.nominal_optimum.design, arm);
  c.validation = compare_on_sample(rb.robust_on_validation, rb.nominal_on_validation);
  return c;
}

namespace {

// A range of kUncertainNames as optimum.json gives it: the mode count's as integers.
json range_json(std::size_t k, const UncertainRange& r) {
  if (k == kUncertainModes) return {{"lower", static_cast<int>(r.lower)}, {"upper", static_cast<int>(r.upper)}};
  return {{"lower", r.lower}, {"upper", r.upper}};
}

// The search's constraints and the optimum's violations, under the bounds file's names.
json constraints_json(const OptimizeSummary& s) {
  const DesignConstraints& c = s.options.constraints;
  json cj = json::object();
  const std::string coordinate = families::get(s.options.bounds.family).coordinate_objective();  // the bounds file's name
  if (c.max_abs_beta_rad) cj[coordinate] = *c.max_abs_beta_rad;
  if (c.max_spring_torque_N_m) cj["max_spring_torque_N_m"] = *c.max_spring_torque_N_m;
  if (c.max_added_mass_kg) cj["max_added_mass_kg"] = *c.max_added_mass_kg;
  cj["rod_fits_on_link"] = c.rod_fits_on_link;
  cj["rule"] = "Deb (2000): a feasible design beats an infeasible one; infeasible ones rank by total normalised violation";
  const ConstraintViolations& v = s.optimum.violations;
  cj["optimum_feasible"] = s.optimum.feasible;
  cj["optimum_violations"] = {{coordinate, v.beta}, {"max_spring_torque_N_m", v.torque}, {"max_added_mass_kg", v.mass},
                              {"rod_fits_on_link", v.fit}, {"total", v.total()}};
  cj["optimum_spring_torque_N_m"] = s.optimum.k22_N_m_per_rad * s.optimum.metrics.max_abs_beta_rad;
  return cj;
}

// The optimum's variables on a bound, each with its step inward.
json active_bounds_json(const OptimizeSummary& s) {
  json out = json::array();
  for (const ActiveBound& a : s.active_bounds) {
    json b = {{"variable", a.variable}, {"bound", a.upper ? "upper" : "lower"}, {"value", a.bound}, {"inward_step", a.step},
              {"inward", evaluation_json(a.inward)}};
    if (a.inward.status == EvaluationStatus::Exact) {
      b["attenuation_time_change_s"] = a.attenuation_time_change_s;
      b["objective_change"] = a.objective_change;
      b["objective_slope_per_unit"] = a.slope_per_unit;
    }
    out.push_back(b);
  }
  return out;
}

// A robust search's settings, its optimum's statistics beside the nominal optimum's, and the
// validation and the rounds of samples "auto".
json robust_json(const Model& model, const OptimizeSummary& s) {
  const OptimizeSummary::Robust& rb = *s.robust;
  const UncertaintyOptions& u = s.options.uncertainty;
  json rj;
  rj["statistic"] = to_string(s.options.robust.statistic);
  rj["alpha"] = s.options.robust.alpha;
  rj["samples"] = rb.scenarios.size();
  rj["sampling"] = u.scenarios.empty() ? to_string(u.sampling) : "explicit list";
  rj["seed"] = u.seed;
  rj["ranges"] = json::object();
  for (std::size_t k = 0; k < kUncertainNames.size(); ++k)
    if (u.ranges[k]) rj["ranges"][kUncertainNames[k]] = range_json(k, *u.ranges[k]);
  if (u.exclude_absorber_footprint) rj["ranges"]["impact_position_m"]["exclude_absorber_footprint"] = true;
  rj["optimum"] = robust_stats_json(s.optimum);
  rj["nominal_optimum"] = evaluation_json(rb.nominal_optimum);
  rj["nominal_optimum"]["on_search_scenarios"] = robust_stats_json(rb.nominal_optimum_on_sample);
  const RobustCounts counts = robust_counts(model, s);
  rj["optimum_impacts_on_joint_housing"] = counts.robust_search_housing;
  if (!rb.validation.empty()) {
    const ValidationComparison& c = counts.validation;
    rj["validation"] = {{"samples", rb.validation.size()},
                        {"seed", u.validation_seed},
                        {"robust_optimum", robust_stats_json(rb.robust_on_validation)},
                        {"nominal_optimum", robust_stats_json(rb.nominal_on_validation)},
                        {"robust_optimum_impacts_on_joint_housing", counts.robust_validation_housing},
                        {"nominal_optimum_impacts_on_joint_housing", counts.nominal_validation_housing},
                        {"both_modelled", c.both_modelled},
                        {"robust_faster", c.robust_faster},
                        {"nominal_faster", c.nominal_faster},
                        {"robust_statistic_no_worse", c.robust_statistic_no_worse}};
  }
  if (!rb.rounds.empty()) {
    rj["samples_auto"] = {{"tolerance", u.auto_tolerance}, {"max_samples", u.auto_max_samples}, {"stop", rb.rounds_stop},
                          {"rounds", json::array()}};
    for (const SampleRound& r : rb.rounds)
      rj["samples_auto"]["rounds"].push_back({{"samples", r.samples}, {"optimum", r.optimum_x}, {"in_sample_s", r.in_sample_s},
                                              {"validation_s", r.validation_s}, {"agree", r.agree}, {"simulations", r.simulations},
                                              {"wall_time_s", r.wall_time_s}});
  }
  return rj;
}

// The search's settings and counters: the swarm, the polish, the seed, the threads, the runs.
void add_search_json(json& j, const OptimizeSummary& s) {
  const PsoOptions& p = s.options.pso;
  j["pso"] = {{"swarm_size", p.swarm_size},
              {"iterations", p.iterations},
              {"iterations_done", s.pso.iterations_done},
              {"cognitive", p.cognitive},
              {"social", p.social},
              {"inertia_start", p.inertia_start},
              {"inertia_end", p.inertia_end},
              {"velocity_clamp_fraction", p.velocity_clamp_fraction},
              {"stall_iterations", p.stall_iterations},
              {"best_objective_s", s.pso.best_f},
              {"stop_reason", s.pso.stop_reason}};
  j["polish"] = {{"algorithm", to_string(s.options.polish.algorithm)},
                 {"result", s.polish_result},
                 {"evaluations", s.polish_evaluations},
                 {"pso_best", evaluation_json(s.pso_best)},
                 {"gain_s", s.polish_gain_s}};
  j["seed"] = p.seed;
  j["threads"] = s.options.threads;
  j["early_stopping"] = s.options.early_stopping;
  j["evaluations"] = {{"simulations", s.simulations},
                      {"stopped_early", s.stopped_early},
                      {"failed", s.failed},
                      {"rejected", s.rejected}};
}

}  // namespace

json optimum_json(const Model& model, const OptimizeSummary& s) {
  const Scenario& sc = model.scenario();
  json j;
  j["model"] = sc.model;
  j["scenario"] = {{"calibrated", model.calibrated()},
                   {"statement", scenario_statement(model)},
                   {"impact_speed_m_s", model.impact_speed_m_s()},
                   {"impact", impact_equivalents_json(impact_equivalents(model))},
                   {"description", sc.description},
                   {"beta0_rad", sc.absorber.beta0_rad},
                   {"threshold_m", model.threshold_m()}};
  j["interrupted"] = s.interrupted;
  j["stop_reason"] = s.stop_reason;
  j["nothing_to_attenuate"] = s.nothing_to_attenuate;
  const families::Family& family = families::get(s.options.bounds.family);
  if (family.files_name_family()) {
    j["family"] = family.name();
    json names = json::array();
    for (const families::Variable& v : family.variables()) names.push_back(v.name);
    j["variables"] = names;
  }
  // Whether the rod swung out of beta0 (a point absorber has no beta0).
  j["absorber_engages"] = family.kernel() == families::Kernel::Rod ? json(s.absorber_engages(sc.absorber.beta0_rad)) : json(nullptr);
  j["optimum"] = evaluation_json(s.optimum);
  if (s.optimum.status == EvaluationStatus::Exact)
    j["optimum"]["build_sheet"] = build_sheet_json(model, s.optimum.design, s.optimum.metrics, s.optimum.k22_N_m_per_rad,
                                                   s.options.constraints.max_spring_torque_N_m);
  // Whether the optimum engages by the slow flow's estimate, beside what the run showed.
  if (s.optimum.activation) add_activation_json(j["optimum"], *s.optimum.activation);
  j["uncontrolled"] = {{"attenuation_time_s", model.uncontrolled().attenuation_time_s},
                       {"censored", model.uncontrolled().censored},
                       {"peak_endpoint_deflection_m", model.uncontrolled().peak_endpoint_deflection_m}};
  j["bare_arm"] = bare_arm_json(model);
  if (s.benefit) j["benefit"] = benefit_json(*s.benefit);
  if (s.modal_convergence) j["modal_convergence"] = modal_convergence_json(*s.modal_convergence);
  if (!s.damping_sensitivity.empty()) j["damping_sensitivity"] = damping_sensitivity_json(s.damping_sensitivity);
  if (s.convergence) j["convergence"] = convergence_json(s);
  if (s.cross_check) j["cross_check"] = cross_check_json(s);
  j["paper_optimum"] = evaluation_json(s.paper_optimum);
  j["paper_optimum"]["paper_says"] = {{"attenuation_time_s", PaperStatements::optimum_attenuation_time_s},
                                      {"residual_deflection_m", PaperStatements::optimum_residual_m}};
  j["scenario_design"] = evaluation_json(s.scenario_design);
  if (!s.classical_tunings.empty()) {
    j["classical_tunings"] = json::object();
    for (const auto& [name, e] : s.classical_tunings) j["classical_tunings"][name] = evaluation_json(e);
  }
  if (!s.other_model.empty()) {
    j["in_other_model"] = {{"model", s.other_model},
                           {"optimum", evaluation_json(s.optimum_other_model)},
                           {"paper_optimum", evaluation_json(s.paper_optimum_other_model)}};
  }
  if (s.local_robustness) j["local_robustness"] = local_robustness_json(*s.local_robustness, s.options.bounds.family);
  if (!s.scans.empty()) j["scans"] = scans_json(s.scans);
  if (s.options.constraints.any()) j["constraints"] = constraints_json(s);
  j["active_bounds"] = active_bounds_json(s);
  j["beta0_sensitivity"] = json::array();
  for (const auto& [b0, e] : s.beta0_sensitivity) {
    json row = evaluation_json(e);
    row["beta0_rad"] = b0;
    j["beta0_sensitivity"].push_back(row);
  }
  add_search_json(j, s);
  const Box b = s.options.bounds.box();
  const auto& vars = families::get(s.options.bounds.family).variables();
  for (std::size_t k = 0; k < vars.size(); ++k) j["bounds"][vars[k].name] = {{"lower", b.lower[k]}, {"upper", b.upper[k]}};
  j["objective"] = to_string(s.options.objective);
  j["objective_formula"] = objective_formula(s.options.objective);
  if (s.multi) j["multi_objective"] = multi_objective_json(s, /*with_archive=*/false);
  if (s.robust) j["robust"] = robust_json(model, s);
  j["wall_time_s"] = s.wall_time_s;
  return j;
}

}  // namespace absorber
