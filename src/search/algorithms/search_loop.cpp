// The one loop of every single-objective algorithm, and the registry of algorithms by name.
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

PsoResult run_search(SearchAlgorithm& a, const BatchEvaluator& evaluate, const PsoObserver& observer, const std::atomic<bool>* stop,
                     const std::function<void(const SearchAlgorithm&)>& checkpoint, bool resumed) {
  StopReason reason = StopReason::Iterations;
  auto observe = [&] {
    if (checkpoint) checkpoint(a);
    if (observer && !observer(a.history().back(), a.evaluations())) reason = StopReason::Interrupted;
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

std::unique_ptr<SearchAlgorithm> make_algorithm(const std::string& name, const PsoOptions& o, const Box& box) {
  AlgorithmFactory f;
  {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (auto& e : r.entries)
      if (e.first == name) f = e.second;
  }
  if (!f) {
    std::string names;
    for (const auto& n : algorithm_names()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("algorithm = \"" + name + "\": not a registered algorithm (" + names + ")");
  }
  return f(o, box);
}

}  // namespace absorber
