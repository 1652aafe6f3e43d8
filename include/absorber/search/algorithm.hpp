#pragma once
// A search algorithm as a type (pagmo's algorithm concept): its options are validated once, in
// the constructor; it evolves one iteration at a time on a batch it hands to an
// ObjectiveBatchEvaluator (which sees only points and cutoffs and returns each point's objective
// vector and constraint violation); its whole state goes to and from JSON beside it (a
// checkpoint). One loop, run_iterations(), drives every algorithm, single- or multi-objective:
// the initial population or a restored state, then iterations until the budget is spent, the
// algorithm stops itself (a stall), or the observer or the stop flag says stop.
//
// Single-objective algorithms (SingleObjectiveAlgorithm: a best point, a history of PsoIteration)
// read objective 0 of each vector; they are found by name (make_algorithm): "pso" and "de" are
// built in (algorithms/); register_algorithm() adds one (a test registers a random search and runs
// it through optimize()). The multi-objective PSO (algorithms/mopso_algorithm.hpp) reads every
// objective and the violation, and reports an archive instead of a best.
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

// One design's objective vector (all minimised, finite) and its total normalised constraint
// violation (0: feasible). A single-objective evaluation is f = {value}, violation 0.
struct ObjectiveVector {
  std::vector<double> f;
  double violation = 0.0;
  bool feasible() const { return violation <= 0.0; }
};

// Fills out[i] for the points xs[i] (out has xs.size() entries). cutoff[i] bounds objective 0:
// any value of it above cutoff[i] will be treated alike, so the evaluator may return any value
// > cutoff[i] instead of the exact one (an algorithm that needs every objective exact hands +inf).
using ObjectiveBatchEvaluator = std::function<void(const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff,
                                                   std::vector<ObjectiveVector>& out)>;

// What the loop needs of an algorithm.
class SearchAlgorithm {
 public:
  virtual ~SearchAlgorithm() = default;
  // The name it is registered under, and the key of its state in a checkpoint.
  virtual const char* name() const = 0;
  // Iteration 0: the initial population evaluated.
  virtual void initialize(const ObjectiveBatchEvaluator& evaluate) = 0;
  // One iteration on a batch (iteration iterations_done() + 1).
  virtual void evolve(const ObjectiveBatchEvaluator& evaluate) = 0;
  virtual int iterations_done() const = 0;
  virtual int iterations_planned() const = 0;
  // A stop the algorithm decides itself after its last iteration (e.g. a stall); nullopt: go on.
  virtual std::optional<StopReason> own_stop() const = 0;
  virtual long evaluations() const = 0;
  // The whole state after an iteration, and back (the same options and box; iterations_planned()
  // may be larger: the search is extended): continuing from it gives the uninterrupted run bit
  // for bit. restore() throws std::invalid_argument or a JSON exception for a state that does not fit.
  virtual nlohmann::json state() const = 0;
  virtual void restore(const nlohmann::json& state) = 0;
};

// A single-objective algorithm: it reads objective 0 and keeps a best.
class SingleObjectiveAlgorithm : public SearchAlgorithm {
 public:
  virtual const std::vector<PsoIteration>& history() const = 0;  // one record per iteration, 0 first
  virtual const std::vector<double>& best_x() const = 0;
  virtual double best_f() const = 0;
  virtual std::vector<std::vector<double>> population() const = 0;  // the last batch's points

 protected:
  // The batch's objective-0 values into f (f has xs.size() entries).
  static void evaluate_first(const ObjectiveBatchEvaluator& evaluate, const std::vector<std::vector<double>>& xs,
                             const std::vector<double>& cutoff, std::vector<double>& f);
};

// An iteration history as JSON, [[iteration, best, mean, inertia], ...], and back: the one
// format of the single-objective algorithms' states and of a checkpoint's kept restart.
nlohmann::json history_json(const std::vector<PsoIteration>& history);
std::vector<PsoIteration> history_from_json(const nlohmann::json& j);

// The loop every algorithm runs in. `resumed`: the algorithm was restored (no initial population).
// After each iteration: checkpoint, then the observer (false: stop, "interrupted").
StopReason run_iterations(SearchAlgorithm& algorithm, const ObjectiveBatchEvaluator& evaluate,
                          const std::function<bool(const SearchAlgorithm&)>& observer = {}, const std::atomic<bool>* stop = nullptr,
                          const std::function<void(const SearchAlgorithm&)>& checkpoint = {}, bool resumed = false);

// A scalar evaluator as an ObjectiveBatchEvaluator: f = {value}, violation 0.
ObjectiveBatchEvaluator single_objective(const BatchEvaluator& evaluate);

// run_iterations() for a single-objective algorithm, its result as pso_minimize's.
PsoResult run_search(SingleObjectiveAlgorithm& algorithm, const BatchEvaluator& evaluate, const PsoObserver& observer = {},
                     const std::atomic<bool>* stop = nullptr,
                     const std::function<void(const SearchAlgorithm&)>& checkpoint = {}, bool resumed = false);

// The registry of single-objective algorithms. A factory gets the search's swarm settings (population size, iterations, seed,
// and the PSO's weights for an algorithm that wants them) and the box; it validates them and
// throws std::invalid_argument naming the field, its value and the rule.
using AlgorithmFactory = std::function<std::unique_ptr<SingleObjectiveAlgorithm>(const PsoOptions& options, const Box& box)>;
void register_algorithm(const std::string& name, AlgorithmFactory factory);
bool algorithm_registered(const std::string& name);
std::vector<std::string> algorithm_names();  // in registration order, "pso" first
std::string algorithm_name_list();  // the names joined for a message: "pso, de"
// Throws std::invalid_argument for a name not registered.
std::unique_ptr<SingleObjectiveAlgorithm> make_algorithm(const std::string& name, const PsoOptions& options, const Box& box);

// Why the algorithm `name` cannot give a second opinion (a cross-check) on a search by `algorithm`
// with these settings and box, or "" when it can: it is registered, another algorithm than the
// search's, and its own rules accept the settings (DE: a population of 4 or more). The one check
// of OptimizeOptions::IsValid and of absorber-opt's --cross-check.
std::string cross_check_refusal(const std::string& name, const std::string& algorithm, const PsoOptions& options, const Box& box);

}  // namespace absorber
