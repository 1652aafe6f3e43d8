// The paper model's lanes for W = 4 (paper_lanes.hpp; this file's compile flags are in CMakeLists.txt).
#include "dynamics/ensemble/paper_lanes.hpp"

namespace absorber::detail::ensemble {

namespace {

// One native register of 4 doubles (lane_math.hpp says why not fixed_size).
using T = std::experimental::simd<double, std::experimental::simd_abi::deduce_t<double, 4>>;

void lanes(const PaperLanePack& p, const double* t, const double* Y, double* F, unsigned char* bad) {
  constexpr int W = 4, n = 2;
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

}  // namespace

PaperLanesFn paper_lanes_w4() { return &lanes; }

}  // namespace absorber::detail::ensemble
