#pragma once
// End stops on a point absorber's stroke z (PointAbsorberConstants::stop_gap_m): past the gap the
// mass meets a spring on the penetration delta = |z| - gap and a dashpot on its rate, the rate
// limited to +-w delta: the force is continuous (0 at contact and at separation), which the
// adaptive integrators need (a plain dashpot's jump c v at contact stalls them: measured), and the
// law is homogeneous in (delta, delta'), so its restitution does not depend on the impact speed.
// Why a compliant law and not an event with a restitution: both drivers (SUNDIALS and the
// ensemble's own controller) would have to stop and restart at every contact (docs/architecture.md,
// "End stops").
//
// One source for every caller: the modal model and the exact model's energy and power
// (dynamics.hpp, floating_frame.cpp) with T = double, the exact model's right-hand side with T =
// double or a SIMD register of lanes (floating_frame_kernel.hpp). Each function tests the contact
// itself, delta > 0 (the same test as |z| > gap: in IEEE arithmetic with gradual underflow a - b > 0
// exactly when a > b, infinities and NaN included), and out of contact leaves its sum as it was,
// not even + 0.0, which would turn a -0 into +0: a design without stops (an infinite gap) runs the
// operations it ran before.
#include <cmath>

#include "dynamics/lane_math.hpp"

namespace absorber::detail {

// The stops' numbers (none: an infinite gap), per lane for T a register.
template <class T>
struct EndStops {
  T gap_m, stiffness_N_per_m, damping_N_s_per_m, rate_limit_1_per_s;
};

// The rate the dashpot sees: z' limited to +-w delta.
template <class T>
inline T end_stop_damper_rate(const EndStops<T>& s, const T& delta, const T& zd) {
  using L = lanes::Traits<T>;
  const T limit = s.rate_limit_1_per_s * delta;
  return L::select(zd > limit, limit, L::select(zd < -limit, -limit, zd));
}

// *f += the stops' force on z where a lane is past its gap; the other lanes keep *f.
template <class T>
inline void add_end_stop_force(const EndStops<T>& s, const T& z, const T& zd, T* f) {
  using L = lanes::Traits<T>;
  const T delta = L::abs(z) - s.gap_m;
  const auto in = delta > 0.0;
  if (!L::any(in)) return;
  const T spring = s.stiffness_N_per_m * delta;
  *f = L::select(in, *f - (L::select(z < 0.0, -spring, spring) + s.damping_N_s_per_m * end_stop_damper_rate(s, delta, zd)), *f);
}

// *p += the power the stops' dashpot dissipates, past the gap (scalar: the energy balance).
inline void add_end_stop_power(const EndStops<double>& s, double z, double zd, double* p) {
  const double delta = std::abs(z) - s.gap_m;
  if (!(delta > 0.0)) return;
  *p += s.damping_N_s_per_m * end_stop_damper_rate(s, delta, zd) * zd;
}

// *e += the stops' spring energy k delta^2 / 2, past the gap.
inline void add_end_stop_energy(const EndStops<double>& s, double z, double* e) {
  const double delta = std::abs(z) - s.gap_m;
  if (!(delta > 0.0)) return;
  *e += 0.5 * s.stiffness_N_per_m * delta * delta;
}

}  // namespace absorber::detail
