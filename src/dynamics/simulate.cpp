#include "absorber/dynamics/simulate.hpp"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>

#include "absorber/core/error.hpp"
#include "dynamics/exact_model.hpp"
#include "absorber/model/motion.hpp"
#include "dynamics/butcher.hpp"
#include "core/fast_trig.hpp"
#include "dynamics/floating_frame.hpp"
#include "dynamics/small_nvector.hpp"

namespace absorber {

namespace {

// ~100 times what the default design needs over 100 s: a run past it is a runaway, not work.
constexpr long kMaxStepsPerPhase = 10'000'000;
constexpr int kMaxState = 2 * (ExactArm::kMaxModes + 3);
static_assert(kMaxState <= detail::kMaxSmallState);

// The equations of one model. The state is (eta, eta_dot) with eta = (phi_1..phi_N, beta).
class Dynamics {
 public:
  virtual ~Dynamics() = default;
  virtual int dofs() const = 0;
  virtual bool accelerations(double t, const double* eta, const double* eta_dot, double* eta_ddot, std::string* error) = 0;
  virtual double tip(const double* eta) const = 0;
  virtual double tip_rate(const double* eta, const double* eta_dot) const = 0;
  virtual double energy(const double* eta, const double* eta_dot) const = 0;  // joints at rest
  virtual double tip_amplitude_for_energy(double e) const = 0;
  virtual ImpactOutcome impact(const JointState& j, const double* eta, double* eta_dot) = 0;
  virtual void start_pulse(double force_N) = 0;  // 0 switches it off
  virtual int joints() const { return 0; }        // joint angles leading the state (free joints)
  double omega_phi = 1.0, omega_beta = 1.0, k22 = 0.0;
};

// Eqs (25)-(26), f1 = f2 = 0, solved for (phi_ddot, beta_ddot) through the 2x2 mass matrix of
// the printed equations (the phi phi_ddot and beta beta_ddot terms are inertia, not forcing).
class PaperDynamics final : public Dynamics {
 public:
  PaperDynamics(const Model& m, const Coefficients& c) : model_(m), c_(c) {
    omega_phi = c.omega_phi_rad_s;
    omega_beta = c.has_absorber ? c.omega_beta_rad_s : 1.0;
    k22 = c.k22_N_m_per_rad;
  }
  int dofs() const override { return 2; }
  bool accelerations(double t, const double* eta, const double* eta_dot, double* a, std::string* error) override {
    const Coefficients& c = c_;
    const double phi = eta[0], beta = eta[1], phid = eta_dot[0], betad = eta_dot[1];
    const JointState j = joint_motion(model_.scenario().motion, t);
    double sq, cq;
    detail::sincos_fast(j.q2, &sq, &cq);
    const double qsum = j.q1_rate + j.q2_rate;
    double f1 = -c.c11_N_s_per_m * phid - (c.k11_N_per_m - c.b1.at(cq, sq) * j.q1_acc - c.b2 * j.q2_acc) * phi +
                c.b3 * phid * phid + c.b5 * betad * betad - c.b6.at(cq, sq) * j.q1_acc - c.b7 * j.q2_acc +
                c.b8 * qsum * qsum - c.b9.at(cq, sq) * j.q1_rate * j.q1_rate;
    if (pulse_force_ != 0.0) f1 += pulse_force_ * (dir_y_ * pulse_u_ - dir_x_ * pulse_B1_ * phi);
    if (!c.has_absorber) {
      a[0] = f1 / c.m11_kg;
      a[1] = 0.0;
      return true;
    }
    const double f2 =
        -c.c22_N_m_s_per_rad * betad - (c.k22_N_m_per_rad - c.b10.at(cq, sq) * j.q1_acc - c.b11 * j.q2_acc) * beta;
    const double m11 = c.m11_kg - c.b4 * phi, m12 = -c.b5 * beta, m22 = c.m22_kg_m2;
    const double det = m11 * m22 - m12 * m12;
    if (!(det > 1e-12 * std::abs(m11 * m22))) {
      std::ostringstream os;
      os << "mass matrix of eqs (25)-(26) singular at t = " << t << " s (phi1 = " << phi << " m, beta = " << beta << " rad)";
      *error = os.str();
      return false;
    }
    a[0] = (m22 * f1 - m12 * f2) / det;
    a[1] = (m11 * f2 - m12 * f1) / det;
    return true;
  }
  double tip(const double* eta) const override { return c_.u1_tip * eta[0]; }
  double tip_rate(const double*, const double* eta_dot) const override { return c_.u1_tip * eta_dot[0]; }
  double energy(const double* eta, const double* eta_dot) const override {
    return flexible_energy(c_, {eta[0], eta_dot[0], eta[1], eta_dot[1]});
  }
  double tip_amplitude_for_energy(double e) const override {
    return c_.u1_tip * std::sqrt(2.0 * std::max(e, 0.0) / c_.k11_N_per_m);
  }
  ImpactOutcome impact(const JointState& j, const double* eta, double* eta_dot) override {
    FlexState x{eta[0], eta_dot[0], eta[1], eta_dot[1]};
    const ImpactOutcome out = apply_impact(model_, c_, j, x);
    eta_dot[0] = x.phi_rate_m_s;
    eta_dot[1] = x.beta_rate_rad_s;
    return out;
  }
  void start_pulse(double force_N) override {
    const ImpactSettings& im = model_.scenario().impact;
    pulse_force_ = force_N;
    pulse_u_ = model_.mode().u(model_.impact_position_m());
    pulse_B1_ = model_.B1(model_.impact_position_m());
    dir_x_ = im.direction_x2;
    dir_y_ = im.direction_y2;
  }

