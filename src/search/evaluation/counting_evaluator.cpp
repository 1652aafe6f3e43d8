// The run's counters, kept where every batch passes, and the evaluator stack of a run.
#include "absorber/search/evaluator.hpp"

namespace absorber {

std::vector<DesignEvaluation> CountingEvaluator::evaluate(const std::vector<std::vector<double>>& xs, RunMode mode,
                                                          const std::vector<double>& cutoffs) {
  std::vector<DesignEvaluation> out = inner_->evaluate(xs, mode, cutoffs);
  counts_.simulations += static_cast<long>(out.size()) * inner_->runs_per_design();
  if (mode == RunMode::Exact) return out;
  for (const DesignEvaluation& e : out) {
    if (e.status == EvaluationStatus::Failed) ++counts_.failed;
    if (e.status == EvaluationStatus::Rejected) ++counts_.rejected;
    if (e.status == EvaluationStatus::LowerBound || !e.residual_exact) ++counts_.stopped_early;
  }
  return out;
}

std::unique_ptr<RunEvaluators> make_evaluators(const SearchModels& models, const OptimizeOptions& options) {
  std::shared_ptr<RunExecutor> executor = options.executor;
  if (!executor) executor = std::make_shared<ThreadExecutor>(models, options);
  auto r = std::make_unique<RunEvaluators>();
  std::unique_ptr<Evaluator> search;
  if (options.uncertainty.active()) search = std::make_unique<RobustEvaluator>(executor, models, options);
  else search = std::make_unique<NominalEvaluator>(executor);
  r->search = std::make_unique<CountingEvaluator>(std::move(search), r->counts);
  r->nominal = std::make_unique<CountingEvaluator>(std::make_unique<NominalEvaluator>(executor), r->counts);
  return r;
}

}  // namespace absorber
