#include "absorber/search/executor.hpp"

#include <omp.h>

#include <exception>
#include <stdexcept>

namespace absorber {

SearchModels search_models(const Model& nominal, const OptimizeOptions& o) {
  SearchModels m;
  m.nominal = &nominal;
  if (o.uncertainty.active())
    m.scenarios = build_scenario_models(nominal, draw_scenarios(o.uncertainty, nominal.scenario(), o.uncertainty.samples, o.uncertainty.seed));
  return m;
}

EvaluationOptions search_evaluation_options(const OptimizeOptions& o) { return {o.early_stopping, o.objective, o.constraints}; }

LocalRunner::LocalRunner(const SearchModels& models, const OptimizeOptions& options)
    : models_(models), options_(options), evaluation_(search_evaluation_options(options)) {
  workspaces_.resize(static_cast<std::size_t>(std::max(1, options.threads)));
}

void LocalRunner::run(const std::vector<RunRequest>& requests, std::size_t offset, std::size_t stride,
                      std::vector<DesignEvaluation>& out) {
  if (out.size() != requests.size()) out.resize(requests.size());
  std::vector<std::size_t> mine;
  for (std::size_t i = offset; i < requests.size(); i += stride) mine.push_back(i);
  for (auto& per_thread : workspaces_)  // workspaces are made here, outside the parallel loop
    while (per_thread.size() < models_.size()) per_thread.emplace_back(models_.at(static_cast<std::uint32_t>(per_thread.size())));
  std::exception_ptr error;
  const long n = static_cast<long>(mine.size());
  const AbsorberDesign& base = models_.nominal->scenario().absorber.design;
#pragma omp parallel for num_threads(static_cast<int>(workspaces_.size())) schedule(dynamic, 1)
  for (long k = 0; k < n; ++k) {
    const std::size_t i = mine[static_cast<std::size_t>(k)];
    const RunRequest& r = requests[i];
    try {
      if (r.model >= models_.size()) throw std::out_of_range("RunRequest::model " + std::to_string(r.model));
      Workspace& ws = workspaces_[static_cast<std::size_t>(omp_get_thread_num())][r.model];
      out[i] = evaluate_design(models_.at(r.model), ws, options_.bounds.to_design(r.x, base), r.cutoff, evaluation_);
    } catch (...) {
#pragma omp critical(absorber_runner_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace absorber
