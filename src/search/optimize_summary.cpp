// The summary's own questions and its brief report.
#include "absorber/search/optimize.hpp"

#include <cmath>
#include <sstream>

#include "model/families/family.hpp"

namespace absorber {

bool OptimizeSummary::absorber_engages(double beta0_rad) const {
  return optimum.metrics.max_abs_beta_rad > 10.0 * std::abs(beta0_rad);
}

std::string OptimizeSummary::BriefReport() const {
  std::ostringstream os;
  os.precision(6);
  if (nothing_to_attenuate) {
    os << "Nothing to attenuate: the uncontrolled endpoint peak is already below the threshold, so no search was run.\n";
    os << "The absorber " << (optimum.metrics.max_abs_beta_rad > 10.0 * std::abs(beta0_rad_) ? "engages" : "does not engage")
       << " at this amplitude (max |beta| " << optimum.metrics.max_abs_beta_rad << " rad from beta0 " << beta0_rad_
       << " rad).\n";
  }
  const auto& d = optimum.design;
  const families::Family& family = families::of(d);
  const std::vector<double> x = design_vector(d);
  const auto& vars = family.variables();
  if (family.own_columns()) {  // the rod's layout: each variable under its symbol, with its unit
    os << "optimum:";
    for (std::size_t k = 0; k < vars.size(); ++k) os << (k ? ", " : " ") << vars[k].short_name() << " = " << x[k] << " " << vars[k].unit;
  } else {
    os << "optimum (" << family.name() << "):";
    for (std::size_t k = 0; k < vars.size(); ++k) os << (k ? ", " : " ") << vars[k].name << " = " << x[k];
  }
  os << "\n";
  os << "  t_a = " << optimum.metrics.attenuation.time_s << " s" << (optimum.metrics.attenuation.censored ? " (censored)" : "")
     << ", residual = " << optimum.metrics.residual_deflection_m << " m, peak = "
     << optimum.metrics.peak_endpoint_deflection_m << " m, max |" << family.coordinate_symbol()
     << "| = " << optimum.metrics.max_abs_beta_rad << " " << family.coordinate_unit() << "\n";
  if (multi) {
    os << "  multi-objective (";
    for (std::size_t k = 0; k < multi->objectives.size(); ++k) os << (k ? ", " : "") << multi->objectives[k];
    os << "): " << multi->archive.size() << " designs on the front, hypervolume " << multi->hypervolume
       << "; the optimum above is its knee (pareto.csv has them all)\n";
  } else {
    os << "  PSO best " << pso_best.objective << " s, polish (" << to_string(options.polish.algorithm) << ", "
       << polish_result << ") gained " << polish_gain_s << " s\n";
  }
  if (benefit) os << "  " << benefit->message << "\n";
  if (modal_convergence) os << "  " << modal_convergence->message << "\n";
  if (convergence) os << "  " << convergence->sentence << (convergence->advice.empty() ? "" : " " + convergence->advice) << "\n";
  if (cross_check) os << "  Second opinion: " << cross_check->sentence << "\n";
  os << "  paper's optimum in this model: t_a = " << paper_optimum.metrics.attenuation.time_s
     << " s, residual = " << paper_optimum.metrics.residual_deflection_m << " m (paper: 2.3 s, 0.005 m)\n";
  os << "  " << simulations << " simulations (" << stopped_early << " stopped early, " << failed << " failed, " << rejected
     << " rejected), " << wall_time_s << " s on " << options.threads << " thread(s), stop: " << stop_reason << "\n";
  return os.str();
}

}  // namespace absorber
