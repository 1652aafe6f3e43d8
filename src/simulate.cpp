#include "absorber/simulate.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "absorber/error.hpp"
#include "absorber/motion.hpp"

namespace absorber {

namespace {

// ~100 times what the default design needs over 100 s: a run past it is a runaway, not work.
constexpr long kMaxStepsPerPhase = 10'000'000;

// What the right-hand side needs; lives in the workspace, pointed to by SUNDIALS' user data.
struct RhsData {
  const Coefficients* c = nullptr;
  MotionKind motion = MotionKind::Sec8;
  double pulse_force_N = 0.0;  // rectangular pulse magnitude while it acts, else 0
  double pulse_u = 0.0, pulse_B1 = 0.0, dir_x = 0.0, dir_y = 1.0;
  std::string error;
};

// Eqs (25)-(26), f1 = f2 = 0, solved for (phi_ddot, beta_ddot) through the 2x2 mass matrix of
// the printed equations (the phi phi_ddot and beta beta_ddot terms are inertia, not forcing).
int rhs(double t, N_Vector yv, N_Vector ydot, void* user) {
  auto& d = *static_cast<RhsData*>(user);
  const Coefficients& c = *d.c;
  const double* y = N_VGetArrayPointer(yv);
  double* f = N_VGetArrayPointer(ydot);
  const double phi = y[0], phid = y[1], beta = y[2], betad = y[3];
  const JointState j = joint_motion(d.motion, t);
  const double cq = std::cos(j.q2), sq = std::sin(j.q2);
  const double qsum = j.q1_rate + j.q2_rate;

  double f1 = -c.c11_N_s_per_m * phid - (c.k11_N_per_m - c.b1.at(cq, sq) * j.q1_acc - c.b2 * j.q2_acc) * phi +
              c.b3 * phid * phid + c.b5 * betad * betad - c.b6.at(cq, sq) * j.q1_acc - c.b7 * j.q2_acc +
              c.b8 * qsum * qsum - c.b9.at(cq, sq) * j.q1_rate * j.q1_rate;
  if (d.pulse_force_N != 0.0) f1 += d.pulse_force_N * (d.dir_y * d.pulse_u - d.dir_x * d.pulse_B1 * phi);
  f[0] = phid;
  f[2] = betad;
  if (!c.has_absorber) {
    f[1] = f1 / c.m11_kg;
    f[3] = 0.0;
    return 0;
  }
  const double f2 = -c.c22_N_m_s_per_rad * betad - (c.k22_N_m_per_rad - c.b10.at(cq, sq) * j.q1_acc - c.b11 * j.q2_acc) * beta;
  const double m11 = c.m11_kg - c.b4 * phi, m12 = -c.b5 * beta, m22 = c.m22_kg_m2;
  const double det = m11 * m22 - m12 * m12;
  if (!(det > 1e-12 * std::abs(m11 * m22))) {
    std::ostringstream os;
    os << "mass matrix of eqs (25)-(26) singular at t = " << t << " s (phi1 = " << phi << " m, beta = " << beta << " rad)";
    d.error = os.str();
    return -1;
  }
  f[1] = (m22 * f1 - m12 * f2) / det;
  f[3] = (m11 * f2 - m12 * f1) / det;
  return 0;
}

// Vector kernels for exactly four states. SUNDIALS' serial kernels are generic loops whose call
// overhead dominates at this size (callgrind: 46 % of all instructions in the stage sums); these
// replace them through the vector's operation table, SUNDIALS' own extension point. Results are
// accumulated in registers first, so z may alias any input, as the interface allows.
constexpr int kStates = 4;

int linear_combination4(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  double a0 = 0, a1 = 0, a2 = 0, a3 = 0;
  for (int i = 0; i < nvec; ++i) {
    const double* x = NV_DATA_S(X[i]);
    a0 += c[i] * x[0];
    a1 += c[i] * x[1];
    a2 += c[i] * x[2];
    a3 += c[i] * x[3];
  }
  double* out = NV_DATA_S(z);
  out[0] = a0;
  out[1] = a1;
  out[2] = a2;
  out[3] = a3;
  return 0;
}

void linear_sum4(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const double* xd = NV_DATA_S(x);
  const double* yd = NV_DATA_S(y);
  double* zd = NV_DATA_S(z);
  for (int i = 0; i < kStates; ++i) zd[i] = a * xd[i] + b * yd[i];
}

sunrealtype wrms_norm4(N_Vector x, N_Vector w) {
  const double* xd = NV_DATA_S(x);
  const double* wd = NV_DATA_S(w);
  double s = 0;
  for (int i = 0; i < kStates; ++i) s += (xd[i] * wd[i]) * (xd[i] * wd[i]);
  return std::sqrt(s / kStates);
}

void use_four_state_kernels(N_Vector v) {
  v->ops->nvlinearcombination = linear_combination4;
  v->ops->nvlinearsum = linear_sum4;
  v->ops->nvwrmsnorm = wrms_norm4;
}

void on_sundials_error(int, const char* module, const char* function, char* msg, void* user) {
  auto& d = *static_cast<RhsData*>(user);
  if (d.error.empty()) d.error = std::string(module) + "/" + function + ": " + msg;
}

}  // namespace

// Integrator choice, by measurement (bench/bench_simulate, default design, 100 s, this machine):
// for the same error in t_a and peak against an rtol 1e-12 reference, ARKODE's explicit 8th-order
// Runge-Kutta (Fehlberg 13-7-8) at rtol 1e-7 (t_a error ~4e-6 s, 300 ms) beats CVODE's Adams at
// rtol 1e-9 (t_a error ~4e-5 s, 500 ms). Adams' global error on this lightly damped 36 Hz
// oscillator over 3600 periods does not fall monotonically with rtol; the problem is not stiff,
// so no implicit method is needed. Both stay selectable ("integrator" in the scenario).
//
// One SUNContext and one solver memory per workspace: SUNDIALS allows one live simulation per
// context, so a thread owns a workspace.
struct Workspace::Impl {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, atol = nullptr, dense = nullptr;
  void* cvode = nullptr;
  SUNNonlinearSolver nls = nullptr;
  void* arkode = nullptr;
  RhsData data;

