// optimum.md: the search's answer in words and tables, section by section (each a helper below).
#include "absorber/dynamics/impact.hpp"
#include "convergence_report.hpp"
#include "model/families/family.hpp"
#include "report/hardware_report.hpp"
#include "report/opt_report.hpp"
#include "report/opt_report_detail.hpp"

#include <algorithm>
#include <ostream>
#include <sstream>

#include "absorber/report/summary.hpp"

namespace absorber {

namespace {

using opt_report_detail::opt_num;

// The title, the model and the scenario, and what stopped or pre-empted the search.
void preamble_markdown(std::ostream& os, const Model& model, const OptimizeSummary& s) {
  os << "# Absorber optimum\n\n";
  os << "Model `" << model.scenario().model << "` ("
     << (model.scenario().model == "exact" ? "exact kinematics, no small-angle truncation" : "eqs 25-26 as printed") << "). "
     << scenario_statement(model) << ".\n\n";
  if (s.interrupted) os << "**The run was interrupted**: this is the best design found so far.\n\n";
  if (s.nothing_to_attenuate)
    os << "**Nothing to attenuate**: the uncontrolled endpoint peak (" << opt_num(model.uncontrolled().peak_endpoint_deflection_m)
       << " m) is already below the threshold (" << opt_num(model.threshold_m()) << " m), so every design has t_a = 0 and no "
       << "search was run. The absorber " << (s.absorber_engages(model.scenario().absorber.beta0_rad) ? "does" : "does not")
       << " engage at this amplitude (max |beta| " << opt_num(s.optimum.metrics.max_abs_beta_rad) << " rad from beta0 = "
       << opt_num(model.scenario().absorber.beta0_rad) << " rad).\n\n";
}

// The designs' table: the optimum, the PSO's best, the paper's optimum, the scenario's design, the
// family's classical tunings and the other model's runs; the rod's variables in columns of their own.
void designs_markdown(std::ostream& os, const OptimizeSummary& s) {
  const families::Family& family = families::get(s.options.bounds.family);
  const bool columns = family.own_columns();
  const auto row = [&](const char* name, const DesignEvaluation& e, const char* paper) {
    const families::Family& f = families::of(e.design);
    const std::vector<double> x = f.to_vector(e.design);
    if (columns) {
      os << "| " << name << " | ";
      for (double v : x) os << opt_num(v) << " | ";
    } else {  // mixed families in one table (the paper's rod beside a point absorber): name = value
      os << "| " << name << " | " << f.name() << ":";
      for (std::size_t k = 0; k < x.size(); ++k) os << (k ? ", " : " ") << f.variables()[k].name << " = " << opt_num(x[k]);
      os << " | ";
    }
    if (e.status == EvaluationStatus::Failed || e.status == EvaluationStatus::Rejected) {
      os << to_string(e.status) << ": " << e.reason << " | | | |\n";
      return;
    }
    os << opt_num(e.metrics.attenuation.time_s) << (e.metrics.attenuation.censored ? " (censored)" : "") << " | "
       << opt_num(e.metrics.residual_deflection_m) << " | " << opt_num(e.metrics.max_abs_beta_rad) << " | " << paper << " |\n";
  };
  if (columns) {
    os << "| design |";
    for (const families::Variable& v : family.variables()) os << " " << v.short_name() << " [" << v.unit << "] |";
    os << " t_a [s] | residual [m] | " << family.coordinate_label() << " | paper |\n";
    os << "|---|";
    for (std::size_t k = 0; k < family.variables().size(); ++k) os << "---|";
    os << "---|---|---|---|\n";
  } else {
    os << "| design | variables | t_a [s] | residual [m] | max abs(beta) [rad] or stroke [m] | paper |\n";
    os << "|---|---|---|---|---|---|\n";
  }
  row("optimum (this run)", s.optimum, "");
  row("PSO best before polish", s.pso_best, "");
  row("paper's optimum, same model", s.paper_optimum, "t_a 2.3 s, residual 0.005 m");
  row("scenario's design", s.scenario_design, "");
  for (const auto& [tname, e] : s.classical_tunings) {
    const std::string label = tname == "warburton"    ? "Warburton's tuning (impulse), same m and r"
                              : tname == "den-hartog" ? "Den Hartog's tuning (harmonic), same m and r"
                                                      : tname + " tuning, same m and r";
    row(label.c_str(), e, "");
  }
  if (!s.other_model.empty()) {
    const std::string a = "optimum, in model `" + s.other_model + "`", b = "paper's optimum, in model `" + s.other_model + "`";
    row(a.c_str(), s.optimum_other_model, "");
    row(b.c_str(), s.paper_optimum_other_model, "");
  }
}

// The optimum's activation estimate, the bare arm, the build sheet, the hardware checks, the
// convergence verdict and cross-check, and the rod's t_a against beta0.
void checks_markdown(std::ostream& os, const Model& model, const OptimizeSummary& s) {
  const families::Family& family = families::get(s.options.bounds.family);
  if (s.optimum.activation) {
    const ActivationEstimate& a = *s.optimum.activation;
    if (!a.failure.empty()) {
      os << "\nActivation estimate: the slow flow failed (" << a.failure << ").\n";
    } else {
      os << "\nActivation (slow flow of eqs 25-26 about a2 = 0): the optimum engages above a link amplitude of "
         << opt_num(a.threshold_m) << " m; the impact gives " << opt_num(a.link_amplitude_m) << " m, so it "
         << (a.engages ? "engages" : "does NOT engage");
      if (a.first_exchange_time_s) os << ", first exchange predicted " << opt_num(*a.first_exchange_time_s) << " s after the impact";
      os << ".\n";
    }
  }
  os << "\nBare arm (no absorber, same scenario): peak " << opt_num(model.uncontrolled().peak_endpoint_deflection_m) << " m, t_a "
     << opt_num(model.uncontrolled().attenuation_time_s) << " s" << (model.uncontrolled().censored ? " (censored)" : "")
     << ". Threshold " << opt_num(model.threshold_m()) << " m, beta0 " << opt_num(model.scenario().absorber.beta0_rad) << " rad.\n\n";
  if (s.optimum.status == EvaluationStatus::Exact)
    os << build_sheet_markdown(build_sheet_json(model, s.optimum.design, s.optimum.metrics, s.optimum.k22_N_m_per_rad,
                                                s.options.constraints.max_spring_torque_N_m));
  if (s.benefit) os << hardware_markdown(*s.benefit, s.modal_convergence ? &*s.modal_convergence : nullptr, s.damping_sensitivity);
  os << convergence_markdown(s) << cross_check_markdown(s) << "\n";
  if (!s.beta0_sensitivity.empty() && family.kernel() == families::Kernel::Rod) {
    os << "The optimum's t_a against the initial absorber angle (beta = 0 never moves; docs/model.md):";
    for (const auto& [b0, e] : s.beta0_sensitivity) {
      os << " beta0 = " << opt_num(b0) << " rad: ";
      if (e.status == EvaluationStatus::Failed || e.status == EvaluationStatus::Rejected)
        os << to_string(e.status) << ";";
      else
        os << opt_num(e.metrics.attenuation.time_s) << " s" << (e.metrics.attenuation.censored ? " (censored)" : "") << ";";
    }
    os << "\n\n";
  }
}

// The multi-objective search's paragraph: its archive, hypervolume, knee and polished ends.
void multi_search_markdown(std::ostream& os, const OptimizeSummary& s) {
  const MultiObjectiveSummary& m = *s.multi;
  os << "Multi-objective search (MOPSO, swarm " << s.options.pso.swarm_size << ", " << s.pso.iterations_done << " of "
     << s.options.pso.iterations << " iterations, stop: " << s.pso.stop_reason << ", seed " << s.options.pso.seed
     << ") over";
  for (std::size_t k = 0; k < m.objectives.size(); ++k) os << (k ? ", " : " ") << m.objectives[k];
  os << ": " << m.archive.size() << " non-dominated designs in the archive ("
     << std::count(m.feasible.begin(), m.feasible.end(), true) << " feasible), hypervolume " << opt_num(m.hypervolume)
     << " against the reference point (";
  for (std::size_t k = 0; k < m.objectives.size(); ++k) os << (k ? ", " : "") << opt_num(m.reference[k]);
  os << "). The optimum above is the front's knee (smallest sum of the objectives normalised to the front's span)";
  if (m.knee) {
    os << ":";
    for (std::size_t k = 0; k < m.objectives.size(); ++k) os << (k ? "," : "") << " " << m.objectives[k] << " = " << opt_num(m.values[*m.knee][k]);
  } else {
    os << "; no archive member is feasible, so it is the least violating one";
  }
  if (m.polished_ends.empty()) os << "; no polish (the archive is the result)";
  for (std::size_t k = 0; k < m.polished_ends.size(); ++k) {
    const FrontEndPolish& p = m.polished_ends[k];
    os << (k ? "; " : ". The front's ends were polished (") << p.objective << " from " << opt_num(p.start) << " to " << opt_num(p.end) << " in "
       << p.evaluations << " evaluations, " << p.result << (k + 1 == m.polished_ends.size() ? "; " : "");
  }
  if (!m.polished_ends.empty())
    os << "each with " << to_string(s.options.polish.algorithm)
       << " on that objective alone, the others held no worse; every polish evaluation was offered to the archive)";
  os << ". The whole front with exact values is in pareto.csv and pareto.json. "
     << s.simulations << " simulations (" << s.stopped_early << " stopped early, " << s.failed << " failed, " << s.rejected
     << " rejected) in " << opt_num(s.wall_time_s) << " s on " << s.options.threads << " thread(s).\n\n";
}

// The search's paragraph (PSO, polish, counts), or the multi-objective one's.
void search_markdown(std::ostream& os, const OptimizeSummary& s) {
  if (s.multi) {
    multi_search_markdown(os, s);
    return;
  }
  os << "Search: PSO swarm " << s.options.pso.swarm_size << ", " << s.pso.iterations_done << " of "
     << s.options.pso.iterations << " iterations (stop: " << s.pso.stop_reason << "), seed " << s.options.pso.seed
     << "; polish " << to_string(s.options.polish.algorithm) << " (" << s.polish_result << ", " << s.polish_evaluations
     << " evaluations) gained " << opt_num(s.polish_gain_s) << " s. " << s.simulations << " simulations (" << s.stopped_early
     << " stopped early, " << s.failed << " failed, " << s.rejected << " rejected) in " << opt_num(s.wall_time_s) << " s on "
     << s.options.threads << " thread(s).\n\n";
}

// The optimum's variables on a bound, each with its step inward.
void active_bounds_markdown(std::ostream& os, const OptimizeSummary& s) {
  if (!s.active_bounds.empty()) {
    os << "Active bounds: ";
    for (std::size_t i = 0; i < s.active_bounds.size(); ++i) {
      const ActiveBound& a = s.active_bounds[i];
      os << (i ? "; " : "") << a.variable << " at its " << (a.upper ? "upper" : "lower") << " bound " << opt_num(a.bound);
      if (a.inward.status == EvaluationStatus::Exact)
        os << " (one step of " << opt_num(a.step) << " inward changes t_a by " << opt_num(a.attenuation_time_change_s) << " s)";
      else
        os << " (the step inward " << to_string(a.inward.status) << ": " << a.inward.reason << ")";
    }
    int held = 0;
    for (const ActiveBound& a : s.active_bounds) held += a.objective_change > 0.0 ? 1 : 0;
    os << ". " << held << " of " << s.active_bounds.size()
       << " would improve beyond the box (moving inward makes the objective worse): for those the box, not the physics, "
          "fixes the optimum; widen it to learn where the physics would put them.\n\n";
  }
}

// The robust design's table: both optima's statistics on the search's and the validation sample.
void robust_table_markdown(std::ostream& os, const OptimizeSummary& s, const std::string& stat) {
  const OptimizeSummary::Robust& rb = *s.robust;
  os << "Robust design: the search minimised the " << stat << " of the objective over " << rb.scenarios.size()
     << " scenarios (scenarios.csv; the same for every design"
     << (s.options.uncertainty.exclude_absorber_footprint ? ", each impact position drawn on the range minus the design's own joint footprint by the same u" : "")
     << "). The table compares the robust optimum with the nominal "
        "search's optimum (same settings, the nominal scenario only)";
  os << (rb.validation.empty() ? ".\n\n" : ", on the search's scenarios and on a fresh validation sample of " +
                                                std::to_string(rb.validation.size()) + " (validation.csv, not used in the search).\n\n");
  os << "| design | sample | " << stat << " [s] | median [s] | mean [s] | worst [s] | spread [s] | censored | not modelled |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  auto line = [&](const char* name, const char* sample, const DesignEvaluation& e) {
    if (!e.robust) return;
    const RobustStats& r = *e.robust;
    const auto modelled = static_cast<double>(r.values.size()) - r.failed();
    os << "| " << name << " | " << sample << " | " << opt_num(r.statistic) << " | " << opt_num(r.median) << " | " << opt_num(r.mean) << " | " << opt_num(r.worst) << " | "
       << opt_num(r.spread) << " | " << r.censored << " (" << opt_num(modelled > 0 ? 100.0 * r.censored / modelled : 0.0) << " %) | " << r.failed() << " |\n";
  };
  line("robust optimum", "search", s.optimum);
  line("nominal optimum", "search", rb.nominal_optimum_on_sample);
  if (!rb.validation.empty()) {
    line("robust optimum", "validation", rb.robust_on_validation);
    line("nominal optimum", "validation", rb.nominal_on_validation);
  }
}

// The robust optimum against the nominal one out of sample.
void robust_validation_markdown(std::ostream& os, const OptimizeSummary& s, const opt_report_detail::RobustCounts& counts,
                                const std::string& stat) {
  const OptimizeSummary::Robust& rb = *s.robust;
  if (!rb.validation.empty() && rb.robust_on_validation.robust && rb.nominal_on_validation.robust && s.optimum.robust) {
    const ValidationComparison& c = counts.validation;
    const double rv = rb.robust_on_validation.robust->statistic, nv = rb.nominal_on_validation.robust->statistic;
    os << "\nOut of sample: on the validation sample the robust optimum's " << stat << " is " << opt_num(rv) << " s against the nominal optimum's "
       << opt_num(nv) << " s, so "
       << (c.robust_statistic_no_worse ? "the robust optimum is the better of the two there"
                                       : "the robust optimum is WORSE there: its advantage on the search's scenarios does not hold on fresh impacts")
       << ".";
    const RobustStats &ra = *rb.robust_on_validation.robust, &na = *rb.nominal_on_validation.robust;
    if (ra.failed() > 0 || na.failed() > 0)  // the two statistics are then over different impacts: said, not hidden
      os << " The robust optimum's " << stat << " is over the " << ra.values.size() - static_cast<std::size_t>(ra.failed())
         << " validation impacts it could be modelled in, the nominal optimum's over " << na.values.size() - static_cast<std::size_t>(na.failed()) << ".";
    os << " Of the " << c.both_modelled << " validation impacts both modelled, the robust optimum is faster in " << c.robust_faster
       << " and the nominal optimum in " << c.nominal_faster << ". The robust optimum's " << stat << " on its search sample is "
       << opt_num(s.optimum.robust->statistic) << " s and " << opt_num(rv) << " s on the validation sample";
    if (rv > 0.0) os << " (ratio " << opt_num(s.optimum.robust->statistic / rv) << ")";
    os << ".\n";
  }
}

// samples "auto": K by round until the validation agreed.
void robust_rounds_markdown(std::ostream& os, const OptimizeSummary& s, const std::string& stat) {
  const OptimizeSummary::Robust& rb = *s.robust;
  if (!rb.rounds.empty()) {
    os << "\nSample size by validation (samples \"auto\"): the search ran with K doubling until the optimum's " << stat
       << " on the validation sample and on its search sample agreed within " << opt_num(100.0 * s.options.uncertainty.auto_tolerance)
       << " % of the former.\n\n| K | optimum | in sample [s] | validation [s] | agree | simulations |\n|---|---|---|---|---|---|\n";
    for (const SampleRound& r : rb.rounds) {
      os << "| " << r.samples << " | ";
      for (std::size_t i = 0; i < r.optimum_x.size(); ++i) os << (i ? ", " : "") << opt_num(r.optimum_x[i]);
      os << " | " << opt_num(r.in_sample_s) << " | " << opt_num(r.validation_s) << " | " << (r.agree ? "yes" : "no") << " | " << r.simulations << " |\n";
    }
    os << "\nStopped: " << rb.rounds_stop << ".\n";
  }
}

// The robust design's section: the table, the out-of-sample comparison, the rounds, the housing impacts.
void robust_markdown(std::ostream& os, const Model& model, const OptimizeSummary& s) {
  const OptimizeSummary::Robust& rb = *s.robust;
  std::string stat = to_string(s.options.robust.statistic);
  if (s.options.robust.statistic == RobustStatistic::Cvar) {  // appended, not " " + opt_num(): GCC 12 warns (-Wrestrict) on the sum
    stat += ' ';
    stat += opt_num(s.options.robust.alpha);
  }
  robust_table_markdown(os, s, stat);
  const opt_report_detail::RobustCounts counts = opt_report_detail::robust_counts(model, s);
  robust_validation_markdown(os, s, counts, stat);
  robust_rounds_markdown(os, s, stat);
  os << "\nThe nominal optimum in the nominal scenario: t_a " << opt_num(rb.nominal_optimum.metrics.attenuation.time_s)
     << " s. An impact within the rod's joint footprint (|x_P - r| < b2 / 2) is simulated: the object strikes the joint housing, "
        "fixed to the beam, and the impulse enters the beam at that point with the rod moving with its joint (impacts on "
        "the robust optimum's housing: "
     << counts.robust_search_housing << " of the search's " << rb.scenarios.size();
  if (!rb.validation.empty())
    os << ", " << counts.robust_validation_housing << " of the validation's " << rb.validation.size()
       << "; on the nominal optimum's: " << counts.nominal_validation_housing << " of the validation's";
  os << "). A run that cannot be modelled (a failed integration, or a rejection in that scenario) is outside every statistic "
        "and counted under not modelled; for the search's ranking such a design stands below every design modelled in all "
        "its scenarios. The optimum's metrics above are those of its worst scenario.\n\n";
}

// The landscape through the optimum, the objective's formula and the Pareto fronts.
void landscape_markdown(std::ostream& os, const OptimizeSummary& s) {
  if (s.local_robustness) os << "Local robustness: " << local_robustness_sentence(*s.local_robustness, s.options.bounds.family) << "\n\n";
  for (const Scan1D& sc : s.scans) {
    if (!sc.fine) continue;
    const auto jump = nearest_jump(sc);
    os << "Scan of " << sc.name << " over [" << opt_num(sc.x.front()) << ", " << opt_num(sc.x.back()) << "]: "
       << (jump ? "the nearest jump of t_a (" + opt_num(jump->size_s) + " s) is " + opt_num(jump->distance) + " from the optimum, at " + opt_num(jump->at)
                : std::string("no jump of t_a"))
       << ".\n";
  }
  if (!s.scans.empty()) os << "\n";
  os << "Objective: " << opt_report_detail::objective_formula(s.options.objective) << ". The optimum's three measures: t_a "
     << opt_num(s.optimum.metrics.attenuation.time_s) << " s, envelope t_a " << opt_num(s.optimum.metrics.envelope_attenuation.time_s)
     << " s, decay integral " << opt_num(s.optimum.metrics.decay_integral_m2_s) << " m^2 s.\n\n";
  if (!s.multi) os << "Pareto fronts (exact values): " << s.pareto_mass.size() << " designs for (t_a, m3), " << s.pareto_residual.size()
     << " for (t_a, residual); see pareto.csv, the knee is marked.\n";
}

}  // namespace

std::string optimum_markdown(const Model& model, const OptimizeSummary& s) {
  std::ostringstream os;
  preamble_markdown(os, model, s);
  designs_markdown(os, s);
  checks_markdown(os, model, s);
  search_markdown(os, s);
  active_bounds_markdown(os, s);
  if (s.robust) robust_markdown(os, model, s);
  landscape_markdown(os, s);
  return os.str();
}

}  // namespace absorber
