#pragma once
// The design optimiser: PSO over the family's variables (the rod's m3, c2, rc3, r), then an NLopt polish, on a thread-parallel
// batch of simulations; one entry point, options validated Ceres style, a summary the report
// writers read. Usable from a design script:
//
//   const absorber::OptimizeProblem p = absorber::read_bounds_file("bounds/paper.json");
//   const absorber::Model model = absorber::build_model(p.scenario);  // analysis/calibration.hpp
//   const absorber::OptimizeSummary s = absorber::optimize(model, p.options);
//   std::cout << s.BriefReport();
#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absorber/search/convergence.hpp"
#include "absorber/search/hardware_checks.hpp"
#include "absorber/search/landscape.hpp"
#include "absorber/search/mopso.hpp"
#include "absorber/search/robust.hpp"
#include "absorber/search/objective.hpp"
#include "absorber/search/polish.hpp"
#include "absorber/search/pso.hpp"

namespace absorber {

struct VariableRange {
  double lower = 0.0, upper = 0.0;
};

// A family's design variables, in the order of the design vector (its registry entry,
// src/model/families/); the first is always the added mass. The built-in ones:
//   rod-2to1: m3_kg, c2_N_m_s_per_rad, rc3_m, r_m (Sec 8)
//   tmd:      m_kg, r_m, frequency_ratio, damping_ratio
//   nes:      m_kg, r_m, k3_N_per_m3, c_N_s_per_m
// The names live as long as the program (the registry never drops a family).
const std::vector<const char*>& variable_names(AbsorberFamily family);
const char* variable_unit(const std::string& name);  // "kg", "N m s/rad", "m", "1", ...

struct DesignBounds {
  AbsorberFamily family = AbsorberFamily::Rod2to1;
  // One range per variable of the family, in variable_names(family) order (as many as it has
  // variables); the default is the rod's search box of Sec 8.
  std::vector<VariableRange> ranges{{0.05, 0.3}, {0.0001, 0.001}, {0.1, 0.5}, {0.2, 0.8}};
  // A family's bounds at its variables' default ranges.
  static DesignBounds defaults(AbsorberFamily family);
  // The range of the family's variable of this name (std::invalid_argument if it has none).
  VariableRange& range(const std::string& name);
  const VariableRange& range(const std::string& name) const;
  Box box() const;
  // The design at x: the family's variables set on `base` (the scenario's design, whose other
  // settings it keeps); design_vector() is the way back.
  AbsorberDesign to_design(const std::vector<double>& x, const AbsorberDesign& base) const;
};
// A bounds file's "variables" block of these bounds: {name: {"lower", "upper"}} in the family's
// order, what parse_bounds() reads back into the same ranges.
nlohmann::json variables_json(const DesignBounds& bounds);
// The rod's design vector (family rod-2to1).
AbsorberDesign to_design(const std::vector<double>& x);
std::vector<double> to_vector(const AbsorberDesign& d);
double added_mass_kg(const AbsorberDesign& d);  // m3 of the rod, m of a point absorber
// Any design's variables, in variable_names(d.family) order (a point design's unset r_m or
// tuning reads 0: resolve_design() sets them).
std::vector<double> design_vector(const AbsorberDesign& d);
// A point design with its defaults made explicit on this model (r_m = l2 when unset; a TMD's
// frequency and damping ratios from its tuning); a rod design unchanged.
AbsorberDesign resolve_design(const Model& model, const AbsorberDesign& d);

// A bounds file's "objectives": with two or three, the multi-objective PSO (mopso.hpp)
// searches instead of PSO + polish, on the same batch evaluator and swarm settings.
//   attenuation_time_s, envelope_attenuation_time_s, decay_integral_s: objective_value() of that
//     kind (a censored design ranked as in the single-objective search);
//   m3_kg (rod) or m_kg (point families): the added mass;
//   residual_deflection_m; max_abs_beta_rad (rod) or max_abs_stroke_m (point families);
//   max_spring_torque_N_m (rod): k22 times the largest |beta|.
// Constraints act through Deb's constrained domination; a failed or rejected design counts as
// infeasible with violation kFailedViolation.
struct MultiObjectiveOptions {
  std::vector<std::string> objectives;  // none or one: the single-objective search
  // The hypervolume's reference point, per objective (nullopt: default_hypervolume_reference()).
  std::vector<std::optional<double>> reference;
  int archive_size = 100;
  double mutation_fraction = 0.5;
  bool active() const { return objectives.size() >= 2; }
};
inline constexpr double kFailedViolation = 1e6;
// The objective names a family's search may use.
std::vector<std::string> design_objective_names(AbsorberFamily family);

class RunExecutor;  // executor.hpp
namespace detail {
class ReferenceRuns;  // the search layer's (src/search/reference_runs.hpp)
}

struct OptimizeOptions {
  DesignBounds bounds;
  // The single-objective search algorithm by its registered name (algorithm.hpp), run with `pso`'s
  // swarm size, iterations and seed (and the PSO's weights).
  std::string algorithm = "pso";
  PsoOptions pso;
  // Independent searches (a bounds file's pso.restarts): restart k runs the algorithm and the
  // polish from seed restart_seed(pso.seed, k) (convergence.hpp; restart 0 keeps the seed, so 1 is
  // the plain search); the best is the answer and all of them feed the convergence verdict.
  int restarts = 1;
  // A second opinion (a bounds file's pso.cross_check, --cross-check): after the run, the search
  // and its polish again with this registered algorithm, the same budget and seed, no companion
  // runs; the summary says whether it found something better. Empty: none.
  std::string cross_check;
  PolishOptions polish;
  int threads = 1;
  bool early_stopping = true;
  ObjectiveKind objective = ObjectiveKind::AttenuationTime;  // a bounds file's "objective"
  DesignConstraints constraints;  // a bounds file's "constraints": Deb's feasibility rules
  // The runs the reports read beside the optimum: the other model, the beta0 sensitivity, the
  // Pareto fronts' re-runs and every evaluation's activation estimate. Off for studies that need
  // only the optimum (absorber-compare runs many searches).
  bool companion_runs = true;
  // With the companion runs, the hardware checks of the optimum (hardware_checks.hpp): the
  // optimum re-run with this many more beam modes (0: not checked), and over the link damping
  // ratios of damping_table_ratios() (damping_table).
  int modal_check_extra_modes = 2;
  bool damping_table = true;
  MultiObjectiveOptions multi;  // a bounds file's "objectives"
  // A bounds file's "uncertainty" and "robust": with samples, every design is run in
  // the K scenarios and the search minimises the statistic of its objective over them.
  UncertaintyOptions uncertainty;
  RobustOptions robust;
  // Where the search's and the polish's runs happen (executor.hpp); empty: this process's threads.
  std::shared_ptr<RunExecutor> executor;
  // The reference designs' runs (the paper's optimum, the scenario's own design) shared by the
  // searches of one study: a search whose model, designs and options were asked for before takes
  // that ask's runs (the same bits) and counts none. Empty: every search runs its own.
  std::shared_ptr<detail::ReferenceRuns> reference_runs;
  // Checkpoint and resume: `checkpoint` receives, after every search iteration, the whole run's
  // state as JSON (the restarts done, the swarm under way with its bests and random engine's
  // state, every evaluation so far, the counters, a fingerprint of the problem; in a robust run's
  // nominal companion search, that search's state inside the robust one's); a non-null `resume`
  // continues from such a state, and the finished summary is bit for bit that of the
  // uninterrupted run (timings aside). A polish cut short is redone from its start. A larger
  // pso.iterations than the state's extends its search (one restart only): the inertia schedule
  // is re-planned over the new total for the iterations still to run, so the result is not the
  // longer uninterrupted run's. A state is read back by the same build (metrics travel as bytes).
  // checkpoint.hpp: the file's text with a checksum, and a check of a state without a search.
  std::function<void(const nlohmann::json&)> checkpoint;
  nlohmann::json resume;
  bool IsValid(std::string* error) const;
};

// One design's value of a multi-objective name (see MultiObjectiveOptions); a failed or rejected
// design gets its failed objective for the times and its mass, else the largest double.
double design_objective_value(const Model& model, const DesignEvaluation& e, const std::string& name);
// The default reference point of the hypervolume: the horizon after the impact for the times
// (a censored design's t_a objective is beyond it), T (peak / threshold)^2 for the decay
// integral (the uncontrolled peak held for the whole horizon), the mass's upper bound, the
// uncontrolled peak for the residual, the constraint's limit for the stroke and the torque
// (nullopt without one: the bounds file must give it).
std::optional<double> default_hypervolume_reference(const Model& model, const OptimizeOptions& options, const std::string& name);
// Whether the settled stop leaves every objective exact (t_a and mass only, no stroke or torque
// constraint): the multi-objective search then keeps it; it never uses cutoffs.
bool multi_objective_early_stopping(const OptimizeOptions& options);

// The multi-objective search's result: the archive, exact values, the knee.
// One end of the front polished (search_multi): NLopt on one objective from the feasible member
// best in it, the other objectives held no worse than that member's.
struct FrontEndPolish {
  std::string objective;
  double start = 0.0, end = 0.0;  // the objective at the start member, and the best found within bounds
  int evaluations = 0;
  std::string result;             // NLopt's outcome
};

struct MultiObjectiveSummary {
  std::vector<std::string> objectives;
  std::vector<double> reference;                 // the hypervolume's reference point
  std::vector<std::size_t> archive;              // indices into OptimizeSummary::evaluations, by objective 1
  std::vector<std::vector<double>> values;       // each archive member's objectives
  std::vector<bool> feasible;                    // each archive member's
  // Position in archive of the knee (knee_index) of the feasible members inside the reference
  // box (those the hypervolume counts), else of the feasible ones; none when nothing is feasible.
  std::optional<std::size_t> knee;
  std::vector<MopsoIteration> history;           // the hypervolume per iteration
  double hypervolume = 0.0;                      // of the final archive's feasible members (after the polish)
  std::vector<FrontEndPolish> polished_ends;     // one per objective with a start inside the reference box
  bool early_stopping = false;                   // the settled stop was on (multi_objective_early_stopping)
};

struct ParetoPoint {
  std::size_t evaluation = 0;  // index into OptimizeSummary::evaluations
  double objective_s = 0.0;    // the t_a objective
  double other = 0.0;          // m3_kg or residual_deflection_m
  bool knee = false;
};

struct OptimizeProgress {
  // "pso", "polish", "mopso" (the multi-objective search) or "companion" (the runs beside the
  // optimum, best_objective_s the optimum's)
  std::string phase;
  int iteration = 0, iterations = 0;
  double best_objective_s = 0.0;  // phase "mopso": the archive's hypervolume
  long evaluations = 0;
  int restart = 0, restarts = 1;  // phases "pso" and "polish" of a restarted search: restart k (0-based) of n
};

// At most this many PSO evaluations in one run (swarm x (iterations + 1)); each is kept in memory.
inline constexpr double kMaxEvaluations = 1e6;

// How many of the best designs get a full-horizon re-run for the (t_a, residual) front.
inline constexpr int kParetoResidualReruns = 40;

// A variable of the optimum on a bound of the box: within kActiveBoundTolerance of its
// range from it. The change of t_a and of the objective for one step inward (1 % of the range,
// an exact re-run): positive, the optimum would go beyond the box: the box, not the physics, fixes it.
struct ActiveBound {
  std::string variable;
  bool upper = false;
  double bound = 0.0, step = 0.0;  // the bound's value; the inward step, in the variable's unit
  DesignEvaluation inward;         // the optimum with that variable one step inside
  double attenuation_time_change_s = 0.0, objective_change = 0.0;  // inward minus at the bound
  double slope_per_unit = 0.0;     // objective change / step (per unit of the variable)
};
// Of the variable's range. A tolerance of 1e-6 was asked for; the polish stops up to ~5e-5 of the range inside
// a bound the PSO put the design on (the main job's c2 = 0.000999955 of an upper 0.001), so 1e-3.
inline constexpr double kActiveBoundTolerance = 1e-3;

struct OptimizeSummary {
  OptimizeOptions options;
  bool interrupted = false;
  std::string stop_reason;
  bool nothing_to_attenuate = false;  // the uncontrolled peak is already below the threshold

