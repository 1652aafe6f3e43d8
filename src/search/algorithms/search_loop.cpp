// The one loop of every search algorithm, and the registry of single-objective algorithms by name.
#include <mutex>
#include <stdexcept>
#include <utility>

#include "absorber/search/algorithm.hpp"
#include "search/algorithms/de_algorithm.hpp"
#include "search/algorithms/pso_algorithm.hpp"

namespace absorber {

const char* to_string(StopReason reason) {
  switch (reason) {
    case StopReason::Stall: return "stall";
    case StopReason::Interrupted: return "interrupted";
    case StopReason::NotRun: return "not run";
    case StopReason::Iterations: break;
  }
  return "iterations";
}

StopReason run_iterations(SearchAlgorithm& a, const ObjectiveBatchEvaluator& evaluate,
                          const std::function<bool(const SearchAlgorithm&)>& observer, const std::atomic<bool>* stop,
                          const std::function<void(const SearchAlgorithm&)>& checkpoint, bool resumed) {
  StopReason reason = StopReason::Iterations;
  auto observe = [&] {
    if (checkpoint) checkpoint(a);
    if (observer && !observer(a)) reason = StopReason::Interrupted;
  };
  if (resumed) {
    // The uninterrupted run would have stopped here for a stall: so does the resumed one.
    if (const auto own = a.own_stop()) reason = *own;
  } else {
    a.initialize(evaluate);
    observe();
  }
  while (reason == StopReason::Iterations && a.iterations_done() < a.iterations_planned()) {
    if (stop && stop->load()) {
      reason = StopReason::Interrupted;
      break;
    }
    a.evolve(evaluate);
    observe();
    if (reason == StopReason::Iterations)
      if (const auto own = a.own_stop()) reason = *own;
  }
  return reason;
}

void SingleObjectiveAlgorithm::evaluate_first(const ObjectiveBatchEvaluator& evaluate, const std::vector<std::vector<double>>& xs,
                                              const std::vector<double>& cutoff, std::vector<double>& f) {
  std::vector<ObjectiveVector> out(xs.size());
  evaluate(xs, cutoff, out);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (out[i].f.empty()) throw std::invalid_argument(std::string("the evaluator returned no objective for point ") + std::to_string(i));
    f[i] = out[i].f[0];
  }
}

nlohmann::json history_json(const std::vector<PsoIteration>& history) {
  nlohmann::json j = nlohmann::json::array();
  for (const PsoIteration& h : history) j.push_back({h.iteration, h.best, h.mean, h.inertia});
  return j;
}

std::vector<PsoIteration> history_from_json(const nlohmann::json& j) {
  std::vector<PsoIteration> history;
  for (const auto& h : j) history.push_back({h.at(0).get<int>(), h.at(1).get<double>(), h.at(2).get<double>(), h.at(3).get<double>()});
  return history;
}

ObjectiveBatchEvaluator single_objective(const BatchEvaluator& evaluate) {
  return [evaluate](const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff, std::vector<ObjectiveVector>& out) {
    std::vector<double> f(xs.size());
    evaluate(xs, cutoff, f);
    for (std::size_t i = 0; i < xs.size(); ++i) out[i] = {{f[i]}, 0.0};
  };
}

PsoResult run_search(SingleObjectiveAlgorithm& a, const BatchEvaluator& evaluate, const PsoObserver& observer, const std::atomic<bool>* stop,
                     const std::function<void(const SearchAlgorithm&)>& checkpoint, bool resumed) {
  std::function<bool(const SearchAlgorithm&)> observed;
  if (observer) observed = [&](const SearchAlgorithm&) { return observer(a.history().back(), a.evaluations()); };
  const StopReason reason = run_iterations(a, single_objective(evaluate), observed, stop, checkpoint, resumed);
  PsoResult r;
  r.best_x = a.best_x();
  r.best_f = a.best_f();
  r.history = a.history();
  r.final_positions = a.population();
  r.evaluations = a.evaluations();
  r.iterations_done = a.iterations_done();
  r.stop_reason = to_string(reason);
  return r;
}

namespace {

struct Registry {
  std::mutex mutex;
  std::vector<std::pair<std::string, AlgorithmFactory>> entries{
      {"pso", [](const PsoOptions& o, const Box& b) { return std::make_unique<detail::PsoAlgorithm>(o, b); }},
      {"de", [](const PsoOptions& o, const Box& b) { return std::make_unique<detail::DeAlgorithm>(o, b); }}};
};
Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_algorithm(const std::string& name, AlgorithmFactory factory) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (auto& e : r.entries)
    if (e.first == name) throw std::invalid_argument("register_algorithm: \"" + name + "\" is registered already");
  r.entries.emplace_back(name, std::move(factory));
}

bool algorithm_registered(const std::string& name) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (auto& e : r.entries)
    if (e.first == name) return true;
  return false;
}

std::vector<std::string> algorithm_names() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> out;
  for (auto& e : r.entries) out.push_back(e.first);
  return out;
}

std::unique_ptr<SingleObjectiveAlgorithm> make_algorithm(const std::string& name, const PsoOptions& o, const Box& box) {
  AlgorithmFactory f;
  {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (auto& e : r.entries)
      if (e.first == name) f = e.second;
  }
  if (!f) throw std::invalid_argument("algorithm = \"" + name + "\": not a registered algorithm (" + algorithm_name_list() + ")");
  return f(o, box);
}

std::string algorithm_name_list() {
  std::string names;
  for (const auto& n : algorithm_names()) names += (names.empty() ? "" : ", ") + n;
  return names;
}

std::string cross_check_refusal(const std::string& name, const std::string& algorithm, const PsoOptions& o, const Box& box) {
  if (!algorithm_registered(name)) return "must be one of " + algorithm_name_list();
  if (name == algorithm) return "must differ from the search's algorithm (" + algorithm + "): a second opinion is another algorithm's";
  try {
    (void)make_algorithm(name, o, box);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace absorber
