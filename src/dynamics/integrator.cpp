#include "dynamics/integrator.hpp"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <sstream>
#include <vector>

#include "absorber/core/error.hpp"
#include "dynamics/butcher.hpp"
#include "dynamics/small_nvector.hpp"

namespace absorber::detail {

IntegratorMethod kernel_method(IntegratorKind kind, bool dense) {
  IntegratorMethod m;
  m.name = to_string(kind);
  if (kind == IntegratorKind::CvodeAdams) {
    m.stepper = IntegratorMethod::Stepper::CvodeAdams;
  } else if (kind == IntegratorKind::ErkStepFehlberg78) {
    m.stepper = IntegratorMethod::Stepper::ErkStep;
    m.erkstep_table = ARKODE_FEHLBERG_13_7_8;
  } else {
    m.stepper = IntegratorMethod::Stepper::ArkStepExplicit;
    // The ensemble integrator's pair, when SUNDIALS is asked for it (the tests' oracle).
    m.arkstep_table = kind == IntegratorKind::EnsembleVerner98 ? IntegratorKind::Verner98 : kind;
    m.end_slope_stage = dense;
  }
  return m;
}

IntegratorMethod dormand_prince_54(int interpolant_degree) {
  IntegratorMethod m;
  m.stepper = IntegratorMethod::Stepper::ErkStep;
  m.name = "dormand-prince-5-4";
  m.erkstep_table = ARKODE_DORMAND_PRINCE_7_4_5;
  m.interpolant_degree = interpolant_degree;
  m.max_num_steps = 1'000'000;
  m.time_unit = "";  // the slow flow integrates in scaled slow time
  return m;
}

struct Integrator::Impl {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, atol = nullptr, dense = nullptr;
  int n = 0;
  void* cvode = nullptr;
  SUNNonlinearSolver nls = nullptr;
  void* erkstep = nullptr;
  void* arkstep = nullptr;
  IntegratorMethod erkstep_method, arkstep_method;  // what each memory was set up with
  IntegratorMethod method;                          // of the current start
  Rhs f = nullptr;
  void* user = nullptr;
  std::string rhs_error, solver_error, failure;
  double t_stop = 0.0;
  long steps_since_start = 0;
  long nfe_done = 0, nst_done = 0;  // of earlier starts in this run (a ReInit resets SUNDIALS' own)
  bool started = false;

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
    n = 0;
    started = false;
  }

  static int rhs(double t, N_Vector yv, N_Vector ydot, void* self_ptr) {
    auto& self = *static_cast<Impl*>(self_ptr);
    return self.f(self.user, t, N_VGetArrayPointer(yv), N_VGetArrayPointer(ydot), &self.rhs_error) ? 0 : -1;
  }
  static void on_error(int, const char* module, const char* function, char* msg, void* self_ptr) {
    auto& self = *static_cast<Impl*>(self_ptr);  // reported through failure(), not stderr
    if (self.solver_error.empty()) self.solver_error = std::string(module) + "/" + function + ": " + msg;
  }

  void counters(long* nfe, long* nst) const {
    *nfe = *nst = 0;
    if (!started) return;
    switch (method.stepper) {
      case IntegratorMethod::Stepper::CvodeAdams:
        CVodeGetNumRhsEvals(cvode, nfe);
        CVodeGetNumSteps(cvode, nst);
        break;
      case IntegratorMethod::Stepper::ErkStep:
        ERKStepGetNumRhsEvals(erkstep, nfe);
        ERKStepGetNumSteps(erkstep, nst);
        break;
      case IntegratorMethod::Stepper::ArkStepExplicit: {
        long nfi = 0;
        ARKStepGetNumRhsEvals(arkstep, nfe, &nfi);
        ARKStepGetNumSteps(arkstep, nst);
        break;
      }
    }
  }

  void start_cvode(double t0, double rtol, double t_stop) {
    if (!cvode) {
      cvode = CVodeCreate(CV_ADAMS, ctx);
      if (!cvode || CVodeInit(cvode, rhs, t0, y) != CV_SUCCESS) throw SimulationError("CVodeInit failed");
      nls = SUNNonlinSol_FixedPoint(y, 0, ctx);
      if (!nls || CVodeSetNonlinearSolver(cvode, nls) != CV_SUCCESS) throw SimulationError("CVODE fixed-point setup failed");
      CVodeSetUserData(cvode, this);
      CVodeSetErrHandlerFn(cvode, on_error, this);
      CVodeSetMaxNumSteps(cvode, method.max_num_steps);
    } else if (CVodeReInit(cvode, t0, y) != CV_SUCCESS) {
      throw SimulationError("CVodeReInit failed");
    }
    CVodeSVtolerances(cvode, rtol, atol);
    CVodeSetStopTime(cvode, t_stop);
  }

