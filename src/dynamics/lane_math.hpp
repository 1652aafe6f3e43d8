#pragma once
// The few operations the right-hand sides need, for a plain double (the scalar path) and for a
// SIMD register of doubles (std::experimental::simd, the ensemble's lanes): one templated source
// for both. Every operation is the same IEEE operation per lane in the same order (no FMA: the
// files are compiled with -ffp-contract=off), so a lane's value is the scalar path's, bit for bit.
#include <cmath>
#include <experimental/simd>

#include "core/fast_trig.hpp"

namespace absorber::detail::lanes {

namespace stdx = std::experimental;

template <class T>
struct Traits;

template <>
struct Traits<double> {
  using Mask = bool;
  static constexpr int width = 1;
  static double load(const double* p) { return *p; }
  static void store(double v, double* p) { *p = v; }
  static double sqrt(double x) { return std::sqrt(x); }
  static double abs(double x) { return std::abs(x); }
  static double floor(double x) { return std::floor(x); }
  static double select(bool m, double a, double b) { return m ? a : b; }
  static bool any(bool m) { return m; }
  static double lane(double v, int) { return v; }
  static void set_lane(double& v, int, double x) { v = x; }
};

// Any std::simd of doubles. The ensemble uses the ABI the compiler deduces for W doubles (one
// native register), not fixed_size: measured (bench_simd_types), GCC 12's fixed_size ABI made the
// right-hand side 1.3-1.6 times slower for the same numbers, bit for bit.
template <class Abi>
struct Traits<stdx::simd<double, Abi>> {
  using T = stdx::simd<double, Abi>;
  using Mask = typename T::mask_type;
  static constexpr int width = static_cast<int>(T::size());
  static T load(const double* p) { return T(p, stdx::element_aligned); }
  static void store(const T& v, double* p) { v.copy_to(p, stdx::element_aligned); }
  static T sqrt(const T& x) { return stdx::sqrt(x); }
  static T abs(const T& x) { return stdx::abs(x); }
  static T floor(const T& x) { return stdx::floor(x); }
  static T select(const Mask& m, const T& a, const T& b) {
    T r = b;
    stdx::where(m, r) = a;
    return r;
  }
  static bool any(const Mask& m) { return stdx::any_of(m); }
  static double lane(const T& v, int l) { return v[l]; }
  static void set_lane(T& v, int l, double x) { v[l] = x; }
};

// sin and cos together: core/fast_trig.hpp's reduction and kernels, operation for operation,
// with the quadrant chosen by selects; lanes outside its range (|x| >= 2^19) go to the library.
// A plain double takes sincos_fast itself (the overload below): the same values, its quadrant by
// a switch on k mod 4 instead of the selects, which in scalar code evaluated all four cases.
inline void sincos(double x, double* s, double* c) { sincos_fast(x, s, c); }
template <class T>
inline void sincos(const T& x, T* s, T* c) {
  using L = Traits<T>;
  constexpr double two_over_pi = 6.36619772367581382433e-01;
  constexpr double pio2_1 = 1.57079632673412561417e+00;
  constexpr double pio2_2 = 6.07710050630396597660e-11;
  constexpr double pio2_2t = 2.02226624879595063154e-21;
  constexpr double shift = 6755399441055744.0;
  const T k = (x * two_over_pi + shift) - shift;
  const T r = ((x - k * pio2_1) - k * pio2_2) - k * pio2_2t;
  const T z = r * r;
  const T sr =
      r + r * z *
              (-1.66666666666666324348e-01 +
               z * (8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 +
                         z * (2.75573137070700676789e-06 + z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
  const T hz = 0.5 * z, w = 1.0 - hz;
  const T cr =
      w + (((1.0 - w) - hz) +
           z * z *
               (4.16666666666666019037e-02 +
                z * (-1.38888888888741095749e-03 +
                     z * (2.48015872894767294178e-05 +
                          z * (-2.75573143513906633035e-07 + z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11))))));
  // k mod 4 in {0, 1, 2, 3}, exactly (k is an integer below 2^19 in magnitude).
  const T q = k - 4.0 * L::floor(k * 0.25);
  const auto q1 = q == 1.0, q2 = q == 2.0, q3 = q == 3.0;
  *s = L::select(q1, cr, L::select(q2, -sr, L::select(q3, -cr, sr)));
  *c = L::select(q1, -sr, L::select(q2, -cr, L::select(q3, sr, cr)));
  const auto far = !(L::abs(x) < 524288.0);
  if (L::any(far)) {
    for (int l = 0; l < L::width; ++l) {
      const double xl = L::lane(x, l);
      if (std::abs(xl) < 524288.0) continue;
      L::set_lane(*s, l, std::sin(xl));
      L::set_lane(*c, l, std::cos(xl));
    }
  }
}

}  // namespace absorber::detail::lanes
