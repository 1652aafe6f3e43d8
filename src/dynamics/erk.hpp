#pragma once
// A small explicit Runge-Kutta driver (ARKODE ERKStep, Dormand-Prince 5(4)) for the analysis models of
// slow_flow.cpp, whose states are small and whose right-hand sides are closures. The simulation
// kernel keeps its own tuned driver (simulate.cpp); this one favours simplicity.
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace absorber::detail {

class ErkDriver {
 public:
  static constexpr long kMaxStepsPerStart = 10'000'000;  // ~100 times a 100 s slow flow's
  // f(t, y, dy): returns false (and sets *error) when the state is outside the model's domain.
  using Rhs = std::function<bool(double t, const double* y, double* dy, std::string* error)>;
  // interpolant_degree: of the dense output (3: cubic Hermite from the step's end values, free;
  // 5: ARKODE's default, ~4 extra right-hand sides per output point).
  ErkDriver(int n, int interpolant_degree, Rhs f);
  ~ErkDriver();
  ErkDriver(const ErkDriver&) = delete;
  ErkDriver& operator=(const ErkDriver&) = delete;

  // (Re)starts at (t0, y0) with rtol and per-component atol; never steps past t_stop.
  void start(double t0, const double* y0, double rtol, const std::vector<double>& atol, double t_stop);
  // One internal step; false with the reason in failure() if the integrator fails.
  bool step(double* t);
  const double* state() const;
  // The integrator's interpolant within the last step.
  bool interpolate(double t, double* out);
  const std::string& failure() const { return failure_; }
  long rhs_evaluations() const;
  long steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string failure_;
};

}  // namespace absorber::detail
