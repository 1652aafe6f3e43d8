#include "absorber/search/objective.hpp"

#include <algorithm>
#include <cmath>

#include "absorber/dynamics/impact.hpp"
#include "absorber/model/absorber_family.hpp"
#include "model/families/family.hpp"
#include "search/ensemble_batch.hpp"

namespace absorber {

std::string to_string(EvaluationStatus s) {
  switch (s) {
    case EvaluationStatus::Exact: return "exact";
    case EvaluationStatus::LowerBound: return "lower-bound";
    case EvaluationStatus::Rejected: return "rejected";
    case EvaluationStatus::Failed: return "failed";
  }
  return "?";
}

double horizon_after_impact_s(const Model& model) {
  const Scenario& s = model.scenario();
  return s.simulation.t_end_s - (s.impact.enabled ? s.impact.time_s : 0.0);
}

std::string to_string(ObjectiveKind k) { return objective_kind_names()[static_cast<std::size_t>(k)]; }

const std::vector<std::string>& objective_kind_names() {
  static const std::vector<std::string> names{"attenuation_time_s", "envelope_attenuation_time_s", "decay_integral_s",
                                              "ratio_to_bare_arm"};
  return names;
}

std::optional<ObjectiveKind> objective_kind(const std::string& name) {
  const auto& n = objective_kind_names();
  for (std::size_t k = 0; k < n.size(); ++k)
    if (n[k] == name) return static_cast<ObjectiveKind>(k);
  return std::nullopt;
}

double bare_arm_objective_s(const Model& model) {
  const UncontrolledReference& b = model.uncontrolled();
  if (!b.censored) return b.attenuation_time_s;
  return horizon_after_impact_s(model) * (1.0 + b.residual_deflection_m / model.threshold_m());
}

double objective_scale_s(const Model& model, ObjectiveKind kind) {
  if (kind != ObjectiveKind::RatioToBareArm) return 1.0;
  // A bare arm that never reaches the threshold has t_a 0: one sample interval keeps the ratio finite.
  const double T = horizon_after_impact_s(model);
  return std::max(bare_arm_objective_s(model), 1e-3 * std::min(1.0, T));
}

double failed_objective(const Model& model, ObjectiveKind kind) {
  const double base = kFailedObjectiveFactor * horizon_after_impact_s(model) / objective_scale_s(model, kind);
  if (kind != ObjectiveKind::DecayIntegral) return base;
  const double ratio = model.uncontrolled().peak_endpoint_deflection_m / model.threshold_m();
  return base * std::max(1.0, ratio * ratio);
}

double objective_value(const Model& model, const Metrics& m, ObjectiveKind kind) {
  if (kind == ObjectiveKind::DecayIntegral) return m.decay_integral_m2_s / (model.threshold_m() * model.threshold_m());
  const LevelCrossing& a = kind == ObjectiveKind::EnvelopeAttenuationTime ? m.envelope_attenuation : m.attenuation;
  const double scale = objective_scale_s(model, kind);
  if (!a.censored) return a.time_s / scale;
  return horizon_after_impact_s(model) * (1.0 + m.residual_deflection_m / model.threshold_m()) / scale;
}

std::optional<std::string> design_rejection(const Model& model, const AbsorberDesign& d) {
  // The family's own rules (src/model/families/), then the rod kernel's solvability.
  if (auto why = families::of(d).rejection(model, d)) return why;
  if (!has_rod_kernel(d)) return std::nullopt;
  // Eqs (25)-(26) must be solvable at the start (mass matrix positive definite at beta0).
  const Coefficients c = compute_coefficients(model, d);
  FlexState x;
  x.beta_rad = model.scenario().absorber.beta0_rad;
  if (!(flexible_mass_matrix(c, x).determinant() > 0.0))
    return "the mass matrix of eqs (25)-(26) is singular at beta0 for this design";
  return std::nullopt;
}

double feasibility_ranked(double objective, double v, double failed) { return v > 0.0 ? failed * (2.0 + v) : objective; }

ConstraintViolations constraint_violations(const Model& model, const DesignConstraints& c, const AbsorberDesign& d,
                                           const Metrics& m, double k22) {
  ConstraintViolations v;
  auto over = [](double value, double limit) { return std::max(0.0, value - limit) / limit; };
  if (c.max_abs_beta_rad) v.beta = over(m.max_abs_beta_rad, *c.max_abs_beta_rad);
  if (c.max_spring_torque_N_m) v.torque = over(k22 * m.max_abs_beta_rad, *c.max_spring_torque_N_m);
  if (c.max_added_mass_kg) v.mass = over(families::of(d).added_mass_kg(d), *c.max_added_mass_kg);
  if (c.rod_fits_on_link) v.fit = families::of(d).fit_violation(model.scenario().arm, d);
  return v;
}

DesignEvaluation failed_evaluation(const Model& model, const AbsorberDesign& d, const std::string& reason, ObjectiveKind kind) {
  DesignEvaluation e;
  e.design = d;
  e.status = EvaluationStatus::Failed;
  e.reason = reason;
  e.objective = failed_objective(model, kind);
  e.feasible = false;
  return e;
}

namespace detail {

std::optional<DesignEvaluation> rejected_evaluation(const Model& model, const AbsorberDesign& d, const EvaluationOptions& options) {
  auto why = design_rejection(model, d);
  if (!why) return std::nullopt;
  DesignEvaluation e;
  e.design = d;
  e.status = EvaluationStatus::Rejected;
  e.reason = *why;
  e.objective = failed_objective(model, options.objective);
  e.feasible = false;
  return e;
}

SimulateOptions evaluation_simulate_options(const Model& model, double cutoff, const EvaluationOptions& options) {
  SimulateOptions so;
  const double t_imp = model.scenario().impact.enabled ? model.scenario().impact.time_s : 0.0;
  const double thr = model.threshold_m();
  const bool integral = options.objective == ObjectiveKind::DecayIntegral;
  if (options.early_stopping) {
    // Both stops are safe: the envelope is at or above |delta| (its last time above the threshold
    // is at least t_a's), and the integral only grows. After the settled stop the integral still
    // grows a little, so it is off for that objective.
    if (std::isfinite(cutoff)) {
      if (integral) so.stop_if_integral_above_m2_s = cutoff * thr * thr;
      else so.stop_if_above_after_s = t_imp + cutoff * objective_scale_s(model, options.objective);
    }
    so.stop_when_settled = !integral;
  }
  return so;
}

DesignEvaluation evaluation_from_result(const Model& model, const AbsorberDesign& d, const SimulationResult& r,
                                        const EvaluationOptions& options) {
  DesignEvaluation e;
  e.design = d;
  const double thr = model.threshold_m();
  const bool integral = options.objective == ObjectiveKind::DecayIntegral;
  e.rhs_evaluations = r.rhs_evaluations;
  if (!r.ok) {
    e.status = EvaluationStatus::Failed;
    e.reason = r.failure;
    e.objective = failed_objective(model, options.objective);
    e.feasible = false;
    return e;
  }
  e.k22_N_m_per_rad = r.k22_N_m_per_rad;
  e.metrics = r.metrics;
  e.residual_exact = !r.stopped_early && !r.settled_early;
  if (r.stopped_early) {
    // The objective already exceeds the cutoff: its value so far is a lower bound.
    e.status = EvaluationStatus::LowerBound;
    const Metrics& m = r.metrics;
    e.objective = integral ? m.decay_integral_m2_s / (thr * thr)
                  : options.objective == ObjectiveKind::EnvelopeAttenuationTime
                      ? std::max(m.envelope_attenuation.time_s, m.attenuation.time_s)
                      : m.attenuation.time_s / objective_scale_s(model, options.objective);
  } else {
    e.objective = objective_value(model, r.metrics, options.objective);
  }
  if (options.constraints.any()) {
    // A stopped run's maxima are lower bounds, so its violations are too: still a valid ranking,
    // since it already ranks behind its cutoff whether feasible or not.
    e.violations = constraint_violations(model, options.constraints, d, r.metrics, r.k22_N_m_per_rad);
    e.feasible = !(e.violations.total() > 0.0);
    e.objective = feasibility_ranked(e.objective, e.violations.total(), failed_objective(model, options.objective));
  }
  return e;
}

}  // namespace detail

DesignEvaluation evaluate_design(const Model& model, Workspace& ws, const AbsorberDesign& d, double cutoff,
                                 const EvaluationOptions& options) {
  if (auto rejected = detail::rejected_evaluation(model, d, options)) return *rejected;
  const SimulationResult r = simulate(model, ws, d, detail::evaluation_simulate_options(model, cutoff, options));
  return detail::evaluation_from_result(model, d, r, options);
}

BatchDesignEvaluator::BatchDesignEvaluator(const Model& model, int threads, EvaluationOptions options)
    : model_(model), threads_(std::max(1, threads)), options_(options) {
  workspaces_.reserve(threads_);
  for (int i = 0; i < threads_; ++i) workspaces_.emplace_back(model);
}

std::vector<DesignEvaluation> BatchDesignEvaluator::evaluate(const std::vector<AbsorberDesign>& designs,
                                                             const std::vector<double>& cutoffs) {
  std::vector<detail::EnsembleRequest> req;
  for (std::size_t i = 0; i < designs.size(); ++i) req.push_back({&model_, &designs[i], cutoffs.empty() ? HUGE_VAL : cutoffs[i]});
  std::vector<DesignEvaluation> out;
  detail::evaluate_requests(req, options_, workspaces_, out);
  return out;
}

}  // namespace absorber
