#pragma once
// One run of optimize() (optimize.hpp), in named phases that share the summary, the evaluators
// and the counters. Internal to the library: the phases live in their own files,
//   optimization.cpp        the run's order, the single-objective search and polish, the reruns
//   optimization_multi.cpp  the multi-objective search and the polish of its front's ends
//   checkpoint.cpp          the search's state as JSON, and back
//   companion_runs.cpp      the runs the reports read beside the optimum
//   pareto_fronts.cpp       the (t_a, mass) and (t_a, residual) fronts
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "absorber/search/optimize.hpp"

namespace absorber::detail {

class Clock {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

class Optimization {
 public:
  Optimization(const Model& model, const OptimizeOptions& options,
               const std::function<void(const OptimizeProgress&)>& progress, const std::atomic<bool>* stop);
  OptimizeSummary run();

 private:
  AbsorberDesign design_at(const std::vector<double>& x) const {
    return options_.bounds.to_design(x, model_.scenario().absorber.design);
  }
  void count(const DesignEvaluation& e);
  std::vector<DesignEvaluation> exact(const std::vector<AbsorberDesign>& ds) const;
  void evaluate_reference_designs();
  void search();
  void search_multi();
  void polish_front_ends(MultiObjectiveSummary& m, std::vector<ArchiveMember>& front, const MultiBatchEvaluator& batch,
                         std::size_t first);
  void polish();
  void rerun_bests();

  // checkpoint.cpp
  nlohmann::json fingerprint() const;
  nlohmann::json checkpoint_json(const PsoState& st) const;
  void restore_common(const nlohmann::json& j, const char* search);
  nlohmann::json common_checkpoint_json() const;
  nlohmann::json mopso_checkpoint_json(const MopsoState& st) const;
  MopsoState restore_mopso_checkpoint(const nlohmann::json& j);
  PsoState restore_checkpoint(const nlohmann::json& j);
  DesignEvaluation restored_evaluation(const nlohmann::json& ej) const;

  std::vector<DesignEvaluation> execute(const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff);
  std::vector<DesignEvaluation> robust_exact(const std::vector<AbsorberDesign>& ds);

  // companion_runs.cpp
  void validate_robust();
  void evaluate_in_other_model();
  void evaluate_classical_tunings();
  void evaluate_beta0_sensitivity();
  void check_hardware();
  void find_active_bounds();
  void local_landscape();
  void add_activation_estimates();

  static bool usable(const DesignEvaluation& e) {
    return e.status != EvaluationStatus::Failed && e.status != EvaluationStatus::Rejected;
  }
  // pareto_fronts.cpp
  std::vector<ParetoPoint> front_of(bool residual);
  void rerun_best_for_residual();
  void pareto_fronts();

  OptimizeSummary finish();

  EvaluationOptions exact_run() const { return {false, options_.objective, options_.constraints}; }
  EvaluationOptions search_run() const { return {options_.early_stopping, options_.objective, options_.constraints}; }
  const Model& model_;
  const OptimizeOptions& options_;
  const std::function<void(const OptimizeProgress&)>& progress_;
  const std::atomic<bool>* stop_;
  const Clock clock_;
  OptimizeSummary s_;
  BatchDesignEvaluator evaluator_;
  std::vector<Model> scenario_models_;             // a robust search's K scenarios
  std::unique_ptr<RobustBatchEvaluator> robust_;   // and their evaluator
  std::vector<double> best_x_;
  double best_f_ = 0.0;
};

}  // namespace absorber::detail