  void start_erkstep(double t0, double rtol, double t_stop) {
    if (erkstep && !(erkstep_method == method)) ERKStepFree(&erkstep);
    if (!erkstep) {
      erkstep = ERKStepCreate(rhs, t0, y, ctx);
      if (!erkstep) throw SimulationError("ERKStepCreate failed");
      erkstep_method = method;
      ERKStepSetUserData(erkstep, this);
      ERKStepSetErrHandlerFn(erkstep, on_error, this);
      ERKStepSetMaxNumSteps(erkstep, method.max_num_steps);
      ERKStepSetTableNum(erkstep, static_cast<ARKODE_ERKTableID>(method.erkstep_table));
      if (method.interpolant_degree >= 0) ERKStepSetInterpolantDegree(erkstep, method.interpolant_degree);
    } else if (ERKStepReInit(erkstep, rhs, t0, y) != ARK_SUCCESS) {
      throw SimulationError("ERKStepReInit failed");
    }
    ERKStepSVtolerances(erkstep, rtol, atol);
    ERKStepSetStopTime(erkstep, t_stop);
  }

  // ARKStep with only an explicit table: every stage, the first included, is evaluated in each
  // step. (ERKStep 6.4.1 instead copies the last stage of a table with c_s = 1 into the next
  // step's first: right only for first-same-as-last tables; tests/test_integrator.cpp.)
  // ARKStep makes the same copy for the slope at the step's end that its Hermite dense output
  // uses, hence the end-slope stage of a recorded run.
  void start_arkstep(double t0, double rtol, double t_stop) {
    if (arkstep && !(arkstep_method == method)) ARKStepFree(&arkstep);
    if (arkstep) {
      if (ARKStepReInit(arkstep, rhs, nullptr, t0, y) != ARK_SUCCESS) throw SimulationError("ARKStepReInit failed");
    } else {
      arkstep = ARKStepCreate(rhs, nullptr, t0, y, ctx);
      if (!arkstep) throw SimulationError("ARKStepCreate failed");
      arkstep_method = method;
      ExplicitTable T = explicit_table(to_string(method.arkstep_table));
      if (method.end_slope_stage) T = with_end_slope_stage(T);
      const int st = T.stages;
      std::vector<double> A(static_cast<std::size_t>(st * st), 0.0);
      for (int i = 0; i < st; ++i)
        for (int j = 0; j < i; ++j) A[static_cast<std::size_t>(i * st + j)] = T.A[i][j];
      ARKodeButcherTable B = ARKodeButcherTable_Create(st, T.order, T.embedded_order, T.c.data(), A.data(), T.b.data(), T.d.data());
      if (!B) throw SimulationError("Butcher table set-up failed");
      const int flag = ARKStepSetTables(arkstep, B->q, B->p, nullptr, B);  // ARKODE keeps its own copy
      ARKodeButcherTable_Free(B);
      if (flag != ARK_SUCCESS) throw SimulationError("ARKStepSetTables failed");
      ARKStepSetUserData(arkstep, this);
      ARKStepSetErrHandlerFn(arkstep, on_error, this);
      ARKStepSetMaxNumSteps(arkstep, method.max_num_steps);
      ARKStepSetMaxErrTestFails(arkstep, kMaxErrorTestFailures);
    }
    ARKStepSVtolerances(arkstep, rtol, atol);
    ARKStepSetStopTime(arkstep, t_stop);
  }
};

Integrator::Integrator() : impl_(std::make_unique<Impl>()) {}
Integrator::~Integrator() = default;
Integrator::Integrator(Integrator&&) noexcept = default;
Integrator& Integrator::operator=(Integrator&&) noexcept = default;

