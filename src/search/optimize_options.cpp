// OptimizeOptions::IsValid: the options' rules, checked once before a run.
#include "absorber/search/optimize.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "absorber/core/error.hpp"
#include "absorber/search/algorithm.hpp"
#include "model/families/family.hpp"
#include "absorber/search/search_rules.hpp"
#include "core/json_reader.hpp"

namespace absorber {

bool OptimizeOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& field, const std::string& value, const std::string& rule) {
    if (error) *error = "OptimizeOptions::" + field + " = " + value + ": " + rule;
    return false;
  };
  std::string pso_error;
  if (!pso.IsValid(&pso_error)) {
    if (error) *error = pso_error;
    return false;
  }
  if (threads < 1) return bad("threads", std::to_string(threads), "must be >= 1");
  if (!kRestartsRule.accepts(restarts)) return bad("restarts", std::to_string(restarts), kRestartsRule.text());
  if (restarts > 1 && multi.active())
    return bad("restarts", std::to_string(restarts), "restarts are of the single-objective search: 1 with objectives");
  if (!algorithm_registered(algorithm)) return bad("algorithm", algorithm, "not a registered search algorithm (" + algorithm_name_list() + ")");
  if (!cross_check.empty()) {
    if (const std::string why = cross_check_refusal(cross_check, algorithm, pso, bounds.box()); !why.empty())
      return bad("cross_check", cross_check, why);
    if (uncertainty.auto_samples)
      return bad("cross_check", cross_check, "not with uncertainty.samples \"auto\" (each round is a search of its own)");
    if (multi.active()) return bad("cross_check", cross_check, "a cross-check is of the single-objective search: none with objectives");
    if (checkpoint || !resume.is_null())
      return bad("cross_check", cross_check, "a checkpoint holds one search: no cross-check with --checkpoint or --resume");
  }
  // Every evaluation is kept for the reports (evaluations.csv, the fronts): bounded work and memory.
  if (const double n = static_cast<double>(restarts) * pso.swarm_size * (static_cast<double>(pso.iterations) + 1.0); n > kMaxEvaluations)
    return bad("restarts x pso.swarm_size x (pso.iterations + 1)", detail::show(n),
               "must be <= " + detail::show(kMaxEvaluations) + " (every evaluation is kept for the reports)");
  // One range per variable of the family, in its order (DesignBounds::ranges).
  const families::Family& family = families::get(bounds.family);
  if (bounds.ranges.size() != family.variables().size())
    return bad("bounds.ranges", std::to_string(bounds.ranges.size()) + " ranges",
               "one per variable of the family " + family.name() + ": " + std::to_string(family.variables().size()));
  const Box b = bounds.box();
  std::size_t free = 0;
  for (std::size_t j = 0; j < b.dim(); ++j) {
    if (!std::isfinite(b.lower[j]) || !std::isfinite(b.upper[j]) || !(b.lower[j] <= b.upper[j]))
      return bad("bounds." + family.variables()[j].name, detail::show(b.lower[j]) + ".." + detail::show(b.upper[j]),
                 "must be finite with lower <= upper (equal: a fixed variable)");
    if (b.lower[j] < b.upper[j]) ++free;
  }
  if (free == 0) return bad("bounds", "every variable fixed", "at least one variable must have lower < upper: nothing to search");
  if (polish.max_evaluations < 0) return bad("polish.max_evaluations", std::to_string(polish.max_evaluations), "must be >= 0");
  if (!(polish.initial_step_fraction > 0.0 && polish.initial_step_fraction <= 0.5))
    return bad("polish.initial_step_fraction", detail::show(polish.initial_step_fraction), "must be in (0, 0.5]");
  if (!(polish.xtol_rel > 0.0)) return bad("polish.xtol_rel", detail::show(polish.xtol_rel), "must be > 0");
  if (uncertainty.active()) {
    if (multi.active()) return bad("uncertainty", "with objectives", "a robust multi-objective search is not built: one objective");
    if (uncertainty.samples > 4096) return bad("uncertainty.samples", std::to_string(uncertainty.samples), "must be <= 4096");
    if (!(robust.alpha >= 0.0 && robust.alpha < 1.0)) return bad("robust.alpha", detail::show(robust.alpha), "must be in [0, 1)");
    if (uncertainty.validation_samples < 0) return bad("uncertainty.validation_samples", std::to_string(uncertainty.validation_samples), "must be >= 0");
    if (uncertainty.auto_samples) {
      if (uncertainty.validation_samples < 1)
        return bad("uncertainty.validation_samples", std::to_string(uncertainty.validation_samples), "must be >= 1 with samples \"auto\" (the rounds stop on it)");
      if (!uncertainty.scenarios.empty()) return bad("uncertainty.samples", "auto", "needs ranges to draw from, not an explicit list");
      if (uncertainty.auto_max_samples < uncertainty.samples || uncertainty.auto_max_samples > 4096)
        return bad("uncertainty.auto_max_samples", std::to_string(uncertainty.auto_max_samples), "must be in [samples, 4096]");
      if (!(uncertainty.auto_tolerance > 0.0 && uncertainty.auto_tolerance < 1.0))
        return bad("uncertainty.auto_tolerance", detail::show(uncertainty.auto_tolerance), "must be in (0, 1)");
    }
  }
  if (!multi.objectives.empty()) {
    if (multi.objectives.size() > 3)
      return bad("multi.objectives", std::to_string(multi.objectives.size()) + " names", "one, two or three objectives");
    const std::vector<std::string> allowed = design_objective_names(bounds.family);
    for (std::size_t k = 0; k < multi.objectives.size(); ++k) {
      const std::string& n = multi.objectives[k];
      if (std::find(allowed.begin(), allowed.end(), n) == allowed.end())
        return bad("multi.objectives[" + std::to_string(k) + "]", n, "not an objective of family " + to_string(bounds.family));
      for (std::size_t j = 0; j < k; ++j)
        if (multi.objectives[j] == n) return bad("multi.objectives[" + std::to_string(k) + "]", n, "named twice");
    }
    if (!multi.reference.empty() && multi.reference.size() != multi.objectives.size())
      return bad("multi.reference", std::to_string(multi.reference.size()) + " values", "one per objective or none");
    if (multi.archive_size < 2) return bad("multi.archive_size", std::to_string(multi.archive_size), "must be >= 2");
    if (!(multi.mutation_fraction >= 0.0 && multi.mutation_fraction <= 1.0))
      return bad("multi.mutation_fraction", detail::show(multi.mutation_fraction), "must be in [0, 1]");
  }
  return true;
}

}  // namespace absorber
