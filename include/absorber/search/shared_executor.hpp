#pragma once
// One executor for a whole program run of many searches and sweeps (absorber-compare runs a
// search per family, added mass, damping ratio, budget and map cell, and its sweeps). Each search
// or sweep opens a context: the runs it asks for on this process (LocalRuns) and a description
// of them that another process turns back into the same runs (the caller's words; under mpirun
// the worker ranks read it with the caller's own factory). The executor open() returns takes
// that context's batches until the next open(); the numbers are those of LocalRuns on this process.
//
//   OptimizeOptions opt = ...;
//   opt.executor = shared.open(search_runs(model, opt), description);
//   const OptimizeSummary s = optimize(model, opt);  // its batches wherever `shared` runs them
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absorber/search/executor.hpp"

namespace absorber {

// A context's runs on this process's threads.
class LocalRuns {
 public:
  virtual ~LocalRuns() = default;
  // out[i] is the run of requests[i] (out resized to requests.size()).
  virtual void run(const std::vector<RunRequest>& requests, std::vector<DesignEvaluation>& out) = 0;
  // The design a request names: a result that ran elsewhere travels without it.
  virtual AbsorberDesign design(const RunRequest& request) const = 0;
};

// A search's runs: LocalRunner on the search's models (search_models()) and options, which it
// keeps (a copy, its executor cleared); `model` must outlive it.
std::unique_ptr<LocalRuns> search_runs(const Model& model, const OptimizeOptions& options);
// The same, owning its model (a worker process builds the model from a description).
std::unique_ptr<LocalRuns> search_runs(Model&& model, const OptimizeOptions& options);

class SharedExecutor {
 public:
  virtual ~SharedExecutor() = default;
  // The executor of a new context: `local` runs this process's share, `context` tells the other
  // processes what to build (ContextFactory). The executor of an earlier context is then closed.
  virtual std::shared_ptr<RunExecutor> open(std::shared_ptr<LocalRuns> local, const std::string& context) = 0;
};

// A worker process's side of a context: the runs its description names.
using ContextFactory = std::function<std::shared_ptr<LocalRuns>(const std::string& context)>;

}  // namespace absorber
