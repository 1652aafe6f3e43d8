// The run's order of phases; optimize(), the single-objective search and polish, the reruns of the bests.
#include "optimization.hpp"

#include <algorithm>
#include <cmath>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/model/paper.hpp"
#include "absorber/search/executor.hpp"

namespace absorber {
namespace detail {

Optimization::Optimization(const Model& model, const OptimizeOptions& options,
                           const std::function<void(const OptimizeProgress&)>& progress, const std::atomic<bool>* stop)
    : model_(model), options_(options), progress_(progress), stop_(stop),
      evaluator_(model, options.threads, {options.early_stopping, options.objective, options.constraints}) {
  s_.options = options;
  s_.beta0_rad_ = model.scenario().absorber.beta0_rad;
  if (options.uncertainty.active()) {  // the K scenarios, drawn once for every design (common random numbers)
    s_.robust.emplace();
    s_.robust->scenarios = draw_scenarios(options.uncertainty, model.scenario(), options.uncertainty.samples, options.uncertainty.seed);
    scenario_models_ = build_scenario_models(model, s_.robust->scenarios);
    robust_ = std::make_unique<RobustBatchEvaluator>(scenario_models_, options.threads, search_run(), options.robust);
  }
}

OptimizeSummary Optimization::run() {
  evaluate_reference_designs();
  s_.nothing_to_attenuate = model_.uncontrolled().peak_endpoint_deflection_m < model_.threshold_m();
  if (s_.nothing_to_attenuate) {
    // Every design has t_a = 0: there is nothing to search. Report the scenario's own design.
    s_.stop_reason = "nothing to attenuate: the uncontrolled peak is below the threshold";
    s_.optimum = s_.scenario_design;
    s_.pso_best = s_.scenario_design;
    s_.polish_result = "skipped";
    s_.pso.stop_reason = "not run";
    return finish();
  }
  if (options_.multi.active()) {
    search_multi();
  } else {
    search();
    polish();
    rerun_bests();
  }
  evaluate_classical_tunings();
  if (options_.companion_runs) {
    evaluate_in_other_model();
    evaluate_beta0_sensitivity();
    check_hardware();
    if (robust_) {
      // The nominal landscape and residual front would describe another objective than the
      // robust statistic: a robust search reports its validation instead.
      validate_robust();
      find_active_bounds();
      s_.pareto_mass = front_of(false);
    } else {
      local_landscape();
      find_active_bounds();
      pareto_fronts();
    }
  } else if (robust_) {
    s_.robust->optimum_runs = RobustBatchEvaluator(scenario_models_, options_.threads, exact_run(), options_.robust).runs(s_.optimum.design);
  }
  return finish();
}

void Optimization::count(const DesignEvaluation& e) {
  ++s_.simulations;  // a robust design's other K - 1 runs are added where it is evaluated
  if (e.status == EvaluationStatus::Failed) ++s_.failed;
  if (e.status == EvaluationStatus::Rejected) ++s_.rejected;
  if (e.status == EvaluationStatus::LowerBound || !e.residual_exact) ++s_.stopped_early;
}

// Exact, full-length runs (reference designs, the optimum, Pareto points).
std::vector<DesignEvaluation> Optimization::exact(const std::vector<AbsorberDesign>& ds) const {
  BatchDesignEvaluator full(model_, std::min<int>(options_.threads, static_cast<int>(ds.size())), exact_run());
  return full.evaluate(ds, {});
}

void Optimization::evaluate_reference_designs() {
  const auto refs = exact({paper_optimum_design(), resolve_design(model_, model_.scenario().absorber.design)});
  s_.paper_optimum = refs[0];
  s_.scenario_design = refs[1];
  s_.simulations += 2;
}

// PSO over the box; the batch evaluator is all it sees.
void Optimization::search() {
  const BatchEvaluator batch = [&](const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff,
                                   std::vector<double>& f) {
    std::vector<AbsorberDesign> ds;
    for (const auto& x : xs) ds.push_back(design_at(x));
    // A robust search compares exact statistics (no cutoff: a statistic has no per-run bound).
    const auto results = options_.executor ? execute(xs, cutoff) : robust_ ? robust_->evaluate(ds) : evaluator_.evaluate(ds, cutoff);
    if (robust_) s_.simulations += static_cast<long>(ds.size() * (scenario_models_.size() - 1));
    for (std::size_t i = 0; i < results.size(); ++i) {
      f[i] = results[i].objective;
      count(results[i]);
      s_.evaluations.push_back(results[i]);
    }
  };
  const PsoObserver observer = [&](const PsoIteration& it, long evaluations) {
    if (progress_) progress_({"pso", it.iteration, options_.pso.iterations, it.best, evaluations});
    return !(stop_ && stop_->load());
  };
  std::optional<PsoState> resumed;
  if (!options_.resume.is_null()) resumed = restore_checkpoint(options_.resume);
  PsoCheckpoint checkpoint;
  if (options_.checkpoint) checkpoint = [&](const PsoState& st) { options_.checkpoint(checkpoint_json(st)); };
  s_.pso = pso_minimize(options_.pso, options_.bounds.box(), batch, observer, stop_, checkpoint, resumed ? &*resumed : nullptr);
  s_.interrupted = s_.pso.stop_reason == "interrupted";
  s_.stop_reason = s_.pso.stop_reason;
  best_x_ = s_.pso.best_x;
  best_f_ = s_.pso.best_f;
}

// NLopt polish from the PSO best. No cutoff here: the simplex compares exact values. The
// settled stop stays on (it leaves t_a exact).
void Optimization::polish() {
  if (s_.interrupted) {
    s_.polish_result = "skipped";
    return;
  }
  Workspace ws(model_);  // NLopt is sequential: its callback runs on this thread
  const auto f = [&](const std::vector<double>& x) {
    const DesignEvaluation e = options_.executor ? execute({x}, {}).front()
                               : robust_         ? robust_->evaluate({design_at(x)}).front()
                                                 : evaluate_design(model_, ws, design_at(x), HUGE_VAL, search_run());
    if (robust_) s_.simulations += static_cast<long>(scenario_models_.size() - 1);
    count(e);
    s_.evaluations.push_back(e);
    if (progress_)
      progress_({"polish", static_cast<int>(s_.evaluations.size() - s_.pso.evaluations), options_.polish.max_evaluations,
                 std::min(best_f_, e.objective), s_.simulations});
    return e.objective;
  };
  const PolishResult p = polish_minimize(options_.polish, options_.bounds.box(), f, best_x_, best_f_, stop_);
  s_.polish_result = p.result;
  s_.polish_evaluations = p.evaluations;
  best_x_ = p.x;
  best_f_ = p.f;
  if (p.interrupted) {
    s_.interrupted = true;
    s_.stop_reason = "interrupted";
  }
}

// Exact full-length runs of the two bests (the residual needs the whole horizon).
void Optimization::rerun_bests() {
  const auto r = robust_ ? robust_exact({design_at(s_.pso.best_x), design_at(best_x_)}) : exact({design_at(s_.pso.best_x), design_at(best_x_)});
  s_.pso_best = r[0];
  s_.optimum = r[1].objective <= r[0].objective ? r[1] : r[0];  // the polish never makes it worse
  s_.polish_gain_s = s_.pso_best.objective - s_.optimum.objective;
  s_.simulations += 2;
}

// A batch through the executor (executor.hpp): one run per design, or K for a robust search
// (models 1..K, reduced here as RobustBatchEvaluator does).
std::vector<DesignEvaluation> Optimization::execute(const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff) {
  std::vector<RunRequest> req;
  const std::size_t k = scenario_models_.size();
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (!robust_) req.push_back({0, xs[i], cutoff.empty() ? HUGE_VAL : cutoff[i]});
    for (std::size_t s = 0; robust_ && s < k; ++s) req.push_back({static_cast<std::uint32_t>(1 + s), xs[i], HUGE_VAL});
  }
  std::vector<DesignEvaluation> runs = options_.executor->run(req);
  if (!robust_) return runs;
  std::vector<DesignEvaluation> out;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const std::vector<DesignEvaluation> mine(runs.begin() + static_cast<long>(i * k), runs.begin() + static_cast<long>((i + 1) * k));
    out.push_back(reduce_runs(scenario_models_, mine, search_run(), options_.robust));
  }
  return out;
}

// Robust evaluations in full (no settled stop): the optimum's statistic as reported.
std::vector<DesignEvaluation> Optimization::robust_exact(const std::vector<AbsorberDesign>& ds) {
  RobustBatchEvaluator full(scenario_models_, options_.threads, exact_run(), options_.robust);
  auto r = full.evaluate(ds);
  s_.simulations += static_cast<long>(ds.size() * (scenario_models_.size() - 1));  // the callers count one per design
  return r;
}

OptimizeSummary Optimization::finish() {
  if (options_.companion_runs) add_activation_estimates();
  if (!s_.nothing_to_attenuate) s_.benefit = benefit_over_bare_arm(model_, s_.optimum.metrics);
  s_.wall_time_s = clock_.seconds();
  return std::move(s_);
}

}  // namespace detail

OptimizeSummary optimize(const Model& model, const OptimizeOptions& options,
                         const std::function<void(const OptimizeProgress&)>& progress, const std::atomic<bool>* stop) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError(error);
  return detail::Optimization(model, options, progress, stop).run();
}

}  // namespace absorber
