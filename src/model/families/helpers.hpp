#pragma once
// Small helpers the family files share (private to src/model/families/).
#include <cstdio>
#include <string>

#include "absorber/core/error.hpp"
#include "core/json_reader.hpp"

namespace absorber::families {

inline bool positive(double x) { return x > 0.0; }
inline bool non_negative(double x) { return x >= 0.0; }
inline const std::string kPositive = "must be > 0";
inline const std::string kNonNegative = "must be >= 0";

// A number as printf's format gives it (the build sheet's and the comparison's text).
inline std::string format(const char* fmt, double v) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

inline void one_of_two(const detail::ObjectReader& r, const std::string& a, const std::string& b) {
  if (r.has(a) && r.has(b)) throw InputError(r.at(b), "given", "give either " + a + " or " + b + ", not both");
}

// Both keys of a pair or neither.
inline void both_or_neither(const detail::ObjectReader& r, const std::string& a, const std::string& b) {
  if (r.has(a) != r.has(b)) {
    const std::string& given = r.has(a) ? a : b;
    const std::string& missing = r.has(a) ? b : a;
    throw InputError(r.at(given), "given", "needs " + missing + " too (give both or neither)");
  }
}

}  // namespace absorber::families
