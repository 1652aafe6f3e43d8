#include "absorber/analysis/slow_flow.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <ostream>
#include <sstream>

#include "absorber/core/error.hpp"
#include "absorber/model/motion.hpp"
#include "analysis/slow_flow_scaled.hpp"
#include "dynamics/integrator.hpp"
#include "dynamics/phases.hpp"

namespace absorber {

namespace {

using slow_scaled::cartesian_rhs;
using slow_scaled::cd;
using slow_scaled::gamma1;
using slow_scaled::Scaled;

double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

// Polar slow flow (a1, a2, gamma, theta2), eqs (56)-(57), (59), (61), scaled amplitudes.
bool polar_rhs(const Scaled& s, double T1, const double* y, double* dy, std::string* error) {
  const SlowFlowParameters& p = s.p;
  const double a1 = y[0], a2 = y[1], g = y[2];
  if (!(a1 > 0.0)) {
    *error = "the polar slow flow is singular at a1 = 0 (use the Cartesian form)";
    return false;
  }
  const SlowForcing f = slow_forcing(p, s.time_s(T1));
  const double w = p.omega, d5 = p.nd.d5, d12 = p.nd.d12, sg = std::sin(g), cg = std::cos(g);
  dy[0] = -0.5 * s.zeta11 * a1 + d5 / (2.0 * w) * a2 * a2 * sg;                      // (56)
  dy[1] = -0.5 * s.zeta22 * a2 - d12 * w * w / 4.0 * a1 * a2 * sg;                    // (57)
  const double theta1_rate = -gamma1(p, f) / s.eps + d5 / (2.0 * w * a1) * a2 * a2 * cg;  // (58)
  dy[3] = -0.5 * f.G3 / s.eps + d12 * w * w / 4.0 * a1 * cg;                          // (59)
  dy[2] = theta1_rate - 2.0 * dy[3] - s.sigma;                                        // (60)-(61)
  return true;
}

struct Flow {
  SlowFlowForm form;
  const Scaled& s;
  // Scaled complex amplitudes <-> integrator state.
  void to_state(double T1, const ModalAmplitudes& z, double* y) const {
    const cd Z1 = z.z1 / s.eps, Z2 = z.z2 / s.eps;
    if (form == SlowFlowForm::Cartesian) {
      y[0] = Z1.real();
      y[1] = Z1.imag();
      y[2] = Z2.real();
      y[3] = Z2.imag();
    } else {
      y[0] = std::abs(Z1);
      y[1] = std::abs(Z2);
      y[3] = std::arg(Z2);
      y[2] = std::arg(Z1) - 2.0 * y[3] - s.sigma * T1;
    }
  }
  ModalAmplitudes from_state(double T1, const double* y) const {
    if (form == SlowFlowForm::Cartesian) return {cd{y[0], y[1]} * s.eps, cd{y[2], y[3]} * s.eps};
    const double theta1 = y[2] + 2.0 * y[3] + s.sigma * T1;
    return {std::polar(y[0], theta1) * s.eps, std::polar(y[1], y[3]) * s.eps};
  }
};

struct SlowRun {
  SlowFlowResult result;
  ModalAmplitudes at_impact;
};

// Crossing bookkeeping of the envelope for t_a and the reduction times (last time at or above a
// level, linear between the grid samples).
struct EnvelopeLevels {
  std::vector<double> levels, last_above;
  double t_prev = 0, e_prev = 0;
  bool have_prev = false;
  void add(double t, double e) {
    for (std::size_t k = 0; k < levels.size(); ++k) {
      const double L = levels[k];
      if (!(L > 0.0)) continue;
      if (e >= L) {
        last_above[k] = t;
      } else if (have_prev && e_prev >= L) {
        last_above[k] = t_prev + (e_prev - L) / (e_prev - e) * (t - t_prev);
      }
    }
    t_prev = t;
    e_prev = e;
    have_prev = true;
  }
};

// One slow-flow run from t = 0 through the impact to t_end (or only to the impact): the flow of
// the modal amplitudes, sampled on the grid (envelope metrics, first exchange), phase by phase
// (run_phases, the impact impulsive) on the integrator driver.
class SlowFlowRun {
 public:
  SlowFlowRun(const Model& model, const std::optional<AbsorberDesign>& design, const SlowFlowOptions& o,
              bool stop_after_impact)
      : model_(model), sc_(model.scenario()), o_(o), stop_after_impact_(stop_after_impact),
        res_(out_.result), p_(init_parameters(model, design, o)), s_(p_, o.epsilon, o.undamped),
        impact_(sc_.impact.enabled), t_imp_(impact_ ? sc_.impact.time_s : 0.0), t_end_(sc_.simulation.t_end_s),
        dt_(o.sample_interval_s), flow_{SlowFlowForm::Cartesian, s_} {
    const Coefficients& c = res_.coefficients;
    // Before the impact the link amplitude may be zero: always Cartesian there.
    z_ = modal_amplitudes_from_state(p_, slow_forcing(p_, 0.0), 0.0, {0.0, 0.0, sc_.absorber.beta0_rad, 0.0});
    const double impulse = impact_ ? sc_.impact.mass_kg * model.impact_speed_m_s() : 0.0;
    a1_impact_scale_ =
        impulse * std::abs(model.mode().u(model.impact_position_m())) / (c.m11_kg * c.omega_phi_rad_s) / p_.metres_per_x;
    mc_.impact_time_s = t_imp_;
    mc_.t_end_s = t_end_;
    mc_.threshold_m = model.threshold_m();
    mc_.censor_window_s = censor_window_s(c.omega_phi_rad_s);  // the kernel's
    lv_.levels.push_back(mc_.threshold_m);
    for (double fr : kReductionFractions) lv_.levels.push_back(fr * model.uncontrolled().peak_endpoint_deflection_m);
    lv_.last_above.assign(lv_.levels.size(), -std::numeric_limits<double>::infinity());
  }

