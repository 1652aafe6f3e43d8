#pragma once
// absorber-compare's searches (a family at an added mass, a damping ratio, a budget, a map cell)
// are independent of each other: the study plans them all, runs them here, then reads their
// optima in its own order. On the ensemble integrator they run in lockstep (compare_lockstep.hpp:
// a round's batches of one family and limit share the registers' lanes, so a 20-design PSO batch
// or a polish step's single design no longer leaves most lanes idle). Otherwise side by side, a
// search per thread (the last one's batches on the idle threads too). A search's numbers do not
// depend on where its batches ran, so the results are those of the searches one after another.
// Under the study's run-wide executor (mpirun) the lockstep's searches are one context (every
// search's model built by every rank from its description) and a round one batch of it, which the
// ranks share; a search off the lockstep (a SUNDIALS integrator, a robust search) goes one after
// another, each its own context. Internal to the search layer: compare.cpp calls it.
#include <cstddef>
#include <exception>
#include <functional>
#include <optional>
#include <vector>

#include "absorber/search/compare.hpp"

namespace absorber::detail {

// One search of the study: family `family` at mass_kg on `scenario`, its largest coordinate
// limited to `limit` (already the tighter of a budget and the bounds file's own).
struct SearchJob {
  std::size_t family = 0;
  Scenario scenario;
  const Model* model = nullptr;  // the study's model of `scenario`; none: built in the job
  double mass_kg = 0.0;
  std::optional<double> limit;
  bool search = true;  // false: only the model (a step that needs no search)
  // The outcome: the model built in the job (when none was given), the search's summary, or
  // what the build or the search threw.
  std::optional<Model> built;
  std::optional<OptimizeSummary> summary;
  std::exception_ptr error;
  const Model& used_model() const { return built ? *built : *model; }
};

// Every job's search (problem and options the study's); done(k) on the calling thread as job k
// ends, in the order they end.
void run_searches(const ComparisonProblem& problem, const ComparisonOptions& options, std::vector<SearchJob>& jobs,
                  const std::function<void(std::size_t)>& done);

}  // namespace absorber::detail
