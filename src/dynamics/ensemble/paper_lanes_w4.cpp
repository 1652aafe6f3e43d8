// The paper model's lanes for W = 4 (paper_lanes_simd.hpp; AVX2, -mavx2: this file's compile flags are in CMakeLists.txt).
#include "dynamics/ensemble/paper_lanes_simd.hpp"

namespace absorber::detail::ensemble {
PaperLanesFn paper_lanes_w4() { return &paper_lanes<4>; }
}  // namespace absorber::detail::ensemble
