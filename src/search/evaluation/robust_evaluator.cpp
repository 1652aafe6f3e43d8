// A design is K runs, one per scenario of the robust search, reduced to its statistic.
#include <cmath>

#include "absorber/core/error.hpp"
#include "absorber/search/evaluator.hpp"

namespace absorber {

RobustEvaluator::RobustEvaluator(std::shared_ptr<RunExecutor> executor, const SearchModels& models, const OptimizeOptions& options)
    : executor_(std::move(executor)), models_(models), options_(options) {
  const UncertaintyOptions& u = options.uncertainty;
  if (!u.exclude_absorber_footprint) return;
  // Each design's scenarios are its own models, built where it runs: not spread over MPI ranks.
  if (options.executor)
    throw InputError("/uncertainty/impact_position_m/exclude_absorber_footprint", "true",
                     "is not built under mpirun (each design's impact positions are its own): run on threads, or drop the flag");
  placement_ = footprint_placement(*models.nominal, u, draw_scenarios(u, models.nominal->scenario(), u.samples, u.seed));
}

std::vector<DesignEvaluation> RobustEvaluator::evaluate(const std::vector<std::vector<double>>& xs, RunMode mode,
                                                        const std::vector<double>&) {
  const std::size_t k = models_.scenarios.size();
  const EvaluationOptions eo = evaluation_options(options_, mode);
  std::vector<DesignEvaluation> out;
  out.reserve(xs.size());
  if (placement_) {  // each design at its own impact positions, on this process's threads
    const AbsorberDesign& base = models_.nominal->scenario().absorber.design;
    std::vector<AbsorberDesign> designs;
    for (const auto& x : xs) designs.push_back(options_.bounds.to_design(x, base));
    const PlacedRuns placed = placed_runs(*placement_, models_.scenarios, designs, eo, options_.threads);
    for (std::size_t i = 0; i < xs.size(); ++i) out.push_back(reduce_runs(placed.models[i], placed.runs[i], eo, options_.robust));
    return out;
  }
  std::vector<RunRequest> req;
  req.reserve(xs.size() * k);
  for (const auto& x : xs)
    for (std::size_t s = 0; s < k; ++s) req.push_back({static_cast<std::uint32_t>(1 + s), x, HUGE_VAL, mode});
  const std::vector<DesignEvaluation> runs = executor_->run(req);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const std::vector<DesignEvaluation> mine(runs.begin() + static_cast<long>(i * k), runs.begin() + static_cast<long>((i + 1) * k));
    out.push_back(reduce_runs(models_.scenarios, mine, eo, options_.robust));
  }
  return out;
}

}  // namespace absorber
