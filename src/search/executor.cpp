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

EvaluationOptions evaluation_options(const OptimizeOptions& o, RunMode mode) {
  switch (mode) {
    case RunMode::Exact: return {false, o.objective, o.constraints};
    case RunMode::MultiObjective: return {multi_objective_early_stopping(o), ObjectiveKind::AttenuationTime, o.constraints};
    case RunMode::Search: break;
  }
  return {o.early_stopping, o.objective, o.constraints};
}

EvaluationOptions search_evaluation_options(const OptimizeOptions& o) { return evaluation_options(o, RunMode::Search); }

LocalRunner::LocalRunner(const SearchModels& models, const OptimizeOptions& options)
    : models_(models), options_(options),
      evaluation_{evaluation_options(options, RunMode::Search), evaluation_options(options, RunMode::Exact),
                  evaluation_options(options, RunMode::MultiObjective)} {
  workspaces_.resize(static_cast<std::size_t>(std::max(1, options.threads)));
}

void LocalRunner::run(const std::vector<RunRequest>& requests, std::size_t offset, std::size_t stride,
                      std::vector<DesignEvaluation>& out) {
  if (out.size() != requests.size()) out.resize(requests.size());
  std::vector<std::size_t> mine;
  for (std::size_t i = offset; i < requests.size(); i += stride) mine.push_back(i);
  for (auto& per_thread : workspaces_)  // workspaces are made here, outside the parallel loop
    while (per_thread.size() < models_.size()) per_thread.emplace_back(models_.at(static_cast<std::uint32_t>(per_thread.size())));
  for (std::size_t i : mine) {  // a wrong index is the caller's bug, not a design's failure
    if (requests[i].model >= models_.size()) throw std::out_of_range("RunRequest::model " + std::to_string(requests[i].model));
    if (static_cast<std::size_t>(requests[i].mode) >= kRunModes)
      throw std::out_of_range("RunRequest::mode " + std::to_string(static_cast<int>(requests[i].mode)));
  }
  const AbsorberDesign& base = models_.nominal->scenario().absorber.design;
  std::vector<AbsorberDesign> designs;  // outside the loop: a malformed request is the caller's bug too
  for (std::size_t i : mine) designs.push_back(options_.bounds.to_design(requests[i].x, base));
  const auto options_of = [&](std::size_t i) -> const EvaluationOptions& { return evaluation_[static_cast<std::size_t>(requests[i].mode)]; };
  if (detail::is_ensemble(models_.nominal->scenario().simulation.integrator)) {
    for (std::size_t mode = 0; mode < kRunModes; ++mode) {  // one ensemble batch per mode (one set of options each)
      std::vector<detail::EnsembleRequest> req;
      std::vector<std::size_t> at;
      for (std::size_t k = 0; k < mine.size(); ++k) {
        if (static_cast<std::size_t>(requests[mine[k]].mode) != mode) continue;
        req.push_back({&models_.at(requests[mine[k]].model), &designs[k], requests[mine[k]].cutoff});
        at.push_back(k);
      }
      if (req.empty()) continue;
      std::vector<DesignEvaluation> got;
      detail::evaluate_on_ensemble(req, evaluation_[mode], static_cast<int>(workspaces_.size()), got);
      for (std::size_t j = 0; j < at.size(); ++j) out[mine[at[j]]] = std::move(got[j]);
    }
    return;
  }
  detail::parallel_runs(
      static_cast<long>(mine.size()), static_cast<int>(workspaces_.size()),
      [&](long k, int thread) {
        const RunRequest& r = requests[mine[static_cast<std::size_t>(k)]];
        out[mine[static_cast<std::size_t>(k)]] =
            evaluate_design(models_.at(r.model), workspaces_[static_cast<std::size_t>(thread)][r.model], designs[static_cast<std::size_t>(k)], r.cutoff,
                           options_of(mine[static_cast<std::size_t>(k)]));
      },
      [&](long k, const std::string& why) {
        const std::size_t i = mine[static_cast<std::size_t>(k)];
        out[i] = failed_evaluation(models_.at(requests[i].model), designs[static_cast<std::size_t>(k)], why, options_of(i).objective);
      });
}

}  // namespace absorber
