#pragma once
// Differential evolution (Storn and Price's DE/rand/1/bin, as pagmo's de) as a SearchAlgorithm:
// a second global algorithm, different in kind from the swarm, for a second opinion on an
// optimum (a bounds file's pso.cross_check, absorber-opt --cross-check de) and for runs that
// want it as their search (pso.algorithm "de").
//
// Population: the swarm size (at least 4); generations: the iterations; so a run costs what the
// PSO costs, swarm x (iterations + 1) evaluations. Each trial only has to beat its target, which
// is its cutoff: a trial worse than that may come back as a lower bound and is discarded alike.
#include "absorber/search/algorithm.hpp"
#include "search/swarm.hpp"

namespace absorber::detail {

struct DeSettings {
  double weight = 0.8;     // F, the difference vector's weight (pagmo's default)
  double crossover = 0.9;  // CR, the share of a trial taken from the mutant (pagmo's default)
};

class DeAlgorithm : public SingleObjectiveAlgorithm {
 public:
  // Throws std::invalid_argument for invalid options, a population under 4, or an invalid box.
  DeAlgorithm(const PsoOptions& options, const Box& box, DeSettings settings = {});
  const char* name() const override { return "de"; }
  void initialize(const ObjectiveBatchEvaluator& evaluate) override;
  void evolve(const ObjectiveBatchEvaluator& evaluate) override;
  int iterations_done() const override { return iteration_; }
  int iterations_planned() const override { return o_.iterations; }
  std::optional<StopReason> own_stop() const override;
  const std::vector<PsoIteration>& history() const override { return history_; }
  long evaluations() const override { return evaluations_; }
  const std::vector<double>& best_x() const override { return best_x_; }
  double best_f() const override { return best_f_; }
  std::vector<std::vector<double>> population() const override { return x_; }
  nlohmann::json state() const override;
  void restore(const nlohmann::json& state) override;

 private:
  void record(int iteration, const std::vector<double>& batch_f);
  PsoOptions o_;
  Box box_;
  DeSettings de_;
  std::size_t n_;
  Uniform rnd_;
  std::vector<std::vector<double>> x_;  // the population
  std::vector<double> f_;               // its values (exact: a member only enters by beating its cutoff)
  std::vector<double> best_x_;
  double best_f_ = HUGE_VAL;
  int stalled_ = 0, iteration_ = 0;
  std::vector<PsoIteration> history_;
  long evaluations_ = 0;
};

}  // namespace absorber::detail
