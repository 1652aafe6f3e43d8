#pragma once
// A single-objective search algorithm as a type (pagmo's algorithm concept): its options are
// validated once, in the constructor; it evolves one iteration at a time on a batch it hands to a
// BatchEvaluator (which sees only points and cutoffs); its whole state goes to and from JSON
// beside it (a checkpoint). One loop, run_search(), drives every algorithm: the initial
// population or a restored state, then iterations until the budget is spent, the algorithm stops
// itself (a stall), or the observer or the stop flag says stop.
//
// Algorithms are found by name (make_algorithm): "pso" and "de" are built in (algorithms/);
// register_algorithm() adds one (a test registers a random search and runs it through optimize()).
#include <atomic>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "absorber/search/pso.hpp"

namespace absorber {

enum class StopReason { Iterations, Stall, Interrupted, NotRun };
// "iterations", "stall", "interrupted", "not run": the words the reports print.
const char* to_string(StopReason reason);

class SearchAlgorithm {
 public:
  virtual ~SearchAlgorithm() = default;
  // The name it is registered under, and the key of its state in a checkpoint.
  virtual const char* name() const = 0;
  // Iteration 0: the initial population evaluated.
  virtual void initialize(const BatchEvaluator& evaluate) = 0;
  // One iteration on a batch (iteration iterations_done() + 1).
  virtual void evolve(const BatchEvaluator& evaluate) = 0;
  virtual int iterations_done() const = 0;
  virtual int iterations_planned() const = 0;
  // A stop the algorithm decides itself after its last iteration (e.g. a stall); nullopt: go on.
  virtual std::optional<StopReason> own_stop() const = 0;
  virtual const std::vector<PsoIteration>& history() const = 0;  // one record per iteration, 0 first
  virtual long evaluations() const = 0;
  virtual const std::vector<double>& best_x() const = 0;
  virtual double best_f() const = 0;
  virtual std::vector<std::vector<double>> population() const = 0;  // the last batch's points
  // The whole state after an iteration, and back (the same options and box): continuing from it
  // gives the uninterrupted run bit for bit. restore() throws std::invalid_argument or a JSON
  // exception for a state that does not fit.
  virtual nlohmann::json state() const = 0;
  virtual void restore(const nlohmann::json& state) = 0;
};

// The loop every algorithm runs in. `resumed`: the algorithm was restored (no initial population).
// checkpoint is called after each iteration, then the observer (false: stop, "interrupted").
PsoResult run_search(SearchAlgorithm& algorithm, const BatchEvaluator& evaluate, const PsoObserver& observer = {},
                     const std::atomic<bool>* stop = nullptr,
                     const std::function<void(const SearchAlgorithm&)>& checkpoint = {}, bool resumed = false);

// The registry. A factory gets the search's swarm settings (population size, iterations, seed,
// and the PSO's weights for an algorithm that wants them) and the box; it validates them and
// throws std::invalid_argument naming the field, its value and the rule.
using AlgorithmFactory = std::function<std::unique_ptr<SearchAlgorithm>(const PsoOptions& options, const Box& box)>;
void register_algorithm(const std::string& name, AlgorithmFactory factory);
bool algorithm_registered(const std::string& name);
std::vector<std::string> algorithm_names();  // in registration order, "pso" first
// Throws std::invalid_argument for a name not registered.
std::unique_ptr<SearchAlgorithm> make_algorithm(const std::string& name, const PsoOptions& options, const Box& box);

}  // namespace absorber
