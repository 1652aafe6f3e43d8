#include "absorber/search/convergence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace absorber {

const char* to_string(ConvergenceStatus s) {
  switch (s) {
    case ConvergenceStatus::SingleRun: return "single_run";
    case ConvergenceStatus::Converged: return "converged";
    case ConvergenceStatus::NotConverged: return "not_converged";
  }
  return "?";
}

std::uint64_t restart_seed(std::uint64_t seed, int k) {
  if (k == 0) return seed;
  // SplitMix64 (Steele, Lea, Flood 2014) of seed + k * golden gamma: its mixing keeps seeds 1 and 2
  // from giving neighbouring streams. Kept to 31 bits, the range a bounds file's seed takes, so that
  // `--seed S` reruns restart k alone.
  std::uint64_t z = seed + static_cast<std::uint64_t>(k) * 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return (z ^ (z >> 31)) & 0x7fffffffULL;
}

double normalised_distance(const std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& lower,
                           const std::vector<double>& upper) {
  double sum = 0.0;
  int free = 0;
  for (std::size_t d = 0; d < a.size(); ++d) {
    const double width = upper[d] - lower[d];
    if (!(width > 0.0)) continue;  // a fixed variable
    const double u = (a[d] - b[d]) / width;
    sum += u * u;
    ++free;
  }
  return free ? std::sqrt(sum / free) : 0.0;
}

namespace {

double max_pairwise(const std::vector<const RestartOutcome*>& set, const std::vector<double>& lower,
                    const std::vector<double>& upper) {
  double m = 0.0;
  for (std::size_t i = 0; i < set.size(); ++i)
    for (std::size_t j = i + 1; j < set.size(); ++j) m = std::max(m, normalised_distance(set[i]->x, set[j]->x, lower, upper));
  return m;
}

std::string convergence_fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

ConvergenceVerdict judge_convergence(const std::vector<RestartOutcome>& outcomes, const std::vector<double>& lower,
                                     const std::vector<double>& upper, double objective_tolerance_fraction) {
  if (outcomes.empty()) throw std::invalid_argument("judge_convergence: no restarts");
  if (lower.size() != upper.size()) throw std::invalid_argument("judge_convergence: box bounds differ in size");
  if (!(objective_tolerance_fraction >= 0.0)) throw std::invalid_argument("judge_convergence: tolerance must be >= 0");
  for (const auto& o : outcomes) {
    if (o.x.size() != lower.size()) throw std::invalid_argument("judge_convergence: a design's size differs from the box's");
    if (!std::isfinite(o.objective)) throw std::invalid_argument("judge_convergence: a restart's objective is not finite");
  }
  ConvergenceVerdict v;
  v.restarts = static_cast<int>(outcomes.size());
  v.objective_tolerance_fraction = objective_tolerance_fraction;
  for (int i = 1; i < v.restarts; ++i)
    if (outcomes[i].objective < outcomes[v.best_index].objective) v.best_index = i;  // first of equals: restart 0 wins ties
  v.best_objective = outcomes[v.best_index].objective;
  v.worst_objective = v.best_objective;
  const double tolerance = objective_tolerance_fraction * std::abs(v.best_objective);
  std::vector<const RestartOutcome*> all, agreeing;
  for (const auto& o : outcomes) {
    all.push_back(&o);
    v.worst_objective = std::max(v.worst_objective, o.objective);
    if (o.objective <= v.best_objective + tolerance) agreeing.push_back(&o);
  }
  v.within_tolerance = static_cast<int>(agreeing.size());
  v.design_spread = max_pairwise(all, lower, upper);
  v.agreeing_design_spread = max_pairwise(agreeing, lower, upper);
  v.flat = v.within_tolerance >= 2 && v.agreeing_design_spread > kFlatSpread;

  const std::string pct = convergence_fmt("%.3g %%", 100.0 * objective_tolerance_fraction);
  if (v.restarts == 1) {
    v.status = ConvergenceStatus::SingleRun;
    v.sentence = "One search: it cannot judge whether another seed would find the same optimum.";
    v.advice = "Set pso.restarts to 3 or more to check that independent searches agree.";
    return v;
  }
  if (v.within_tolerance >= 2) {
    v.status = ConvergenceStatus::Converged;
    v.sentence = convergence_fmt("Converged: %.0f of %.0f independent searches end within ", v.within_tolerance, v.restarts) + pct +
                 " of the best objective" +
                 (v.flat ? convergence_fmt(", at designs %.0f %% of the box apart: several designs are as good, the optimum is flat.",
                               100.0 * v.agreeing_design_spread)
                         : convergence_fmt(", at designs %.2g %% of the box apart.", 100.0 * v.agreeing_design_spread));
    if (v.flat)
      v.advice = "Choose among the agreeing designs by what the objective does not see (mass, travel, footprint); "
                 "every restart's design is listed.";
    else if (2 * v.within_tolerance < v.restarts)
      v.advice = convergence_fmt("Only %.0f of %.0f searches reach the best basin: a single search often misses it; keep restarts "
                     "(or raise pso.iterations) for studies on this box.",
                     v.within_tolerance, v.restarts);
    return v;
  }
  v.status = ConvergenceStatus::NotConverged;
  v.sentence = convergence_fmt("Not converged: no other of the %.0f independent searches comes within ", v.restarts) + pct +
               " of the best objective; " +
               (v.best_objective > 0.0 ? convergence_fmt("their results range up to %.3g times the best", v.worst_objective / v.best_objective)
                                       : convergence_fmt("their results range from %.4g to %.4g", v.best_objective, v.worst_objective)) +
               convergence_fmt(", at designs %.0f %% of the box apart.", 100.0 * v.design_spread);
  // Were the searches still improving when they stopped? Then more iterations; else they had stalled
  // in different basins, and more (or larger) swarms are what helps.
  std::vector<double> late;
  for (const auto& o : outcomes) late.push_back(o.last_improvement_fraction);
  std::sort(late.begin(), late.end());
  const double median_late = late[late.size() / 2];
  if (median_late > 0.8)
    v.advice = convergence_fmt("The searches were still improving in their last fifth (median last improvement at %.0f %% of the "
                   "iterations): raise pso.iterations.",
                   100.0 * median_late);
  else
    v.advice = convergence_fmt("The searches had stopped improving (median last improvement at %.0f %% of the iterations) in "
                   "different places: raise pso.restarts or pso.swarm_size.",
                   100.0 * median_late);
  return v;
}

}  // namespace absorber
