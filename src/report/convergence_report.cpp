#include "convergence_report.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/atomic_file.hpp"

namespace absorber {
namespace {

std::string convergence_num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

nlohmann::json convergence_json(const OptimizeSummary& s) {
  if (!s.convergence) return nullptr;
  const ConvergenceVerdict& v = *s.convergence;
  const auto& names = variable_names(s.options.bounds.family);
  nlohmann::json restarts = nlohmann::json::array();
  for (std::size_t k = 0; k < s.restarts.size(); ++k) {
    const RestartOutcome& r = s.restarts[k];
    nlohmann::json design = nlohmann::json::object();
    for (std::size_t j = 0; j < r.x.size() && j < names.size(); ++j) design[names[j]] = r.x[j];
    restarts.push_back({{"restart", k},
                        {"seed", r.seed},
                        {"objective", r.objective},
                        {"design", design},
                        {"evaluations", r.evaluations},
                        {"last_improvement_fraction", r.last_improvement_fraction},
                        {"within_tolerance", r.objective <= v.best_objective + v.objective_tolerance_fraction * std::abs(v.best_objective)}});
  }
  return {{"status", to_string(v.status)},
          {"restarts", restarts},
          {"best_restart", v.best_index},
          {"best_objective", v.best_objective},
          {"worst_objective", v.worst_objective},
          {"objective_tolerance_fraction", v.objective_tolerance_fraction},
          {"within_tolerance", v.within_tolerance},
          {"agreeing_design_spread", v.agreeing_design_spread},
          {"design_spread", v.design_spread},
          {"design_spread_rule", "largest distance between two designs, each variable divided by its box width, over sqrt(free variables)"},
          {"flat", v.flat},
          {"sentence", v.sentence},
          {"advice", v.advice}};
}

std::string convergence_markdown(const OptimizeSummary& s) {
  if (!s.convergence) return "";
  const ConvergenceVerdict& v = *s.convergence;
  std::ostringstream os;
  os << "\n## Would another seed find it?\n\n" << v.sentence << "\n";
  if (!v.advice.empty()) os << "\n" << v.advice << "\n";
  if (s.restarts.size() > 1) {
    const auto& names = variable_names(s.options.bounds.family);
    os << "\n| restart | seed | objective |";
    for (const char* n : names) os << " " << n << " |";
    os << " evaluations |\n|---|---|---|";
    for (std::size_t j = 0; j < names.size(); ++j) os << "---|";
    os << "---|\n";
    for (std::size_t k = 0; k < s.restarts.size(); ++k) {
      const RestartOutcome& r = s.restarts[k];
      os << "| " << k << (static_cast<int>(k) == v.best_index ? " (best)" : "") << " | " << r.seed << " | " << convergence_num(r.objective) << " |";
      for (std::size_t j = 0; j < names.size(); ++j) os << " " << (j < r.x.size() ? convergence_num(r.x[j]) : "") << " |";
      os << " " << r.evaluations << " |\n";
    }
  }
  return os.str();
}

nlohmann::json cross_check_json(const OptimizeSummary& s) {
  if (!s.cross_check) return nullptr;
  const OptimizeSummary::CrossCheck& c = *s.cross_check;
  const auto& names = variable_names(s.options.bounds.family);
  const std::vector<double> x = design_vector(c.optimum.design);
  nlohmann::json design = nlohmann::json::object();
  for (std::size_t j = 0; j < x.size() && j < names.size(); ++j) design[names[j]] = x[j];
  return {{"algorithm", c.algorithm},
          {"objective", c.optimum.objective},
          {"attenuation_time_s", c.optimum.metrics.attenuation.time_s},
          {"design", design},
          {"evaluations", c.evaluations},
          {"simulations", c.simulations},
          {"relative_difference", c.relative_difference},
          {"design_distance", c.design_distance},
          {"found_better", c.found_better},
          {"rule", "found_better: the cross-check's objective more than 1 % below the answer's; same budget and seed"},
          {"sentence", c.sentence}};
}

std::string cross_check_markdown(const OptimizeSummary& s) {
  if (!s.cross_check) return "";
  return "\n**Second opinion** (" + s.cross_check->algorithm + ", " + std::to_string(s.cross_check->evaluations) +
         " evaluations): " + s.cross_check->sentence + "\n";
}

void write_restarts_csv(const std::string& path, const OptimizeSummary& s) {
  write_file_atomically(path, [&](std::ostream& o) {
    const auto& names = variable_names(s.options.bounds.family);
    o << "restart,seed,objective";
    for (const char* n : names) o << "," << n;
    o << ",evaluations,last_improvement_fraction\n";
    o.precision(17);
    for (std::size_t k = 0; k < s.restarts.size(); ++k) {
      const RestartOutcome& r = s.restarts[k];
      o << k << "," << r.seed << "," << r.objective;
      for (std::size_t j = 0; j < names.size(); ++j) o << "," << (j < r.x.size() ? r.x[j] : 0.0);
      o << "," << r.evaluations << "," << r.last_improvement_fraction << "\n";
    }
  });
}

}  // namespace absorber
