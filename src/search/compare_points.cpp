// A point of absorber-compare's sweeps and searches, and the travel budget's rule (compare_points.hpp).
#include "search/compare_points.hpp"

#include <algorithm>
#include <sstream>

namespace absorber::detail {

namespace {

std::string coordinate_text(double v, const std::string& unit) {
  std::ostringstream os;
  os.precision(3);
  os << v << " " << unit;
  return os.str();
}

}  // namespace

std::optional<double> tighter(std::optional<double> a, std::optional<double> b) {
  if (a && b) return std::min(*a, *b);
  return a ? a : b;
}

void check_budget(ComparisonPoint& p, const std::optional<double>& limit, const std::string& unit) {
  if (!limit || !p.ok || !p.infeasible.empty() || !(p.max_abs_coordinate > *limit)) return;
  p.infeasible = (unit == "m" ? "travel " : "swing ") + coordinate_text(p.max_abs_coordinate, unit) + " over the budget of " +
                 coordinate_text(*limit, unit);
}

ComparisonPoint point_from(double x, const Model& model, bool ok, const std::string& failure, const Metrics& m) {
  ComparisonPoint p;
  p.x = x;
  p.uncontrolled_peak_m = model.uncontrolled().peak_endpoint_deflection_m;
  p.ok = ok;
  p.failure = failure;
  if (!ok) return p;
  p.attenuation_time_s = m.attenuation.time_s;
  p.censored = m.attenuation.censored;
  p.reduction_10_s = m.reductions[2].time_s;
  p.reduction_10_censored = m.reductions[2].censored;
  p.peak_m = m.peak_endpoint_deflection_m;
  p.max_abs_coordinate = m.max_abs_beta_rad;
  return p;
}
ComparisonPoint point_from(double x, const Model& model, const DesignEvaluation& e) {
  ComparisonPoint p = point_from(x, model, e.status != EvaluationStatus::Failed && e.status != EvaluationStatus::Rejected,
                                 e.reason, e.metrics);
  p.design = e.design;
  if (p.ok && !e.feasible) {
    std::ostringstream os;
    os.precision(3);
    os << "the search found no design within the constraints (total normalised violation " << e.violations.total() << ")";
    p.infeasible = os.str();
  }
  return p;
}

}  // namespace absorber::detail
