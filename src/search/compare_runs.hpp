#pragma once
// The runs of absorber-compare as contexts of a run-wide executor (shared_executor.hpp): a
// family's search (its bounds with the mass pinned) and a sweep (every built absorber on every
// scenario of the sweep). The driving process builds them and their descriptions; a worker
// process builds the same runs from a description (comparison_runs(), compare.hpp, defined here).
// Internal to the search layer: compare.cpp calls it.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absorber/search/compare.hpp"
#include "absorber/search/shared_executor.hpp"

namespace absorber::detail {

// The family's search at one added mass: its bounds with the mass pinned (the PSO and the
// polish move the other three variables), none of the report's companion runs, the largest
// coordinate limited to `limit`, which every caller has already tightened with the bounds file's
// own limit (nullopt: neither has one).
OptimizeOptions pinned(const OptimizeProblem& p, double mass_kg, const ComparisonOptions& o, std::optional<double> limit);

// The description of family f's search on `scenario` (the one its model was built from).
std::string search_context(std::size_t family, double mass_kg, std::optional<double> limit, const Scenario& scenario);

// The description of every job's search as one context in lockstep (LockstepRuns,
// compare_lockstep.hpp: search k is job k's; a job with no search has none). A worker builds
// every search's model from it, on the study's threads.
struct SearchJob;
std::string lockstep_context(const std::vector<SearchJob>& jobs);

// A sweep's runs: request i names the scenario (model) and, in x[0], the family whose built
// design runs on it, one full run (SimulateOptions{}) on a fresh workspace. A run that throws
// comes back Rejected with the exception's words as its reason; a failed run Failed.
class SweepRuns : public LocalRuns {
 public:
  // Every scenario that is given is built (threads at a time); designs: each family's built
  // absorber (nullopt: none).
  SweepRuns(const std::vector<std::optional<Scenario>>& scenarios, std::vector<std::optional<AbsorberDesign>> designs, int threads);
  void run(const std::vector<RunRequest>& requests, std::vector<DesignEvaluation>& out) override;
  AbsorberDesign design(const RunRequest& request) const override;
  const Model* model(std::size_t i) const { return models_[i] ? &*models_[i] : nullptr; }
  const std::string& failure(std::size_t i) const { return failures_[i]; }
  // The description a worker builds the same runs from.
  std::string context() const;

 private:
  std::vector<std::optional<Scenario>> scenarios_;
  std::vector<std::optional<Model>> models_;
  std::vector<std::string> failures_;  // a scenario that could not be built
  std::vector<std::optional<AbsorberDesign>> designs_;
  int threads_ = 1;
};

}  // namespace absorber::detail
