#include "absorber/search/hardware_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <new>

#include "absorber/analysis/calibration.hpp"
#include "absorber/model/coefficients.hpp"
#include "search/modal_models.hpp"
#include "search/ensemble_batch.hpp"

namespace absorber {

namespace {

std::string fmt(double v, const char* f = "%.3g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// "exact model, 2 modes, link damping 0.5 %": what a bare-arm comparison holds fixed.
std::string scenario_context(const Model& model) {
  const Scenario& s = model.scenario();
  const int modes = link_modes(s);
  std::string damping;
  bool uniform = true;
  for (int i = 1; i < modes; ++i) uniform = uniform && s.arm.damping_ratio(i) == s.arm.damping_ratio(0);
  if (uniform) {
    damping = "link damping " + fmt(100.0 * s.arm.damping_ratio(0)) + " %";
  } else {
    damping = "modal damping";
    for (int i = 0; i < modes; ++i) damping += (i ? " / " : " ") + fmt(100.0 * s.arm.damping_ratio(i));
    damping += " %";
  }
  return s.model + " model, " + std::to_string(modes) + (modes == 1 ? " mode, " : " modes, ") + damping;
}

std::string time_text(double t, bool censored) { return censored ? "more than " + fmt(t, "%.3g") + " s" : fmt(t, "%.3g") + " s"; }

EvaluationOptions exact_options(ObjectiveKind kind) { return {false, kind, {}}; }

// The model's scenario with the same impact (target peak, or the resolved speed when not calibrated).
Scenario same_impact(const Model& model) {
  Scenario s = model.scenario();
  if (!model.calibrated()) s.impact.speed_m_s = model.impact_speed_m_s();
  return s;
}

// The failure parallel_runs() gives a run that throws (a lost allocation still ends the checks).
std::string failure_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& x) {
    return std::string("the evaluation threw: ") + x.what();
  } catch (...) {
    return "the evaluation threw an unknown exception";
  }
}

// evaluate_design() of `design` with no early stop in each model (none where errors[i] is set:
// its model failed), as one batch of runs; a run that throws sets errors[i].
std::vector<DesignEvaluation> evaluate_in_models(const std::vector<const Model*>& models, const AbsorberDesign& design, int threads,
                                                 ObjectiveKind kind, std::vector<std::exception_ptr>& errors) {
  std::vector<detail::EnsembleRequest> req;
  for (const Model* m : models) req.push_back({m, &design, HUGE_VAL});
  return detail::evaluate_runs(req, exact_options(kind), threads, errors);
}

}  // namespace

Benefit benefit_over_bare_arm(const Model& model, const Metrics& m) {
  Benefit b;
  const UncontrolledReference& bare = model.uncontrolled();
  const double ta = m.attenuation.time_s, tb = bare.attenuation_time_s;
  const bool cd = m.attenuation.censored, cb = bare.censored;
  b.ratio_to_bare_arm = tb > 0.0 ? ta / tb : (ta > 0.0 ? ta / 1e-3 : 1.0);
  b.time_saved_s = tb - ta;
  const std::string with = "with the absorber the arm settles in " + time_text(ta, cd) + ", without it (the bare arm) in " +
                           time_text(tb, cb) + " (" + scenario_context(model) + ")";
  if (cd && cb) {
    b.bound = "undetermined";
    b.worse_than_bare_arm = m.residual_deflection_m > bare.residual_deflection_m;
    b.message = "Neither settles within the horizon (" + scenario_context(model) + "): residual " +
                fmt(m.residual_deflection_m, "%.3g") + " m with the absorber, " + fmt(bare.residual_deflection_m, "%.3g") +
                " m without" + (b.worse_than_bare_arm ? "; the absorber leaves more vibration than the bare arm." : ".");
    return b;
  }
  if (cd) {
    b.bound = "ratio at least";
    b.worse_than_bare_arm = true;
  } else if (cb) {
    b.bound = "ratio at most";
  } else {
    b.bound = "exact";
    b.worse_than_bare_arm = ta > tb;
  }
  if (b.worse_than_bare_arm)
    b.message = "WORSE THAN THE BARE ARM: " + with + ". This absorber makes the arm settle later than no absorber at all.";
  else
    b.message = "Better than the bare arm: " + with + "; " + (cb ? "at least " : "") + fmt(b.time_saved_s, "%.3g") + " s saved.";
  return b;
}

std::vector<Scenario> modal_check_scenarios(const Model& model, int extra_modes) {
  const Scenario& s = model.scenario();
  const int base = link_modes(s);
  std::vector<Scenario> scenarios;
  for (int k = 1; k <= extra_modes && base + k <= kMaxModesAccepted; ++k) {
    Scenario sc = same_impact(model);
    sc.model = "exact";
    sc.modes = base + k;
    scenarios.push_back(sc);
  }
  return scenarios;
}

ModalConvergence modal_convergence(const Model& model, const AbsorberDesign& design, int extra_modes, int threads, ObjectiveKind kind) {
  return modal_convergence(model, design, extra_modes, threads, kind,
                           detail::build_models(modal_check_scenarios(model, extra_modes), std::max(1, threads)));
}

namespace {
// A check's row (modal or damping) from its model's outcome and the design's run in it: the
// failure if the model could not be built or the run was not exact. False: no model, nothing run.
template <class Row>
bool take_run(Row& r, const std::exception_ptr& error, const DesignEvaluation& run, const Model* model) {
  if (error) {
    r.ok = false;
    r.failure = failure_of(error);
    return false;
  }
  r.design = run;
  r.bare_arm = model->uncontrolled();
  r.ok = r.design.status == EvaluationStatus::Exact;
  if (!r.ok) r.failure = r.design.reason;
  return true;
}
}  // namespace