  DesignEvaluation optimum;        // exact re-run of the best design, no early stopping
  DesignEvaluation pso_best;       // exact re-run of PSO's best, before the polish
  double polish_gain_s = 0.0;      // pso_best.objective - optimum.objective (>= 0)
  int polish_evaluations = 0;
  std::string polish_result;       // NLopt's result code, or "skipped"
  DesignEvaluation paper_optimum;  // m3 = 0.0507, c2 = 0.0009, rc3 = 0.1031, r = 0.6013, same model
  DesignEvaluation scenario_design;  // the scenario's own absorber (Sec 8: 0.1, 0.001, 0.2, 0.5)
  // A TMD search's classical tunings at the optimum's mass and position: ("warburton", ...),
  // ("den-hartog", ...); exact runs like the optimum's.
  std::vector<std::pair<std::string, DesignEvaluation>> classical_tunings;
  // The optimum and the paper's optimum in the other model ("exact" when the search ran on
  // "paper" and the reverse), at the same impact speed: does the other model agree?
  std::string other_model;
  DesignEvaluation optimum_other_model, paper_optimum_other_model;
  // The optimum at other initial absorber angles (docs/model.md: t_a depends on beta0 roughly
  // like log(1 / beta0), and the reports show it): beta0 / 10, the scenario's, beta0 * 10.
  std::vector<std::pair<double, DesignEvaluation>> beta0_sensitivity;
  // The landscape through the optimum: its neighbours within manufacturing tolerances
  // and the 1-D scans along each variable (exact runs, companion runs).
  std::optional<LocalRobustness> local_robustness;
  std::vector<ActiveBound> active_bounds;
  std::vector<Scan1D> scans;
  // Does the optimum hold for real hardware (companion runs): with more modes, and with link damping.
  std::optional<Benefit> benefit;  // the optimum against the bare arm (none with nothing to attenuate)
  std::optional<ModalConvergence> modal_convergence;
  std::vector<DampingRow> damping_sensitivity;

