#pragma once
// The prescribed joint motion of Sec 8 (perfect tracking).
#include "absorber/model/scenario.hpp"

namespace absorber {

struct JointState {
  double q1 = 0, q1_rate = 0, q1_acc = 0;
  double q2 = 0, q2_rate = 0, q2_acc = 0;
};

// Sec 8: q1 = 0.1 sin(pi t / 7), q2 = 0.1 cos(sqrt(2) t / 5); None: all zero.
JointState joint_motion(MotionKind kind, double t_s);

}  // namespace absorber
