// The paper model's lanes for W = 8 (paper_lanes_simd.hpp; AVX-512, -mavx512f: this file's compile flags are in CMakeLists.txt).
#include "dynamics/ensemble/paper_lanes_simd.hpp"

namespace absorber::detail::ensemble {
PaperLanesFn paper_lanes_w8() { return &paper_lanes<8>; }
}  // namespace absorber::detail::ensemble
