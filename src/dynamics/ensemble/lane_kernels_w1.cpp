// The lane kernels for W = 1 (see lane_kernels.hpp; this file's compile flags are in CMakeLists.txt).
#include "dynamics/ensemble/lane_kernels.hpp"

namespace absorber::detail::ensemble {

namespace {
// Every single run is one lane: its usual state sizes (2 (modes + 1), 1 to 3 modes; the modal
// models' 4) with the loops unrolled at compile time, the same operations as the run-time loop
// (the step's end likewise: step_end_unrolled).
void stage_state_w(int m, int nonzero, const int* j, const double* a, const double* y, const double* K, const double* h,
                   double* Y) {
  switch (m) {
    case 4: return stage_state<1, 4>(m, nonzero, j, a, y, K, h, Y);
    case 6: return stage_state<1, 6>(m, nonzero, j, a, y, K, h, Y);
    case 8: return stage_state<1, 8>(m, nonzero, j, a, y, K, h, Y);
    default: return stage_state<1>(m, nonzero, j, a, y, K, h, Y);
  }
}
}  // namespace

LaneKernels lane_kernels_w1() { return {1, &stage_state_w, &step_end_unrolled<1>}; }

}  // namespace absorber::detail::ensemble