void Integrator::resize(int n) {
  Impl& m = *impl_;
  if (n == m.n) return;
  if (n > kMaxSmallState) throw SimulationError("integrator: state too large for the small-state kernels");
  m.release();
  m.y = N_VNew_Serial(n, m.ctx);
  m.atol = N_VNew_Serial(n, m.ctx);
  m.dense = N_VNew_Serial(n, m.ctx);
  if (!m.y || !m.atol || !m.dense) throw SimulationError("N_VNew_Serial failed");
  // Fused vector kernels: fewer calls per step, which is what a small problem pays for.
  N_VEnableFusedOps_Serial(m.y, SUNTRUE);
  use_small_state_kernels(m.y);  // the integrators clone y, and with it these kernels
  m.n = n;
}

int Integrator::size() const { return impl_->n; }
double* Integrator::state() { return N_VGetArrayPointer(impl_->y); }
double* Integrator::abs_tolerances() { return N_VGetArrayPointer(impl_->atol); }

void Integrator::begin_run(Rhs f, void* user) {
  Impl& m = *impl_;
  m.f = f;
  m.user = user;
  m.rhs_error.clear();
  m.solver_error.clear();
  m.failure.clear();
  m.nfe_done = m.nst_done = 0;
  m.started = false;
}

void Integrator::start(const IntegratorMethod& method, double t0, double rtol, double t_stop) {
  Impl& m = *impl_;
  long nfe = 0, nst = 0;
  m.counters(&nfe, &nst);  // the previous start's work, before a ReInit resets it
  m.nfe_done += nfe;
  m.nst_done += nst;
  m.method = method;
  switch (method.stepper) {
    case IntegratorMethod::Stepper::CvodeAdams: m.start_cvode(t0, rtol, t_stop); break;
    case IntegratorMethod::Stepper::ErkStep: m.start_erkstep(t0, rtol, t_stop); break;
    case IntegratorMethod::Stepper::ArkStepExplicit: m.start_arkstep(t0, rtol, t_stop); break;
  }
  m.started = true;
  m.t_stop = t_stop;
  m.steps_since_start = 0;
}

bool Integrator::step(double* t) {
  Impl& m = *impl_;
  // MaxNumSteps does not bound one-step mode (each call is one step): the driver counts its own.
  if (++m.steps_since_start > kMaxStepsPerStart) {
    m.failure = "integration needed more than " + std::to_string(kMaxStepsPerStart) +
                " steps in one phase (a runaway or a stiff case)";
    return false;
  }
  int flag = 0;
  switch (m.method.stepper) {
    case IntegratorMethod::Stepper::CvodeAdams: flag = CVode(m.cvode, m.t_stop, m.y, t, CV_ONE_STEP); break;
    case IntegratorMethod::Stepper::ErkStep: flag = ERKStepEvolve(m.erkstep, m.t_stop, m.y, t, ARK_ONE_STEP); break;
    case IntegratorMethod::Stepper::ArkStepExplicit: flag = ARKStepEvolve(m.arkstep, m.t_stop, m.y, t, ARK_ONE_STEP); break;
  }
  if (flag >= 0) return true;
  std::ostringstream os;
  os << "integration failed near t = " << *t << m.method.time_unit << " (" << m.method.name << " flag " << flag << ")";
  if (!m.rhs_error.empty()) os << ": " << m.rhs_error;
  else if (!m.solver_error.empty()) os << ": " << m.solver_error;
  m.failure = os.str();
  return false;
}

bool Integrator::interpolate(double t, double* out) {
  Impl& m = *impl_;
  int flag = 0;
  switch (m.method.stepper) {
    case IntegratorMethod::Stepper::CvodeAdams: flag = CVodeGetDky(m.cvode, t, 0, m.dense); break;
    case IntegratorMethod::Stepper::ErkStep: flag = ERKStepGetDky(m.erkstep, t, 0, m.dense); break;
    case IntegratorMethod::Stepper::ArkStepExplicit: flag = ARKStepGetDky(m.arkstep, t, 0, m.dense); break;
  }
  if (flag < 0) return false;
  const double* d = N_VGetArrayPointer(m.dense);
  for (int i = 0; i < m.n; ++i) out[i] = d[i];
  return true;
}

const std::string& Integrator::failure() const { return impl_->failure; }

long Integrator::rhs_evaluations() const {
  long nfe = 0, nst = 0;
  impl_->counters(&nfe, &nst);
  return impl_->nfe_done + nfe;
}

long Integrator::steps() const {
  long nfe = 0, nst = 0;
  impl_->counters(&nfe, &nst);
  return impl_->nst_done + nst;
}

}  // namespace absorber::detail
