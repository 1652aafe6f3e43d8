#include "absorber/model/model.hpp"

#include <cmath>

#include "absorber/core/error.hpp"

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

Model Model::uncalibrated(const Scenario& scenario) {
  validate(scenario);
  return Model(scenario);
}

Model Model::with_calibration(double impact_speed_m_s, int calibration_iterations,
                              const UncontrolledReference& uncontrolled) const {
  Model m = *this;
  m.impact_speed_m_s_ = impact_speed_m_s;
  m.calibration_iterations_ = calibration_iterations;
  m.uncontrolled_ = uncontrolled;
  return m;
}

}  // namespace absorber
