#include "absorber/model/model.hpp"

#include <cmath>
#include <sstream>

#include "absorber/core/error.hpp"
#include "absorber/dynamics/simulate.hpp"

namespace absorber {

namespace {
constexpr int kQuadratureOrder = 48;  // the integrands are cosh/cos of at most ~1.9 x / L: exact to round-off
}

Model::Model(const Scenario& s)
    : scenario_(s),
      mode_(s.mode_shape, s.arm.l2_m, s.arm.tip_mass_kg / (s.arm.mass_per_length_kg_m() * s.arm.l2_m)),
      rule_(gauss_legendre(kQuadratureOrder)) {
  const double L = s.arm.l2_m, rho2 = s.arm.mass_per_length_kg_m(), EI = s.arm.flexural_rigidity_N_m2();
  const ModeShape& u = mode_;
  integrals_.B2_kg = rho2 * integrate(rule_, 0.0, L, [&](double x) { return u.u(x) * u.u(x); });
  integrals_.B3_kg_m = rho2 * integrate(rule_, 0.0, L, [&](double x) { return u.u(x) * x; });
  integrals_.B4_kg = rho2 * integrate(rule_, 0.0, L, [&](double x) { return u.u(x); });
  integrals_.k11_N_per_m = EI * integrate(rule_, 0.0, L, [&](double x) { return u.d2u(x) * u.d2u(x); });
  // Both shapes are cosh/cos combinations, so u'''' = (lambda/L)^4 u exactly.
  const double k4 = std::pow(u.lambda() / L, 4);
  integrals_.k11_paper_form_N_per_m = EI * k4 * integrals_.B2_kg / rho2;
  integrals_.u1_tip = u.u(L);
  impact_speed_m_s_ = s.impact.speed_m_s;
}

double Model::B1(double x) const {
  return integrate(rule_, 0.0, x, [&](double z) { return mode_.du(z) * mode_.du(z); });
}

double Model::impact_position_m() const { return scenario_.impact.position_m.value_or(scenario_.arm.l2_m); }

double Model::threshold_m() const {
  if (scenario_.metrics.threshold_relative)
    return *scenario_.metrics.threshold_relative * uncontrolled_.peak_endpoint_deflection_m;
  return scenario_.metrics.threshold_m;
}

std::optional<AbsorberDesign> Model::default_design() const {
  if (!scenario_.absorber.enabled) return std::nullopt;
  return scenario_.absorber.design;
}

Model Model::build(const Scenario& scenario) {
  validate(scenario);
  Model m(scenario);
  Workspace ws(m);
  auto uncontrolled_peak = [&](SimulationResult* keep) {
    SimulateOptions o;
    // Reductions are relative to this run's own peak: none yet.
    o.reference_peak_m = 0.0;
    SimulationResult r = simulate(m, ws, std::nullopt, o);
    if (!r.ok) throw SimulationError("uncontrolled simulation failed: " + r.failure);
    const double peak = r.metrics.peak_endpoint_deflection_m;
    if (keep) *keep = std::move(r);
    return peak;
  };

  if (scenario.impact.target_peak_m) {
    // The uncontrolled arm (m3 = 0) is linear in phi1, so the peak is affine in the impact
    // speed (impact response plus a small forced response): a secant iteration converges in a
    // few steps. Start from the printed speed.
    const double target = *scenario.impact.target_peak_m;
    const double tolerance = std::min(1e-4, std::max(1e-6, 10.0 * scenario.simulation.rtol));
    double v0 = 0.3, p0 = 0.0;
    m.impact_speed_m_s_ = v0;
    p0 = uncontrolled_peak(nullptr);
    double v1 = v0 * target / p0;
    double best_v = v0, best_err = std::abs(p0 / target - 1.0);
    for (int it = 1; it <= 12; ++it) {
      m.impact_speed_m_s_ = v1;
      m.calibration_iterations_ = it;
      const double p1 = uncontrolled_peak(nullptr);
      const double err = std::abs(p1 / target - 1.0);
      if (err < best_err) {
        best_err = err;
        best_v = v1;
      }
      // Above the integration noise of the peak (~rtol), far inside the 0.1 % asked.
      if (err < tolerance) break;
      const double v2 = (p1 != p0) ? v1 + (target - p1) * (v1 - v0) / (p1 - p0) : v1 * target / p1;
      v0 = v1;
      p0 = p1;
      v1 = v2;
      if (!(v1 > 0.0) || !std::isfinite(v1)) throw SimulationError("impact calibration diverged");
    }
    // The peak estimate carries a little noise (more with several modes, whose sum is not one
    // sinusoid): the best iterate is kept if it is within the 0.1 % promised.
    if (best_err > 1e-3) throw SimulationError("impact calibration did not reach the target peak within 0.1 %");
    m.impact_speed_m_s_ = best_v;
  }

  // The uncontrolled reference at the resolved speed. A relative threshold is a fraction of this
  // very peak, so its t_a needs a second run once the peak is known.
  SimulationResult unc;
  m.uncontrolled_.peak_endpoint_deflection_m = uncontrolled_peak(&unc);
  if (scenario.metrics.threshold_relative) uncontrolled_peak(&unc);
  m.uncontrolled_.attenuation_time_s = unc.metrics.attenuation.time_s;
  m.uncontrolled_.censored = unc.metrics.attenuation.censored;
  return m;
}

}  // namespace absorber
