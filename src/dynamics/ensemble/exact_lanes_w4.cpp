// The exact model's lanes for W = 4 (exact_lanes.hpp; this file's compile flags are in CMakeLists.txt).
#include "dynamics/ensemble/exact_lanes.hpp"

namespace absorber::detail::ensemble {

namespace {

// One native register of 4 doubles (lane_math.hpp says why not fixed_size).
using T = std::experimental::simd<double, std::experimental::simd_abi::deduce_t<double, 4>>;

template <int N>
void lanes_n(const ExactLanePack& p, bool sec8, const double* t, const double* Y, double* F, unsigned char* bad) {
  constexpr int W = 4, n = N + 1;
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

void lanes(const ExactLanePack& p, bool sec8, const double* t, const double* Y, double* F, unsigned char* bad) {
  switch (p.modes()) {
    case 1: return lanes_n<1>(p, sec8, t, Y, F, bad);
    case 2: return lanes_n<2>(p, sec8, t, Y, F, bad);
    case 3: return lanes_n<3>(p, sec8, t, Y, F, bad);
    case 4: return lanes_n<4>(p, sec8, t, Y, F, bad);
    default: return lanes_n<5>(p, sec8, t, Y, F, bad);
  }
}

}  // namespace

ExactLanesFn exact_lanes_w4() { return &lanes; }

}  // namespace absorber::detail::ensemble
