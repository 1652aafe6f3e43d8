#pragma once
// What the peer benchmarks (bench_pagmo, bench_mopso_pagmo) share: wall time and the median over seeds.
#include <algorithm>
#include <chrono>
#include <vector>

namespace absorber::bench {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace absorber::bench
