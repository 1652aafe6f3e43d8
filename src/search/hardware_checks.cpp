#include "absorber/search/hardware_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "absorber/analysis/calibration.hpp"
#include "absorber/model/coefficients.hpp"
#include "search/parallel_runs.hpp"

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
  const int modes = s.model == "exact" ? s.modes : 1;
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

ModalConvergence modal_convergence(const Model& model, const AbsorberDesign& design, int extra_modes, int threads, ObjectiveKind kind) {
  ModalConvergence c;
  const Scenario& s = model.scenario();
  const int base = s.model == "exact" ? s.modes : 1;
  std::vector<int> modes{base};
  for (int k = 1; k <= extra_modes; ++k) {
    if (base + k <= kMaxModesAccepted) modes.push_back(base + k);
    else c.skipped_modes.push_back(base + k);
  }
  c.runs.resize(modes.size());
  detail::parallel_runs(
      static_cast<long>(modes.size()), std::max(1, threads),
      [&](long i, int) {
        ModalRun& r = c.runs[static_cast<std::size_t>(i)];
        r.modes = modes[static_cast<std::size_t>(i)];
        r.model = i == 0 ? s.model : "exact";  // the paper's equations have one mode
        r.failure.clear();
        if (i == 0) {
          Workspace ws(model);
          r.design = evaluate_design(model, ws, design, HUGE_VAL, exact_options(kind));
          r.bare_arm = model.uncontrolled();
          r.impact_speed_m_s = model.impact_speed_m_s();
        } else {
          Scenario sc = same_impact(model);
          sc.model = "exact";
          sc.modes = r.modes;
          const Model m = build_model(sc);
          Workspace ws(m);
          r.design = evaluate_design(m, ws, design, HUGE_VAL, exact_options(kind));
          r.bare_arm = m.uncontrolled();
          r.impact_speed_m_s = m.impact_speed_m_s();
        }
        r.ok = r.design.status == EvaluationStatus::Exact;
        if (!r.ok) r.failure = r.design.reason;
      },
      [&](long i, const std::string& why) {
        ModalRun& r = c.runs[static_cast<std::size_t>(i)];
        r.modes = modes[static_cast<std::size_t>(i)];
        r.ok = false;
        r.failure = why;
      });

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
  std::vector<DampingRow> rows(ratios.size());
  detail::parallel_runs(
      static_cast<long>(ratios.size()), std::max(1, threads),
      [&](long i, int) {
        DampingRow& r = rows[static_cast<std::size_t>(i)];
        r.link_damping_ratio = ratios[static_cast<std::size_t>(i)];
        Scenario sc = same_impact(model);
        sc.arm.link_damping_ratio = r.link_damping_ratio;
        sc.arm.modal_damping_ratios.clear();
        const Model m = build_model(sc);
        Workspace ws(m);
        r.design = evaluate_design(m, ws, design, HUGE_VAL, exact_options(kind));
        r.bare_arm = m.uncontrolled();
        r.ok = r.design.status == EvaluationStatus::Exact;
        if (!r.ok) r.failure = r.design.reason;
        else r.benefit = benefit_over_bare_arm(m, r.design.metrics);
      },
      [&](long i, const std::string& why) {
        DampingRow& r = rows[static_cast<std::size_t>(i)];
        r.link_damping_ratio = ratios[static_cast<std::size_t>(i)];
        r.ok = false;
        r.failure = why;
      });
  return rows;
}

}  // namespace absorber