 private:
  const Model& model_;
  const Coefficients& c_;
  double pulse_force_ = 0.0, pulse_u_ = 0.0, pulse_B1_ = 0.0, dir_x_ = 0.0, dir_y_ = 1.0;
};

// The exact-kinematics model with prescribed joints: its equations from the inertia invariants
// (floating_frame.hpp); the impact, once per run, from ExactArm itself, the invariants' oracle.
class ExactDynamics final : public Dynamics {
 public:
  ExactDynamics(const Model& m, const std::optional<AbsorberDesign>& d) : model_(m), arm_(m, d), fast_(arm_) {
    omega_phi = arm_.omega_phi_rad_s();
    omega_beta = d ? arm_.omega_beta_rad_s() : 1.0;
    k22 = arm_.k22_N_m_per_rad();
  }
  int dofs() const override { return arm_.dofs(); }
  bool accelerations(double t, const double* eta, const double* eta_dot, double* a, std::string* error) override {
    return fast_.accelerations(joint_motion(model_.scenario().motion, t), eta, eta_dot, pulse_force_, a, error);
  }
  double tip(const double* eta) const override { return arm_.tip_deflection(eta); }
  double tip_rate(const double*, const double* eta_dot) const override { return arm_.tip_rate(eta_dot); }
  double energy(const double* eta, const double* eta_dot) const override { return fast_.energy(eta, eta_dot); }
  double tip_amplitude_for_energy(double e) const override { return arm_.tip_amplitude_for_energy(e); }
  ImpactOutcome impact(const JointState& j, const double* eta, double* eta_dot) override {
    return arm_.apply_impact(j, eta, eta_dot);
  }
  void start_pulse(double force_N) override { pulse_force_ = force_N; }

