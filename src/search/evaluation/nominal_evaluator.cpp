// A design is one run of the nominal model, wherever the executor runs it.
#include <cmath>

#include "absorber/search/evaluator.hpp"

namespace absorber {

std::vector<DesignEvaluation> NominalEvaluator::evaluate(const std::vector<std::vector<double>>& xs, RunMode mode,
                                                         const std::vector<double>& cutoffs) {
  std::vector<RunRequest> req;
  req.reserve(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) req.push_back({0, xs[i], cutoffs.empty() ? HUGE_VAL : cutoffs[i], mode});
  return executor_->run(req);
}

}  // namespace absorber