  Impl() {
    if (SUNContext_Create(nullptr, &ctx) != 0) throw SimulationError("SUNContext_Create failed");
    y = N_VNew_Serial(kStates, ctx);
    atol = N_VNew_Serial(kStates, ctx);
    dense = N_VNew_Serial(kStates, ctx);
    if (!y || !atol || !dense) throw SimulationError("N_VNew_Serial failed");
    // Fused vector kernels: fewer calls per step, which is what a 4-state problem pays for.
    N_VEnableFusedOps_Serial(y, SUNTRUE);
    use_four_state_kernels(y);  // the integrators clone y, and with it these kernels
  }
  ~Impl() {
    if (cvode) CVodeFree(&cvode);
    if (nls) SUNNonlinSolFree(nls);
    if (arkode) ERKStepFree(&arkode);
    if (y) N_VDestroy(y);
    if (atol) N_VDestroy(atol);
    if (dense) N_VDestroy(dense);
    if (ctx) SUNContext_Free(&ctx);
  }

  // Starts (or restarts after a discontinuity) the chosen integrator at (t0, y).
  void start(IntegratorKind kind, double t0, double rtol, double t_stop) {
    if (kind == IntegratorKind::CvodeAdams) {
      if (!cvode) {
        cvode = CVodeCreate(CV_ADAMS, ctx);
        if (!cvode || CVodeInit(cvode, rhs, t0, y) != CV_SUCCESS) throw SimulationError("CVodeInit failed");
        nls = SUNNonlinSol_FixedPoint(y, 0, ctx);
        if (!nls || CVodeSetNonlinearSolver(cvode, nls) != CV_SUCCESS) throw SimulationError("CVODE fixed-point setup failed");
        CVodeSetUserData(cvode, &data);
        CVodeSetErrHandlerFn(cvode, on_sundials_error, &data);
        CVodeSetMaxNumSteps(cvode, 200000);
      } else if (CVodeReInit(cvode, t0, y) != CV_SUCCESS) {
        throw SimulationError("CVodeReInit failed");
      }
      CVodeSVtolerances(cvode, rtol, atol);
      CVodeSetStopTime(cvode, t_stop);
    } else {
      if (!arkode) {
        arkode = ERKStepCreate(rhs, t0, y, ctx);
        if (!arkode) throw SimulationError("ERKStepCreate failed");
        ERKStepSetUserData(arkode, &data);
        ERKStepSetErrHandlerFn(arkode, on_sundials_error, &data);
        ERKStepSetMaxNumSteps(arkode, 200000);
        ERKStepSetOrder(arkode, 8);
      } else if (ERKStepReInit(arkode, rhs, t0, y) != ARK_SUCCESS) {
        throw SimulationError("ERKStepReInit failed");
      }
      ERKStepSVtolerances(arkode, rtol, atol);
      ERKStepSetStopTime(arkode, t_stop);
    }
  }
  // One internal step toward t_stop (never past it): the metrics read the step points.
  int step(IntegratorKind kind, double t_stop, double* t) {
    return kind == IntegratorKind::CvodeAdams ? CVode(cvode, t_stop, y, t, CV_ONE_STEP)
                                              : ERKStepEvolve(arkode, t_stop, y, t, ARK_ONE_STEP);
  }
  // The integrator's interpolant within the last step (for the recorded grid only).
  int interpolate(IntegratorKind kind, double t, N_Vector out) {
    return kind == IntegratorKind::CvodeAdams ? CVodeGetDky(cvode, t, 0, out) : ERKStepGetDky(arkode, t, 0, out);
  }
  void counters(IntegratorKind kind, long* nfe, long* nst) {
    if (kind == IntegratorKind::CvodeAdams) {
      CVodeGetNumRhsEvals(cvode, nfe);
      CVodeGetNumSteps(cvode, nst);
    } else {
      ERKStepGetNumRhsEvals(arkode, nfe);
      ERKStepGetNumSteps(arkode, nst);
    }
  }
};

Workspace::Workspace(const Model&) : impl_(std::make_unique<Impl>()) {}
Workspace::~Workspace() = default;
Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;

double joint_driven_deflection_bound_m(const Model& model, const Coefficients& c) {
  if (model.scenario().motion == MotionKind::None) return 0.0;
  // Sec 8 motion: |q1_ddot| <= 0.1 (pi/7)^2, |q2_ddot| <= 0.1 (sqrt 2/5)^2, |q1_dot| <= 0.1 pi/7,
  // |q2_dot| <= 0.1 sqrt 2/5.
  const double a1 = 0.1 * std::pow(std::numbers::pi / 7.0, 2), a2 = 0.1 * 0.08;
  const double v1 = 0.1 * std::numbers::pi / 7.0, v2 = 0.1 * std::numbers::sqrt2 / 5.0;
  auto mag = [](const TrigCoefficient& t) { return std::abs(t.c0) + std::hypot(t.ccos, t.csin); };
  const double force = mag(c.b6) * a1 + std::abs(c.b7) * a2 + std::abs(c.b8) * (v1 + v2) * (v1 + v2) + mag(c.b9) * v1 * v1;
  return 3.0 * c.u1_tip * force / c.k11_N_per_m;
}

double sample_interval_s(const Model& model, const Coefficients& c) {
  return 2.0 * std::numbers::pi / c.omega_phi_rad_s / model.scenario().simulation.samples_per_period;
}

SimulationResult simulate(const Model& model, Workspace& ws, const SimulateOptions& options) {
  return simulate(model, ws, model.default_design(), options);
}

SimulationResult simulate(const Model& model, Workspace& ws, const std::optional<AbsorberDesign>& design,
                          const SimulateOptions& options) {
  const Scenario& s = model.scenario();
  const SimulationSettings& sim = s.simulation;
  const ImpactSettings& im = s.impact;
  Workspace::Impl& w = ws.impl();

  SimulationResult res;
  res.coefficients = compute_coefficients(model, design);
  const Coefficients& c = res.coefficients;
  w.data = RhsData{};
  w.data.c = &c;
  w.data.motion = s.motion;

  const double dt = sample_interval_s(model, c);
  res.sample_interval_s = dt;
  const double t_end = sim.t_end_s;
  const double t_imp = im.enabled ? im.time_s : 0.0;
  const double period = 2.0 * std::numbers::pi / c.omega_phi_rad_s;

  MetricsConfig mc;
  mc.impact_time_s = t_imp;
  mc.t_end_s = t_end;
  mc.threshold_m = model.threshold_m();
  mc.reference_peak_m = options.reference_peak_m.value_or(model.uncontrolled().peak_endpoint_deflection_m);
  mc.residual_window_s = s.metrics.residual_window_s;
  mc.censor_window_s = 2.0 * period;
  mc.omega_rad_s = c.omega_phi_rad_s;
  mc.omega_beta_rad_s = c.has_absorber ? c.omega_beta_rad_s : 1.0;
  MetricsAccumulator acc(mc);

  FlexState x;
  x.beta_rad = c.has_absorber ? s.absorber.beta0_rad : 0.0;

  // Absolute tolerances scaled by the expected size of each state, so rtol means the same
  // whether the impact gives micrometres (Table 1) or centimetres (calibrated).
  const double xp = model.impact_position_m();
  const double impulse = im.enabled ? im.mass_kg * model.impact_speed_m_s() : 0.0;
  const double impact_amp = impulse * std::abs(model.mode().u(xp)) / (c.m11_kg * c.omega_phi_rad_s);
  const double forced_amp = (std::abs(c.b6.c0) + std::abs(c.b6.ccos) + std::abs(c.b7)) * 0.1 / c.k11_N_per_m;
  const double s_phi = std::max({impact_amp, forced_amp, 1e-12});
  const double s_beta = std::max(std::abs(x.beta_rad), 1e-9);
  double* a = N_VGetArrayPointer(w.atol);
  a[0] = sim.rtol * s_phi;
  a[1] = sim.rtol * s_phi * c.omega_phi_rad_s;
  a[2] = sim.rtol * s_beta;
  a[3] = sim.rtol * s_beta * std::max(c.omega_beta_rad_s, 1.0);

  // Metrics from the step points; the recorded response on a uniform grid from the interpolant,
  // so recording changes nothing that the metrics see.
  auto observe = [&](double t) {
    acc.add(t, c.u1_tip * x.phi_m, c.u1_tip * x.phi_rate_m_s, x.beta_rad, x.beta_rate_rad_s);
  };
  auto record = [&](double t, const double* v) {
    Response& r = res.response;
    r.t_s.push_back(t);
    r.endpoint_deflection_m.push_back(c.u1_tip * v[0]);  // eq (20) at x2 = l2
    r.phi1_m.push_back(v[0]);
    r.phi1_rate_m_s.push_back(v[1]);
    r.beta_rad.push_back(v[2]);
    r.beta_rate_rad_s.push_back(v[3]);
  };
  if (options.record) res.response.t_s.reserve(static_cast<std::size_t>(t_end / dt) + 8);
  const double settle_level = 0.5 * mc.threshold_m - joint_driven_deflection_bound_m(model, c);
  auto settled = [&](double t) {
    const double forced_until = t_imp + (im.mode == ImpactMode::Pulse ? im.pulse_duration_s : 0.0);
    if (!options.stop_when_settled || !im.enabled || t <= forced_until || !(settle_level > 0.0)) return false;
    const double e = flexible_energy(c, x);
    return c.u1_tip * std::sqrt(2.0 * std::max(e, 0.0) / c.k11_N_per_m) < settle_level;
  };

  struct Phase {
    double a, b;
    bool pulse;
  };
  std::vector<Phase> phases;
  if (!im.enabled) {
    phases.push_back({0.0, t_end, false});
  } else if (im.mode == ImpactMode::Pulse) {
    phases = {{0.0, t_imp, false}, {t_imp, t_imp + im.pulse_duration_s, true}, {t_imp + im.pulse_duration_s, t_end, false}};
  } else {
    phases = {{0.0, t_imp, false}, {t_imp, t_end, false}};
  }

  observe(0.0);
  double* y = N_VGetArrayPointer(w.y);
  if (options.record) {
    const double y0[4] = {x.phi_m, x.phi_rate_m_s, x.beta_rad, x.beta_rate_rad_s};
    record(0.0, y0);
  }
  long next_grid = 1;  // index of the next recorded grid time k * dt
  for (std::size_t p = 0; p < phases.size() && !res.stopped_early && !res.settled_early; ++p) {
    const Phase& ph = phases[p];
    if (p == 1 && im.enabled) {
      // Velocities jump (impulsive modes) or the pulse force switches on; positions are unchanged.
      res.impact = apply_impact(model, c, joint_motion(s.motion, t_imp), x);
      if (im.mode == ImpactMode::Pulse) {
        w.data.pulse_force_N = res.impact.impulse_N_s / im.pulse_duration_s;
        w.data.pulse_u = model.mode().u(xp);
        w.data.pulse_B1 = model.B1(xp);
        w.data.dir_x = im.direction_x2;
        w.data.dir_y = im.direction_y2;
      }
    }
    if (!ph.pulse) w.data.pulse_force_N = 0.0;
    if (ph.b <= ph.a) continue;
    y[0] = x.phi_m;
    y[1] = x.phi_rate_m_s;
    y[2] = x.beta_rad;
    y[3] = x.beta_rate_rad_s;
    w.start(sim.integrator, ph.a, sim.rtol, ph.b);
    double t = ph.a;
    long steps_here = 0;
    while (t < ph.b) {
      if (++steps_here > kMaxStepsPerPhase) {
        res.failure = "integration needed more than " + std::to_string(kMaxStepsPerPhase) + " steps in one phase";
        return res;
      }
      const int flag = w.step(sim.integrator, ph.b, &t);
      if (flag < 0) {
        std::ostringstream os;
        os << "integration failed near t = " << t << " s (" << to_string(sim.integrator) << " flag " << flag << ")";
        if (!w.data.error.empty()) os << ": " << w.data.error;
        res.failure = os.str();
        return res;
      }
      if (!std::isfinite(y[0]) || !std::isfinite(y[1]) || !std::isfinite(y[2]) || !std::isfinite(y[3])) {
        std::ostringstream os;
        os << "non-finite state at t = " << t << " s";
        res.failure = os.str();
        return res;
      }
      if (options.record) {
        for (; next_grid * dt <= t; ++next_grid) {
          if (w.interpolate(sim.integrator, next_grid * dt, w.dense) < 0) {
            res.failure = "interpolation of the recorded response failed";
            return res;
          }
          record(next_grid * dt, N_VGetArrayPointer(w.dense));
        }
      }
      x = {y[0], y[1], y[2], y[3]};
      observe(t);
      if (options.stop_if_above_after_s && acc.last_above_threshold_s() > *options.stop_if_above_after_s) {
        res.stopped_early = true;
        break;
      }
      if (settled(t)) {
        res.settled_early = true;
        break;
      }
    }
    long nfe = 0, nst = 0;
    w.counters(sim.integrator, &nfe, &nst);
    res.rhs_evaluations += nfe;
    res.steps += nst;
    res.end_time_s = t;
  }
  res.metrics = acc.finish();
  res.ok = true;
  return res;
}

}  // namespace absorber
