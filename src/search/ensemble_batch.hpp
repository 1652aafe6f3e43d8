#pragma once
// The batch evaluator on the ensemble integrator (dynamics/ensemble/): a batch's designs on W
// lanes per thread, each thread refilling its lanes from the one queue, so every core keeps its
// registers full. A design's evaluation does not depend on its lane-mates, the thread count or
// the order (the ensemble's invariant), so the search stays the same with 1 and 2 threads.
#include <exception>
#include <optional>
#include <vector>

#include "absorber/search/objective.hpp"
#include "dynamics/ensemble/ensemble.hpp"

namespace absorber::detail {

// evaluate_design() in its three parts, for the batch drivers.
std::optional<DesignEvaluation> rejected_evaluation(const Model& model, const AbsorberDesign& d, const EvaluationOptions& options);
SimulateOptions evaluation_simulate_options(const Model& model, double cutoff, const EvaluationOptions& options);
DesignEvaluation evaluation_from_result(const Model& model, const AbsorberDesign& d, const SimulationResult& r,
                                        const EvaluationOptions& options);

struct EnsembleRequest {
  const Model* model = nullptr;
  const AbsorberDesign* design = nullptr;
  double cutoff = HUGE_VAL;
};

// out[k] (out sized like req) for every request, on `threads` threads. stats: summed over threads.
void evaluate_on_ensemble(const std::vector<EnsembleRequest>& req, const EvaluationOptions& options, int threads,
                          std::vector<DesignEvaluation>& out, EnsembleStats* stats = nullptr);

// out[k] for every request on the integrator the requests' scenario names: the ensemble's lanes,
// or one design at a time per thread (one workspace per thread: a workspace holds no model
// data, so any request's model runs in it). A design that throws is a failed evaluation.
void evaluate_requests(const std::vector<EnsembleRequest>& req, const EvaluationOptions& options, std::vector<Workspace>& workspaces,
                       std::vector<DesignEvaluation>& out);

// out[k] = evaluate_design(*req[k].model, ws, *req[k].design, req[k].cutoff, options) for requests
// of any models (any state sizes: dynamics/run_batch.hpp groups them), on `threads` threads. Where
// evaluate_design() would throw, errors[k] holds the exception instead (errors sized like req; a
// request whose errors[k] is set on entry is not run).
std::vector<DesignEvaluation> evaluate_runs(const std::vector<EnsembleRequest>& req, const EvaluationOptions& options, int threads,
                                            std::vector<std::exception_ptr>& errors);

}  // namespace absorber::detail
