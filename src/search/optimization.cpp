// The run's order of phases; optimize(), the single-objective search and polish, the reruns of the bests.
#include "optimization.hpp"
#include "search/cross_check.hpp"
#include "search/reference_runs.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/model/paper.hpp"
#include "absorber/search/executor.hpp"

namespace absorber {
namespace detail {

Optimization::Optimization(const Model& model, const OptimizeOptions& options,
                           const std::function<void(const OptimizeProgress&)>& progress, const std::atomic<bool>* stop)
    : model_(model), options_(options), progress_(progress), stop_(stop) {
  s_.options = options;
  s_.beta0_rad_ = model.scenario().absorber.beta0_rad;
  models_.nominal = &model;
  const Box box = options.bounds.box();
  for (std::size_t j = 0; j < box.dim(); ++j)
    if (box.lower[j] < box.upper[j]) free_.push_back(j);
  if (options.uncertainty.active()) {  // the K scenarios, drawn once for every design (common random numbers)
    s_.robust.emplace();
    s_.robust->scenarios = draw_scenarios(options.uncertainty, model.scenario(), options.uncertainty.samples, options.uncertainty.seed);
    models_.scenarios = build_scenario_models(model, s_.robust->scenarios);
    robust_ = true;
  }
  eval_ = make_evaluators(models_, options);
}

Optimization::~Optimization() { abandon_modal_ = true; }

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
  start_modal_models();
  if (options_.multi.active()) {
    search_multi();
  } else {
    search_restarts();
    rerun_bests();
  }
  release_modal_design();
  evaluate_classical_tunings();
  if (options_.companion_runs) {
    // Each companion step a progress step ("companion", k of 6): they take seconds after the search.
    int step = 0;
    const auto stepped = [&] {
      if (progress_) progress_({"companion", ++step, 6, s_.optimum.objective, eval_->counts.simulations});
    };
    evaluate_in_other_model();
    stepped();
    evaluate_beta0_sensitivity();
    stepped();
    if (robust_) {
      check_modes();
      check_damping();
      stepped();
      // The nominal landscape and residual front would describe another objective than the
      // robust statistic: a robust search reports its validation instead.
      validate_robust();
      stepped();
      find_active_bounds();
      stepped();
      s_.pareto_mass = front_of(false);
      stepped();
    } else {
      local_landscape();
      stepped();
      find_active_bounds();
      stepped();
      pareto_fronts();
      stepped();
      check_damping();
      stepped();
    }
  } else if (robust_) {
    s_.robust->optimum_runs = RobustBatchEvaluator(models_.scenarios, options_.threads, exact_run(), options_.robust,
                                                   footprint_placement(model_, options_.uncertainty, s_.robust->scenarios))
                                  .runs(s_.optimum.design);
  }
  return finish();
}

std::vector<DesignEvaluation> Optimization::rerun(Evaluator& e, const std::vector<AbsorberDesign>& ds) {
  std::vector<std::vector<double>> xs;
  for (const AbsorberDesign& d : ds) xs.push_back(design_vector(d));
  return e.evaluate(xs, RunMode::Exact);
}

// The paper's optimum is a rod design in every family and the scenario's own design may give a
// TMD's k and c instead of its ratios: neither is a point of the search's design space, which
// is what an evaluator takes, so these two run here, on the nominal model.
// A study's searches may share them (OptimizeOptions::reference_runs): then only the search that
// ran them counts them.
void Optimization::evaluate_reference_designs() {
  const std::vector<AbsorberDesign> ds{paper_optimum_design(), resolve_design(model_, model_.scenario().absorber.design)};
  std::vector<DesignEvaluation> refs;
  bool ran = true;
  if (options_.reference_runs) {
    refs = options_.reference_runs->evaluate(model_, ds, exact_run(), options_.threads, ran);
  } else {
    BatchDesignEvaluator full(model_, std::min<int>(options_.threads, static_cast<int>(ds.size())), exact_run());
    refs = full.evaluate(ds, {});
  }
  s_.paper_optimum = refs[0];
  s_.scenario_design = refs[1];
  if (ran) eval_->add(static_cast<long>(ds.size()));
}

Box Optimization::free_box() const {
  const Box b = options_.bounds.box();
  Box out;
  for (std::size_t j : free_) {
    out.lower.push_back(b.lower[j]);
    out.upper.push_back(b.upper[j]);
  }
  return out;
}

std::vector<double> Optimization::expand(const std::vector<double>& y) const {
  std::vector<double> x = options_.bounds.box().lower;  // a fixed variable's value (lower == upper)
  for (std::size_t k = 0; k < free_.size(); ++k) x[free_[k]] = y[k];
  return x;
}

std::vector<double> Optimization::reduce(const std::vector<double>& x) const {
  std::vector<double> y;
  for (std::size_t j : free_) y.push_back(x[j]);
  return y;
}

std::vector<std::vector<double>> Optimization::expand_all(const std::vector<std::vector<double>>& ys) const {
  std::vector<std::vector<double>> xs;
  xs.reserve(ys.size());
  for (const auto& y : ys) xs.push_back(expand(y));
  return xs;
}

// Restart k: the search and its polish from seed restart_seed(seed, k); the best restart is the
// answer (the first of equals, so one restart is the plain search, bit for bit), every restart
// goes to the convergence verdict. Restarts run one after another: each already fills the
// evaluator's batches, and the same seed then gives the same restarts on any executor.
void Optimization::search_restarts() {
  int from = 0;
  if (!options_.resume.is_null()) {
    // The restarts done and the one under way come back from the checkpoint (search() restores
    // the latter's algorithm state); a checkpoint taken after the search continues its last.
    try {
      restore_common(options_.resume, options_.algorithm.c_str());
      restore_restarts(options_.resume);
    } catch (const nlohmann::json::exception& e) {
      throw InputError("--resume", "the checkpoint", std::string("is not a complete checkpoint: ") + e.what());
    }
    from = resume_restart_;
    // The state a later phase's checkpoint is written inside, until this run writes its own.
    last_search_state_ = options_.resume;
    last_search_state_.erase("companion");
  }
  for (int k = from; k < options_.restarts; ++k) {
    PsoOptions pso = options_.pso;
    pso.seed = restart_seed(options_.pso.seed, k);
    restart_ = k;
    if (k != resume_restart_) restart_first_ = s_.evaluations.size();
    const std::size_t first = restart_first_;
    search(pso);
    polish();
    RestartOutcome o;
    o.seed = pso.seed;
    o.objective = best_f_;
    o.x = best_x_;
    o.evaluations = static_cast<long>(s_.evaluations.size() - first);
    o.first_evaluation = static_cast<long>(first);
    o.search_evaluations = s_.pso.evaluations;
    o.interrupted = s_.interrupted;
    // When the swarm last improved, as a share of its iterations (the verdict's advice reads it).
    const auto& h = s_.pso.history;
    int last = 0;
    for (std::size_t i = 1; i < h.size(); ++i)
      if (h[i].best < h[i - 1].best) last = h[i].iteration;
    // Of the planned iterations: a swarm that stopped itself on a stall did not improve late.
    o.last_improvement_fraction = pso.iterations > 0 ? static_cast<double>(last) / pso.iterations : 0.0;
    s_.restarts.push_back(o);
    if (!best_restart_ || best_f_ < best_restart_->f)
      best_restart_ = KeptRestart{s_.pso, best_x_, best_f_, s_.polish_result, s_.polish_evaluations};
    if (s_.interrupted) break;  // what was found so far is the answer
  }
  KeptRestart& best = *best_restart_;
  s_.pso = best.pso;
  best_x_ = best.x;
  best_f_ = best.f;
  s_.polish_result = best.polish_result;
  s_.polish_evaluations = best.polish_evaluations;
  if (!s_.interrupted) s_.stop_reason = s_.pso.stop_reason;  // the answer's search's (an interrupt stays "interrupted")
  // The verdict over the restarts that ran to the end (a restart cut short by the user says nothing
  // about convergence); with none, the one that was cut short, which cannot judge alone.
  std::vector<RestartOutcome> complete;
  for (const RestartOutcome& r : s_.restarts)
    if (!r.interrupted) complete.push_back(r);
  const Box box = options_.bounds.box();
  s_.convergence = judge_convergence(complete.empty() ? std::vector<RestartOutcome>{s_.restarts.back()} : complete, box.lower, box.upper);
}

// The algorithm over the free variables' box; the batch evaluator is all it sees.
void Optimization::search(const PsoOptions& pso) {
  const BatchEvaluator batch = [&](const std::vector<std::vector<double>>& ys, const std::vector<double>& cutoff,
                                   std::vector<double>& f) {
    // A robust search compares exact statistics (RobustEvaluator: a statistic has no per-run bound).
    const auto results = eval_->search->evaluate(expand_all(ys), RunMode::Search, cutoff);
    for (std::size_t i = 0; i < results.size(); ++i) {
      f[i] = results[i].objective;
      s_.evaluations.push_back(results[i]);
    }
  };
  const PsoObserver observer = [&](const PsoIteration& it, long evaluations) {
    if (progress_) progress_({"pso", it.iteration, pso.iterations, it.best, evaluations, restart_, options_.restarts});
    return !(stop_ && stop_->load());
  };
  // The algorithm by name (algorithm.hpp's registry; "pso" by default), in the one search loop.
  const std::unique_ptr<SingleObjectiveAlgorithm> algorithm = make_algorithm(options_.algorithm, pso, free_box());
  // The checkpoint's restart continues from its state; the restarts after it start afresh.
  const bool resumed = restart_ == resume_restart_;
  if (resumed) {
    try {
      algorithm->restore(options_.resume.at(algorithm->name()));
    } catch (const nlohmann::json::exception& e) {
      throw InputError("--resume", "the search state", std::string("is not complete: ") + e.what());
    } catch (const std::invalid_argument& e) {
      throw InputError("--resume", "the search state", e.what());
    }
  }
  std::function<void(const SearchAlgorithm&)> checkpoint;
  if (options_.checkpoint)
    checkpoint = [&](const SearchAlgorithm& a) {
      last_search_state_ = checkpoint_json(a);
      options_.checkpoint(last_search_state_);
    };
  s_.pso = run_search(*algorithm, batch, observer, stop_, checkpoint, resumed);
  s_.pso.best_x = expand(s_.pso.best_x);
  s_.pso.final_positions = expand_all(s_.pso.final_positions);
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
  double best = best_f_;  // the best so far (the progress never shows a value that goes up)
  const std::size_t start = s_.evaluations.size();  // this restart's polish steps are counted from here
  const auto f = [&](const std::vector<double>& y) {  // NLopt is sequential: one design a call
    const DesignEvaluation e = eval_->search->evaluate({expand(y)}, RunMode::Search).front();
    s_.evaluations.push_back(e);
    best = std::min(best, e.objective);
    if (progress_)
      progress_({"polish", static_cast<int>(s_.evaluations.size() - start), options_.polish.max_evaluations, best,
                 eval_->counts.simulations, restart_, options_.restarts});
    return e.objective;
  };
  const PolishResult p = polish_minimize(options_.polish, free_box(), f, reduce(best_x_), best_f_, stop_);
  s_.polish_result = p.result;
  s_.polish_evaluations = p.evaluations;
  best_x_ = expand(p.x);
  best_f_ = p.f;
  if (p.interrupted) {
    s_.interrupted = true;
    s_.stop_reason = "interrupted";
  }
}

// Exact full-length runs of the two bests (the residual needs the whole horizon).
void Optimization::rerun_bests() {
  const auto r = eval_->search->evaluate({s_.pso.best_x, best_x_}, RunMode::Exact);
  s_.pso_best = r[0];
  s_.optimum = r[1].objective <= r[0].objective ? r[1] : r[0];  // the polish never makes it worse
  s_.polish_gain_s = s_.pso_best.objective - s_.optimum.objective;
}

OptimizeSummary Optimization::finish() {
  if (options_.companion_runs) add_activation_estimates();
  // Last: the modal check may still be under way on its own thread (start_modal_models).
  if (options_.companion_runs && !robust_ && !s_.nothing_to_attenuate) check_modes();
  if (!s_.nothing_to_attenuate) s_.benefit = benefit_over_bare_arm(model_, s_.optimum.metrics);
  sync_counts();
  s_.wall_time_s = clock_.seconds();
  return std::move(s_);
}

}  // namespace detail

OptimizeSummary optimize(const Model& model, const OptimizeOptions& options,
                         const std::function<void(const OptimizeProgress&)>& progress, const std::atomic<bool>* stop) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError(error);
  if (options.uncertainty.auto_samples) return optimize_auto_samples(model, options, progress, stop);  // rounds of K (robust.cpp)
  OptimizeSummary s = detail::Optimization(model, options, progress, stop).run();
  if (!options.cross_check.empty() && !s.interrupted && !s.nothing_to_attenuate) {
    s.cross_check = detail::cross_check(model, options, s, progress, stop);
    if (s.cross_check) s.simulations += s.cross_check->simulations;
  }
  return s;
}

}  // namespace absorber
