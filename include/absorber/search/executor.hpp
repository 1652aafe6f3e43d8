#pragma once
// Where the search's runs happen. By default on this process's OpenMP threads; an
// executor set in OptimizeOptions::executor takes every batch of the search and the polish
// instead (the MPI executor of apps/ spreads them over the ranks). The searches see only results.
//
// A run names its model by index: 0 the nominal model, 1..K the robust search's scenarios in
// order; every process builds the same models from the same bounds file (search_models()).
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "absorber/search/optimize.hpp"

namespace absorber {

// How a run is made. Search: the search's settings (early stopping as the options say, cutoffs
// honoured); Exact: the whole horizon, no early stop (the reported optimum, the fronts' points);
// MultiObjective: the multi-objective search's (the settled stop only where it leaves every
// objective exact, multi_objective_early_stopping(); never a cutoff).
enum class RunMode : std::uint8_t { Search = 0, Exact = 1, MultiObjective = 2 };
inline constexpr std::size_t kRunModes = 3;
// The evaluation options of a run in that mode.
EvaluationOptions evaluation_options(const OptimizeOptions& options, RunMode mode);

struct RunRequest {
  std::uint32_t model = 0;
  std::vector<double> x;  // the family's four variables (DesignBounds::to_design)
  double cutoff = HUGE_VAL;
  RunMode mode = RunMode::Search;
};

class RunExecutor {
 public:
  virtual ~RunExecutor() = default;
  // out[i] is the run of requests[i] with the search's evaluation options: the same numbers as
  // evaluate_design() on this process, wherever it ran.
  virtual std::vector<DesignEvaluation> run(const std::vector<RunRequest>& requests) = 0;
};

// The models a search's runs refer to: the nominal one, then the robust search's scenarios.
// Built the same way on every process (the scenarios drawn from the bounds file's seed).
struct SearchModels {
  const Model* nominal = nullptr;
  std::vector<Model> scenarios;
  const Model& at(std::uint32_t index) const { return index == 0 ? *nominal : scenarios[index - 1]; }
  std::size_t size() const { return 1 + scenarios.size(); }
};
SearchModels search_models(const Model& nominal, const OptimizeOptions& options);
// The evaluation options of the search's runs (early stopping as the options say):
// evaluation_options(options, RunMode::Search).
EvaluationOptions search_evaluation_options(const OptimizeOptions& options);

namespace detail {
// The designs of requests[i] for every i in `indices`, once every one's model and mode is checked:
// a wrong index is the caller's bug (std::out_of_range before any design is built), not a design's
// failure. LocalRunner and absorber-compare's lockstep rounds both take their designs from here.
std::vector<AbsorberDesign> checked_designs(const std::vector<RunRequest>& requests, const std::vector<std::size_t>& indices,
                                            const SearchModels& models, const DesignBounds& bounds);
}  // namespace detail

// Runs requests on this process's threads (a batch per run mode, search/ensemble_batch.hpp). Both
// the default path and each MPI rank use it.
class LocalRunner {
 public:
  LocalRunner(const SearchModels& models, const OptimizeOptions& options);
  // Fills out[i] for the requests with i % stride == offset.
  void run(const std::vector<RunRequest>& requests, std::size_t offset, std::size_t stride, std::vector<DesignEvaluation>& out);

 private:
  const SearchModels& models_;
  const OptimizeOptions& options_;
  std::array<EvaluationOptions, kRunModes> evaluation_;  // by RunMode
  std::vector<Workspace> workspaces_;  // a thread's, for any model (a workspace holds no model data)
};

// LocalRunner as an executor: every request on this process's threads (the default).
class ThreadExecutor : public RunExecutor {
 public:
  ThreadExecutor(const SearchModels& models, const OptimizeOptions& options) : local_(models, options) {}
  std::vector<DesignEvaluation> run(const std::vector<RunRequest>& requests) override {
    std::vector<DesignEvaluation> out;
    local_.run(requests, 0, 1, out);
    return out;
  }

 private:
  LocalRunner local_;
};

}  // namespace absorber