ModalConvergence modal_convergence(const Model& model, const AbsorberDesign& design, int extra_modes, int threads, ObjectiveKind kind,
                                   const std::vector<detail::ModelOutcome>& built) {
  ModalConvergence c;
  const Scenario& s = model.scenario();
  const int base = link_modes(s);
  std::vector<int> modes{base};
  for (int k = 1; k <= extra_modes; ++k) {
    if (base + k <= kMaxModesAccepted) modes.push_back(base + k);
    else c.skipped_modes.push_back(base + k);
  }
  // The added mode counts' models (calibrated side by side), then the design in every model in one batch.
  std::vector<const Model*> models{&model};
  std::vector<std::exception_ptr> errors(modes.size());
  for (std::size_t i = 1; i < modes.size(); ++i) {
    models.push_back(built[i - 1].model ? &*built[i - 1].model : nullptr);
    errors[i] = built[i - 1].error;
  }
  const std::vector<DesignEvaluation> runs = evaluate_in_models(models, design, std::max(1, threads), kind, errors);
  c.runs.resize(modes.size());
  for (std::size_t i = 0; i < modes.size(); ++i) {
    ModalRun& r = c.runs[i];
    r.modes = modes[i];
    r.model = i == 0 ? s.model : "exact";  // the paper's equations have one mode
    if (take_run(r, errors[i], runs[i], models[i])) r.impact_speed_m_s = models[i]->impact_speed_m_s();
  }

  const ModalRun& first = c.runs.front();
  const double t0 = first.design.metrics.attenuation.time_s;
  const double half_period_s = M_PI / compute_coefficients(model, design).omega_phi_rad_s;
  c.tolerance_s = std::max(c.tolerance_relative * t0, half_period_s);
  bool all = true;
  std::string worst;
  for (const ModalRun& r : c.runs) {
    const Metrics& m = r.design.metrics;
    const bool agrees = r.ok && !m.attenuation.censored && std::abs(m.attenuation.time_s - t0) <= c.tolerance_s;
    all = all && agrees;
    if (!r.ok && worst.empty()) worst = std::to_string(r.modes) + " modes: the run failed (" + r.failure + ")";
  }
  c.converged = all && c.runs.size() > 1;
  std::string list;
  for (const ModalRun& r : c.runs)
    list += (list.empty() ? "" : ", ") + std::to_string(r.modes) + (r.modes == 1 ? " mode " : " modes ") +
            (r.ok ? time_text(r.design.metrics.attenuation.time_s, r.design.metrics.attenuation.censored) : "failed");
  if (c.runs.size() == 1) {
    c.message = "Not checked: no more modes than the scenario's " + std::to_string(base) + " can be run (at most " +
                std::to_string(kMaxModesAccepted) + ").";
  } else if (c.converged) {
    c.message = "Converged in the modes: t_a " + list + " (each within " + fmt(c.tolerance_s) + " s: " + fmt(100.0 * c.tolerance_relative) +
                " % of t_a or half a link period, whichever is larger).";
  } else {
    const bool undamped = s.arm.damping_ratio(base) == 0.0;  // the first added mode's
    c.message = "NOT CONVERGED IN THE MODES: t_a " + list + "; the answer depends on how many beam modes are modelled (tolerance " +
                fmt(c.tolerance_s) + " s: " + fmt(100.0 * c.tolerance_relative) + " % of t_a or half a link period). The higher modes take part of the impact" +
                (undamped ? " and, with no structural damping, nothing damps them: give the link its damping "
                            "(arm.link_damping_ratio) and search with more modes (--modes)."
                          : ": search with more modes (--modes) to design for them.");
    if (!worst.empty()) c.message += " " + worst + ".";
  }
  if (!c.skipped_modes.empty())
    c.message += " " + std::to_string(c.skipped_modes.front()) + " modes and more not run (at most " +
                 std::to_string(kMaxModesAccepted) + ": " + kModesLimitWhy + ").";
  return c;
}

std::vector<DampingRow> damping_sensitivity(const Model& model, const AbsorberDesign& design, const std::vector<double>& ratios,
                                            int threads, ObjectiveKind kind) {
  // Every ratio's bare arm calibrated side by side, then the design in every model in one batch.
  std::vector<Scenario> scenarios;
  for (double ratio : ratios) {
    Scenario sc = same_impact(model);
    sc.arm.link_damping_ratio = ratio;
    sc.arm.modal_damping_ratios.clear();
    scenarios.push_back(sc);
  }
  const std::vector<detail::ModelOutcome> built = detail::build_models(scenarios, std::max(1, threads));
  std::vector<const Model*> models;
  std::vector<std::exception_ptr> errors(ratios.size());
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    models.push_back(built[i].model ? &*built[i].model : nullptr);
    errors[i] = built[i].error;
  }
  const std::vector<DesignEvaluation> runs = evaluate_in_models(models, design, std::max(1, threads), kind, errors);
  std::vector<DampingRow> rows(ratios.size());
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    DampingRow& r = rows[i];
    r.link_damping_ratio = ratios[i];
    if (take_run(r, errors[i], runs[i], models[i]) && r.ok) r.benefit = benefit_over_bare_arm(*models[i], r.design.metrics);
  }
  return rows;
}

}  // namespace absorber
