#pragma once
// What the optimiser's tests share (test_optimize.cpp, test_optimize_multi.cpp): the calibrated
// model on a 30 s horizon and small search options, so that each test runs in seconds.
#include <gtest/gtest.h>

#include <map>

#include "absorber/analysis/calibration.hpp"
#include "absorber/search/optimize.hpp"

namespace absorber::test {
inline const Model& calibrated_model() {
  static const Model m = [] {
    Scenario s;
    s.impact.target_peak_m = 0.0881;
    s.simulation.t_end_s = 30.0;
    return build_model(s);
  }();
  return m;
}

inline OptimizeOptions small_options(int threads, bool early) {
  OptimizeOptions o;
  o.modal_check_extra_modes = 1;  // 2 modes: the check runs, at a small cost
  o.pso.swarm_size = 8;
  o.pso.iterations = 5;
  o.pso.seed = 3;
  o.polish.max_evaluations = 10;
  o.threads = threads;
  o.early_stopping = early;
  return o;
}

// Two restarts of three iterations each, no companion runs: a run whose checkpoints hold finished
// restarts and a swarm under way (the checkpoint and fault tests).
inline OptimizeOptions small_restart_options() {
  OptimizeOptions o = small_options(2, true);
  o.companion_runs = false;
  o.pso.iterations = 3;
  o.restarts = 2;
  return o;
}

inline const OptimizeSummary& run(int threads, bool early) {
  static std::map<std::pair<int, bool>, OptimizeSummary> cache;
  auto key = std::make_pair(threads, early);
  if (!cache.count(key)) cache[key] = optimize(calibrated_model(), small_options(threads, early));
  return cache[key];
}

inline void expect_same_design(const AbsorberDesign& a, const AbsorberDesign& b) {
  EXPECT_EQ(a.m3_kg, b.m3_kg);
  EXPECT_EQ(a.c2_N_m_s_per_rad, b.c2_N_m_s_per_rad);
  EXPECT_EQ(a.rc3_m, b.rc3_m);
  EXPECT_EQ(a.r_m, b.r_m);
}

}  // namespace absorber::test