 private:
  const Model& model_;
  ExactArm arm_;
  detail::FloatingFrameArm fast_;
  double pulse_force_ = 0.0;
};

// The exact model with free joints: chi = (q1, q2, phi_1..phi_N, beta) all integrated, the joints
// driven by constant torques; the impact is the full eq (18). Equations from the invariants; the
// impact, once per run, from ExactArm.
class ExactFreeDynamics final : public Dynamics {
 public:
  ExactFreeDynamics(const Model& m, const std::optional<AbsorberDesign>& d) : model_(m), arm_(m, d), fast_(arm_) {
    omega_phi = arm_.omega_phi_rad_s();
    omega_beta = d ? arm_.omega_beta_rad_s() : 1.0;
    k22 = arm_.k22_N_m_per_rad();
  }
  int dofs() const override { return arm_.dofs() + 2; }
  int joints() const override { return 2; }
  bool accelerations(double, const double* chi, const double* chi_dot, double* a, std::string* error) override {
    return fast_.free_accelerations(chi, chi_dot, model_.scenario().joint_torques_N_m, pulse_force_, a, error);
  }
  double tip(const double* chi) const override { return arm_.tip_deflection(chi + 2); }
  double tip_rate(const double*, const double* chi_dot) const override { return arm_.tip_rate(chi_dot + 2); }
  double energy(const double* chi, const double* chi_dot) const override { return fast_.free_energy(chi, chi_dot); }
  double tip_amplitude_for_energy(double e) const override { return arm_.tip_amplitude_for_energy(e); }
  ImpactOutcome impact(const JointState&, const double* chi, double* chi_dot) override {
    const ImpactSettings& im = model_.scenario().impact;
    ImpactOutcome out;
    out.mode = im.mode;
    out.impulse_N_s = im.mass_kg * model_.impact_speed_m_s();
    out.h = out.impulse_N_s * arm_.impulse_partials(chi[0], chi[1], chi + 2);
    if (im.mode == ImpactMode::Pulse) return out;
    Eigen::VectorXd d = arm_.arm_mass_matrix(chi[0], chi[1], chi + 2).ldlt().solve(out.h);
    if (!arm_.has_absorber()) d(d.size() - 1) = 0.0;
    for (int i = 0; i < d.size(); ++i) chi_dot[i] += d(i);
    out.dq1_rate_rad_s = d(0);
    out.dq2_rate_rad_s = d(1);
    out.dphi_rate_m_s = arm_.tip_rate(d.data() + 2);
    out.dbeta_rate_rad_s = d(d.size() - 1);
    return out;
  }
  void start_pulse(double force_N) override { pulse_force_ = force_N; }

 private:
  const Model& model_;
  ExactArm arm_;
  detail::FloatingFrameArm fast_;
  double pulse_force_ = 0.0;
};

// What the right-hand side needs; lives in the workspace, pointed to by SUNDIALS' user data.
struct RhsData {
  Dynamics* dynamics = nullptr;
  std::string error;
};

int rhs(double t, N_Vector yv, N_Vector ydot, void* user) {
  auto& d = *static_cast<RhsData*>(user);
  const int n = d.dynamics->dofs();
  const double* y = N_VGetArrayPointer(yv);
  double* f = N_VGetArrayPointer(ydot);
  for (int i = 0; i < n; ++i) f[i] = y[n + i];
  return d.dynamics->accelerations(t, y, y + n, f + n, &d.error) ? 0 : -1;
}

void on_sundials_error(int, const char* module, const char* function, char* msg, void* user) {
  auto& d = *static_cast<RhsData*>(user);
  if (d.error.empty()) d.error = std::string(module) + "/" + function + ": " + msg;
}

}  // namespace

// Integrator choice, by measurement (bench/work_precision.py, 100 s, calibrated impact, both
// models, against Verner 9(8) at rtol 1e-12): ARKStep with Verner's 9(8) pair at rtol 1e-6 gives the
// peak to 3-4e-6 and t_a to 1-2e-5 s in ~410 k right-hand sides, the accuracy of the former
// kernel (ERKStep, Fehlberg 7(8), rtol 1e-7, ~790 k) at about half the work. CVODE's Adams is
// ~4 x slower per unit of accuracy (its global error is not monotone in rtol over 3600 periods);
// the problem is not stiff. Every table stays selectable ("integrator" in the scenario).
//
// One SUNContext and one solver memory per workspace: SUNDIALS allows one live simulation per
// context, so a thread owns a workspace. Vectors are rebuilt when the state size changes (the
// exact model with N modes has 2 (N + 1) states, the paper's 4).
struct Workspace::Impl {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, atol = nullptr, dense = nullptr;
  void* cvode = nullptr;
  SUNNonlinearSolver nls = nullptr;
  void* erkstep = nullptr;
  void* arkstep = nullptr;
  IntegratorKind arkstep_kind = IntegratorKind::Verner87;  // the table arkstep was set up with
  bool arkstep_dense = false;                              // ... and whether with the end-slope stage
  RhsData data;
  int size = 0;