  // A robust search: its K scenarios, the optimum's runs in each, the nominal search's
  // optimum beside it, and both on a fresh validation sample (exact runs, not used in the search).
  struct Robust {
    std::vector<ScenarioSample> scenarios;
    std::vector<DesignEvaluation> optimum_runs;        // the optimum in each search scenario
    DesignEvaluation nominal_optimum;                  // the nominal search's optimum, in the nominal scenario
    DesignEvaluation nominal_optimum_on_sample;        // ... reduced over the search's scenarios
    std::vector<ScenarioSample> validation;
    DesignEvaluation robust_on_validation, nominal_on_validation;  // reduced over the validation sample
    // samples "auto": every round's K and statistics (the summary is the last round's search), and
    // why the rounds stopped; empty with a fixed K.
    std::vector<SampleRound> rounds;
    std::string rounds_stop;
  };
  std::optional<Robust> robust;

  PsoResult pso;  // the multi-objective search fills its counters and stop reason, no history
  // The single-objective search's restarts (one for a plain search; pso is the best one's) and
  // whether they agree; none for a multi-objective search or with nothing to attenuate.
  std::vector<RestartOutcome> restarts;
  std::optional<ConvergenceVerdict> convergence;
  // The second opinion's outcome (options.cross_check).
  struct CrossCheck {
    std::string algorithm;
    DesignEvaluation optimum;       // its best design, re-run exactly as the answer's
    long evaluations = 0, simulations = 0;
    double relative_difference = 0.0;  // (its objective - the answer's) / the answer's
    double design_distance = 0.0;      // between the two designs, normalised by the box (convergence.hpp)
    bool found_better = false;         // more than 1 % lower than the answer
    std::string sentence;
  };
  std::optional<CrossCheck> cross_check;
  std::optional<MultiObjectiveSummary> multi;  // a multi-objective search's archive; then optimum = its knee
  std::vector<DesignEvaluation> evaluations;  // every evaluated design, in order (PSO, then polish)
  std::vector<ParetoPoint> pareto_mass;       // (t_a, m3), exact values, knee marked
  std::vector<ParetoPoint> pareto_residual;   // (t_a, residual), exact values, knee marked
  long simulations = 0, failed = 0, rejected = 0, stopped_early = 0;
  int pareto_reruns = 0;  // rounds of exact re-runs the Pareto fronts needed
  double wall_time_s = 0.0;

