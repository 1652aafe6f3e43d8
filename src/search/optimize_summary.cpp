// The summary's own questions and its brief report.
#include "absorber/search/optimize.hpp"

#include <cmath>
#include <sstream>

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
  if (d.is_rod()) {
    os << "optimum: m3 = " << d.m3_kg << " kg, c2 = " << d.c2_N_m_s_per_rad << " N m s/rad, rc3 = " << d.rc3_m
       << " m, r = " << d.r_m << " m\n";
  } else {
    const auto& names = variable_names(d.family);
    const std::vector<double> x = design_vector(d);
    os << "optimum (" << to_string(d.family) << "):";
    for (int k = 0; k < 4; ++k) os << (k ? ", " : " ") << names[k] << " = " << x[k];
    os << "\n";
  }
  os << "  t_a = " << optimum.metrics.attenuation.time_s << " s" << (optimum.metrics.attenuation.censored ? " (censored)" : "")
     << ", residual = " << optimum.metrics.residual_deflection_m << " m, peak = "
     << optimum.metrics.peak_endpoint_deflection_m << " m, "
     << (optimum.design.is_rod() ? "max |beta| = " : "max |stroke| = ") << optimum.metrics.max_abs_beta_rad
     << (optimum.design.is_rod() ? " rad\n" : " m\n");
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
