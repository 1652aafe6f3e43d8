#include "absorber/model/motion.hpp"

#include <cmath>
#include <numbers>

#include "core/fast_trig.hpp"

namespace absorber {

JointState joint_motion(MotionKind kind, double t) {
  JointState j;
  if (kind != MotionKind::Sec8) return j;  // held, or free (then the joints are states)
  constexpr double w1 = std::numbers::pi / 7.0, w2 = std::numbers::sqrt2 / 5.0, a = 0.1;
  double s1, c1, s2, c2;
  detail::sincos_fast(w1 * t, &s1, &c1);  // evaluated in every right-hand side
  detail::sincos_fast(w2 * t, &s2, &c2);
  j.q1 = a * s1;
  j.q1_rate = a * w1 * c1;
  j.q1_acc = -a * w1 * w1 * s1;
  j.q2 = a * c2;
  j.q2_rate = -a * w2 * s2;
  j.q2_acc = -a * w2 * w2 * c2;
  return j;
}

}  // namespace absorber
