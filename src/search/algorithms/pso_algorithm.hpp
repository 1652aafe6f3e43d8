#pragma once
// The in-house PSO as a SearchAlgorithm (algorithm.hpp); pso_minimize() runs it in run_search().
#include "absorber/search/algorithm.hpp"
#include "search/swarm.hpp"

namespace absorber::detail {

class PsoAlgorithm : public SingleObjectiveAlgorithm {
 public:
  // Throws std::invalid_argument for invalid options or box.
  PsoAlgorithm(const PsoOptions& options, const Box& box);
  const char* name() const override { return "pso"; }
  void initialize(const ObjectiveBatchEvaluator& evaluate) override;
  void evolve(const ObjectiveBatchEvaluator& evaluate) override;
  int iterations_done() const override { return iteration_; }
  int iterations_planned() const override { return o_.iterations; }
  std::optional<StopReason> own_stop() const override;
  const std::vector<PsoIteration>& history() const override { return history_; }
  long evaluations() const override { return evaluations_; }
  const std::vector<double>& best_x() const override { return gbest_; }
  double best_f() const override { return gbest_f_; }
  std::vector<std::vector<double>> population() const override { return sw_.x; }
  nlohmann::json state() const override;
  void restore(const nlohmann::json& state) override;
  // The same state as a struct (pso.hpp's PsoState, the free function's checkpoint).
  PsoState swarm_state() const;
  void restore(const PsoState& state);

 private:
  double mean_of() const;
  PsoOptions o_;
  Box box_;
  std::size_t n_;
  Uniform rnd_;
  Swarm sw_;
  std::vector<double> f_, cutoff_;
  std::vector<std::vector<double>> pbest_;
  std::vector<double> pbest_f_, gbest_;
  double gbest_f_ = 0.0;
  int stalled_ = 0, iteration_ = 0;
  std::vector<PsoIteration> history_;
  long evaluations_ = 0;
};

}  // namespace absorber::detail
