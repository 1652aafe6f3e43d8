#include "search/ensemble_batch.hpp"

#include <exception>
#include <string>

#include "dynamics/run_batch.hpp"

namespace absorber::detail {

namespace {

// A request's evaluation options: its own, else the batch's.
const EvaluationOptions& options_of(const EnsembleRequest& r, const EvaluationOptions& batch) { return r.options ? *r.options : batch; }

// evaluate_design()'s parts as a batch's items: a rejected design is never run; errors go to failed.
BatchItems evaluation_items(const std::vector<EnsembleRequest>& req, const std::vector<long>& at, const EvaluationOptions& options,
                            std::vector<DesignEvaluation>& out, const std::function<void(long, std::exception_ptr)>& failed) {
  const auto request = [&req, &at](long k) -> const EnsembleRequest& { return req[static_cast<std::size_t>(at[static_cast<std::size_t>(k)])]; };
  const auto slot = [&out, &at](long k) -> DesignEvaluation& { return out[static_cast<std::size_t>(at[static_cast<std::size_t>(k)])]; };
  BatchItems items;
  items.count = static_cast<long>(at.size());
  items.shape = [&options, request](long k) {
    const EnsembleRequest& r = request(k);
    return shape_of(*r.model, *r.design, evaluation_simulate_options(*r.model, r.cutoff, options_of(r, options)));
  };
  items.spec = [&options, request, slot](long k) -> std::optional<RunSpec> {
    const EnsembleRequest& r = request(k);
    const EvaluationOptions& o = options_of(r, options);
    if (auto rejected = rejected_evaluation(*r.model, *r.design, o)) {
      slot(k) = std::move(*rejected);
      return std::nullopt;
    }
    return RunSpec{r.model, *r.design, evaluation_simulate_options(*r.model, r.cutoff, o)};
  };
  items.done = [&options, request, slot](long k, SimulationResult&& res) {
    const EnsembleRequest& r = request(k);
    slot(k) = evaluation_from_result(*r.model, *r.design, res, options_of(r, options));
  };
  items.failed = failed;
  return items;
}

}  // namespace

// One text wherever the batch ran (evaluate_requests(), the lockstep rounds).
std::string evaluation_failure(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return std::string("the evaluation threw: ") + x.what();
  } catch (...) {
    return "the evaluation threw an unknown exception";
  }
}

void evaluate_requests(const std::vector<EnsembleRequest>& req, const EvaluationOptions& options, std::vector<Workspace>& workspaces,
                       std::vector<DesignEvaluation>& out) {
  out.resize(req.size());
  if (req.empty()) return;
  std::vector<long> at(req.size());
  for (std::size_t i = 0; i < req.size(); ++i) at[i] = static_cast<long>(i);
  const BatchItems items = evaluation_items(req, at, options, out, [&](long i, std::exception_ptr e) {
    const EnsembleRequest& r = req[static_cast<std::size_t>(i)];
    out[static_cast<std::size_t>(i)] = failed_evaluation(*r.model, *r.design, evaluation_failure(e), options_of(r, options).objective);
  });
  run_batch(items, static_cast<int>(std::max<std::size_t>(1, workspaces.size())), &workspaces);
}

std::vector<DesignEvaluation> evaluate_runs(const std::vector<EnsembleRequest>& req, const EvaluationOptions& options, int threads,
                                            std::vector<std::exception_ptr>& errors) {
  std::vector<DesignEvaluation> out(req.size());
  errors.resize(req.size());
  std::vector<long> at;
  for (std::size_t i = 0; i < req.size(); ++i)
    if (!errors[i]) at.push_back(static_cast<long>(i));
  const BatchItems items =
      evaluation_items(req, at, options, out, [&](long k, std::exception_ptr e) { errors[static_cast<std::size_t>(at[static_cast<std::size_t>(k)])] = std::move(e); });
  run_batch(items, threads);
  return out;
}

}  // namespace absorber::detail
