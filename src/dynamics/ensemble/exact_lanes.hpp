#pragma once
// The exact model's right-hand side (prescribed joints) over a register of lanes: each lane's
// arm numbers packed side by side (ExactLanePack), then the one templated source of
// floating_frame_kernel.hpp instantiated for std::experimental::simd of width W
// (exact_lanes_simd.hpp) in a file compiled for that width (exact_lanes_w4.cpp: AVX2,
// exact_lanes_w8.cpp: AVX-512).
#include <vector>

#include "dynamics/ensemble/pack_kind.hpp"
#include "dynamics/floating_frame_kernel.hpp"

namespace absorber::detail::ensemble {

// The exact model's branches a pack runs: with the rod or without, a point absorber, the joints'
// motion. (The mode count is the pack's size: one per batch, since its runs have one state size.)
struct ExactKind {
  bool absorber = false, point = false, sec8 = false;
  bool operator==(const ExactKind&) const = default;
};

class ExactLanePack {
 public:
  ExactLanePack(int width, int modes);
  int width() const { return W_; }
  int modes() const { return N_; }
  bool sec8() const { return kind_.get().sec8; }
  // Lane l takes an arm's numbers (FloatingFrameArm::data()), its joints' motion and its pulse
  // force. reset: no other lane uses the pack now, so its kind may change (PackKind). false when
  // the kind differs and another lane holds the pack: that lane's slopes come one by one.
  bool pack(int l, const ff::FFData& arm, bool sec8, double pulse_force_N, bool reset);
  const ff::FFData& data() const { return d_; }
  const double* pulse() const { return pulse_.data(); }

 private:
  int W_, N_;
  PackKind<ExactKind> kind_;
  std::vector<double> mu_, mxu_, Muu_, Mc_, Mxc_, P_, Q_, imp_u_, imp_C_, r_u_, r_du_, r_C_, K_, D_;
  std::vector<double> l1_, r_, rod_m_, rod_h_, rod_I2_, k3_, dir_x_, dir_y_, pulse_, stop_gap_, stop_k_, stop_c_, stop_w_;
  ff::FFData d_;
};

// F = (y_dot, eta_ddot) of every lane for Y in the lane layout [i * W + l] (state (eta, eta_dot),
// 2 (modes + 1) components); bad[l] = 1 where the mass matrix is not positive definite.
using ExactLanesFn = void (*)(const ExactLanePack& pack, bool sec8, const double* t, const double* Y, double* F,
                              unsigned char* bad);
ExactLanesFn exact_lanes_w4();
ExactLanesFn exact_lanes_w8();

// One lane without a register (W = 1, every single run): f = (y_dot, eta_ddot) for y = (eta,
// eta_dot) from the arm's numbers, straight into the scalar instance of the same templated source
// that FloatingFrameArm::accelerations runs (the same operations in the same order, so the same
// bits), without the virtual Dynamics call, the joint state's copy and the arm's FFData rebuilt
// at every call; false where the mass matrix is not positive definite. nullptr beyond the modes
// the kernel instantiates.
using ExactOneLaneFn = bool (*)(const ff::FFData& arm, bool sec8, double pulse_force_N, double t, const double* y, double* f);
ExactOneLaneFn exact_one_lane(int modes);

}  // namespace absorber::detail::ensemble
