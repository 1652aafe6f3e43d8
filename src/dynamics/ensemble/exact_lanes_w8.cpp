// The exact model's lanes for W = 8 (exact_lanes_simd.hpp; AVX-512, -mavx512f: this file's compile flags are in CMakeLists.txt).
#include "dynamics/ensemble/exact_lanes_simd.hpp"

namespace absorber::detail::ensemble {
ExactLanesFn exact_lanes_w8() { return &exact_lanes<8>; }
}  // namespace absorber::detail::ensemble
