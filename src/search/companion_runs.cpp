// The runs the reports read beside the optimum: the other model, beta0, the classical tunings,
// the hardware checks, the robust validation, the active bounds, the landscape, the activation estimates.
#include "absorber/model/absorber_family.hpp"
#include "optimization.hpp"

#include <cmath>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/model/paper.hpp"
#include "search/modal_models.hpp"
#include "search/ensemble_batch.hpp"
#include "model/families/family.hpp"

namespace absorber::detail {

// The robust run's nominal search: the same problem and settings without the uncertainty.
OptimizeOptions Optimization::nominal_companion_options() const {
  OptimizeOptions nominal = options_;
  nominal.uncertainty = {};
  nominal.companion_runs = false;
  nominal.checkpoint = {};
  nominal.resume = nullptr;
  return nominal;
}

// The robust optimum beside the nominal one: the nominal search with the same
// settings (samples "auto": the first round's, reused), both optima's runs in the search's
// scenarios, and both on a fresh validation sample.
void Optimization::validate_robust() {
  OptimizeSummary::Robust& rb = *s_.robust;
  // The runs in each scenario, unreduced, and the validation sample's models (not the executor's):
  // on this process's threads.
  RobustBatchEvaluator full(models_.scenarios, options_.threads, exact_run(), options_.robust,
                            footprint_placement(model_, options_.uncertainty, rb.scenarios));
  rb.optimum_runs = full.runs(s_.optimum.design);
  if (options_.uncertainty.nominal_optimum) {
    rb.nominal_optimum = *options_.uncertainty.nominal_optimum;  // samples "auto": searched in an earlier round
  } else {
    OptimizeOptions nominal = nominal_companion_options();
    // Its checkpoint is written inside the robust run's last search state, so that a resume finds
    // the robust search done and this one under way. A run already interrupted writes none (its
    // checkpoint stays the robust search's); a resume past the robust search continues this one.
    const nlohmann::json& resume = options_.resume;
    if (!resume.is_null() && resume.is_object() && resume.contains("companion") && !extends(resume)) nominal.resume = resume.at("companion");
    if (options_.checkpoint && !s_.interrupted && !last_search_state_.is_null())
      nominal.checkpoint = [this](const nlohmann::json& inner) {
        nlohmann::json j = last_search_state_;
        j["companion"] = inner;
        options_.checkpoint(j);
      };
    const OptimizeSummary ns = optimize(model_, nominal, {}, stop_);
    if (ns.interrupted) {  // the comparison is not complete: the run is resumed from here
      s_.interrupted = true;
      s_.stop_reason = "interrupted";
    }
    eval_->add(ns.simulations);
    rb.nominal_optimum = ns.optimum;
  }
  eval_->add(2 * static_cast<long>(models_.scenarios.size()));
  rb.nominal_optimum_on_sample = full.evaluate({rb.nominal_optimum.design}).front();
  if (options_.uncertainty.validation_samples == 0 || !options_.uncertainty.scenarios.empty()) return;
  rb.validation = draw_scenarios(options_.uncertainty, model_.scenario(), options_.uncertainty.validation_samples,
                                 options_.uncertainty.validation_seed);
  const std::vector<Model> vm = build_scenario_models(model_, rb.validation);
  RobustBatchEvaluator ve(vm, options_.threads, exact_run(), options_.robust, footprint_placement(model_, options_.uncertainty, rb.validation));
  const auto r = ve.evaluate({s_.optimum.design, rb.nominal_optimum.design});
  rb.robust_on_validation = r[0];
  rb.nominal_on_validation = r[1];
  eval_->add(ve.simulations());
}

// The two optima in the other model, same impulse (the speed is fixed, not recalibrated).
void Optimization::evaluate_in_other_model() {
  Scenario other = model_.scenario();
  other.model = other.model == "exact" ? "paper" : "exact";
  other.impact.target_peak_m.reset();
  other.impact.speed_m_s = model_.impact_speed_m_s();
  s_.other_model = other.model;
  // A scenario the other model cannot take (free joints are the exact model's alone) leaves
  // these two evaluations failed with the reason; the search's own result stands.
  try {
    const Model other_model = build_model(other);
    BatchDesignEvaluator ev(other_model, std::min(options_.threads, 2), exact_run());
    const auto r = ev.evaluate({s_.optimum.design, paper_optimum_design()}, {});
    s_.optimum_other_model = r[0];
    s_.paper_optimum_other_model = r[1];
    eval_->add(3);
  } catch (const InputError& e) {
    const std::string why = std::string("not evaluated in the ") + other.model + " model: " + e.what();
    s_.optimum_other_model = failed_evaluation(model_, s_.optimum.design, why, options_.objective);
    s_.paper_optimum_other_model = failed_evaluation(model_, paper_optimum_design(), why, options_.objective);
  }
}

// The optimum beside its family's classical tunings at its own mass and position (the TMD's).
void Optimization::evaluate_classical_tunings() {
  const auto refs = families::get(options_.bounds.family).reference_tunings(model_, s_.optimum.design);
  if (refs.empty()) return;
  std::vector<AbsorberDesign> ds;
  for (const auto& r : refs) ds.push_back(r.second);
  const auto r = rerun(*eval_->nominal, ds);
  for (std::size_t i = 0; i < refs.size(); ++i) s_.classical_tunings.emplace_back(refs[i].first, r[i]);
}

// The optimum at beta0 / 10 and beta0 * 10 (same impact speed); the rod's alone (a point
// absorber starts at rest on its spring).
void Optimization::evaluate_beta0_sensitivity() {
  const double b0 = model_.scenario().absorber.beta0_rad;
  const bool rod = has_rod_kernel(s_.optimum.design);  // only the rod has a beta0
  std::vector<double> factors;                         // the points with a run of their own
  std::vector<Scenario> scenarios;
  for (double f : {0.1, 10.0}) {
    if (!rod || std::abs(b0 * f) >= 3.14159) continue;
    Scenario sc = model_.scenario();
    sc.absorber.beta0_rad = b0 * f;
    sc.impact.target_peak_m.reset();
    sc.impact.speed_m_s = model_.impact_speed_m_s();
    factors.push_back(f);
    scenarios.push_back(sc);
  }
  // The models, then the runs, each as one batch; an error is thrown where the points one after
  // another would throw it.
  const std::vector<ModelOutcome> models = build_models(scenarios, options_.threads);
  std::vector<EnsembleRequest> req;
  std::vector<std::exception_ptr> errors;
  for (const ModelOutcome& m : models) {
    req.push_back({m.model ? &*m.model : nullptr, &s_.optimum.design, HUGE_VAL});
    errors.push_back(m.error);
  }
  const std::vector<DesignEvaluation> runs = evaluate_runs(req, exact_run(), options_.threads, errors);
  std::size_t k = 0;
  for (double f : {0.1, 1.0, 10.0}) {
    if (f == 1.0) {
      s_.beta0_sensitivity.emplace_back(b0, s_.optimum);
      continue;
    }
    if (k == factors.size() || factors[k] != f) continue;
    if (errors[k]) std::rethrow_exception(errors[k]);
    s_.beta0_sensitivity.emplace_back(b0 * f, runs[k]);
    eval_->add(2);
    ++k;
  }
}

// The modal check's models do not depend on the design: with two threads or more they are built
// on a thread of their own from the search's start, and the optimum's runs in them follow there
// as soon as it is known, beside the other checks. Their calibrations are the run's longest chain
// of runs that must run one after another (four bare-arm runs each, a three-mode run about 28
// times a one-mode run). The same check either way: build_models() gives
// build_model()'s on any thread count.
void Optimization::start_modal_models() {
  if (!options_.companion_runs || options_.modal_check_extra_modes <= 0 || options_.threads < 2) return;
  std::vector<Scenario> scenarios = modal_check_scenarios(model_, options_.modal_check_extra_modes);
  if (scenarios.empty()) return;
  std::future<AbsorberDesign> design = modal_design_.get_future();
  modal_check_ = std::async(std::launch::async, [this, scenarios = std::move(scenarios), design = std::move(design)]() mutable {
    const std::vector<ModelOutcome> built = build_models(scenarios, options_.threads, &abandon_modal_);
    const AbsorberDesign d = design.get();  // throws when the run ended without an optimum
    return modal_convergence(model_, d, options_.modal_check_extra_modes, options_.threads, options_.objective, built);
  });
}

// The optimum is final: the modal thread may run it.
void Optimization::release_modal_design() {
  if (modal_check_.valid()) modal_design_.set_value(s_.optimum.design);
}

// The optimum with more beam modes (hardware_checks.hpp).
void Optimization::check_modes() {
  if (options_.modal_check_extra_modes > 0) {
    const AbsorberDesign& d = s_.optimum.design;
    s_.modal_convergence = modal_check_.valid() ? modal_check_.get()
                                                : modal_convergence(model_, d, options_.modal_check_extra_modes, options_.threads, options_.objective);
    eval_->add(static_cast<long>(s_.modal_convergence->runs.size()));
  }
}

// The optimum over link damping ratios (hardware_checks.hpp).
void Optimization::check_damping() {
  if (options_.damping_table) {
    s_.damping_sensitivity = damping_sensitivity(model_, s_.optimum.design, damping_table_ratios(), options_.threads, options_.objective);
    eval_->add(static_cast<long>(s_.damping_sensitivity.size()));
  }
}

// The optimum's neighbourhood and the 1-D scans through it: exact runs.
// The optimum's variables on a bound, each with one exact run a step inside.
void Optimization::find_active_bounds() {
  const Box box = options_.bounds.box();
  const auto& names = variable_names(options_.bounds.family);
  const std::vector<double> x = design_vector(s_.optimum.design);
  std::vector<AbsorberDesign> inside;
  for (std::size_t K = 0; K < x.size(); ++K) {
    const double lo = box.lower[K], hi = box.upper[K], range = hi - lo;
    if (!(range > 0.0)) continue;  // a fixed variable: at its value by the designer's choice, not a bound
    for (bool upper : {false, true}) {
      const double b = upper ? hi : lo;
      if (!(std::abs(x[K] - b) <= kActiveBoundTolerance * range)) continue;
      ActiveBound a;
      a.variable = names[K];
      a.upper = upper;
      a.bound = b;
      a.step = 0.01 * range;
      std::vector<double> xi = x;
      xi[K] = b + (upper ? -a.step : a.step);
      inside.push_back(design_at(xi));
      s_.active_bounds.push_back(a);
    }
  }
  if (inside.empty()) return;
  const std::vector<DesignEvaluation> r = rerun(*eval_->search, inside);
  for (std::size_t i = 0; i < r.size(); ++i) {
    ActiveBound& a = s_.active_bounds[i];
    a.inward = r[i];
    a.attenuation_time_change_s = r[i].metrics.attenuation.time_s - s_.optimum.metrics.attenuation.time_s;
    a.objective_change = r[i].objective - s_.optimum.objective;
    a.slope_per_unit = a.objective_change / a.step;
  }
}

void Optimization::local_landscape() {
  LandscapeOptions lo;
  lo.threads = options_.threads;
  lo.objective = options_.objective;
  lo.coarse_points = 0;  // the fine scans only: the report draws them; absorber-landscape has the whole box
  s_.local_robustness = local_robustness(model_, options_.bounds, s_.optimum.design, lo);
  s_.scans = scans_through(model_, options_.bounds, s_.optimum.design, lo);
  eval_->add(static_cast<long>(s_.local_robustness->neighbours.size()) + 1);  // landscape.cpp runs them
  for (const Scan1D& sc : s_.scans) eval_->add(static_cast<long>(sc.points.size()));
}

// The slow flow's activation estimate of every evaluated design and of the optimum, for the
// reports (which compute nothing themselves).
void Optimization::add_activation_estimates() {
  auto estimate = [&](DesignEvaluation& e) {
    if (e.status == EvaluationStatus::Rejected || !has_rod_kernel(e.design)) return;  // the slow flow is the rod's
    try {  // no exception may leave the parallel loop: one becomes the estimate's failure
      e.activation = activation_at_impact(model_, e.design);
    } catch (const std::exception& ex) {
      e.activation = ActivationEstimate{};
      e.activation->failure = ex.what();
    }
  };
  const long n = static_cast<long>(s_.evaluations.size());
  // Independent estimates, each into its own slot: the same result on any thread count.
#pragma omp parallel for num_threads(options_.threads) schedule(dynamic, 16)
  for (long i = 0; i < n; ++i) estimate(s_.evaluations[static_cast<std::size_t>(i)]);
  estimate(s_.optimum);
}

}  // namespace absorber::detail
