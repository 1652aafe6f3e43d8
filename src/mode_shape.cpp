#include "absorber/mode_shape.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace absorber {

std::string to_string(ModeShapeKind kind) {
  return kind == ModeShapeKind::TipMass ? "tip-mass" : "cantilever";
}

double tip_mass_frequency_equation(double l, double mu) {
  return 1.0 + std::cos(l) * std::cosh(l) + mu * l * (std::cos(l) * std::sinh(l) - std::sin(l) * std::cosh(l));
}

double first_tip_mass_eigenvalue(double mu) {
  if (!(mu >= 0.0) || !std::isfinite(mu)) throw std::invalid_argument("tip-mass ratio must be finite and >= 0");
  // f(0+) = 2 > 0 and f < 0 just past the first root; the root is below pi for every mu >= 0.
  // Scan for the first sign change (the root tends to 0 like (3/mu)^(1/4) for large mu), then bisect.
  double lo = 1e-6, hi = lo;
  const double step = 1e-3;
  while (tip_mass_frequency_equation(hi, mu) > 0.0) {
    lo = hi;
    hi += step;
    if (hi > std::numbers::pi) throw std::runtime_error("first_tip_mass_eigenvalue: no root below pi");
  }
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    (tip_mass_frequency_equation(mid, mu) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

ModeShape::ModeShape(ModeShapeKind kind, double length_m, double mu)
    : kind_(kind), length_(length_m), mu_(kind == ModeShapeKind::Cantilever ? 0.0 : mu) {
  lambda_ = first_tip_mass_eigenvalue(mu_);
  k_ = lambda_ / length_;
  // u = cosh - cos - s (sinh - sin); u''(L) = 0 (no rotary inertia at the tip) fixes s.
  // The shear condition EI u'''(L) = -m_B w^2 u(L) holds because lambda solves the frequency equation.
  const double l = lambda_;
  s_ = (std::cosh(l) + std::cos(l)) / (std::sinh(l) + std::sin(l));
  scale_ = 1.0;
  scale_ = 1.0 / u(length_);
}

double ModeShape::u(double x) const {
  const double z = k_ * x;
  return scale_ * (std::cosh(z) - std::cos(z) - s_ * (std::sinh(z) - std::sin(z)));
}
double ModeShape::du(double x) const {
  const double z = k_ * x;
  return scale_ * k_ * (std::sinh(z) + std::sin(z) - s_ * (std::cosh(z) - std::cos(z)));
}
double ModeShape::d2u(double x) const {
  const double z = k_ * x;
  return scale_ * k_ * k_ * (std::cosh(z) + std::cos(z) - s_ * (std::sinh(z) + std::sin(z)));
}
double ModeShape::d3u(double x) const {
  const double z = k_ * x;
  return scale_ * k_ * k_ * k_ * (std::sinh(z) - std::sin(z) - s_ * (std::cosh(z) + std::cos(z)));
}

}  // namespace absorber
