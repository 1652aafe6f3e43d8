// A design is K runs, one per scenario of the robust search, reduced to its statistic.
#include <cmath>

#include "absorber/search/evaluator.hpp"

namespace absorber {

std::vector<DesignEvaluation> RobustEvaluator::evaluate(const std::vector<std::vector<double>>& xs, RunMode mode,
                                                        const std::vector<double>&) {
  const std::size_t k = models_.scenarios.size();
  std::vector<RunRequest> req;
  req.reserve(xs.size() * k);
  for (const auto& x : xs)
    for (std::size_t s = 0; s < k; ++s) req.push_back({static_cast<std::uint32_t>(1 + s), x, HUGE_VAL, mode});
  const std::vector<DesignEvaluation> runs = executor_->run(req);
  const EvaluationOptions eo = evaluation_options(options_, mode);
  std::vector<DesignEvaluation> out;
  out.reserve(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const std::vector<DesignEvaluation> mine(runs.begin() + static_cast<long>(i * k), runs.begin() + static_cast<long>((i + 1) * k));
    out.push_back(reduce_runs(models_.scenarios, mine, eo, options_.robust));
  }
  return out;
}

}  // namespace absorber
