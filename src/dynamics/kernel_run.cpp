#include "dynamics/kernel_run.hpp"
#include "absorber/model/absorber_family.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace absorber::detail {

MetricsConfig metrics_config(const Model& model, const Dynamics& dyn, const SimulateOptions& options) {
  const Scenario& s = model.scenario();
  MetricsConfig mc;
  mc.impact_time_s = s.impact.enabled ? s.impact.time_s : 0.0;
  mc.t_end_s = s.simulation.t_end_s;
  mc.threshold_m = model.threshold_m();
  mc.reference_peak_m = options.reference_peak_m.value_or(model.uncontrolled().peak_endpoint_deflection_m);
  mc.residual_window_s = s.metrics.residual_window_s;
  mc.censor_window_s = censor_window_s(dyn.omega_phi);
  mc.omega_rad_s = dyn.omega_phi;
  mc.omega_beta_rad_s = dyn.omega_beta;
  mc.one_mode = link_modes(s) == 1;
  return mc;
}

KernelRun::KernelRun(const Model& model, const std::optional<AbsorberDesign>& design, const SimulateOptions& options)
    : model_(model), s_(model.scenario()), options_(options) {
  res_.coefficients = compute_coefficients(model, design);
  if (design) res_.point_absorber = point_constants_of(model, *design, res_.coefficients);
  dyn_ = make_dynamics(model, design, res_.coefficients, res_.point_absorber);
  n_ = dyn_->dofs();
  res_.omega_phi_rad_s = dyn_->omega_phi;
  res_.omega_beta_rad_s = dyn_->omega_beta;
  res_.k22_N_m_per_rad = dyn_->k22;
  dt_ = sample_interval_s(model, dyn_->omega_phi);
  res_.sample_interval_s = dt_;
  acc_.emplace(metrics_config(model, *dyn_, options_));
  track_ = options_.track_energy;
  m_ = 2 * n_ + (track_ ? 2 : 0);
  res_.energy.tracked = track_;
  // The absorber starts at beta0 (beta = 0 never moves; docs/model.md).
  if (res_.coefficients.has_absorber) x_[n_ - 1] = s_.absorber.beta0_rad;
  scale_tolerances();
  settle_level_ = 0.5 * model.threshold_m() - joint_driven_deflection_bound_m(model, res_.coefficients);
  const ImpactSettings& im = s_.impact;
  phases_ = run_phases(im.enabled, im.enabled ? im.time_s : 0.0, im.mode == ImpactMode::Pulse ? im.pulse_duration_s : 0.0,
                       s_.simulation.t_end_s);
}

void KernelRun::begin() {
  if (track_) res_.energy.initial_J = dyn_->energy(x_, x_ + n_);
  observe(0.0);
  if (options_.record) {
    res_.response.t_s.reserve(static_cast<std::size_t>(s_.simulation.t_end_s / dt_) + 8);
    record(0.0, x_);
  }
}

bool KernelRun::next_phase() {
  const ImpactSettings& im = s_.impact;
  const double t_imp = im.enabled ? im.time_s : 0.0;
  while (++phase_ < static_cast<int>(phases_.size())) {
    if (res_.stopped_early || res_.settled_early) break;
    const RunPhase& ph = phase();
    if (ph.starts_with_impact) {
      // Velocities jump (impulsive modes) or the pulse force switches on; positions are unchanged.
      if (track_) res_.energy.before_impact_J = dyn_->energy(x_, x_ + n_);
      res_.impact = dyn_->impact(joint_motion(s_.motion, t_imp), x_, x_ + n_);
      if (track_) res_.energy.after_impact_J = dyn_->energy(x_, x_ + n_);
      if (im.mode == ImpactMode::Pulse) dyn_->start_pulse(res_.impact.impulse_N_s / im.pulse_duration_s);
    }
    if (!ph.pulse) dyn_->start_pulse(0.0);
    if (ph.end_s <= ph.begin_s) continue;
    return true;
  }
  phase_ = static_cast<int>(phases_.size()) - 1;
  return false;
}

// Absolute tolerances scaled by the expected size of each state, so rtol means the same
// whether the impact gives micrometres (Table 1) or centimetres (calibrated), and per phase:
// before the impact only the joint-driven response (micrometres) is there to resolve; the
// impact's amplitude would make the tolerance 1e5 times too loose for it.
void KernelRun::scale_tolerances() {
  const ImpactSettings& im = s_.impact;
  const Coefficients& c = res_.coefficients;
  const double xp = model_.impact_position_m();
  const double impulse = im.enabled ? im.mass_kg * model_.impact_speed_m_s() : 0.0;
  impact_amp_ = impulse * std::abs(model_.mode().u(xp)) / (c.m11_kg * c.omega_phi_rad_s);
  forced_amp_ = (std::abs(c.b6.c0) + std::abs(c.b6.ccos) + std::abs(c.b7)) * 0.1 / c.k11_N_per_m;
  s_beta_ = std::max(std::abs(s_.absorber.beta0_rad), 1e-9);
}

