#include "absorber/search/executor.hpp"

#include <stdexcept>
#include <string>

#include "search/ensemble_batch.hpp"
#include "search/parallel_runs.hpp"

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
  for (std::size_t i : mine)  // a wrong index is the caller's bug, not a design's failure
    if (requests[i].model >= models_.size()) throw std::out_of_range("RunRequest::model " + std::to_string(requests[i].model));
  const AbsorberDesign& base = models_.nominal->scenario().absorber.design;
  std::vector<AbsorberDesign> designs;  // outside the loop: a malformed request is the caller's bug too
  for (std::size_t i : mine) designs.push_back(options_.bounds.to_design(requests[i].x, base));
  if (detail::is_ensemble(models_.nominal->scenario().simulation.integrator)) {
    std::vector<detail::EnsembleRequest> req;
    for (std::size_t k = 0; k < mine.size(); ++k)
      req.push_back({&models_.at(requests[mine[k]].model), &designs[k], requests[mine[k]].cutoff});
    std::vector<DesignEvaluation> got;
    detail::evaluate_on_ensemble(req, evaluation_, static_cast<int>(workspaces_.size()), got);
    for (std::size_t k = 0; k < mine.size(); ++k) out[mine[k]] = std::move(got[k]);
    return;
  }
  detail::parallel_runs(
      static_cast<long>(mine.size()), static_cast<int>(workspaces_.size()),
      [&](long k, int thread) {
        const RunRequest& r = requests[mine[static_cast<std::size_t>(k)]];
        out[mine[static_cast<std::size_t>(k)]] =
            evaluate_design(models_.at(r.model), workspaces_[static_cast<std::size_t>(thread)][r.model], designs[static_cast<std::size_t>(k)], r.cutoff, evaluation_);
      },
      [&](long k, const std::string& why) {
        const std::size_t i = mine[static_cast<std::size_t>(k)];
        out[i] = failed_evaluation(models_.at(requests[i].model), designs[static_cast<std::size_t>(k)], why, evaluation_.objective);
      });
}

}  // namespace absorber