  Impl() {
    if (SUNContext_Create(nullptr, &ctx) != 0) throw SimulationError("SUNContext_Create failed");
  }
  ~Impl() {
    release();
    if (ctx) SUNContext_Free(&ctx);
  }
  void release() {
    if (cvode) CVodeFree(&cvode);
    if (nls) SUNNonlinSolFree(nls);
    if (erkstep) ERKStepFree(&erkstep);
    if (arkstep) ARKStepFree(&arkstep);
    if (y) N_VDestroy(y);
    if (atol) N_VDestroy(atol);
    if (dense) N_VDestroy(dense);
    cvode = erkstep = arkstep = nullptr;
    nls = nullptr;
    y = atol = dense = nullptr;
    size = 0;
  }
  void ensure_size(int n) {
    if (n == size) return;
    release();
    y = N_VNew_Serial(n, ctx);
    atol = N_VNew_Serial(n, ctx);
    dense = N_VNew_Serial(n, ctx);
    if (!y || !atol || !dense) throw SimulationError("N_VNew_Serial failed");
    // Fused vector kernels: fewer calls per step, which is what a small problem pays for.
    N_VEnableFusedOps_Serial(y, SUNTRUE);
    detail::use_small_state_kernels(y);  // the integrators clone y, and with it these kernels
    size = n;
  }

  // ARKStep with only an explicit table: every stage, the first included, is evaluated in each
  // step. (ERKStep 6.4.1 instead copies the last stage of a table with c_s = 1 into the next
  // step's first: right only for first-same-as-last tables; tests/test_integrator.cpp.)
  // ARKStep makes the same copy for the slope at the step's end that its Hermite dense output
  // uses, so a recorded run gets one more stage, c = 1 with the row b: f(y_n+1) itself, weight 0
  // in both solutions. Steps and step points are bit for bit those of the run without it.
  void start_arkstep(IntegratorKind kind, bool dense, double t0) {
    if (arkstep && (arkstep_kind != kind || arkstep_dense != dense)) ARKStepFree(&arkstep);
    if (arkstep) {
      if (ARKStepReInit(arkstep, rhs, nullptr, t0, y) != ARK_SUCCESS) throw SimulationError("ARKStepReInit failed");
      return;
    }
    arkstep = ARKStepCreate(rhs, nullptr, t0, y, ctx);
    if (!arkstep) throw SimulationError("ARKStepCreate failed");
    arkstep_kind = kind;
    arkstep_dense = dense;
    detail::ExplicitTable T = detail::explicit_table(to_string(kind));
    if (dense) T = detail::with_end_slope_stage(T);
    const int st = T.stages;
    std::vector<double> A(static_cast<std::size_t>(st * st), 0.0);
    for (int i = 0; i < st; ++i)
      for (int j = 0; j < i; ++j) A[static_cast<std::size_t>(i * st + j)] = T.A[i][j];
    ARKodeButcherTable B = ARKodeButcherTable_Create(st, T.order, T.embedded_order, T.c.data(), A.data(), T.b.data(), T.d.data());
    if (!B) throw SimulationError("Butcher table set-up failed");
    const int flag = ARKStepSetTables(arkstep, B->q, B->p, nullptr, B);  // ARKODE keeps its own copy
    ARKodeButcherTable_Free(B);
    if (flag != ARK_SUCCESS) throw SimulationError("ARKStepSetTables failed");
    ARKStepSetUserData(arkstep, &data);
    ARKStepSetErrHandlerFn(arkstep, on_sundials_error, &data);
    ARKStepSetMaxNumSteps(arkstep, 200000);
  }

