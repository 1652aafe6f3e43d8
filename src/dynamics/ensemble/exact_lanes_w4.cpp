// The exact model's lanes for W = 4 (exact_lanes_simd.hpp; AVX2, -mavx2: this file's compile flags are in CMakeLists.txt).
#include "dynamics/ensemble/exact_lanes_simd.hpp"

namespace absorber::detail::ensemble {
ExactLanesFn exact_lanes_w4() { return &exact_lanes<4>; }
}  // namespace absorber::detail::ensemble
