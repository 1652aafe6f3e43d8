#pragma once
// One evaluation interface for every phase of a run (as pagmo's batch evaluators are for its
// algorithms): the search, the polish, the multi-objective search and its front's polish, the
// re-runs of the bests and of the fronts' points, the classical tunings and the active bounds all
// hand a batch of designs (the family's variables) to one Evaluator built once per run:
//
//   CountingEvaluator          the run's counters (simulations, failed, rejected, stopped early)
//     NominalEvaluator         a design is one run of the nominal model      } through a RunExecutor:
//     or RobustEvaluator       or K runs, reduced to the robust statistic    } threads or MPI ranks
//
// make_evaluators() builds that stack from the options (their executor, or this process's
// threads). An evaluator of another kind (a cluster queue, a surrogate) implements Evaluator.
#include <cstddef>
#include <memory>
#include <vector>

#include "absorber/search/executor.hpp"

namespace absorber {

class Evaluator {
 public:
  virtual ~Evaluator() = default;
  // out[i] evaluates the design at xs[i] in `mode`. cutoffs: empty or one per design; a design
  // worse than its cutoff may come back as a lower bound (status LowerBound), +inf: exact.
  virtual std::vector<DesignEvaluation> evaluate(const std::vector<std::vector<double>>& xs, RunMode mode,
                                                 const std::vector<double>& cutoffs = {}) = 0;
  // The simulations one design costs (K for a robust evaluator).
  virtual long runs_per_design() const = 0;
};

// Each design one run of model 0 (the nominal one) through the executor.
class NominalEvaluator : public Evaluator {
 public:
  explicit NominalEvaluator(std::shared_ptr<RunExecutor> executor) : executor_(std::move(executor)) {}
  std::vector<DesignEvaluation> evaluate(const std::vector<std::vector<double>>& xs, RunMode mode,
                                         const std::vector<double>& cutoffs = {}) override;
  long runs_per_design() const override { return 1; }

 private:
  std::shared_ptr<RunExecutor> executor_;
};

// Each design run in the K scenarios (models 1..K of SearchModels) through the executor, and
// reduced as RobustBatchEvaluator does (reduce_runs): a statistic has no per-run bound, so no
// cutoff reaches the runs.
class RobustEvaluator : public Evaluator {
 public:
  // With exclude_absorber_footprint the runs are on this process's threads (each design's models
  // are its own): refused with an executor of another kind (mpirun), InputError.
  RobustEvaluator(std::shared_ptr<RunExecutor> executor, const SearchModels& models, const OptimizeOptions& options);
  std::vector<DesignEvaluation> evaluate(const std::vector<std::vector<double>>& xs, RunMode mode,
                                         const std::vector<double>& cutoffs = {}) override;
  long runs_per_design() const override { return static_cast<long>(models_.scenarios.size()); }

 private:
  std::shared_ptr<RunExecutor> executor_;
  const SearchModels& models_;
  const OptimizeOptions& options_;
  std::optional<ScenarioPlacement> placement_;
};

// The counters of a run's simulations and of its search's evaluations' outcomes.
struct RunCounts {
  long simulations = 0, failed = 0, rejected = 0, stopped_early = 0;
};

// Counts what passes through another evaluator into `counts`: every run of every mode in
// `simulations`; the outcome (failed, rejected, stopped early) of the search's evaluations (modes
// Search and MultiObjective: the designs the search saw). An Exact run re-measures a design in
// full and adds only its simulations.
class CountingEvaluator : public Evaluator {
 public:
  CountingEvaluator(std::unique_ptr<Evaluator> inner, RunCounts& counts) : inner_(std::move(inner)), counts_(counts) {}
  std::vector<DesignEvaluation> evaluate(const std::vector<std::vector<double>>& xs, RunMode mode,
                                         const std::vector<double>& cutoffs = {}) override;
  long runs_per_design() const override { return inner_->runs_per_design(); }

 private:
  std::unique_ptr<Evaluator> inner_;
  RunCounts& counts_;
};

// The evaluators of one run, over one executor and one set of counters: the search's (nominal,
// or robust with uncertainty) and the nominal model's (the same in a nominal run; in a robust
// run the fronts' and the classical tunings' re-runs, which describe the nominal scenario).
struct RunEvaluators {
  RunCounts counts;  // add() here the runs made outside the evaluators (other models)
  std::unique_ptr<CountingEvaluator> search, nominal;
  void add(long simulations) { counts.simulations += simulations; }
};
// options.executor, or without one a ThreadExecutor on options.threads. `models` and `options`
// must outlive the result.
std::unique_ptr<RunEvaluators> make_evaluators(const SearchModels& models, const OptimizeOptions& options);

}  // namespace absorber