  // Members refer to one another (the flow to the scaling, the scaling to the parameters): not copied.
  SlowFlowRun(const SlowFlowRun&) = delete;
  SlowFlowRun& operator=(const SlowFlowRun&) = delete;

  SlowRun run() {
    // The kernel's phases with the impact impulsive; up to the impact only for the activation estimate.
    std::vector<detail::RunPhase> phases = detail::run_phases(impact_, t_imp_, 0.0, t_end_);
    if (stop_after_impact_) phases.resize(impact_ ? 1 : 0);
    bool impacted = false;
    if (!impact_ || t_imp_ <= 0.0) {
      if (impact_) {
        apply_the_impact();
        impacted = true;
      } else {
        out_.at_impact = z_;
        res_.activation = activation_estimate(p_, slow_forcing(p_, 0.0), 0.0, z_, o_.undamped);
      }
    }
    if (sampling()) {
      sample(0.0, z_);
      next_grid_ = 1;
    }
    // One driver for both phases (its SUNDIALS context is most of a short run's fixed cost).
    auto f = [this](double T1, const double* y, double* dy, std::string* err) {
      if (flow_.form == SlowFlowForm::Cartesian) {
        cartesian_rhs(s_, T1, y, dy);
        return true;
      }
      return polar_rhs(s_, T1, y, dy, err);
    };
    integ_.resize(4);
    integ_.begin_run(f);
    for (const detail::RunPhase& ph : phases) {
      if (ph.starts_with_impact && !impacted) {
        apply_the_impact();
        impacted = true;
      }
      if (ph.end_s <= ph.begin_s) continue;
      if (!integrate(ph)) return std::move(out_);
    }
    res_.rhs_evaluations = integ_.rhs_evaluations();
    res_.steps = integ_.steps();
    if (stop_after_impact_ && impact_ && t_imp_ > 0.0) apply_the_impact();
    Metrics& m = res_.metrics;
    auto crossing = [&](std::size_t k) { return level_crossing(lv_.levels[k], lv_.last_above[k], mc_); };
    m.attenuation = crossing(0);
    for (std::size_t k = 0; k < 3; ++k) m.reductions[k] = crossing(k + 1);
    res_.ok = true;
    return std::move(out_);
  }

