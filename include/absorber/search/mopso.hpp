#pragma once
// Multi-objective particle swarm optimisation, written here: Coello Coello, Pulido and
// Lechuga (2004), with the leaders chosen by their hypervolume contribution (see leader_pool).
//   - An external archive holds the non-dominated designs seen so far, at most archive_size; when
//     it is full the most crowded member leaves (smallest crowding distance, extremes never).
//   - Each particle follows a leader drawn uniformly from the tenth of the archive that adds most
//     to the hypervolume (leader_pool) and its own best, which moves to each new position that it
//     does not dominate.
//   - Same velocity rule, inertia schedule, clamp and bound handling as pso_minimize.
//   - Coello's mutation over the first mutation_fraction of the iterations: one variable of a
//     particle redrawn within a range that shrinks to zero (keeps the swarm off false fronts).
//   - Constraints by Deb's constrained domination: feasible beats infeasible, two infeasible ones
//     by their total violation, two feasible ones by Pareto dominance. No weight.
// As in pso_minimize, every random number of an iteration is drawn in a fixed order that does not
// depend on the evaluation: the archive is the same on any number of threads.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absorber/search/algorithm.hpp"

namespace absorber {

struct MopsoOptions {
  PsoOptions pso;                  // swarm, iterations, c1, c2, inertia schedule, clamp, seed (stall unused)
  int archive_size = 100;          // at most this many non-dominated designs kept
  double mutation_fraction = 0.5;  // mutate over the first half of the iterations (0: never)
  bool IsValid(std::string* error) const;
};

// ObjectiveVector (one design's objectives and violation) is the search algorithms' (algorithm.hpp).

// a dominates b: Deb's constrained domination (see above).
bool constrained_dominates(const ObjectiveVector& a, const ObjectiveVector& b);
// Plain Pareto dominance (every objective <=, one <).
bool dominates(const std::vector<double>& a, const std::vector<double>& b);

// Fills out[i] for the points xs[i] (out has xs.size() entries).
using MultiBatchEvaluator = std::function<void(const std::vector<std::vector<double>>& xs, std::vector<ObjectiveVector>& out)>;

struct ArchiveMember {
  std::vector<double> x;
  ObjectiveVector value;
  long evaluation = 0;  // its index in evaluation order (0 = the first point of the initial swarm)
};

struct MopsoIteration {
  int iteration = 0;             // 0: the initial swarm
  std::size_t archive_size = 0;  // members after this iteration
  std::size_t feasible = 0;      // feasible members
  double hypervolume = 0.0;      // of the feasible members, against the reference point
  double inertia = 0.0;
};

struct MopsoResult {
  std::vector<ArchiveMember> archive;  // in order of objective 1
  std::vector<MopsoIteration> history;
  long evaluations = 0;
  int iterations_done = 0;
  std::string stop_reason;  // "iterations", "interrupted"
};

using MopsoObserver = std::function<bool(const MopsoIteration&, long evaluations)>;

// Minimises `objectives` objectives (2 or 3) over the box; `reference` is the hypervolume's
// reference point (one value per objective). The observer sees each iteration (false: stop);
// a checkpoint and a resume are the algorithm's JSON state (algorithms/mopso_algorithm.hpp, run
// by run_iterations, as optimize() does). Throws std::invalid_argument for invalid input.
MopsoResult mopso_minimize(const MopsoOptions& options, const Box& box, std::size_t objectives,
                           const std::vector<double>& reference, const MultiBatchEvaluator& evaluate,
                           const MopsoObserver& observer = {}, const std::atomic<bool>* stop = nullptr);

// Crowding distance of each point of a set of objective vectors (Deb et al. 2002): the sum over
// objectives of the normalised gap between its two neighbours; the extremes of each objective +inf.
std::vector<double> crowding_distances(const std::vector<std::vector<double>>& f);

// The archive's rule, for designs found outside the swarm (the front's polish, optimization_multi.cpp): adds p
// unless a member dominates it (constrained domination) or has its objective vector and violation;
// drops the members it dominates; then, over capacity, the most crowded member (the first of the
// smallest crowding distances: among ties, the earliest in `members`).
void offer_to_archive(std::vector<ArchiveMember>& members, const ArchiveMember& p, std::size_t capacity);

// The leader pool: indices of the tenth (at least one) of the archive's members that are feasible
// and strictly inside the reference box and contribute most to their hypervolume (each member's
// exclusive contribution, hypervolume_contributions), every member tied with the last one taken
// too (the order among equals is arbitrary). Only while no member is inside, the least crowded
// tenth of the whole archive (MOPSO-CD, Raquel and Naval 2005), ties included likewise.
// Why contributions: the hypervolume is what the search reports and what a designer compares
// fronts by; chosen over MOPSO-CD's crowding on bench_mopso_suite (ZDT1-4, 6 and DTLZ2 at 640,
// 2020 and 25 100 evaluations, 50 seeds: no worse median on any problem at any budget, up to
// +0.15 on ZDT3 and +0.13 on DTLZ2 at 2020; bench/README). Why the box: members beyond the reference (a
// censored t_a, say) are outside the region the user asked for and add nothing to the hypervolume.
std::vector<std::size_t> leader_pool(const std::vector<ObjectiveVector>& members, const std::vector<double>& reference);

// Each point's exclusive contribution to the hypervolume: the hypervolume of all the points less
// that of all but this one (0 for a point dominated by another or beyond the reference).
std::vector<double> hypervolume_contributions(const std::vector<std::vector<double>>& points, const std::vector<double>& reference);

// The volume dominated by the points and bounded by the reference point (2 or 3 objectives,
// exact; points not strictly below the reference in every objective add nothing).
double hypervolume(const std::vector<std::vector<double>>& points, const std::vector<double>& reference);

// The knee of a front: the point with the smallest sum of objectives normalised to the front's
// span (for 2 objectives, the farthest below the chord between the two ends, as pareto_front()).
std::size_t knee_index(const std::vector<std::vector<double>>& f);

}  // namespace absorber
