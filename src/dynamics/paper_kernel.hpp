#pragma once
// The paper model's right-hand side, eqs (25)-(26) (dynamics.hpp's PaperDynamics), templated over
// the number type as the exact model's is (floating_frame_kernel.hpp): T = double for the scalar
// path (every SUNDIALS run and one lane), T = a SIMD register for the ensemble's lanes
// (ensemble/paper_lanes_simd.hpp). One source, the same operations in the same order for both
// (the files are compiled with -ffp-contract=off), so a lane's slopes are the scalar path's bit
// for bit. The design's numbers come as one array laid out [field * W + lane], W the lane count
// (1 for the scalar path), so a design's own array and a lane pack share the code.
#include "dynamics/floating_frame_kernel.hpp"
#include "dynamics/lane_math.hpp"

namespace absorber::detail::paper {

// The fields of the array: Coefficients' numbers (a TrigCoefficient b takes three: c0, ccos,
// csin), then the pulse's force and what it acts through (ModalLinkDynamics::start_pulse).
enum Field : int {
  kC11, kK11, kB1, kB1Cos, kB1Sin, kB2, kB3, kB5, kB6, kB6Cos, kB6Sin, kB7, kB8, kB9, kB9Cos, kB9Sin,
  kM11, kC22, kK22, kB10, kB10Cos, kB10Sin, kB11, kB4, kM22,
  kPulseForce, kPulseU, kPulseB1, kDirX, kDirY,
  kFields
};

template <class T>
inline T ld(const double* v, int field) {
  return lanes::Traits<T>::load(v + field * lanes::Traits<T>::width);
}

// TrigCoefficient::at(cos q2, sin q2): c0 + ccos cos + csin sin, in that order.
template <class T>
inline T trig(const double* v, int field, const T& cq, const T& sq) {
  return ld<T>(v, field) + ld<T>(v, field + 1) * cq + ld<T>(v, field + 2) * sq;
}

// (phi_ddot, beta_ddot) = a[0], a[1] from eqs (25)-(26), f1 = f2 = 0, through the 2x2 mass matrix
// of the printed equations (the phi phi_ddot and beta beta_ddot terms are inertia, not forcing).
// absorber: the design has the rod (else beta is a dummy coordinate, a[1] = 0). The mask is false
// where that matrix is singular (det <= 1e-12 |m11 m22|, or not a number); its a are then unused.
template <class T>
typename lanes::Traits<T>::Mask accelerations(bool absorber, const double* v, const ff::JointsT<T>& j, const T* eta,
                                              const T* eta_dot, T* a) {
  using L = lanes::Traits<T>;
  using Mask = typename L::Mask;
  const T phi = eta[0], beta = eta[1], phid = eta_dot[0], betad = eta_dot[1];
  T sq, cq;
  lanes::sincos(j.q2, &sq, &cq);
  const T qsum = j.q1_rate + j.q2_rate;
  T f1 = -ld<T>(v, kC11) * phid - (ld<T>(v, kK11) - trig<T>(v, kB1, cq, sq) * j.q1_acc - ld<T>(v, kB2) * j.q2_acc) * phi +
         ld<T>(v, kB3) * phid * phid + ld<T>(v, kB5) * betad * betad - trig<T>(v, kB6, cq, sq) * j.q1_acc -
         ld<T>(v, kB7) * j.q2_acc + ld<T>(v, kB8) * qsum * qsum - trig<T>(v, kB9, cq, sq) * j.q1_rate * j.q1_rate;
  // The pulse's work on phi (y2 through u1(xp), x2 through the foreshortening B1(xp) phi), only on
  // the lanes with a pulse: the others keep their operations.
  const T force = ld<T>(v, kPulseForce);
  const auto pulsed = force != 0.0;
  if (L::any(pulsed)) {
    const T dir_y = ld<T>(v, kDirY), u = ld<T>(v, kPulseU), dir_x = ld<T>(v, kDirX), B1 = ld<T>(v, kPulseB1);
    f1 = L::select(pulsed, f1 + force * (dir_y * u - dir_x * B1 * phi), f1);
  }
  if (!absorber) {
    a[0] = f1 / ld<T>(v, kM11);
    a[1] = T(0.0);
    return Mask(true);
  }
  const T f2 = -ld<T>(v, kC22) * betad -
               (ld<T>(v, kK22) - trig<T>(v, kB10, cq, sq) * j.q1_acc - ld<T>(v, kB11) * j.q2_acc) * beta;
  const T m11 = ld<T>(v, kM11) - ld<T>(v, kB4) * phi, m12 = -ld<T>(v, kB5) * beta, m22 = ld<T>(v, kM22);
  const T det = m11 * m22 - m12 * m12;
  const Mask ok = det > 1e-12 * L::abs(m11 * m22);
  a[0] = (m22 * f1 - m12 * f2) / det;
  a[1] = (m11 * f2 - m12 * f1) / det;
  return ok;
}

}  // namespace absorber::detail::paper
