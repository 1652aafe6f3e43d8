#pragma once
// The multi-objective PSO (mopso.hpp: the method, its archive and leader rules) as a
// SearchAlgorithm, run by the one loop (run_iterations) like the PSO and DE: mopso_minimize() and
// optimize()'s multi-objective search (optimization_multi.cpp) drive it. It reads every objective
// and the violation of its evaluations, hands +inf cutoffs (every objective exact), has no stall
// rule, and reports an archive instead of a best.
#include "absorber/search/algorithm.hpp"
#include "absorber/search/mopso.hpp"
#include "search/swarm.hpp"

namespace absorber::detail {

class MopsoAlgorithm : public SearchAlgorithm {
 public:
  // Throws std::invalid_argument for invalid options or box, an objective count other than 2
  // or 3, or a reference point of another size.
  MopsoAlgorithm(const MopsoOptions& options, const Box& box, std::size_t objectives, std::vector<double> reference);
  const char* name() const override { return "mopso"; }
  void initialize(const ObjectiveBatchEvaluator& evaluate) override;
  void evolve(const ObjectiveBatchEvaluator& evaluate) override;
  int iterations_done() const override { return iteration_; }
  int iterations_planned() const override { return o_.pso.iterations; }
  std::optional<StopReason> own_stop() const override { return std::nullopt; }  // the budget alone
  long evaluations() const override { return evaluations_; }
  nlohmann::json state() const override;
  void restore(const nlohmann::json& state) override;

  const std::vector<MopsoIteration>& history() const { return history_; }  // one record per iteration, 0 first
  // The archive in its own (insertion) order, and sorted by objective 1 as a result reports it.
  const std::vector<ArchiveMember>& archive() const { return archive_; }
  std::vector<ArchiveMember> archive_by_first_objective() const;

 private:
  void run_batch(const ObjectiveBatchEvaluator& evaluate);
  void record(int iteration, double inertia);
  MopsoOptions o_;
  Box box_;
  std::size_t objectives_;
  std::vector<double> reference_;
  std::size_t n_;
  Uniform rnd_;
  Swarm sw_;
  std::vector<ObjectiveVector> f_;  // the last batch's values
  std::vector<std::vector<double>> pbest_;
  std::vector<ObjectiveVector> pbest_f_;
  std::vector<ArchiveMember> archive_;  // insertion order: among equally crowded members the older one leaves
  int iteration_ = 0;
  std::vector<MopsoIteration> history_;
  long evaluations_ = 0;
};

}  // namespace absorber::detail
