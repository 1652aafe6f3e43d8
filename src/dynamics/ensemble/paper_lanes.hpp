#pragma once
// The paper model's right-hand side (eqs 25-26) over a register of lanes: each lane's numbers
// (PaperDynamics::paper_numbers) packed side by side, then the one templated source of
// paper_kernel.hpp instantiated for std::experimental::simd of width W (paper_lanes_simd.hpp)
// in a file compiled for that width (paper_lanes_w4.cpp: AVX2, paper_lanes_w8.cpp: AVX-512), as
// the exact model's lanes.
#include <algorithm>
#include <vector>

#include "dynamics/ensemble/pack_kind.hpp"
#include "dynamics/paper_kernel.hpp"

namespace absorber::detail::ensemble {

// The paper model's branches a pack runs: with the rod or without, the joints' motion.
struct PaperKind {
  bool absorber = false, sec8 = false;
  bool operator==(const PaperKind&) const = default;
};

class PaperLanePack {
 public:
  explicit PaperLanePack(int width) : W_(width), v_(static_cast<std::size_t>(paper::kFields * width), 0.0) {}
  int width() const { return W_; }
  bool absorber() const { return kind_.get().absorber; }
  bool sec8() const { return kind_.get().sec8; }
  const double* numbers() const { return v_.data(); }
  // Lane l takes a design's numbers. reset: no other lane uses the pack now, so its kind may
  // change (PackKind). false when the kind differs and another lane holds the pack: that lane's
  // slopes come one by one.
  bool pack(int l, const double* numbers, bool absorber, bool sec8, bool reset) {
    if (!kind_.admit({absorber, sec8}, reset)) return false;
    for (int f = 0; f < paper::kFields; ++f) v_[static_cast<std::size_t>(f * W_ + l)] = numbers[f];
    return true;
  }

 private:
  int W_;
  PackKind<PaperKind> kind_;
  std::vector<double> v_;
};

// F = (y_dot, (phi_ddot, beta_ddot)) of every lane for Y = (phi, beta, phi_dot, beta_dot) in the
// lane layout [i * W + l]; bad[l] = 1 where eqs (25)-(26)'s mass matrix is singular.
using PaperLanesFn = void (*)(const PaperLanePack& pack, const double* t, const double* Y, double* F, unsigned char* bad);
PaperLanesFn paper_lanes_w4();
PaperLanesFn paper_lanes_w8();

}  // namespace absorber::detail::ensemble
