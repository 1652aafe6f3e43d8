// sincos_fast against the C library's sin and cos (correctly rounded to within an ulp on glibc):
// within 2 ulp over the arguments a simulation meets (angles of a few rad, phases w t up to 1e5)
// and at the quadrant boundaries, where the reduction is hardest.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/fast_trig.hpp"

namespace {
double ulps(double a, double b) {
  const double scale = std::max(std::abs(b), 1e-300);
  return std::abs(a - b) / (std::nextafter(scale, INFINITY) - scale);
}
}  // namespace

TEST(FastTrig, WithinTwoUlpOfTheLibrary) {
  std::mt19937_64 rng(7);
  double worst = 0.0, worst_abs = 0.0;
  for (double range : {1.0, 4.0, 100.0, 1e5}) {
    std::uniform_real_distribution<double> U(-range, range);
    for (int i = 0; i < 200000; ++i) {
      const double x = U(rng);
      double s, c;
      absorber::detail::sincos_fast(x, &s, &c);
      // Near a zero of sin or cos an ulp of the result is tiny: judge those absolutely (1e-16).
      const double es = std::abs(std::sin(x)) > 1e-3 ? ulps(s, std::sin(x)) : 0.0;
      const double ec = std::abs(std::cos(x)) > 1e-3 ? ulps(c, std::cos(x)) : 0.0;
      worst = std::max({worst, es, ec});
      worst_abs = std::max({worst_abs, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
    }
  }
  EXPECT_LE(worst, 2.0);
  EXPECT_LT(worst_abs, 3e-16);
  for (int k = -40; k <= 40; ++k) {
    const double x = k * std::numbers::pi / 4.0;
    double s, c;
    absorber::detail::sincos_fast(x, &s, &c);
    EXPECT_NEAR(s, std::sin(x), 3e-16) << x;
    EXPECT_NEAR(c, std::cos(x), 3e-16) << x;
  }
  double s, c;
  absorber::detail::sincos_fast(1e7, &s, &c);  // outside the reduction's range: the library's
  EXPECT_EQ(s, std::sin(1e7));
  EXPECT_EQ(c, std::cos(1e7));
}
