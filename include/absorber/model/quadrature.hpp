#pragma once
// Gauss-Legendre quadrature: the mode-shape integrals B1..B4 and k11 are smooth, so a
// fixed rule of moderate order integrates them to round-off.
#include <vector>

namespace absorber {

struct GaussLegendreRule {
  std::vector<double> nodes;    // on [-1, 1]
  std::vector<double> weights;
};

// n-point rule, nodes by Newton iteration on P_n (accurate to ~1e-15 for n <= 200).
GaussLegendreRule gauss_legendre(int n);

// Integral of f over [a, b] with the given rule.
template <class F>
double integrate(const GaussLegendreRule& rule, double a, double b, F&& f) {
  const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
  double sum = 0.0;
  for (std::size_t i = 0; i < rule.nodes.size(); ++i) sum += rule.weights[i] * f(mid + half * rule.nodes[i]);
  return sum * half;
}

}  // namespace absorber
