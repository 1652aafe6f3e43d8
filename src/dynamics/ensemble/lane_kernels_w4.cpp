// The lane kernels for W = 4 (lane_kernels.hpp; AVX2, -mavx2: this file's compile flags are in CMakeLists.txt).
#include "dynamics/ensemble/lane_kernels.hpp"

namespace absorber::detail::ensemble {
LaneKernels lane_kernels_w4() { return wide_lane_kernels<4>(); }
}  // namespace absorber::detail::ensemble
