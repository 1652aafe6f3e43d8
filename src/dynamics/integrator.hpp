#pragma once
// The one integrator driver (SUNDIALS) for every model here: the full simulation (simulate.cpp)
// and the slow flow's analysis models (analysis/slow_flow.cpp). It owns one SUNContext, the state,
// tolerance and interpolation vectors, and one solver memory per stepper kind, kept across runs
// (ReInit) while the method and the state size stay; SUNDIALS allows one live integration per
// context, so a thread owns an Integrator. One internal step at a time: the callers read the
// step points (metrics, invariants) and the dense output (recorded grids).
#include <memory>
#include <string>

#include "absorber/model/scenario.hpp"

namespace absorber::detail {

// Error-test failures in a row before a run fails (ARKODE's default is 7): the end stops' contact
// force has kinks (dynamics.hpp) that tight tolerances pass only after more cuts of the step.
// Both drivers use it; a run that passed with 7 takes the same steps.
inline constexpr int kMaxErrorTestFailures = 30;

struct IntegratorMethod {
  enum class Stepper { CvodeAdams, ErkStep, ArkStepExplicit };
  Stepper stepper = Stepper::ArkStepExplicit;
  std::string name;             // in failure messages ("verner-9-8 flag -8")
  int erkstep_table = -1;       // ERKStep: SUNDIALS' ARKODE_ERKTableID
  IntegratorKind arkstep_table = IntegratorKind::Verner98;  // ArkStepExplicit: our tables (butcher.hpp)
  // ArkStepExplicit: one more stage, c = 1 with the row b (f(y_n+1), weight 0), for the Hermite
  // dense output's end slope; steps and step points bit for bit those without it.
  bool end_slope_stage = false;
  int interpolant_degree = -1;  // ERKStep's dense output degree (-1: SUNDIALS' default)
  long max_num_steps = 200000;  // SUNDIALS' limit per Evolve call (its own; one-step mode ignores it)
  const char* time_unit = " s";  // of the independent variable, in messages ("" for scaled times)
  bool operator==(const IntegratorMethod&) const = default;
};

// The simulation kernel's method for a scenario's integrator (dense: a recorded run).
IntegratorMethod kernel_method(IntegratorKind kind, bool dense);
// Dormand-Prince 5(4) on ERKStep, for the slow flow (its choice: analysis/slow_flow.cpp).
IntegratorMethod dormand_prince_54(int interpolant_degree);

class Integrator {
 public:
  // A run past this many steps between two starts is a runaway or a stiff case, not work
  // (~100 times what a 100 s run needs).
  static constexpr long kMaxStepsPerStart = 10'000'000;
  // f(user, t, y, dy, error): false (with *error set) where the state is outside the model's domain.
  using Rhs = bool (*)(void* user, double t, const double* y, double* dy, std::string* error);

  Integrator();
  ~Integrator();
  Integrator(Integrator&&) noexcept;
  Integrator& operator=(Integrator&&) noexcept;
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  // Vectors for n states (kept while n is unchanged; the solver memories go when it changes).
  void resize(int n);
  int size() const;
  double* state();           // set before start(); the solution after each step()
  double* abs_tolerances();  // per component, set before start()

  // A new run: the right-hand side, counters from zero, no error.
  void begin_run(Rhs f, void* user);
  // The same for a callable f(t, y, dy, error), which must outlive the run.
  template <class F>
  void begin_run(F& f) {
    begin_run([](void* u, double t, const double* y, double* dy, std::string* e) { return (*static_cast<F*>(u))(t, y, dy, e); }, &f);
  }
  // (Re)starts at (t0, state()) after a discontinuity; never steps past t_stop.
  void start(const IntegratorMethod& method, double t0, double rtol, double t_stop);
  // One internal step toward t_stop; false with the reason in failure().
  bool step(double* t);
  // The integrator's interpolant within the last step, into out[0..n).
  bool interpolate(double t, double* out);
  const std::string& failure() const;
  long rhs_evaluations() const;  // since begin_run()
  long steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace absorber::detail
