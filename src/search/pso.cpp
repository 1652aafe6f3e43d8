#include "absorber/search/pso.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "absorber/search/search_rules.hpp"
#include "search/algorithms/pso_algorithm.hpp"

namespace absorber {

namespace {

std::string pso_fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

bool PsoOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& field, const std::string& value, const std::string& rule) {
    if (error) *error = "PsoOptions::" + field + " = " + value + ": " + rule;
    return false;
  };
  if (!kSwarmSizeRule.accepts(swarm_size)) return bad("swarm_size", std::to_string(swarm_size), kSwarmSizeRule.text());
  if (!kIterationsRule.accepts(iterations)) return bad("iterations", std::to_string(iterations), kIterationsRule.text());
  if (!(cognitive >= 0.0) || !std::isfinite(cognitive)) return bad("cognitive", pso_fmt(cognitive), "must be finite and >= 0");
  if (!(social >= 0.0) || !std::isfinite(social)) return bad("social", pso_fmt(social), "must be finite and >= 0");
  if (!(inertia_start >= 0.0 && inertia_start <= 1.0)) return bad("inertia_start", pso_fmt(inertia_start), "must be in [0, 1]");
  if (!(inertia_end >= 0.0 && inertia_end <= 1.0)) return bad("inertia_end", pso_fmt(inertia_end), "must be in [0, 1]");
  if (!(velocity_clamp_fraction > 0.0 && velocity_clamp_fraction <= 1.0))
    return bad("velocity_clamp_fraction", pso_fmt(velocity_clamp_fraction), "must be in (0, 1]");
  if (!kStallIterationsRule.accepts(stall_iterations))
    return bad("stall_iterations", std::to_string(stall_iterations), kStallIterationsRule.text());
  return true;
}

double inertia_weight(const PsoOptions& o, int k, int n) {
  if (n <= 1) return o.inertia_start;
  return o.inertia_start + (o.inertia_end - o.inertia_start) * static_cast<double>(k - 1) / (n - 1);
}

// The PSO as an algorithm type in the one search loop (algorithm.hpp); this keeps the free
// function's contract (a PsoState checkpoint).
PsoResult pso_minimize(const PsoOptions& o, const Box& box, const BatchEvaluator& evaluate, const PsoObserver& observer,
                       const std::atomic<bool>* stop, const PsoCheckpoint& checkpoint, const PsoState* resume) {
  detail::PsoAlgorithm a(o, box);
  if (resume) a.restore(*resume);
  std::function<void(const SearchAlgorithm&)> saved;
  if (checkpoint) saved = [&](const SearchAlgorithm&) { checkpoint(a.swarm_state()); };
  return run_search(a, evaluate, observer, stop, saved, resume != nullptr);
}

}  // namespace absorber
