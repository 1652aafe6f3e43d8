#pragma once
// The rules of the search's settings, one table each, read by the bounds-file parser
// (bounds_file.cpp), the options' IsValid() and absorber-opt's flags alike: a value is refused by
// the same rule, with the same words, wherever it is given.
#include <array>
#include <string>
#include <vector>

#include "absorber/search/polish.hpp"

namespace absorber {

struct IntegerRule {
  long long lower, upper;
  bool accepts(long long v) const { return v >= lower && v <= upper; }
  std::string text() const { return "must be in [" + std::to_string(lower) + ", " + std::to_string(upper) + "]"; }
};

inline constexpr IntegerRule kSwarmSizeRule{2, 100000};
inline constexpr IntegerRule kIterationsRule{1, 1000000};
inline constexpr IntegerRule kStallIterationsRule{0, 1000000};
inline constexpr IntegerRule kPolishEvaluationsRule{0, 100000};
// Independent searches of one run (pso.restarts): each a whole search and polish from its own seed.
inline constexpr IntegerRule kRestartsRule{1, 64};

// The polish algorithms by name, in PolishAlgorithm's order.
inline const std::vector<std::string>& polish_algorithm_names() {
  static const std::vector<std::string> names{"none", "LN_SBPLX", "LN_BOBYQA", "LN_NELDERMEAD"};
  return names;
}

}  // namespace absorber