 private:
  // Validates the options, and fills the result's coefficients and parameters (before s_ needs them).
  const SlowFlowParameters& init_parameters(const Model& model, const std::optional<AbsorberDesign>& design,
                                            const SlowFlowOptions& o) {
    if (!(o.epsilon > 0.0) || !std::isfinite(o.epsilon))
      throw InputError("epsilon", std::to_string(o.epsilon), "must be a finite number > 0");
    if (!(o.rtol > 0.0) || o.rtol >= 1.0) throw InputError("rtol", std::to_string(o.rtol), "must be in (0, 1)");
    res_.coefficients = compute_coefficients(model, design);
    res_.epsilon = o.epsilon;
    res_.parameters = slow_flow_parameters(model, res_.coefficients);
    return res_.parameters;
  }

  bool sampling() const { return dt_ > 0.0 && !stop_after_impact_; }

  // Eq (18) on the state the amplitudes reconstruct, and the activation estimate right after it.
  void apply_the_impact() {
    FlexState x = state_from_modal_amplitudes(p_, slow_forcing(p_, t_imp_), t_imp_, z_);
    res_.impact = apply_impact(model_, res_.coefficients, joint_motion(sc_.motion, t_imp_), x);
    z_ = modal_amplitudes_from_state(p_, slow_forcing(p_, t_imp_), t_imp_, x);
    out_.at_impact = z_;
    res_.energy_after_impact = std::norm(z_.z1) + p_.nd.v * std::norm(z_.z2);
    res_.activation = activation_estimate(p_, slow_forcing(p_, t_imp_), t_imp_, z_, o_.undamped);
  }

  // One grid sample: the envelope metrics, the first exchange, the recorded sample.
  void sample(double t, const ModalAmplitudes& zz) {
    Metrics& m = res_.metrics;
    const SlowForcing f = slow_forcing(p_, t);
    ModalSample ms;
    ms.t_s = t;
    ms.z = zz;
    const double a1 = std::abs(zz.z1), a2 = std::abs(zz.z2);
    ms.a1_m = a1 * p_.metres_per_x;
    ms.a2_rad = a2;
    ms.gamma_rad = wrap_angle(std::arg(zz.z1) - 2.0 * std::arg(zz.z2) - p_.detuning * p_.omega_beta_rad_s * t);
    ms.energy = a1 * a1 + p_.nd.v * a2 * a2;
    ms.envelope_m = (std::abs(f.x_static) + a1) * p_.metres_per_x;
    m.max_abs_beta_rad = std::max(m.max_abs_beta_rad, a2);
    if (t >= t_imp_ && (!impact_ || t > t_imp_)) {
      if (ms.envelope_m > m.peak_endpoint_deflection_m) {
        m.peak_endpoint_deflection_m = ms.envelope_m;
        m.peak_time_s = t;
      }
      if (t >= t_end_ - sc_.metrics.residual_window_s) m.residual_deflection_m = std::max(m.residual_deflection_m, ms.envelope_m);
      lv_.add(t, ms.envelope_m);
      if (post_samples_ == 0) a1_at_impact_ = a1;
      // First exchange: the first local minimum of a1 well below its value at the impact.
      if (post_samples_ >= 2 && !res_.first_exchange_time_s && a1_prev_ < a1_prev2_ && a1_prev_ <= a1 &&
          a1_prev_ < 0.9 * a1_at_impact_) {
        // The parabola through the three samples places the minimum between grid points.
        const double curv = a1_prev2_ - 2.0 * a1_prev_ + a1;
        const double shift = curv > 0.0 ? 0.5 * (a1_prev2_ - a1) / curv : 0.0;
        res_.first_exchange_time_s = t - dt_ * (1.0 - shift) - t_imp_;
      }
      a1_prev2_ = a1_prev_;
      a1_prev_ = a1;
      ++post_samples_;
    }
    if (o_.record) res_.samples.push_back(ms);
  }

