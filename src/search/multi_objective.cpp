// The design objectives of the multi-objective search: names, values, the hypervolume's
// reference point. The search itself is in optimization_multi.cpp (Optimization::search_multi) on mopso.hpp.
#include <cmath>
#include <limits>

#include "model/families/family.hpp"
#include "absorber/search/optimize.hpp"

namespace absorber {

std::vector<std::string> design_objective_names(AbsorberFamily family) {
  std::vector<std::string> n = objective_kind_names();
  for (const std::string& x : families::get(family).objective_names()) n.push_back(x);  // the family's own
  return n;
}

double design_objective_value(const Model& model, const DesignEvaluation& e, const std::string& name) {
  const bool ran = e.status == EvaluationStatus::Exact || e.status == EvaluationStatus::LowerBound;
  if (const auto kind = objective_kind(name)) return ran ? objective_value(model, e.metrics, *kind) : failed_objective(model, *kind);
  if (name == "m3_kg" || name == "m_kg") return added_mass_kg(e.design);
  if (!ran) return std::numeric_limits<double>::max();
  if (name == "residual_deflection_m") return e.metrics.residual_deflection_m;
  if (name == "max_abs_beta_rad" || name == "max_abs_stroke_m") return e.metrics.max_abs_beta_rad;
  if (name == "max_spring_torque_N_m") return e.k22_N_m_per_rad * e.metrics.max_abs_beta_rad;
  throw std::invalid_argument("design_objective_value: unknown objective " + name);
}

std::optional<double> default_hypervolume_reference(const Model& model, const OptimizeOptions& o, const std::string& name) {
  const double T = horizon_after_impact_s(model);
  if (name == "decay_integral_s") {
    const double ratio = model.uncontrolled().peak_endpoint_deflection_m / model.threshold_m();
    return T * ratio * ratio;
  }
  if (const auto kind = objective_kind(name)) return T / objective_scale_s(model, *kind);
  if (name == "m3_kg" || name == "m_kg") return o.bounds.box().upper[0];
  if (name == "residual_deflection_m") return model.uncontrolled().peak_endpoint_deflection_m;
  if (name == "max_abs_beta_rad" || name == "max_abs_stroke_m") return o.constraints.max_abs_beta_rad;
  if (name == "max_spring_torque_N_m") return o.constraints.max_spring_torque_N_m;
  return std::nullopt;
}

bool multi_objective_early_stopping(const OptimizeOptions& o) {
  if (!o.early_stopping || o.constraints.max_abs_beta_rad || o.constraints.max_spring_torque_N_m) return false;
  for (const std::string& n : o.multi.objectives)
    if (n != "attenuation_time_s" && n != "m3_kg" && n != "m_kg") return false;
  return true;
}

}  // namespace absorber
