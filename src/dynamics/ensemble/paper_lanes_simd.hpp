#pragma once
// The paper model's lanes of width W (PaperLanesFn), once for every width: paper_lanes_w4.cpp and
// paper_lanes_w8.cpp each instantiate their own width in a file compiled for its instruction set
// (CMakeLists.txt). No other file may instantiate these templates: the linker keeps one copy of
// each, and one compiled for another instruction set would run there.
#include "dynamics/ensemble/paper_lanes.hpp"

namespace absorber::detail::ensemble {

// One native register of W doubles (lane_math.hpp says why not fixed_size).
template <int W>
using PaperRegister = std::experimental::simd<double, std::experimental::simd_abi::deduce_t<double, W>>;

template <int W>
void paper_lanes(const PaperLanePack& p, const double* t, const double* Y, double* F, unsigned char* bad) {
  using T = PaperRegister<W>;
  constexpr int n = 2;
  T eta[n], eta_dot[n], acc[n];
  for (int a = 0; a < n; ++a) {
    eta[a] = T(Y + a * W, std::experimental::element_aligned);
    eta_dot[a] = T(Y + (n + a) * W, std::experimental::element_aligned);
  }
  const T tt(t, std::experimental::element_aligned);
  const auto ok = paper::accelerations<T>(p.absorber(), p.numbers(), ff::joint_motion<T>(p.sec8(), tt), eta, eta_dot, acc);
  for (int a = 0; a < n; ++a) {
    for (int l = 0; l < W; ++l) F[a * W + l] = Y[(n + a) * W + l];
    acc[a].copy_to(F + (n + a) * W, std::experimental::element_aligned);
  }
  for (int l = 0; l < W; ++l) bad[l] = !ok[l];
}

}  // namespace absorber::detail::ensemble
