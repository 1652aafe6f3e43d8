#pragma once
// Particle swarm optimisation, written here (the users asked for an in-house engine).
// Like pagmo's pso_gen, every random number of an iteration is drawn while the velocities and
// positions are updated, then the whole batch goes to the evaluator: the result does not depend
// on how (or on how many threads) the batch is evaluated.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace absorber {

struct PsoOptions {
  int swarm_size = 20;
  int iterations = 30;               // velocity/position updates after the initial swarm
  double cognitive = 2.0;            // c1
  double social = 2.0;               // c2
  double inertia_start = 0.95;       // weight at the first iteration ...
  double inertia_end = 0.4;          // ... and at the last, linear between
  double velocity_clamp_fraction = 0.5;  // |v_d| <= fraction * (upper_d - lower_d)
  int stall_iterations = 0;          // stop after this many iterations without improvement (0: off)
  std::uint64_t seed = 1;

  // Ceres style: false and a message naming the field, its value and the rule.
  bool IsValid(std::string* error) const;
};

// Inertia weight of iteration k (1-based) of n: inertia_start at k = 1, inertia_end at k = n.
double inertia_weight(const PsoOptions& o, int k, int n);

struct Box {
  std::vector<double> lower, upper;
  std::size_t dim() const { return lower.size(); }
};

// Fills f[i] for the points xs[i]. cutoff[i] tells the evaluator that any value above it will
// be treated alike (the particle's own best): an evaluator may then return any value > cutoff[i]
// instead of the exact one. Values must be finite.
using BatchEvaluator = std::function<void(const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff,
                                          std::vector<double>& f)>;

struct PsoIteration {
  int iteration = 0;        // 0: the initial swarm
  double best = 0.0;        // best objective so far
  double mean = 0.0;        // mean objective of this iteration's batch
  double inertia = 0.0;     // weight used (0 for the initial swarm)
};

struct PsoResult {
  std::vector<double> best_x;
  double best_f = 0.0;
  std::vector<PsoIteration> history;
  std::vector<std::vector<double>> final_positions;
  long evaluations = 0;
  int iterations_done = 0;
  std::string stop_reason;  // "iterations", "stall", "interrupted"
};

// Called after each iteration (progress display); return false to stop.
using PsoObserver = std::function<bool(const PsoIteration&, long evaluations)>;

// The swarm's whole state after an iteration: continuing from it gives, bit for bit,
// what the uninterrupted run gives.
struct PsoState {
  int iteration = 0;  // iterations done (0: the initial swarm evaluated)
  std::vector<std::vector<double>> x, v, pbest;
  std::vector<double> pbest_f, gbest;
  double gbest_f = 0.0;
  int stalled = 0;
  std::string rng;  // the random engine's state (text)
  std::vector<PsoIteration> history;
  long evaluations = 0;
};
using PsoCheckpoint = std::function<void(const PsoState&)>;

// Minimises over the box. Out-of-bounds positions are set to the bound they crossed and that
// velocity component is zeroed. `checkpoint` receives the state after each iteration; `resume`
// continues from one (same options and box). Throws std::invalid_argument for invalid options,
// box or state.
PsoResult pso_minimize(const PsoOptions& options, const Box& box, const BatchEvaluator& evaluate,
                       const PsoObserver& observer = {}, const std::atomic<bool>* stop = nullptr,
                       const PsoCheckpoint& checkpoint = {}, const PsoState* resume = nullptr);

}  // namespace absorber
