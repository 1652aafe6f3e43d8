#include "absorber/dynamics/simulate.hpp"
#include "absorber/model/absorber_family.hpp"

#include <cmath>
#include <memory>
#include <numbers>

#include "absorber/core/error.hpp"
#include "dynamics/dynamics.hpp"
#include "dynamics/ensemble/ensemble.hpp"
#include "dynamics/integrator.hpp"
#include "dynamics/kernel_run.hpp"

namespace absorber {

// Integrator choice, by measurement (bench/work_precision.py, 100 s, calibrated impact, both
// models, against Verner 9(8) at rtol 1e-12): ARKStep with Verner's 9(8) pair at rtol 1e-6 gives the
// peak to 3-4e-6 and t_a to 1-2e-5 s in ~410 k right-hand sides, the accuracy of the former
// kernel (ERKStep, Fehlberg 7(8), rtol 1e-7, ~790 k) at about half the work. CVODE's Adams is
// ~4 x slower per unit of accuracy (its global error is not monotone in rtol over 3600 periods);
// the problem is not stiff. Every table stays selectable ("integrator" in the scenario).
//
// A workspace is one integrator driver (dynamics/integrator.hpp: one SUNContext, its vectors and
// solver memories, kept across runs): a thread owns a workspace.
struct Workspace::Impl {
  detail::Integrator integrator;
};

Workspace::Workspace(const Model&) : impl_(std::make_unique<Impl>()) {}
Workspace::~Workspace() = default;
Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;

namespace detail {

std::unique_ptr<Dynamics> make_dynamics(const Model& model, const std::optional<AbsorberDesign>& design,
                                        const Coefficients& c, const std::optional<PointAbsorberConstants>& point) {
  const Scenario& s = model.scenario();
  if (point && s.model != "exact") return std::make_unique<PointAbsorberDynamics>(model, c, *point);
  if (s.model == "exact" && s.motion == MotionKind::Free) return std::make_unique<ExactFreeDynamics>(model, design);
  if (s.model == "exact") return std::make_unique<ExactDynamics>(model, design);
  return std::make_unique<PaperDynamics>(model, c);
}

}  // namespace detail

struct RightHandSide::Impl {
  Coefficients c;
  std::unique_ptr<detail::Dynamics> dyn;
};

RightHandSide::RightHandSide(const Model& model, const std::optional<AbsorberDesign>& design)
    : impl_(std::make_unique<Impl>()) {
  impl_->c = compute_coefficients(model, design);
  std::optional<PointAbsorberConstants> point;
  if (design) point = point_constants_of(model, *design);
  impl_->dyn = detail::make_dynamics(model, design, impl_->c, point);
}
RightHandSide::~RightHandSide() = default;
int RightHandSide::size() const { return 2 * impl_->dyn->dofs(); }
bool RightHandSide::operator()(double t, const double* y, double* dy, std::string* error) {
  return detail::rhs(impl_->dyn.get(), t, y, dy, error);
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


namespace {

// One run on the workspace's SUNDIALS driver: phase by phase from a restart, observed at every
// step point and, when recorded, on the uniform sample grid from the interpolant (so recording
// changes nothing the metrics see).
SimulationResult run_on_sundials(detail::KernelRun& k, detail::Integrator& integ) {
  const Scenario& s = k.scenario();
  integ.resize(k.state_size());
  integ.begin_run(k.tracks_energy() ? &detail::rhs_with_energy : &detail::rhs, &k.dynamics());
  k.begin();
  double v[detail::kMaxStateWithEnergy];
  while (k.next_phase()) {
    const detail::RunPhase& ph = k.phase();
    double* y = integ.state();
    for (int i = 0; i < k.state_size(); ++i) y[i] = k.state()[i];
    k.tolerances(integ.abs_tolerances());
    integ.start(detail::kernel_method(s.simulation.integrator, k.options().record), ph.begin_s, s.simulation.rtol, ph.end_s);
    double t = ph.begin_s;
    while (t < ph.end_s) {
      if (!integ.step(&t)) {
        k.fail(integ.failure());
        return k.finish();
      }
      if (!k.state_is_sane(y, t)) return k.finish();
      while (k.wants_grid(t)) {
        if (!integ.interpolate(k.next_grid_time(), v)) {
          k.fail("interpolation of the recorded response failed");
          return k.finish();
        }
        k.record_grid(v);
      }
      if (k.accept(t, y) == detail::KernelRun::Verdict::Stop) break;
    }
    k.end_phase(integ.rhs_evaluations(), integ.steps(), t);
  }
  return k.finish();
}

}  // namespace

SimulationResult simulate(const Model& model, Workspace& ws, const SimulateOptions& options) {
  return simulate(model, ws, model.default_design(), options);
}

SimulationResult simulate(const Model& model, Workspace& ws, const std::optional<AbsorberDesign>& design,
                          const SimulateOptions& options) {
  detail::KernelRun k(model, design, options);
  if (detail::is_ensemble(model.scenario().simulation.integrator)) return detail::simulate_one_lane(k);
  return run_on_sundials(k, ws.impl_->integrator);
}

}  // namespace absorber
