#pragma once
// The exact model's lanes of width W (ExactLanesFn), once for every width: exact_lanes_w4.cpp and
// exact_lanes_w8.cpp each instantiate their own width in a file compiled for its instruction set
// (CMakeLists.txt). No other file may instantiate these templates: the linker keeps one copy of
// each, and one compiled for another instruction set would run there.
#include "dynamics/ensemble/exact_lanes.hpp"

namespace absorber::detail::ensemble {

// One native register of W doubles (lane_math.hpp says why not fixed_size).
template <int W>
using ExactRegister = std::experimental::simd<double, std::experimental::simd_abi::deduce_t<double, W>>;

template <int W, int N>
void exact_lanes_n(const ExactLanePack& p, bool sec8, const double* t, const double* Y, double* F, unsigned char* bad) {
  using T = ExactRegister<W>;
  constexpr int n = N + 1;
  T eta[n], eta_dot[n], acc[n];
  for (int a = 0; a < n; ++a) {
    eta[a] = T(Y + a * W, std::experimental::element_aligned);
    eta_dot[a] = T(Y + (n + a) * W, std::experimental::element_aligned);
  }
  const T tt(t, std::experimental::element_aligned), pulse(p.pulse(), std::experimental::element_aligned);
  const auto ok = ff::accelerations<T, N>(p.data(), ff::joint_motion<T>(sec8, tt), eta, eta_dot, pulse, acc);
  for (int a = 0; a < n; ++a) {
    for (int l = 0; l < W; ++l) F[a * W + l] = Y[(n + a) * W + l];
    acc[a].copy_to(F + (n + a) * W, std::experimental::element_aligned);
  }
  for (int l = 0; l < W; ++l) bad[l] = !ok[l];
}

template <int W>
void exact_lanes(const ExactLanePack& p, bool sec8, const double* t, const double* Y, double* F, unsigned char* bad) {
  switch (p.modes()) {  // the mode count fixed at compile time, as FloatingFrameArm::accelerations
    case 1: return exact_lanes_n<W, 1>(p, sec8, t, Y, F, bad);
    case 2: return exact_lanes_n<W, 2>(p, sec8, t, Y, F, bad);
    case 3: return exact_lanes_n<W, 3>(p, sec8, t, Y, F, bad);
    case 4: return exact_lanes_n<W, 4>(p, sec8, t, Y, F, bad);
    default: return exact_lanes_n<W, 5>(p, sec8, t, Y, F, bad);
  }
}

}  // namespace absorber::detail::ensemble
