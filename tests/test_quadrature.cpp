// Gauss-Legendre rule. References: an n-point rule is exact for polynomials of degree 2n-1
// (closed form of int x^k); int_0^2 cosh = sinh(2).
#include <gtest/gtest.h>

#include <cmath>

#include "absorber/model/quadrature.hpp"

using namespace absorber;

TEST(Quadrature, ExactForPolynomialsUpToDegree2nMinus1) {
  for (int n : {1, 2, 5, 48}) {
    const auto rule = gauss_legendre(n);
    for (int k = 0; k <= 2 * n - 1; ++k) {
      const double got = integrate(rule, 0.0, 1.0, [&](double x) { return std::pow(x, k); });
      EXPECT_NEAR(got, 1.0 / (k + 1), 1e-14) << "n = " << n << ", k = " << k;
    }
  }
}

TEST(Quadrature, WeightsSumToTwo) {
  const auto rule = gauss_legendre(48);
  double s = 0;
  for (double w : rule.weights) s += w;
  EXPECT_NEAR(s, 2.0, 1e-14);
}

TEST(Quadrature, SmoothTranscendental) {
  const auto rule = gauss_legendre(48);
  EXPECT_NEAR(integrate(rule, 0.0, 2.0, [](double x) { return std::cosh(x); }), std::sinh(2.0), 1e-14);
}
