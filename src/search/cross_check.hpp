#pragma once
// The second opinion of a search (OptimizeOptions::cross_check), run by optimize() after the answer.
#include <atomic>
#include <functional>
#include <optional>

#include "absorber/search/convergence.hpp"
#include "absorber/search/optimize.hpp"

namespace absorber::detail {

// The cross-check is "better" or "agrees" by this share of the answer's objective: the
// convergence verdict's tolerance.
inline constexpr double kCrossCheckTolerance = kObjectiveToleranceFraction;

// nullopt when the cross-check was interrupted.
std::optional<OptimizeSummary::CrossCheck> cross_check(const Model& model, const OptimizeOptions& options, const OptimizeSummary& answer,
                                                       const std::function<void(const OptimizeProgress&)>& progress,
                                                       const std::atomic<bool>* stop);

}  // namespace absorber::detail