void KernelRun::tolerances(double* a) const {
  const bool before_impact = s_.impact.enabled && phase().before_impact;
  const double rtol = s_.simulation.rtol;
  const double s_phi = before_impact ? std::max(forced_amp_, 1e-12) : std::max({impact_amp_, forced_amp_, 1e-12});
  for (int i = 0; i < n_; ++i) {
    const bool beta = i == n_ - 1, joint = i < dyn_->joints();
    const double scale = joint ? 1e-2 : beta ? s_beta_ : s_phi;  // joint angles: ~0.01 rad
    const double rate = joint ? 1.0 : beta ? std::max(dyn_->omega_beta, 1.0) : dyn_->omega_phi;
    a[i] = rtol * scale;
    a[n_ + i] = rtol * scale * rate;
  }
  // The dissipated energy: on the scale of the strain energy at the expected amplitude.
  if (track_) a[2 * n_] = a[2 * n_ + 1] = rtol * 0.5 * res_.coefficients.k11_N_per_m * s_phi * s_phi;
}

void KernelRun::observe(double t) { acc_->add(t, dyn_->tip(x_), dyn_->tip_rate(x_, x_ + n_), x_[n_ - 1], x_[2 * n_ - 1]); }

void KernelRun::record(double t, const double* v) {
  Response& r = res_.response;
  r.t_s.push_back(t);
  r.endpoint_deflection_m.push_back(dyn_->tip(v));  // eq (20) at x2 = l2
  r.phi1_m.push_back(v[dyn_->joints()]);
  r.phi1_rate_m_s.push_back(v[n_ + dyn_->joints()]);
  r.beta_rad.push_back(v[n_ - 1]);
  r.beta_rate_rad_s.push_back(v[2 * n_ - 1]);
  if (track_) {
    r.dissipated_energy_J.push_back(v[2 * n_]);
    r.absorber_dissipated_energy_J.push_back(v[2 * n_ + 1]);
  }
}

// Early stop once the remaining energy cannot bring the endpoint back to the threshold.
bool KernelRun::settled(double t) const {
  const ImpactSettings& im = s_.impact;
  const double forced_until = im.time_s + (im.mode == ImpactMode::Pulse ? im.pulse_duration_s : 0.0);
  if (!options_.stop_when_settled || !im.enabled || t <= forced_until || !(settle_level_ > 0.0)) return false;
  return dyn_->tip_amplitude_for_energy(dyn_->energy(x_, x_ + n_)) < settle_level_;
}

// The state after a step: finite, and within ten link lengths, beyond which no model here means
// anything (a runaway, e.g. at absurd speeds): the run fails with that reason instead of
// integrating to overflow.
bool KernelRun::state_is_sane(const double* y, double t) {
  for (int i = 0; i < 2 * n_; ++i) {
    if (!std::isfinite(y[i])) {
      std::ostringstream os;
      os << "non-finite state at t = " << t << " s";
      fail(os.str());
      return false;
    }
  }
  const double runaway_m = 10.0 * s_.arm.l2_m;
  if (const double tip = std::abs(dyn_->tip(y)); !(tip <= runaway_m)) {
    std::ostringstream os;
    os << "the endpoint deflection reached " << tip << " m at t = " << t << " s, more than ten link lengths ("
       << runaway_m << " m): outside every model's range (a runaway)";
    fail(os.str());
    return false;
  }
  return true;
}

KernelRun::Verdict KernelRun::accept(double t, const double* y) {
  for (int i = 0; i < m_; ++i) x_[i] = y[i];
  observe(t);
  if ((options_.stop_if_above_after_s && acc_->last_above_threshold_s() > *options_.stop_if_above_after_s) ||
      (options_.stop_if_integral_above_m2_s && acc_->decay_integral_so_far_m2_s() > *options_.stop_if_integral_above_m2_s)) {
    res_.stopped_early = true;
    return Verdict::Stop;
  }
  if (settled(t)) {
    res_.settled_early = true;
    return Verdict::Stop;
  }
  return Verdict::Continue;
}

void KernelRun::end_phase(long rhs_evaluations, long steps, double t) {
  res_.rhs_evaluations = rhs_evaluations;
  res_.steps = steps;
  res_.end_time_s = t;
}

SimulationResult KernelRun::finish() {
  if (failed_) return std::move(res_);
  res_.metrics = acc_->finish();
  if (track_) {
    res_.energy.final_J = dyn_->energy(x_, x_ + n_);
    res_.energy.dissipated_J = x_[2 * n_];
    res_.energy.absorber_dissipated_J = x_[2 * n_ + 1];
  }
  res_.ok = true;
  return std::move(res_);
}

}  // namespace absorber::detail