  bool absorber_engages(double beta0_rad) const;  // max |beta| at the optimum grew tenfold
  std::string BriefReport() const;
  double beta0_rad_ = 0.0;  // the scenario's, for the report
};

// Runs the search. `progress` is called after each PSO iteration and polish step; `stop`, when
// set, ends the run at the next iteration with what was found (summary.interrupted).
// Throws InputError for invalid options.
OptimizeSummary optimize(const Model& model, const OptimizeOptions& options,
                         const std::function<void(const OptimizeProgress&)>& progress = {},
                         const std::atomic<bool>* stop = nullptr);
// uncertainty.samples "auto": optimize() hands the search to this, which runs it per K (robust.hpp).
OptimizeSummary optimize_auto_samples(const Model& model, const OptimizeOptions& options,
                                      const std::function<void(const OptimizeProgress&)>& progress, const std::atomic<bool>* stop);

// Non-dominated points (minimise both), on values given; knee = largest distance from the line
// through the two ends, in coordinates normalised to the front's span.
std::vector<ParetoPoint> pareto_front(const std::vector<std::pair<double, double>>& points);

// A bounds file: the scenario, the variables' bounds and the search settings.
struct OptimizeProblem {
  std::string description;
  Scenario scenario;
  OptimizeOptions options;
};
OptimizeProblem parse_bounds(const nlohmann::json& j);  // throws InputError with JSON pointers
// The scenario of a bounds file. The optimiser's default model is "exact" (validated against the
// paper's equations, tests/test_exact_model.cpp): a bounds file whose scenario names no model
// gets it; "model": "paper" selects eqs (25)-(26) as printed.
Scenario bounds_scenario(const nlohmann::json& bounds);
OptimizeProblem read_bounds_file(const std::string& path);

}  // namespace absorber
