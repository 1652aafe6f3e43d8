#include "absorber/search/executor.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "search/ensemble_batch.hpp"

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
  for (int t = 0; t < std::max(1, options.threads); ++t) workspaces_.emplace_back(*models.nominal);
}

namespace detail {

std::vector<AbsorberDesign> checked_designs(const std::vector<RunRequest>& requests, const std::vector<std::size_t>& indices,
                                            const SearchModels& models, const DesignBounds& bounds) {
  for (std::size_t i : indices) {
    if (requests[i].model >= models.size()) throw std::out_of_range("RunRequest::model " + std::to_string(requests[i].model));
    if (static_cast<std::size_t>(requests[i].mode) >= kRunModes)
      throw std::out_of_range("RunRequest::mode " + std::to_string(static_cast<int>(requests[i].mode)));
  }
  const AbsorberDesign& base = models.nominal->scenario().absorber.design;
  std::vector<AbsorberDesign> designs;
  designs.reserve(indices.size());
  for (std::size_t i : indices) designs.push_back(bounds.to_design(requests[i].x, base));
  return designs;
}

}  // namespace detail

void LocalRunner::run(const std::vector<RunRequest>& requests, std::size_t offset, std::size_t stride,
                      std::vector<DesignEvaluation>& out) {
  if (out.size() != requests.size()) out.resize(requests.size());
  std::vector<std::size_t> mine;
  for (std::size_t i = offset; i < requests.size(); i += stride) mine.push_back(i);
  const std::vector<AbsorberDesign> designs = detail::checked_designs(requests, mine, models_, options_.bounds);
  for (std::size_t mode = 0; mode < kRunModes; ++mode) {  // one batch per mode (one set of options each)
    std::vector<detail::EnsembleRequest> req;
    std::vector<std::size_t> at;
    for (std::size_t k = 0; k < mine.size(); ++k) {
      if (static_cast<std::size_t>(requests[mine[k]].mode) != mode) continue;
      req.push_back({&models_.at(requests[mine[k]].model), &designs[k], requests[mine[k]].cutoff});
      at.push_back(mine[k]);
    }
    if (req.empty()) continue;
    std::vector<DesignEvaluation> got;
    detail::evaluate_requests(req, evaluation_[mode], workspaces_, got);
    for (std::size_t j = 0; j < at.size(); ++j) out[at[j]] = std::move(got[j]);
  }
}

}  // namespace absorber