  // Absolute tolerances from the energy scale of the phase, so small amplitudes keep relative accuracy.
  void set_tolerances(SlowFlowForm form) {
    const double sqv = std::sqrt(std::max(p_.nd.v, 1e-300));
    const double s1 = std::max({std::abs(z_.z1) + sqv * std::abs(z_.z2), a1_impact_scale_, 1e-200}) / o_.epsilon;
    const double s2 = std::max(s1 / sqv, std::abs(z_.z2) / o_.epsilon);
    const double rtol = o_.rtol;
    double* a = integ_.abs_tolerances();
    if (form == SlowFlowForm::Cartesian) {
      a[0] = a[1] = 1e-3 * rtol * s1;
      a[2] = a[3] = 1e-3 * rtol * s2;
    } else {
      a[0] = 1e-3 * rtol * s1;
      a[1] = 1e-3 * rtol * s2;
      a[2] = a[3] = rtol;
    }
  }

  // One phase from a restart; false when the run failed (the result says why).
  bool integrate(const detail::RunPhase& ph) {
    // Before the impact the link amplitude may be zero: always Cartesian there.
    flow_.form = ph.before_impact ? SlowFlowForm::Cartesian : o_.form;
    set_tolerances(flow_.form);
    if (ph.begin_s >= t_imp_) e_step_ref_ = std::norm(z_.z1) + p_.nd.v * std::norm(z_.z2);
    const double T_a = s_.slow_time(ph.begin_s), T_b = s_.slow_time(ph.end_s);
    flow_.to_state(T_a, z_, integ_.state());
    integ_.start(detail::dormand_prince_54(o_.sample_interpolant_degree), T_a, o_.rtol, T_b);
    double T = T_a;
    double yi[4];
    while (T < T_b) {
      if (!integ_.step(&T)) return fail("slow flow: " + integ_.failure());
      const double t_now = s_.time_s(T);
      if (ph.begin_s >= t_imp_ && e_step_ref_ > 0.0) {  // the invariant at the step points themselves
        const ModalAmplitudes zs = flow_.from_state(T, integ_.state());
        const double E = std::norm(zs.z1) + p_.nd.v * std::norm(zs.z2);
        res_.max_relative_energy_change = std::max(res_.max_relative_energy_change, std::abs(E / e_step_ref_ - 1.0));
      }
      if (sampling()) {
        for (; next_grid_ * dt_ <= t_now + 1e-12 * dt_ && next_grid_ * dt_ <= t_end_ + 1e-12 * dt_; ++next_grid_) {
          const double tg = std::min(next_grid_ * dt_, ph.end_s);
          if (!integ_.interpolate(std::min(s_.slow_time(tg), T), yi)) return fail("slow flow: interpolation failed");
          sample(tg, flow_.from_state(s_.slow_time(tg), yi));
        }
      }
    }
    z_ = flow_.from_state(T_b, integ_.state());
    return true;
  }

  bool fail(const std::string& why) {
    res_.failure = why;
    return false;
  }

