#pragma once
// A batch of design evaluations as one batch of runs (dynamics/run_batch.hpp: the ensemble's
// lanes, or one design a thread on a SUNDIALS integrator). A design's evaluation does not depend
// on its lane-mates, the thread count or the order (the ensemble's invariant), so the search
// stays the same with 1 and 2 threads.
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "absorber/search/objective.hpp"
#include "absorber/dynamics/simulate.hpp"

namespace absorber::detail {

// evaluate_design() in its three parts, for the batch drivers.
std::optional<DesignEvaluation> rejected_evaluation(const Model& model, const AbsorberDesign& d, const EvaluationOptions& options);
// The failure text of a design whose evaluation threw: "the evaluation threw: <what>".
std::string evaluation_failure(const std::exception_ptr& e);
SimulateOptions evaluation_simulate_options(const Model& model, double cutoff, const EvaluationOptions& options);
DesignEvaluation evaluation_from_result(const Model& model, const AbsorberDesign& d, const SimulationResult& r,
                                        const EvaluationOptions& options);

struct EnsembleRequest {
  const Model* model = nullptr;
  const AbsorberDesign* design = nullptr;
  double cutoff = HUGE_VAL;
  // The request's own evaluation options (nullptr: the batch's): a batch of many searches'
  // designs (the lockstep rounds, search/compare_lockstep.hpp), each with its search's.
  const EvaluationOptions* options = nullptr;
};

// out[k] = evaluate_design(*req[k].model, ws, *req[k].design, req[k].cutoff, options) for every
// request (any models: dynamics/run_batch.hpp; a request's own options in place of `options`),
// one thread per workspace; the workspaces are the SUNDIALS runs' (kept across a search's
// batches). A design that throws is a failed evaluation.
void evaluate_requests(const std::vector<EnsembleRequest>& req, const EvaluationOptions& options, std::vector<Workspace>& workspaces,
                       std::vector<DesignEvaluation>& out);

// The same on `threads` threads, errors[k] holding the exception where evaluate_design() would
// throw (errors sized like req; a request whose errors[k] is set on entry is not run).
std::vector<DesignEvaluation> evaluate_runs(const std::vector<EnsembleRequest>& req, const EvaluationOptions& options, int threads,
                                            std::vector<std::exception_ptr>& errors);

}  // namespace absorber::detail
