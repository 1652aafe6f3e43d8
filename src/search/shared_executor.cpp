// A search's runs as a context of a run-wide executor (shared_executor.hpp): LocalRunner over the
// search's models and options, kept here because a context outlives the caller's copies.
#include "absorber/search/shared_executor.hpp"

#include <optional>

namespace absorber {

namespace {

class SearchRuns : public LocalRuns {
 public:
  SearchRuns(const Model* model, std::optional<Model> owned, const OptimizeOptions& options)
      : owned_(std::move(owned)), options_(options) {
    options_.executor.reset();  // the context is the executor's, not the other way round
    models_ = search_models(owned_ ? *owned_ : *model, options_);
    runner_.emplace(models_, options_);
  }
  void run(const std::vector<RunRequest>& requests, std::vector<DesignEvaluation>& out) override {
    runner_->run(requests, 0, 1, out);
  }
  AbsorberDesign design(const RunRequest& r) const override {
    return options_.bounds.to_design(r.x, models_.nominal->scenario().absorber.design);
  }

 private:
  std::optional<Model> owned_;
  OptimizeOptions options_;
  SearchModels models_;
  std::optional<LocalRunner> runner_;  // after the models and options it refers to
};

}  // namespace

std::unique_ptr<LocalRuns> search_runs(const Model& model, const OptimizeOptions& options) {
  return std::make_unique<SearchRuns>(&model, std::nullopt, options);
}
std::unique_ptr<LocalRuns> search_runs(Model&& model, const OptimizeOptions& options) {
  return std::make_unique<SearchRuns>(nullptr, std::optional<Model>(std::move(model)), options);
}

}  // namespace absorber
