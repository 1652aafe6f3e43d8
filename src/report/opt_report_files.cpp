// The optimiser's files beside optimum.json and optimum.md (opt_report.cpp): the CSV files of
// every evaluation, the history, the fronts and the final swarm, pareto.json, and a robust run's
// scenarios. Split from opt_report.cpp along that seam (the files, not the summaries).
#include <algorithm>
#include <filesystem>
#include <sstream>

#include "convergence_report.hpp"
#include "absorber/report/summary.hpp"
#include "model/families/family.hpp"
#include "core/atomic_file.hpp"
#include "report/html.hpp"
#include "report/opt_report.hpp"
#include "report/opt_report_detail.hpp"

namespace absorber {

using nlohmann::json;

namespace {

// The files' numbers: %.10g, as optimum.json's writer gives them (one helper for both).
using opt_report_detail::opt_num;

json front_json(const OptimizeSummary& s, const std::vector<ParetoPoint>& f, const std::string& other) {
  json a = json::array();
  for (const auto& p : f) {
    json j = evaluation_json(s.evaluations[p.evaluation]);
    j["evaluation"] = p.evaluation;
    j[other] = p.other;
    j["knee"] = p.knee;
    a.push_back(j);
  }
  return a;
}


// scenarios.csv (the K search scenarios, with the robust optimum's and the nominal optimum's
// objective in each) and validation.csv (the fresh sample, the same two columns).
void write_robust_files(const std::filesystem::path& d, const Model& model, const OptimizeSummary& s) {
  const OptimizeSummary::Robust& rb = *s.robust;
  auto table = [&](const std::string& file, const std::vector<ScenarioSample>& samples, const DesignEvaluation* robust_opt,
                   const DesignEvaluation* nominal_opt) {
    write_file_atomically((d / file).string(), [&](std::ostream& o) {
      o << "scenario";
      for (const char* n : kUncertainNames) o << "," << n;  // the drawn values; report.cpp's figure counts these columns
      o << ",robust_optimum_objective_s,nominal_optimum_objective_s";
      // exclude_absorber_footprint: the draw's u and where each optimum's impact fell (its own allowed set).
      const UncertaintyOptions& u = s.options.uncertainty;
      const ArmParameters& arm = model.scenario().arm;
      if (u.exclude_absorber_footprint) o << ",impact_position_u,robust_optimum_impact_position_m,nominal_optimum_impact_position_m";
      o << "\n";
      for (std::size_t i = 0; i < samples.size(); ++i) {
        const ScenarioSample& x = samples[i];
        o << i << "," << opt_num(x.impact_speed_scale) << "," << opt_num(x.impact_position_m) << "," << opt_num(x.impact_time_s) << ","
          << opt_num(x.beta0_rad) << "," << opt_num(x.tip_mass_kg) << "," << opt_num(x.link_damping_ratio) << "," << x.modes << ",";
        auto value = [&](const DesignEvaluation* e) {
          if (!e || !e->robust || i >= e->robust->values.size()) return;
          const auto& nm = e->robust->not_modelled;  // a scenario not modelled has no objective: left empty
          if (std::find(nm.begin(), nm.end(), static_cast<int>(i)) == nm.end()) o << opt_num(e->robust->values[i]);
        };
        value(robust_opt);
        o << ",";
        value(nominal_opt);
        if (u.exclude_absorber_footprint) {
          o << "," << (x.impact_position_u ? opt_num(*x.impact_position_u) : std::string());
          for (const DesignEvaluation* e : {robust_opt, nominal_opt}) {
            const auto p = e ? placed_impact_position_m(x, u, e->design, arm) : std::nullopt;
            o << "," << (p ? opt_num(*p) : std::string());  // empty: the footprint covers the range
          }
        }
        o << "\n";
      }
    });
  };
  // The optimum's own robust statistics are over the search scenarios (s.optimum.robust).
  table("scenarios.csv", rb.scenarios, &s.optimum, rb.nominal_optimum_on_sample.robust ? &rb.nominal_optimum_on_sample : nullptr);
  if (!rb.validation.empty()) table("validation.csv", rb.validation, &rb.robust_on_validation, &rb.nominal_on_validation);
}

// Which phase made evaluation i: each restart's search, named by its algorithm ("pso", "de", a
// registered one), then its polish (one restart: the search's evaluations come first); a
// multi-objective search's are "mopso".
const char* evaluation_phase(const OptimizeSummary& s, long i) {
  if (s.multi) return i < s.pso.evaluations ? "mopso" : "polish";
  const char* search = s.options.algorithm.c_str();
  for (const RestartOutcome& r : s.restarts)
    if (i >= r.first_evaluation && i < r.first_evaluation + r.evaluations) return i - r.first_evaluation < r.search_evaluations ? search : "polish";
  return i < s.pso.evaluations ? search : "polish";
}

// The family's variables as CSV columns (their names) and a design's values under them.
struct VariableColumns {
  std::string header;
  std::string values(const AbsorberDesign& design) const {
    std::string out;
    for (double v : families::of(design).to_vector(design)) {
      if (!out.empty()) out += ',';
      out += opt_num(v);
    }
    return out;
  }
};

VariableColumns variable_columns(const families::Family& family) {
  VariableColumns c;
  for (const families::Variable& v : family.variables()) {
    if (!c.header.empty()) c.header += ',';
    c.header += v.name;
  }
  return c;
}

// history.csv: the best and mean per iteration, or the archive's hypervolume per iteration.
void write_history_csv(const std::filesystem::path& d, const OptimizeSummary& s) {
  write_file_atomically((d / "history.csv").string(), [&](std::ostream& o) {
    if (s.multi) {  // the multi-objective search: the archive's hypervolume per iteration
      o << "iteration,archive_size,feasible_in_archive,hypervolume,inertia_weight\n";
      for (const auto& h : s.multi->history)
        o << h.iteration << "," << h.archive_size << "," << h.feasible << "," << opt_num(h.hypervolume) << "," << opt_num(h.inertia) << "\n";
      return;
    }
    o << "iteration,best_objective_s,mean_objective_s,inertia_weight\n";
    for (const auto& h : s.pso.history) o << h.iteration << "," << opt_num(h.best) << "," << opt_num(h.mean) << "," << opt_num(h.inertia) << "\n";
  });
}

// One row of evaluations.csv after its index and phase: the variables, the status, the metrics,
// the activation estimate, the smooth measures and violations, a robust search's statistics.
void evaluation_row(std::ostream& o, const OptimizeSummary& s, const VariableColumns& columns, std::size_t i) {
  const auto& e = s.evaluations[i];
  o << i << "," << evaluation_phase(s, static_cast<long>(i)) << "," << columns.values(e.design) << ","
    << to_string(e.status) << "," << opt_num(e.objective) << ",";
  if (e.status == EvaluationStatus::Failed || e.status == EvaluationStatus::Rejected) {
    std::string why = e.reason;
    for (char& c : why)
      if (c == ',' || c == '"' || c == '\n') c = ';';
    o << ",,,,,,\"" << why << "\"";
  } else {
    const Metrics& m = e.metrics;
    o << opt_num(m.attenuation.time_s) << "," << (m.attenuation.censored ? 1 : 0) << "," << opt_num(m.residual_deflection_m) << ","
      << (e.residual_exact ? 1 : 0) << "," << opt_num(m.peak_endpoint_deflection_m) << "," << opt_num(m.max_abs_beta_rad) << ",";
  }
  // The slow flow's activation estimate of every design, none for a rejected one.
  if (!e.activation) {
    o << ",,";
  } else {
    const ActivationEstimate& a = *e.activation;
    if (a.failure.empty()) o << "," << opt_num(a.threshold_m) << "," << (a.engages ? 1 : 0);
    else o << ",,";  // the estimate failed (optimum.json says why for the optimum)
  }
  // The smooth measures, none for a failed or rejected design.
  if (e.status == EvaluationStatus::Failed || e.status == EvaluationStatus::Rejected) {
    o << ",,,,,,,";
  } else {
    const Metrics& m = e.metrics;
    const ConstraintViolations& v = e.violations;
    o << "," << opt_num(m.envelope_attenuation.time_s) << "," << (m.envelope_attenuation.censored ? 1 : 0) << ","
      << opt_num(m.decay_integral_m2_s) << "," << (e.feasible ? 1 : 0) << "," << opt_num(v.beta) << "," << opt_num(v.torque) << ","
      << opt_num(v.mass) << "," << opt_num(v.fit);
  }
  // A robust search's statistics over the K scenarios; a failed run is in them as
  // its failed objective, and counted.
  if (s.robust) {
    if (e.robust)
      o << "," << opt_num(e.robust->statistic) << "," << opt_num(e.robust->mean) << "," << opt_num(e.robust->worst) << ","
        << opt_num(e.robust->spread) << "," << e.robust->censored << "," << e.robust->failed();
    else
      o << ",,,,,,";
  }
}

// evaluations.csv: every design evaluated, in order.
void write_evaluations_csv(const std::filesystem::path& d, const OptimizeSummary& s, const VariableColumns& columns,
                           const std::string& coordinate) {
  write_file_atomically((d / "evaluations.csv").string(), [&](std::ostream& o) {
    o << "index,phase," << columns.header << ",status,objective_s,attenuation_time_s,censored,"
         "residual_deflection_m,residual_exact,peak_endpoint_deflection_m,"
      << coordinate
      << ",reason,activation_threshold_m,engages,envelope_attenuation_time_s,envelope_censored,decay_integral_m2_s,"
         "feasible,violation_beta,violation_torque,violation_mass,violation_fit"
      << (s.robust ? ",robust_statistic_s,robust_mean_s,robust_worst_s,robust_spread_s,robust_censored,robust_failed" : "") << "\n";
    for (std::size_t i = 0; i < s.evaluations.size(); ++i) {
      evaluation_row(o, s, columns, i);
      o << "\n";
    }
  });
}

// pareto.csv: the two fronts (t_a against the mass and the residual), or the multi-objective archive.
void write_pareto_csv(const std::filesystem::path& d, const OptimizeSummary& s, const families::Family& family,
                      const VariableColumns& columns, const std::string& coordinate) {
  const auto& vars = family.variables();
  write_file_atomically((d / "pareto.csv").string(), [&](std::ostream& o) {
    if (s.multi) {  // the archive: its objectives, then the measures every front shows
      const MultiObjectiveSummary& m = *s.multi;
      o << "evaluation," << columns.header;
      for (const auto& n : m.objectives) o << ",objective_" << n;
      o << ",attenuation_time_s,residual_deflection_m," << coordinate << ",feasible,knee\n";
      for (std::size_t a = 0; a < m.archive.size(); ++a) {
        const DesignEvaluation& e = s.evaluations[m.archive[a]];
        o << m.archive[a] << "," << columns.values(e.design);
        for (double v : m.values[a]) o << "," << opt_num(v);
        o << "," << opt_num(e.metrics.attenuation.time_s) << "," << opt_num(e.metrics.residual_deflection_m) << ","
          << opt_num(e.metrics.max_abs_beta_rad) << "," << (m.feasible[a] ? 1 : 0) << "," << (m.knee && *m.knee == a ? 1 : 0) << "\n";
      }
      return;
    }
    o << "front,evaluation," << columns.header << ",objective_s," << vars.front().short_name() + "_or_residual" << ",knee\n";
    auto rows = [&](const char* name, const std::vector<ParetoPoint>& f) {
      for (const auto& p : f) {
        const auto& e = s.evaluations[p.evaluation];
        o << name << "," << p.evaluation << "," << columns.values(e.design) << "," << opt_num(p.objective_s) << "," << opt_num(p.other) << ","
          << (p.knee ? 1 : 0) << "\n";
      }
    };
    rows("ta_vs_m3", s.pareto_mass);
    rows("ta_vs_residual", s.pareto_residual);
  });
}

// final_swarm.csv: the last PSO batch (the final swarm), for the report's parallel-coordinates
// figure; each variable also as its fraction of the box.
void write_final_swarm_csv(const std::filesystem::path& d, const OptimizeSummary& s, const families::Family& family,
                           const VariableColumns& columns) {
  const auto& vars = family.variables();
  write_file_atomically((d / "final_swarm.csv").string(), [&](std::ostream& o) {
    o << columns.header << ",objective_s,status";
    for (const families::Variable& v : vars) o << "," << (family.own_columns() ? v.short_name() : v.name) << "_frac";
    o << "\n";
    const Box b = s.options.bounds.box();
    // The answer's restart's last batch (one restart: the search's last batch).
    long n = s.pso.evaluations;
    if (s.convergence && !s.restarts.empty()) {
      const RestartOutcome& r = s.restarts[static_cast<std::size_t>(s.convergence->best_index)];
      n = r.first_evaluation + r.search_evaluations;
    }
    const long k0 = std::max<long>(0, n - s.options.pso.swarm_size);
    for (long i = k0; i < n && i < static_cast<long>(s.evaluations.size()); ++i) {
      const auto& e = s.evaluations[static_cast<std::size_t>(i)];
      const std::vector<double> x = families::of(e.design).to_vector(e.design);
      for (double v : x) o << opt_num(v) << ",";
      o << opt_num(e.objective) << "," << to_string(e.status);
      for (std::size_t k = 0; k < x.size(); ++k)  // a fixed variable (lower == upper) has no position in its range: empty
        o << "," << (b.upper[k] > b.lower[k] ? opt_num((x[k] - b.lower[k]) / (b.upper[k] - b.lower[k])) : std::string());
      o << "\n";
    }
  });
}

// beta0_sensitivity.csv: the optimum's t_a at other initial absorber angles.
void write_beta0_csv(const std::filesystem::path& d, const OptimizeSummary& s) {
  write_file_atomically((d / "beta0_sensitivity.csv").string(), [&](std::ostream& o) {
    o << "beta0_rad,attenuation_time_s,censored,status\n";
    // A failed or rejected run has no t_a: empty fields (the plot skips them), never 0.
    for (const auto& [b0, e] : s.beta0_sensitivity) {
      const bool has_ta = e.status == EvaluationStatus::Exact || e.status == EvaluationStatus::LowerBound;
      o << opt_num(b0) << ",";
      if (has_ta) o << opt_num(e.metrics.attenuation.time_s) << "," << (e.metrics.attenuation.censored ? 1 : 0);
      else o << ",";
      o << "," << to_string(e.status) << "\n";
    }
  });
}

}  // namespace

void write_optimizer_reports(const std::string& dir, const Model& model, const OptimizeSummary& s) {
  ensure_directory(dir);
  const std::filesystem::path d(dir);
  const families::Family& family = families::get(s.options.bounds.family);
  const VariableColumns columns = variable_columns(family);
  const std::string coordinate = family.coordinate_objective();
  write_history_csv(d, s);
  write_evaluations_csv(d, s, columns, coordinate);
  write_pareto_csv(d, s, family, columns, coordinate);
  write_file_atomically((d / "pareto.json").string(), [&](std::ostream& o) {
    json pj{{"ta_vs_m3", front_json(s, s.pareto_mass, family.mass_objective())},
            {"ta_vs_residual", front_json(s, s.pareto_residual, "residual_deflection_m")}};
    if (s.multi) pj["multi_objective"] = multi_objective_json(s, /*with_archive=*/true);
    o << pj.dump(2) << "\n";
  });
  write_final_swarm_csv(d, s, family, columns);
  if (!s.scans.empty()) write_scans_csv((d / "scans.csv").string(), s.scans, model);
  if (!s.restarts.empty()) write_restarts_csv((d / "restarts.csv").string(), s);
  write_beta0_csv(d, s);
  if (s.robust) write_robust_files(d, model, s);
  write_file_atomically((d / "optimum.md").string(), [&](std::ostream& o) { o << optimum_markdown(model, s); });
  // Last: optimum.json's presence means the set is complete.
  write_file_atomically((d / "optimum.json").string(), [&](std::ostream& o) { o << optimum_json(model, s).dump(2) << "\n"; });
}

}  // namespace absorber