  // Starts (or restarts after a discontinuity) the chosen integrator at (t0, y).
  void start(IntegratorKind kind, bool dense, double t0, double rtol, double t_stop) {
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
    } else if (kind == IntegratorKind::ErkStepFehlberg78) {
      if (!erkstep) {
        erkstep = ERKStepCreate(rhs, t0, y, ctx);
        if (!erkstep) throw SimulationError("ERKStepCreate failed");
        ERKStepSetUserData(erkstep, &data);
        ERKStepSetErrHandlerFn(erkstep, on_sundials_error, &data);
        ERKStepSetMaxNumSteps(erkstep, 200000);
        ERKStepSetTableNum(erkstep, ARKODE_FEHLBERG_13_7_8);
      } else if (ERKStepReInit(erkstep, rhs, t0, y) != ARK_SUCCESS) {
        throw SimulationError("ERKStepReInit failed");
      }
      ERKStepSVtolerances(erkstep, rtol, atol);
      ERKStepSetStopTime(erkstep, t_stop);
    } else {
      start_arkstep(kind, dense, t0);
      ARKStepSVtolerances(arkstep, rtol, atol);
      ARKStepSetStopTime(arkstep, t_stop);
    }
  }
  // One internal step toward t_stop (never past it): the metrics read the step points.
  int step(IntegratorKind kind, double t_stop, double* t) {
    if (kind == IntegratorKind::CvodeAdams) return CVode(cvode, t_stop, y, t, CV_ONE_STEP);
    if (kind == IntegratorKind::ErkStepFehlberg78) return ERKStepEvolve(erkstep, t_stop, y, t, ARK_ONE_STEP);
    return ARKStepEvolve(arkstep, t_stop, y, t, ARK_ONE_STEP);
  }
  // The integrator's interpolant within the last step (for the recorded grid only).
  int interpolate(IntegratorKind kind, double t, N_Vector out) {
    if (kind == IntegratorKind::CvodeAdams) return CVodeGetDky(cvode, t, 0, out);
    if (kind == IntegratorKind::ErkStepFehlberg78) return ERKStepGetDky(erkstep, t, 0, out);
    return ARKStepGetDky(arkstep, t, 0, out);
  }
  void counters(IntegratorKind kind, long* nfe, long* nst) {
    if (kind == IntegratorKind::CvodeAdams) {
      CVodeGetNumRhsEvals(cvode, nfe);
      CVodeGetNumSteps(cvode, nst);
    } else if (kind == IntegratorKind::ErkStepFehlberg78) {
      ERKStepGetNumRhsEvals(erkstep, nfe);
      ERKStepGetNumSteps(erkstep, nst);
    } else {
      long nfi = 0;
      ARKStepGetNumRhsEvals(arkstep, nfe, &nfi);
      ARKStepGetNumSteps(arkstep, nst);
    }
  }
};

Workspace::Workspace(const Model&) : impl_(std::make_unique<Impl>()) {}
Workspace::~Workspace() = default;
Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;

struct RightHandSide::Impl {
  Coefficients c;
  std::unique_ptr<Dynamics> dyn;
};

RightHandSide::RightHandSide(const Model& model, const std::optional<AbsorberDesign>& design)
    : impl_(std::make_unique<Impl>()) {
  impl_->c = compute_coefficients(model, design);
  const Scenario& s = model.scenario();
  if (s.model == "exact" && s.motion == MotionKind::Free)
    impl_->dyn = std::make_unique<ExactFreeDynamics>(model, design);
  else if (s.model == "exact")
    impl_->dyn = std::make_unique<ExactDynamics>(model, design);
  else
    impl_->dyn = std::make_unique<PaperDynamics>(model, impl_->c);
}
RightHandSide::~RightHandSide() = default;
int RightHandSide::size() const { return 2 * impl_->dyn->dofs(); }
bool RightHandSide::operator()(double t, const double* y, double* dy, std::string* error) {
  const int n = impl_->dyn->dofs();
  for (int i = 0; i < n; ++i) dy[i] = y[n + i];
  return impl_->dyn->accelerations(t, y, y + n, dy + n, error);
}

