#include "search/ensemble_batch.hpp"

#include <omp.h>

#include <atomic>
#include <cmath>
#include <exception>
#include <new>
#include <string>

#include "dynamics/run_batch.hpp"
#include "search/parallel_runs.hpp"

namespace absorber::detail {

void evaluate_on_ensemble(const std::vector<EnsembleRequest>& req, const EvaluationOptions& options, int threads,
                          std::vector<DesignEvaluation>& out, EnsembleStats* stats) {
  out.resize(req.size());
  std::atomic<long> next_index{0};
  const long n = static_cast<long>(req.size());
  std::exception_ptr fatal;
  std::vector<EnsembleStats> per_thread(static_cast<std::size_t>(std::max(1, threads)));
  // A register as wide as a thread's share of the batch (one design, the polish's, on one lane).
  const int width = ensemble_width_for((n + std::max(1, threads) - 1) / std::max(1, threads));
  auto fail = [&](long i, const std::string& why) {
    out[static_cast<std::size_t>(i)] = failed_evaluation(*req[i].model, *req[i].design, why, options.objective);
  };
  // Nothing may leave the OpenMP region: as in parallel_runs(), a std::exception is that design's
  // failure, only a lost allocation ends the batch.
#pragma omp parallel num_threads(std::max(1, threads))
  {
    EnsembleStats& st = per_thread[static_cast<std::size_t>(omp_get_thread_num())];
    try {
      simulate_ensemble(
          width,
          [&](long* index, std::unique_ptr<KernelRun>* run) {
            for (long i; (i = next_index.fetch_add(1)) < n;) {
              const EnsembleRequest& r = req[static_cast<std::size_t>(i)];
              try {
                if (auto rejected = rejected_evaluation(*r.model, *r.design, options)) {
                  out[static_cast<std::size_t>(i)] = std::move(*rejected);
                  continue;
                }
                *run = std::make_unique<KernelRun>(*r.model, *r.design, evaluation_simulate_options(*r.model, r.cutoff, options));
              } catch (const std::bad_alloc&) {
                throw;
              } catch (const std::exception& e) {
                fail(i, std::string("the evaluation threw: ") + e.what());
                continue;
              }
              *index = i;
              return true;
            }
            return false;
          },
          [&](long i, SimulationResult&& res) {
            const EnsembleRequest& r = req[static_cast<std::size_t>(i)];
            out[static_cast<std::size_t>(i)] = evaluation_from_result(*r.model, *r.design, res, options);
          },
          &st);
    } catch (...) {
#pragma omp critical(absorber_ensemble_batch)
      if (!fatal) fatal = std::current_exception();
    }
  }
  if (fatal) std::rethrow_exception(fatal);
  if (stats) {
    *stats = EnsembleStats{};
    for (const EnsembleStats& s : per_thread) {
      stats->iterations += s.iterations;
      stats->lane_attempts += s.lane_attempts;
      stats->rhs_evaluations += s.rhs_evaluations;
      stats->width = s.width;
    }
  }
}

void evaluate_requests(const std::vector<EnsembleRequest>& req, const EvaluationOptions& options, std::vector<Workspace>& workspaces,
                       std::vector<DesignEvaluation>& out) {
  out.resize(req.size());
  if (req.empty()) return;
  const int threads = static_cast<int>(std::max<std::size_t>(1, workspaces.size()));
  if (is_ensemble(req.front().model->scenario().simulation.integrator)) {
    evaluate_on_ensemble(req, options, threads, out);
    return;
  }
  parallel_runs(
      static_cast<long>(req.size()), threads,
      [&](long i, int t) {
        const EnsembleRequest& r = req[static_cast<std::size_t>(i)];
        out[static_cast<std::size_t>(i)] = evaluate_design(*r.model, workspaces[static_cast<std::size_t>(t)], *r.design, r.cutoff, options);
      },
      [&](long i, const std::string& why) {
        const EnsembleRequest& r = req[static_cast<std::size_t>(i)];
        out[static_cast<std::size_t>(i)] = failed_evaluation(*r.model, *r.design, why, options.objective);
      });
}

std::vector<DesignEvaluation> evaluate_runs(const std::vector<EnsembleRequest>& req, const EvaluationOptions& options, int threads,
                                            std::vector<std::exception_ptr>& errors) {
  std::vector<DesignEvaluation> out(req.size());
  errors.resize(req.size());
  std::vector<RunSpec> runs;
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i < req.size(); ++i) {
    if (errors[i]) continue;
    try {
      if (auto rejected = rejected_evaluation(*req[i].model, *req[i].design, options)) {
        out[i] = std::move(*rejected);
        continue;
      }
      runs.push_back({req[i].model, *req[i].design, evaluation_simulate_options(*req[i].model, req[i].cutoff, options)});
      at.push_back(i);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  std::vector<std::exception_ptr> run_errors;
  const std::vector<SimulationResult> results = simulate_runs(runs, threads, &run_errors);
  for (std::size_t k = 0; k < at.size(); ++k) {
    const std::size_t i = at[k];
    if (run_errors[k]) {
      errors[i] = run_errors[k];
      continue;
    }
    try {
      out[i] = evaluation_from_result(*req[i].model, *req[i].design, results[k], options);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  return out;
}

}  // namespace absorber::detail
