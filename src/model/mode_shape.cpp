#include "absorber/model/mode_shape.hpp"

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

double tip_mass_eigenvalue(double mu, int n) {
  if (!(mu >= 0.0) || !std::isfinite(mu)) throw std::invalid_argument("tip-mass ratio must be finite and >= 0");
  if (n < 1) throw std::invalid_argument("mode index must be >= 1");
  // Roots are simple and separated by about pi (the n-th lies below n pi); scan for the n-th sign
  // change in steps of 1e-3, then bisect. The first tends to 0 like (3/mu)^(1/4) for large mu.
  // f grows like cosh: scale it by 1/cosh to keep the scan well conditioned.
  auto f = [&](double l) { return tip_mass_frequency_equation(l, mu) / std::cosh(l); };
  double lo = 1e-6, hi = lo;
  const double step = 1e-3;
  int found = 0;
  double prev = f(lo);
  while (found < n) {
    lo = hi;
    hi += step;
    if (hi > (n + 1) * std::numbers::pi) throw std::runtime_error("tip_mass_eigenvalue: root not found");
    const double cur = f(hi);
    if ((prev > 0.0) != (cur > 0.0)) ++found;
    prev = cur;
  }
  const bool lo_positive = f(lo) > 0.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    ((f(mid) > 0.0) == lo_positive ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double first_tip_mass_eigenvalue(double mu) { return tip_mass_eigenvalue(mu, 1); }

ModeShape::ModeShape(ModeShapeKind kind, double length_m, double mu, int index)
    : kind_(kind), length_(length_m), mu_(kind == ModeShapeKind::Cantilever ? 0.0 : mu) {
  lambda_ = tip_mass_eigenvalue(mu_, index);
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
