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
#include <future>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "absorber/search/algorithm.hpp"
#include "absorber/search/evaluator.hpp"
#include "absorber/search/optimize.hpp"
#include "analysis/model_batch.hpp"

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
  ~Optimization();
  OptimizeSummary run();

 private:
  AbsorberDesign design_at(const std::vector<double>& x) const {
    return options_.bounds.to_design(x, model_.scenario().absorber.design);
  }
  // Exact runs of designs of the search's space through an evaluator (the optimum, the fronts' points).
  std::vector<DesignEvaluation> rerun(Evaluator& e, const std::vector<AbsorberDesign>& ds);
  void sync_counts() {  // the evaluators' counters into the summary
    s_.simulations = eval_->counts.simulations;
    s_.failed = eval_->counts.failed;
    s_.rejected = eval_->counts.rejected;
    s_.stopped_early = eval_->counts.stopped_early;
  }
  void evaluate_reference_designs();
  // The search's space: the free variables (lower < upper); a fixed one (lower == upper) is held
  // at its value. With none fixed, expand and reduce copy.
  Box free_box() const;
  std::vector<double> expand(const std::vector<double>& y) const;
  std::vector<double> reduce(const std::vector<double>& x) const;
  std::vector<std::vector<double>> expand_all(const std::vector<std::vector<double>>& ys) const;
  void search(const PsoOptions& pso);
  void search_restarts();
  void search_multi();
  MopsoOptions mopso_options() const;  // the run's swarm settings and its archive's
  void polish_front_ends(MultiObjectiveSummary& m, std::vector<ArchiveMember>& front, const MultiBatchEvaluator& batch,
                         std::size_t first);
  void polish();
  void rerun_bests();

  // checkpoint.cpp
 public:
  // The checkpoint's state restored as a resume would, without searching (check_checkpoint()).
  void check_resume();

 private:
  nlohmann::json fingerprint() const;
  nlohmann::json checkpoint_json(const SearchAlgorithm& a) const;
  void restore_common(const nlohmann::json& j, const char* search);
  void restore_restarts(const nlohmann::json& j);
  // A larger iteration count than the checkpoint's: the search goes on (checkpoint.cpp).
  bool extends(const nlohmann::json& j) const;
  nlohmann::json common_checkpoint_json() const;
  // The multi-objective search's checkpoint: the run's evaluations and counters, the MOPSO's state.
  nlohmann::json multi_checkpoint_json(const SearchAlgorithm& a) const;
  void restore_multi_checkpoint(const nlohmann::json& j, SearchAlgorithm& a);
  void restore_checkpoint(const nlohmann::json& j, SearchAlgorithm& a);
  DesignEvaluation restored_evaluation(const nlohmann::json& ej) const;


  // companion_runs.cpp
  OptimizeOptions nominal_companion_options() const;  // the robust run's nominal search
  void validate_robust();
  void evaluate_in_other_model();
  void evaluate_classical_tunings();
  void evaluate_beta0_sensitivity();
  void start_modal_models();
  void release_modal_design();
  void check_modes();
  void check_damping();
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
  SearchModels models_;                  // the nominal model and a robust search's K scenarios
  bool robust_ = false;                  // a robust search (uncertainty.active())
  std::vector<std::size_t> free_;        // the free variables' indices, in order
  std::unique_ptr<RunEvaluators> eval_;  // every phase's evaluators and the run's counters
  int restart_ = 0;  // the restart under way (search_restarts)
  // The best restart so far: what the answer is taken from when the restarts are done.
  struct KeptRestart {
    PsoResult pso;
    std::vector<double> x;
    double f = 0.0;
    std::string polish_result;
    int polish_evaluations = 0;
  };
  std::optional<KeptRestart> best_restart_;
  std::size_t restart_first_ = 0;  // the restart under way's first evaluation
  int resume_restart_ = -1;        // the restart a checkpoint continues (-1: none)
  // The last search state written: a later phase's checkpoint (the robust run's nominal
  // companion search) is written inside it, so that a resume finds the search done.
  nlohmann::json last_search_state_;
  std::vector<double> best_x_;
  double best_f_ = 0.0;
  // The modal check, on a thread of their own beside the search (start_modal_models): its models,
  // then, once the optimum is known (release_modal_design), the optimum's runs in them. An
  // abandoned run (an exception) stops the models after the step under way; the promise, declared
  // after the future, is destroyed first, so a thread still waiting for the design ends.
  std::atomic<bool> abandon_modal_{false};
  std::future<ModalConvergence> modal_check_;
  std::promise<AbsorberDesign> modal_design_;
};

}  // namespace absorber::detail
