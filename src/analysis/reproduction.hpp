#pragma once
// The reproduction table: each number the paper states in Sec 8 beside what this project
// computes for the same inputs, in each model (eqs 25-26 as printed, exact kinematics), for the
// printed impact and for the calibrated one, with one line on why they differ. Computed by
// simulation (absorber-report --reproduce, and absorber-opt's report); report/reproduction_tables.hpp
// renders it from reproduction.json, never from numbers typed in.
#include <nlohmann/json.hpp>
#include <string>

namespace absorber {

// Runs the cases (4 models: {printed, calibrated} x {paper, exact}; per model the arm alone, the
// Sec 8 absorber, the paper's optimum, and the paper's optimum hit at twice the speed, the
// "0.6 m/s" case) on `threads` threads. Several seconds: the exact model's calibration dominates.
nlohmann::json run_reproduction(int threads);

}  // namespace absorber
