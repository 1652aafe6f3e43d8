#include "dynamics/erk.hpp"

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <sstream>

#include "absorber/core/error.hpp"
#include "dynamics/small_nvector.hpp"

namespace absorber::detail {

struct ErkDriver::Impl {
  int n = 0;
  Rhs f;
  std::string rhs_error, solver_error;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, atol = nullptr, dense = nullptr;
  void* mem = nullptr;
  int degree = 3;
  double t_stop = 0.0;
  long nfe_done = 0, nst_done = 0;  // counters of earlier starts (ReInit resets them)
  long steps_since_start = 0;

  static void on_error(int, const char* module, const char* function, char* msg, void* user) {
    auto& self = *static_cast<Impl*>(user);
    if (self.solver_error.empty()) self.solver_error = std::string(module) + "/" + function + ": " + msg;
  }
  static int rhs(sunrealtype t, N_Vector y, N_Vector dy, void* user) {
    auto& self = *static_cast<Impl*>(user);
    return self.f(t, NV_DATA_S(y), NV_DATA_S(dy), &self.rhs_error) ? 0 : -1;
  }
  ~Impl() {
    if (mem) ERKStepFree(&mem);
    if (y) N_VDestroy(y);
    if (atol) N_VDestroy(atol);
    if (dense) N_VDestroy(dense);
    if (ctx) SUNContext_Free(&ctx);
  }
  void counters(long* nfe, long* nst) const {
    *nfe = *nst = 0;
    if (!mem) return;
    ERKStepGetNumRhsEvals(mem, nfe);
    ERKStepGetNumSteps(mem, nst);
  }
};

ErkDriver::ErkDriver(int n, int interpolant_degree, Rhs f) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.degree = interpolant_degree;
  m.n = n;
  m.f = std::move(f);
  if (SUNContext_Create(nullptr, &m.ctx) != 0) throw SimulationError("SUNContext_Create failed");
  m.y = N_VNew_Serial(n, m.ctx);
  m.atol = N_VNew_Serial(n, m.ctx);
  m.dense = N_VNew_Serial(n, m.ctx);
  if (!m.y || !m.atol || !m.dense) throw SimulationError("N_VNew_Serial failed");
  if (n > kMaxSmallState) throw SimulationError("ErkDriver: state too large for the small-state kernels");
  N_VEnableFusedOps_Serial(m.y, SUNTRUE);
  use_small_state_kernels(m.y);
}

ErkDriver::~ErkDriver() = default;

void ErkDriver::start(double t0, const double* y0, double rtol, const std::vector<double>& atol, double t_stop) {
  Impl& m = *impl_;
  double* y = NV_DATA_S(m.y);
  double* a = NV_DATA_S(m.atol);
  for (int i = 0; i < m.n; ++i) {
    y[i] = y0[i];
    a[i] = atol[static_cast<std::size_t>(i)];
  }
  if (!m.mem) {
    m.mem = ERKStepCreate(Impl::rhs, t0, m.y, m.ctx);
    if (!m.mem) throw SimulationError("ERKStepCreate failed");
    ERKStepSetUserData(m.mem, &m);
    ERKStepSetErrHandlerFn(m.mem, Impl::on_error, &m);  // reported through failure(), not stderr
    // Dormand-Prince 5(4), not the kernel's Fehlberg 7(8): on a sweep of 2160 slow-flow runs
    // (designs x amplitudes x rtol x epsilon) Fehlberg failed its error test in 23, with error
    // estimates that fell only like h as the step shrank; Dormand-Prince failed none, in 30 % less time.
    ERKStepSetTableNum(m.mem, ARKODE_DORMAND_PRINCE_7_4_5);
    ERKStepSetMaxNumSteps(m.mem, 1'000'000);
    ERKStepSetInterpolantDegree(m.mem, m.degree);
  } else {
    long nfe = 0, nst = 0;
    m.counters(&nfe, &nst);
    m.nfe_done += nfe;
    m.nst_done += nst;
    if (ERKStepReInit(m.mem, Impl::rhs, t0, m.y) != ARK_SUCCESS) throw SimulationError("ERKStepReInit failed");
  }
  ERKStepSVtolerances(m.mem, rtol, m.atol);
  ERKStepSetStopTime(m.mem, t_stop);
  m.t_stop = t_stop;
  m.steps_since_start = 0;
}

bool ErkDriver::step(double* t) {
  Impl& m = *impl_;
  // MaxNumSteps does not bound one-step mode (each call is one step): the driver counts its own.
  if (++m.steps_since_start > kMaxStepsPerStart) {
    failure_ = "integration needed more than " + std::to_string(kMaxStepsPerStart) + " steps (a runaway or a stiff case)";
    return false;
  }
  const int flag = ERKStepEvolve(m.mem, m.t_stop, m.y, t, ARK_ONE_STEP);
  if (flag >= 0) return true;
  std::ostringstream os;
  os << "integration failed near t = " << *t << " (ARKODE flag " << flag << ")";
  if (!m.rhs_error.empty()) os << ": " << m.rhs_error;
  else if (!m.solver_error.empty()) os << ": " << m.solver_error;
  failure_ = os.str();
  return false;
}

const double* ErkDriver::state() const { return NV_DATA_S(impl_->y); }

bool ErkDriver::interpolate(double t, double* out) {
  Impl& m = *impl_;
  if (ERKStepGetDky(m.mem, t, 0, m.dense) < 0) return false;
  const double* d = NV_DATA_S(m.dense);
  for (int i = 0; i < m.n; ++i) out[i] = d[i];
  return true;
}

long ErkDriver::rhs_evaluations() const {
  long nfe = 0, nst = 0;
  impl_->counters(&nfe, &nst);
  return impl_->nfe_done + nfe;
}

long ErkDriver::steps() const {
  long nfe = 0, nst = 0;
  impl_->counters(&nfe, &nst);
  return impl_->nst_done + nst;
}

}  // namespace absorber::detail