double joint_driven_deflection_bound_m(const Model& model, const Coefficients& c) {
  if (model.scenario().motion == MotionKind::None) return 0.0;
  // Free joints under torque: no bound is known, so the settled stop is off (infinite bound).
  if (model.scenario().motion == MotionKind::Free) return HUGE_VAL;
  // Sec 8 motion: |q1_ddot| <= 0.1 (pi/7)^2, |q2_ddot| <= 0.1 (sqrt 2/5)^2, |q1_dot| <= 0.1 pi/7,
  // |q2_dot| <= 0.1 sqrt 2/5.
  const double a1 = 0.1 * std::pow(std::numbers::pi / 7.0, 2), a2 = 0.1 * 0.08;
  const double v1 = 0.1 * std::numbers::pi / 7.0, v2 = 0.1 * std::numbers::sqrt2 / 5.0;
  auto mag = [](const TrigCoefficient& t) { return std::abs(t.c0) + std::hypot(t.ccos, t.csin); };
  const double force = mag(c.b6) * a1 + std::abs(c.b7) * a2 + std::abs(c.b8) * (v1 + v2) * (v1 + v2) + mag(c.b9) * v1 * v1;
  return 3.0 * c.u1_tip * force / c.k11_N_per_m;
}

double sample_interval_s(const Model& model, double omega_phi_rad_s) {
  return 2.0 * std::numbers::pi / omega_phi_rad_s / model.scenario().simulation.samples_per_period;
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
  std::unique_ptr<Dynamics> dyn;
  if (s.model == "exact" && s.motion == MotionKind::Free)
    dyn = std::make_unique<ExactFreeDynamics>(model, design);
  else if (s.model == "exact")
    dyn = std::make_unique<ExactDynamics>(model, design);
  else
    dyn = std::make_unique<PaperDynamics>(model, c);
  const int n = dyn->dofs();
  res.omega_phi_rad_s = dyn->omega_phi;
  res.omega_beta_rad_s = dyn->omega_beta;
  res.k22_N_m_per_rad = dyn->k22;
  w.ensure_size(2 * n);
  w.data = RhsData{};
  w.data.dynamics = dyn.get();

  const double dt = sample_interval_s(model, dyn->omega_phi);
  res.sample_interval_s = dt;
  const double t_end = sim.t_end_s;
  const double t_imp = im.enabled ? im.time_s : 0.0;
  const double period = 2.0 * std::numbers::pi / dyn->omega_phi;

  MetricsConfig mc;
  mc.impact_time_s = t_imp;
  mc.t_end_s = t_end;
  mc.threshold_m = model.threshold_m();
  mc.reference_peak_m = options.reference_peak_m.value_or(model.uncontrolled().peak_endpoint_deflection_m);
  mc.residual_window_s = s.metrics.residual_window_s;
  mc.censor_window_s = 2.0 * period;
  mc.omega_rad_s = dyn->omega_phi;
  mc.omega_beta_rad_s = dyn->omega_beta;
  MetricsAccumulator acc(mc);

  // State (eta, eta_dot); the absorber starts at beta0 (MODEL-NOTES.md).
  double x[kMaxState] = {};
  if (c.has_absorber) x[n - 1] = s.absorber.beta0_rad;

  // Absolute tolerances scaled by the expected size of each state, so rtol means the same
  // whether the impact gives micrometres (Table 1) or centimetres (calibrated), and per phase:
  // before the impact only the joint-driven response (micrometres) is there to resolve; the
  // impact's amplitude would make the tolerance 1e5 times too loose for it (issue 12).
  const double xp = model.impact_position_m();
  const double impulse = im.enabled ? im.mass_kg * model.impact_speed_m_s() : 0.0;
  const double impact_amp = impulse * std::abs(model.mode().u(xp)) / (c.m11_kg * c.omega_phi_rad_s);
  const double forced_amp = (std::abs(c.b6.c0) + std::abs(c.b6.ccos) + std::abs(c.b7)) * 0.1 / c.k11_N_per_m;
  const double s_beta = std::max(std::abs(s.absorber.beta0_rad), 1e-9);
  auto set_tolerances = [&](bool before_impact) {
    const double s_phi = before_impact ? std::max(forced_amp, 1e-12) : std::max({impact_amp, forced_amp, 1e-12});
    double* a = N_VGetArrayPointer(w.atol);
    for (int i = 0; i < n; ++i) {
      const bool beta = i == n - 1, joint = i < dyn->joints();
      const double scale = joint ? 1e-2 : beta ? s_beta : s_phi;  // joint angles: ~0.01 rad
      const double rate = joint ? 1.0 : beta ? std::max(dyn->omega_beta, 1.0) : dyn->omega_phi;
      a[i] = sim.rtol * scale;
      a[n + i] = sim.rtol * scale * rate;
    }
  };
  // Beyond ten link lengths no model here means anything (a runaway, e.g. at absurd speeds): the
  // run fails with that reason instead of integrating to overflow.
  const double runaway_m = 10.0 * s.arm.l2_m;

  // Metrics from the step points; the recorded response on a uniform grid from the interpolant,
  // so recording changes nothing that the metrics see.
  auto observe = [&](double t) { acc.add(t, dyn->tip(x), dyn->tip_rate(x, x + n), x[n - 1], x[2 * n - 1]); };
  auto record = [&](double t, const double* v) {
    Response& r = res.response;
    r.t_s.push_back(t);
    r.endpoint_deflection_m.push_back(dyn->tip(v));  // eq (20) at x2 = l2
    r.phi1_m.push_back(v[dyn->joints()]);
    r.phi1_rate_m_s.push_back(v[n + dyn->joints()]);
    r.beta_rad.push_back(v[n - 1]);
    r.beta_rate_rad_s.push_back(v[2 * n - 1]);
  };
  if (options.record) res.response.t_s.reserve(static_cast<std::size_t>(t_end / dt) + 8);
  const double settle_level = 0.5 * mc.threshold_m - joint_driven_deflection_bound_m(model, c);
  const double forced_until = t_imp + (im.mode == ImpactMode::Pulse ? im.pulse_duration_s : 0.0);
  auto settled = [&](double t) {
    if (!options.stop_when_settled || !im.enabled || t <= forced_until || !(settle_level > 0.0)) return false;
    return dyn->tip_amplitude_for_energy(dyn->energy(x, x + n)) < settle_level;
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
  if (options.record) record(0.0, x);
  long next_grid = 1;  // index of the next recorded grid time k * dt
  for (std::size_t p = 0; p < phases.size() && !res.stopped_early && !res.settled_early; ++p) {
    const Phase& ph = phases[p];
    if (p == 1 && im.enabled) {
      // Velocities jump (impulsive modes) or the pulse force switches on; positions are unchanged.
      res.impact = dyn->impact(joint_motion(s.motion, t_imp), x, x + n);
      if (im.mode == ImpactMode::Pulse) dyn->start_pulse(res.impact.impulse_N_s / im.pulse_duration_s);
    }
    if (!ph.pulse) dyn->start_pulse(0.0);
    if (ph.b <= ph.a) continue;
    for (int i = 0; i < 2 * n; ++i) y[i] = x[i];
    set_tolerances(im.enabled && p == 0);
    w.start(sim.integrator, options.record, ph.a, sim.rtol, ph.b);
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
      for (int i = 0; i < 2 * n; ++i) {
        if (!std::isfinite(y[i])) {
          std::ostringstream os;
          os << "non-finite state at t = " << t << " s";
          res.failure = os.str();
          return res;
        }
      }
      if (const double tip = std::abs(dyn->tip(y)); !(tip <= runaway_m)) {
        std::ostringstream os;
        os << "the endpoint deflection reached " << tip << " m at t = " << t << " s, more than ten link lengths ("
           << runaway_m << " m): outside every model's range (a runaway)";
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
      for (int i = 0; i < 2 * n; ++i) x[i] = y[i];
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
