// The lane kernels for W = 8 (lane_kernels.hpp; AVX-512, -mavx512f: this file's compile flags are in CMakeLists.txt).
#include "dynamics/ensemble/lane_kernels.hpp"

namespace absorber::detail::ensemble {
LaneKernels lane_kernels_w8() { return wide_lane_kernels<8>(); }
}  // namespace absorber::detail::ensemble