  const Model& model_;
  const Scenario& sc_;
  const SlowFlowOptions& o_;
  const bool stop_after_impact_;
  SlowRun out_;
  SlowFlowResult& res_;
  const SlowFlowParameters& p_;
  const Scaled s_;
  const bool impact_;
  const double t_imp_, t_end_, dt_;
  Flow flow_;
  detail::Integrator integ_;
  ModalAmplitudes z_;
  double a1_impact_scale_ = 0.0;
  MetricsConfig mc_;
  EnvelopeLevels lv_;
  double e_step_ref_ = 0.0, a1_at_impact_ = 0.0, a1_prev_ = 0.0, a1_prev2_ = 0.0;
  int post_samples_ = 0;
  long next_grid_ = 0;
};

SlowRun run(const Model& model, const std::optional<AbsorberDesign>& design, const SlowFlowOptions& o,
            bool stop_after_impact) {
  return SlowFlowRun(model, design, o, stop_after_impact).run();
}

}  // namespace

SlowFlowParameters slow_flow_parameters(const Model& model, const Coefficients& c) {
  if (!c.has_absorber) throw InputError("/absorber/enabled", "false", "the slow flow needs an absorber (a2 is its mode)");
  SlowFlowParameters p;
  p.l2_m = model.scenario().arm.l2_m;
  p.nd = nondimensional(c, p.l2_m);
  p.omega = p.nd.omega_phi_beta;
  p.detuning = 2.0 - p.omega;
  p.omega_beta_rad_s = c.omega_beta_rad_s;
  p.metres_per_x = p.l2_m * c.u1_tip;
  p.motion = model.scenario().motion;
  return p;
}

SlowForcing slow_forcing(const SlowFlowParameters& p, double t_s) {
  SlowForcing f;
  const JointState j = joint_motion(p.motion, t_s);
  const double wb = p.omega_beta_rad_s, w2 = p.omega * p.omega;
  // Joint rates and accelerations in t* = omega_beta t (eq 27).
  const double q1dd = j.q1_acc / (wb * wb), q2dd = j.q2_acc / (wb * wb), q1d = j.q1_rate / wb;
  const double qsum = (j.q1_rate + j.q2_rate) / wb;
  const double cq = std::cos(j.q2), sq = std::sin(j.q2);
  const NondimensionalCoefficients& d = p.nd;
  f.G2 = d.d1.at(cq, sq) * q1dd + d.d2 * q2dd;
  f.G3 = d.d10.at(cq, sq) * q1dd + d.d11 * q2dd;
  // Eq (34)'s forcing -d6 q1'' - d7 q2'' (eq 28 prints +d6: a typo against eq 25's -b6).
  const double F = -d.d6.at(cq, sq) * q1dd - d.d7 * q2dd;
  f.x_static_g1 = F / w2;
  f.x_static = (F + d.d8 * qsum * qsum - d.d9.at(cq, sq) * q1d * q1d) / w2;
  return f;
}

ModalAmplitudes modal_amplitudes_from_state(const SlowFlowParameters& p, const SlowForcing& f, double t_s,
                                            const FlexState& s) {
  const double tau = p.omega_beta_rad_s * t_s, w = p.omega;
  const double x = s.phi_m / p.l2_m, xd = s.phi_rate_m_s / (p.l2_m * p.omega_beta_rad_s);
  const double y = s.beta_rad, yd = s.beta_rate_rad_s / p.omega_beta_rad_s;
  ModalAmplitudes z;
  z.z1 = cd{x - f.x_static, -xd / w} * std::polar(1.0, -w * tau);
  z.z2 = cd{y, -yd} * std::polar(1.0, -tau);
  return z;
}

FlexState state_from_modal_amplitudes(const SlowFlowParameters& p, const SlowForcing& f, double t_s,
                                      const ModalAmplitudes& z) {
  const double tau = p.omega_beta_rad_s * t_s, w = p.omega;
  const cd w1 = z.z1 * std::polar(1.0, w * tau), w2 = z.z2 * std::polar(1.0, tau);
  FlexState s;
  s.phi_m = p.l2_m * (f.x_static + w1.real());
  s.phi_rate_m_s = -p.l2_m * p.omega_beta_rad_s * w * w1.imag();
  s.beta_rad = w2.real();
  s.beta_rate_rad_s = -p.omega_beta_rad_s * w2.imag();
  return s;
}

ActivationEstimate activation_estimate(const SlowFlowParameters& p, const SlowForcing& f, double t_s,
                                       const ModalAmplitudes& z, bool undamped) {
  ActivationEstimate a;
  const double w = p.omega, eta22 = undamped ? 0.0 : p.nd.eta22;
  const double a1 = std::abs(z.z1);
  // Effective detuning of the absorber against half the link's phase (motion terms at t).
  const double delta = 0.5 * (f.G3 - gamma1(p, f) - p.detuning);
  const double k = p.nd.d12 * w * w / 4.0, nu = k * a1;
  a.threshold_m = std::sqrt(delta * delta + 0.25 * eta22 * eta22) / k * p.metres_per_x;
  a.link_amplitude_m = a1 * p.metres_per_x;
  const double kappa2 = nu * nu - delta * delta;
  const double kappa = kappa2 > 0.0 ? std::sqrt(kappa2) : 0.0;
  const double lambda = -0.5 * eta22 + kappa;  // per t*
  a.growth_rate_per_s = lambda * p.omega_beta_rad_s;
  a.engages = lambda > 0.0;
  if (kappa > 0.0) {
    // Rotate z2 into the frame of half the link phase, Theta = theta1 - (eps sigma) t*, and project
    // on the growing eigenvector (delta + nu, kappa) with the left one (kappa, nu + delta).
    const double Theta = std::arg(z.z1) - p.detuning * p.omega_beta_rad_s * t_s;
    const cd w0 = z.z2 * std::polar(1.0, -0.5 * Theta);
    const double proj = (kappa * w0.real() + (nu + delta) * w0.imag()) / (2.0 * kappa * (nu + delta));
    a.absorber_amplitude_rad = std::abs(proj) * std::hypot(delta + nu, kappa);
  }
  // Above the threshold but exactly at rest (beta0 = 0, and beta = 0 is invariant): it never moves.
  if (!(a.absorber_amplitude_rad > 0.0)) a.engages = false;
  if (a.engages && p.nd.v > 0.0) {
    const double a2_max = a1 / std::sqrt(p.nd.v);
    a.first_exchange_time_s = std::max(0.0, std::log(2.0 * a2_max / a.absorber_amplitude_rad)) / a.growth_rate_per_s;
  }
  return a;
}

SlowFlowResult run_slow_flow(const Model& model, const std::optional<AbsorberDesign>& design, const SlowFlowOptions& o) {
  SlowFlowResult r = run(model, design, o, false).result;
  r.equilibria = equilibrium_analysis(r.parameters, r.epsilon, 0.0, model.scenario().impact.time_s);
  return r;
}

ActivationEstimate activation_at_impact(const Model& model, const std::optional<AbsorberDesign>& design) {
  SlowFlowOptions o;
  o.record = false;
  SlowRun r = run(model, design, o, true);
  if (!r.result.ok) {
    ActivationEstimate failed;
    failed.failure = r.result.failure;
    return failed;
  }
  return r.result.activation;
}

ScaledRun integrate_scaled_equations(const Model& model, const AbsorberDesign& design, double eps, double dt,
                                     double rtol) {
  const Scenario& sc = model.scenario();
  const Coefficients c = compute_coefficients(model, design);
  const SlowFlowParameters p = slow_flow_parameters(model, c);
  const NondimensionalCoefficients& d = p.nd;
  const double wb = p.omega_beta_rad_s, w = p.omega, l2 = p.l2_m;
  const double zeta11 = d.eta11 / eps, zeta22 = d.eta22 / eps;
  ScaledRun out;
  // State (phi, phi', psi, psi') of eq (30) against t*.
  auto f = [&](double tau, const double* y, double* dy, std::string* err) {
    const JointState j = joint_motion(sc.motion, tau / wb);
    const double cq = std::cos(j.q2), sq = std::sin(j.q2);
    // Omega of eq (30): q*' = eps Omega'.
    const double O1dd = j.q1_acc / (wb * wb) / eps, O2dd = j.q2_acc / (wb * wb) / eps;
    const double O1d = j.q1_rate / wb / eps, Osum = (j.q1_rate + j.q2_rate) / wb / eps;
    const double phi = y[0], phid = y[1], psi = y[2], psid = y[3];
    // Eq (34): phi'' (1 - eps d4 phi) - eps d5 psi psi'' = r1; eq (35): psi'' - eps d12 psi phi'' = r2.
    const double r1 = -w * w * phi - d.d6.at(cq, sq) * O1dd - d.d7 * O2dd +
                      eps * (-zeta11 * phid + (d.d1.at(cq, sq) * O1dd + d.d2 * O2dd) * phi + d.d3 * phid * phid +
                             d.d5 * psid * psid + d.d8 * Osum * Osum - d.d9.at(cq, sq) * O1d * O1d);
    const double r2 = -psi + eps * (-zeta22 * psid + (d.d10.at(cq, sq) * O1dd + d.d11 * O2dd) * psi);
    const double m11 = 1.0 - eps * d.d4 * phi, m12 = -eps * d.d5 * psi, m21 = -eps * d.d12 * psi;
    const double det = m11 - m12 * m21;
    if (!(std::abs(det) > 1e-12)) {
      *err = "eqs (34)-(35): singular inertia";
      return false;
    }
    dy[0] = phid;
    dy[2] = psid;
    dy[1] = (r1 - m12 * r2) / det;
    dy[3] = (m11 * r2 - m21 * r1) / det;
    return true;
  };
  detail::Integrator erk;
  erk.resize(4);
  erk.begin_run(f);
  auto to_physical = [&](const double* y) {
    return FlexState{eps * y[0] * l2, eps * y[1] * l2 * wb, eps * y[2], eps * y[3] * wb};
  };
  auto from_physical = [&](const FlexState& x, double* y) {
    y[0] = x.phi_m / (eps * l2);
    y[1] = x.phi_rate_m_s / (eps * l2 * wb);
    y[2] = x.beta_rad / eps;
    y[3] = x.beta_rate_rad_s / (eps * wb);
  };
  const bool impact = sc.impact.enabled;
  const double t_imp = impact ? sc.impact.time_s : 0.0, t_end = sc.simulation.t_end_s;
  const double impulse = impact ? sc.impact.mass_kg * model.impact_speed_m_s() : 0.0;
  const double x_scale = std::max(impulse * std::abs(model.mode().u(model.impact_position_m())) /
                                      (c.m11_kg * c.omega_phi_rad_s * l2),
                                  1e-12) / eps;
  const double y_scale = std::max(x_scale / std::sqrt(std::max(d.v, 1e-300)), std::abs(sc.absorber.beta0_rad) / eps);
  const std::vector<double> atol{1e-3 * rtol * x_scale, 2e-3 * rtol * x_scale, 1e-3 * rtol * y_scale, 1e-3 * rtol * y_scale};
  double y[4] = {0.0, 0.0, sc.absorber.beta0_rad / eps, 0.0};
  auto record = [&](double t, const double* v) {
    const FlexState x = to_physical(v);
    out.t_s.push_back(t);
    out.phi1_m.push_back(x.phi_m);
    out.phi1_rate_m_s.push_back(x.phi_rate_m_s);
    out.beta_rad.push_back(x.beta_rad);
    out.beta_rate_rad_s.push_back(x.beta_rate_rad_s);
  };
  record(0.0, y);
  long next = 1;
  for (const detail::RunPhase& ph : detail::run_phases(impact, t_imp, 0.0, t_end)) {
    const double a = ph.begin_s, b = ph.end_s;
    if (ph.starts_with_impact) {
      FlexState x = to_physical(y);
      apply_impact(model, c, joint_motion(sc.motion, t_imp), x);
      from_physical(x, y);
    }
    if (b <= a) continue;
    for (int i = 0; i < 4; ++i) {
      erk.state()[i] = y[i];
      erk.abs_tolerances()[i] = atol[static_cast<std::size_t>(i)];
    }
    erk.start(detail::dormand_prince_54(5), a * wb, rtol, b * wb);
    double tau = a * wb, yi[4];
    while (tau < b * wb) {
      if (!erk.step(&tau)) {
        out.failure = erk.failure();
        return out;
      }
      for (; next * dt <= std::min(tau / wb, b) * (1.0 + 1e-15); ++next) {
        if (!erk.interpolate(std::min(next * dt * wb, tau), yi)) {
          out.failure = "interpolation failed";
          return out;
        }
        record(next * dt, yi);
      }
    }
    for (int i = 0; i < 4; ++i) y[i] = erk.state()[i];
  }
  out.ok = true;
  return out;
}

}  // namespace absorber
