#pragma once
// Whether independent searches agree: the verdict that tells a converged optimum from a lucky one.
// Each restart is a whole search from its own seed; the verdict looks only at where they ended,
// so it is the same whatever algorithm or evaluator produced them.
#include <cstdint>
#include <string>
#include <vector>

namespace absorber {

struct RestartOutcome {
  std::uint64_t seed = 0;
  double objective = 0.0;            // the restart's best (lower is better)
  std::vector<double> x;             // its design, in the box's coordinates
  long evaluations = 0;              // designs it evaluated (its search's, then its polish's)
  long first_evaluation = 0;         // its first in the run's list of evaluations
  long search_evaluations = 0;       // how many of its evaluations were the search's (the rest: its polish)
  bool interrupted = false;          // cut short by a stop: listed, but not judged
  double last_improvement_fraction = 0.0;  // share of its iterations done when it last improved (0-1)
};

enum class ConvergenceStatus {
  SingleRun,     // one search: nothing to compare it with
  Converged,     // at least two restarts end within the tolerance of the best objective
  NotConverged,  // only the best restart reaches it
};
const char* to_string(ConvergenceStatus s);

// Two objectives agree within this share of the better one (1 %): the verdict's default, and the
// cross-check's "better" or "agrees".
inline constexpr double kObjectiveToleranceFraction = 0.01;

struct ConvergenceVerdict {
  ConvergenceStatus status = ConvergenceStatus::SingleRun;
  int restarts = 0;
  int best_index = 0;                   // the restart that gave the answer
  double best_objective = 0.0;
  double objective_tolerance_fraction = kObjectiveToleranceFraction;
  int within_tolerance = 0;             // restarts within the tolerance of the best (the best included)
  double worst_objective = 0.0;
  // Distances between designs, each coordinate divided by its box width, over sqrt(dim): 0 the same
  // design, 1 opposite corners. Among the restarts within the tolerance of the best (0 if only one),
  // and over all restarts.
  double agreeing_design_spread = 0.0;
  double design_spread = 0.0;
  bool flat = false;  // agreeing restarts are far apart (> flat_spread): several designs are as good
  std::string sentence;  // for a designer: what the verdict means
  std::string advice;    // what to raise, from the data ("" when converged and not flat)
};

// Designs this far apart (normalised, as above) that still agree on the objective are called a
// flat optimum rather than one design.
inline constexpr double kFlatSpread = 0.1;

// The distance between two designs, each coordinate over its box width, over sqrt(free dimensions)
// (a fixed variable, lower == upper, does not count): 0 the same design, 1 opposite corners.
double normalised_distance(const std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& lower,
                           const std::vector<double>& upper);

// lower/upper: the box (a fixed variable, lower == upper, does not count in the distance).
// Throws std::invalid_argument for no outcomes, a size mismatch or a non-finite objective.
ConvergenceVerdict judge_convergence(const std::vector<RestartOutcome>& outcomes, const std::vector<double>& lower,
                                     const std::vector<double>& upper, double objective_tolerance_fraction = kObjectiveToleranceFraction);

// The seed of restart k (0-based) of a search seeded with `seed`: restart 0 keeps the seed, so a
// one-restart search is the search it always was; the others are spread by a SplitMix64 step so
// that nearby user seeds do not give overlapping streams; in [0, 2^31 - 1], so that a bounds file's
// seed (or --seed) reproduces any restart on its own.
std::uint64_t restart_seed(std::uint64_t seed, int k);

}  // namespace absorber
