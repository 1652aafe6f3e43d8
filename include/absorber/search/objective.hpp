#pragma once
// The optimiser's objective for one design, and a batch evaluator that runs designs serially
// or on OpenMP threads with one Workspace per thread.
#include <optional>
#include <string>
#include <vector>

#include "absorber/analysis/slow_flow.hpp"
#include "absorber/dynamics/simulate.hpp"

namespace absorber {

enum class EvaluationStatus {
  Exact,       // full information for the objective (t_a exact; residual exact unless settled early)
  LowerBound,  // stopped once its t_a exceeded the cutoff: objective is a lower bound > cutoff
  Rejected,    // geometrically impossible or singular at the start: not simulated
  Failed,      // the simulation failed
};
std::string to_string(EvaluationStatus s);

// A bounds file's "constraints", each optional. Violations are normalised by their
// limit (l2 for the fit), 0 when met.
struct DesignConstraints {
  // The absorber's largest coordinate (Metrics::max_abs_beta_rad): the rod's swing [rad], a point
  // absorber's travel [m]; a bounds file names it /constraints/max_abs_beta_rad or max_abs_stroke_m.
  std::optional<double> max_abs_beta_rad;
  std::optional<double> max_spring_torque_N_m;  // k22 times the largest |beta|
  std::optional<double> max_added_mass_kg;
  // The rod (2 rc3 long) swings about its joint at r: the circle it sweeps must stay on the link,
  // r - 2 rc3 >= 0 and r + 2 rc3 <= l2. A point absorber always fits.
  bool rod_fits_on_link = false;
  bool any() const { return max_abs_beta_rad || max_spring_torque_N_m || max_added_mass_kg || rod_fits_on_link; }
};
struct ConstraintViolations {
  double beta = 0.0, torque = 0.0, mass = 0.0, fit = 0.0;
  double total() const { return beta + torque + mass + fit; }
};

// A design over a scenario set (robust.hpp): the objective in each scenario and its
// statistics (seconds, as the objective).
struct RobustStats {
  double statistic = 0.0, mean = 0.0, median = 0.0, worst = 0.0, best = 0.0;
  double spread = 0.0;  // standard deviation over the scenarios
  int censored = 0;
  // The objective in each scenario, in scenario order; a scenario not modelled holds the failed
  // run's rank (100 T), which only ranks the design below every design modelled everywhere.
  std::vector<double> values;
  std::vector<int> not_modelled;  // scenarios whose run failed or was rejected, in order
  // Failed or rejected runs: outside every statistic above.
  int failed() const { return static_cast<int>(not_modelled.size()); }
};

struct DesignEvaluation {
  AbsorberDesign design;
  EvaluationStatus status = EvaluationStatus::Exact;
  std::string reason;           // Rejected / Failed
  double objective = 0.0;       // always finite
  Metrics metrics;
  bool residual_exact = true;   // false when the run was stopped early
  long rhs_evaluations = 0;
  double k22_N_m_per_rad = 0.0;  // the rod's spring as simulated
  ConstraintViolations violations;  // with constraints; a stopped run's are lower bounds
  bool feasible = true;             // no violation (a failed or rejected design is not feasible)
  // The slow flow's activation estimate (every design but a rejected one), filled by optimize()
  // after the search for the reports (~0.2 ms each); evaluate_design() leaves it empty.
  std::optional<ActivationEstimate> activation;
  std::optional<RobustStats> robust;  // a robust search's design: then metrics are its worst scenario's
};

// Objective (seconds), documented in docs/model.md, "Metrics":
//   t_a                                   when the response falls below the threshold for good;
//   T (1 + residual / threshold)          when censored (T = horizon - impact time), so that a
//                                         censored design is always worse than any attenuated one
//                                         and censored designs are still ranked by their final
//                                         envelope (no flat plateau for the swarm);
//   kFailedObjectiveFactor * T            for a failed or rejected design (finite, worst).
inline constexpr double kFailedObjectiveFactor = 100.0;

// What the search minimises (a bounds file's "objective"):
//   attenuation_time_s (default): t_a as above;
//   envelope_attenuation_time_s: the same rule on the link mode's energy envelope
//     (Metrics::envelope_attenuation), censored designs ranked by T (1 + residual / threshold);
//   decay_integral_s: Metrics::decay_integral_m2_s / threshold^2, the integral of the envelope's
//     square in seconds at the threshold's amplitude (continuous in the design: no crossing);
//     a failed design gets kFailedObjectiveFactor T max(1, (uncontrolled peak / threshold)^2),
//     above any run's integral.
//   ratio_to_bare_arm: the t_a objective over the bare arm's in the same scenario
//     (bare_arm_objective_s): below 1 the absorber helps. In one scenario it has t_a's minimiser;
//     over a scenario set whose link damping or modes vary it weighs each scenario by its bare
//     arm. (The time saved, t_a of the bare arm - t_a, has t_a's minimiser in one scenario and
//     the mean's over a set, so it is reported, not offered as an objective.)
enum class ObjectiveKind { AttenuationTime, EnvelopeAttenuationTime, DecayIntegral, RatioToBareArm };
std::string to_string(ObjectiveKind k);
std::optional<ObjectiveKind> objective_kind(const std::string& name);
const std::vector<std::string>& objective_kind_names();
double objective_value(const Model& model, const Metrics& m, ObjectiveKind kind = ObjectiveKind::AttenuationTime);
double failed_objective(const Model& model, ObjectiveKind kind = ObjectiveKind::AttenuationTime);
double horizon_after_impact_s(const Model& model);  // the simulated time after the impact (T)
// The bare arm's t_a objective: its t_a, or T (1 + residual / threshold) when censored.
double bare_arm_objective_s(const Model& model);
// What a kind's value is measured in, in seconds of t_a: the bare arm's objective for
// ratio_to_bare_arm, else 1 (the early stop's cutoff is a t_a: value * scale).
double objective_scale_s(const Model& model, ObjectiveKind kind);

// A design that could not be evaluated, with the reason (status Failed, the failed objective).
DesignEvaluation failed_evaluation(const Model& model, const AbsorberDesign& d, const std::string& reason,
                                   ObjectiveKind kind = ObjectiveKind::AttenuationTime);

// Why a design cannot be built for this scenario (nullopt if it can).
std::optional<std::string> design_rejection(const Model& model, const AbsorberDesign& d);

struct EvaluationOptions {
  bool early_stopping = true;  // cutoff stop and settled stop (both leave the optimum unchanged)
  ObjectiveKind objective = ObjectiveKind::AttenuationTime;
  DesignConstraints constraints;
};

ConstraintViolations constraint_violations(const Model& model, const DesignConstraints& c, const AbsorberDesign& d,
                                           const Metrics& m, double k22_N_m_per_rad);
// Deb's (2000) feasibility rules as one number, so that the PSO and the polish compare designs by
// it unchanged: a feasible design keeps its objective; an infeasible one gets F (2 + v), with F the
// failed objective (above every feasible value, failed ones included) and v its total normalised
// violation. A feasible design beats an infeasible one and two infeasible ones rank by v: no
// penalty weight, the order is Deb's.
double feasibility_ranked(double objective, double total_violation, double failed_objective);

// Evaluates one design. cutoff: values above it may be returned as lower bounds (+inf: exact).
DesignEvaluation evaluate_design(const Model& model, Workspace& ws, const AbsorberDesign& d, double cutoff,
                                 const EvaluationOptions& options);

// Runs batches of designs on `threads` threads (1: serial), one workspace each. Results do
// not depend on the thread count. No exception leaves the parallel region: the first one is
// kept and rethrown after the loop.
class BatchDesignEvaluator {
 public:
  BatchDesignEvaluator(const Model& model, int threads, EvaluationOptions options);
  std::vector<DesignEvaluation> evaluate(const std::vector<AbsorberDesign>& designs, const std::vector<double>& cutoffs);
  int threads() const { return threads_; }

 private:
  const Model& model_;
  int threads_;
  EvaluationOptions options_;
  std::vector<Workspace> workspaces_;
};

}  // namespace absorber
