#pragma once
// sin and cos together for the right-hand sides, which need four such pairs per call (the joint
// motion's two phases, q2, the rod angle beta): glibc's sincos is ~20 % of a simulation. Argument
// reduction by pi/2 in three parts (Cody and Waite; exact for |x| < 2^19 with fdlibm's split of
// pi/2), then fdlibm's minimax kernels on [-pi/4, pi/4]. Within 2 ulp of std::sin and std::cos
// (tests/test_fast_trig.cpp); other arguments go to the library.
#include <cmath>

namespace absorber::detail {

inline void sincos_fast(double x, double* s, double* c) {
  if (!(std::abs(x) < 524288.0)) {
    *s = std::sin(x);
    *c = std::cos(x);
    return;
  }
  constexpr double two_over_pi = 6.36619772367581382433e-01;
  constexpr double pio2_1 = 1.57079632673412561417e+00;   // first 33 bits of pi/2
  constexpr double pio2_2 = 6.07710050630396597660e-11;   // next 33 bits
  constexpr double pio2_2t = 2.02226624879595063154e-21;  // pi/2 - (pio2_1 + pio2_2)
  // Round to nearest by the 1.5 * 2^52 shift (std::nearbyint is a library call without SSE4.1).
  constexpr double shift = 6755399441055744.0;
  const double k = (x * two_over_pi + shift) - shift;
  const double r = ((x - k * pio2_1) - k * pio2_2) - k * pio2_2t;
  const double z = r * r;
  const double sr =
      r + r * z *
              (-1.66666666666666324348e-01 +
               z * (8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 +
                         z * (2.75573137070700676789e-06 + z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  const double cr =
      w + (((1.0 - w) - hz) +
           z * z *
               (4.16666666666666019037e-02 +
                z * (-1.38888888888741095749e-03 +
                     z * (2.48015872894767294178e-05 +
                          z * (-2.75573143513906633035e-07 + z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11))))));
  switch (static_cast<long>(k) & 3) {
    case 0: *s = sr; *c = cr; break;
    case 1: *s = cr; *c = -sr; break;
    case 2: *s = -sr; *c = -cr; break;
    default: *s = -cr; *c = sr; break;
  }
}

}  // namespace absorber::detail
