#pragma once
// A point of absorber-compare's sweeps and searches from a run's outcome, and the travel budget's
// rule (compare.hpp). Internal to the search layer: compare.cpp calls it.
#include <optional>
#include <string>

#include "absorber/search/compare.hpp"

namespace absorber::detail {

// The tighter of a budget and the bounds file's own limit of the same coordinate.
std::optional<double> tighter(std::optional<double> a, std::optional<double> b);
// A point whose measured largest coordinate exceeds the limit breaks the budget: said, not hidden.
void check_budget(ComparisonPoint& p, const std::optional<double>& limit, const std::string& unit);
// One point from a run's outcome: ok (with its metrics) or the reason it failed.
ComparisonPoint point_from(double x, const Model& model, bool ok, const std::string& failure, const Metrics& m);
// A search's optimum: infeasible when the search found no design within its constraints.
ComparisonPoint point_from(double x, const Model& model, const DesignEvaluation& e);

}  // namespace absorber::detail
