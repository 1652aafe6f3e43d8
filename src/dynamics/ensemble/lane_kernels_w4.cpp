// The lane kernels for W = 4 (see lane_kernels.hpp; this file's compile flags are in CMakeLists.txt).
#include "dynamics/ensemble/lane_kernels.hpp"

namespace absorber::detail::ensemble {

namespace {
void stage_state_w(int m, int nonzero, const int* j, const double* a, const double* y, const double* K, const double* h,
                   double* Y) {
  stage_state_by_component<4>(m, nonzero, j, a, y, K, h, Y);
}
void step_end_w(int m, int stages, const double* b, const double* e, const double* y, const double* K, const double* h,
                double rtol, const double* atol, double* y_new, double* norm) {
  switch (m) {
    case 4: return step_end<4, 4>(m, stages, b, e, y, K, h, rtol, atol, y_new, norm);
    case 6: return step_end<4, 6>(m, stages, b, e, y, K, h, rtol, atol, y_new, norm);
    case 8: return step_end<4, 8>(m, stages, b, e, y, K, h, rtol, atol, y_new, norm);
    default: return step_end<4>(m, stages, b, e, y, K, h, rtol, atol, y_new, norm);
  }
}
}  // namespace

LaneKernels lane_kernels_w4() { return {4, &stage_state_w, &step_end_w}; }

}  // namespace absorber::detail::ensemble
