#pragma once
// What the paper states (Sec 8): its designs and its printed numbers. Data only: the reports
// print these beside our numbers, the search evaluates the designs as references.
#include "absorber/model/scenario.hpp"

namespace absorber {

struct PaperStatements {
  static constexpr double uncontrolled_peak_m = 0.0881;
  static constexpr double sec8_reduction_times_s[3] = {7.0, 10.0, 15.0};  // 50, 75, 90 % reduction
  static constexpr double sec8_attenuation_time_s = 15.0;                 // absorber of Sec 8, before optimisation
  static constexpr double optimum_attenuation_time_s = 2.3;
  static constexpr double optimum_residual_m = 0.005;
};
inline AbsorberDesign paper_sec8_design() { return {0.1, 0.001, 0.2, 0.5}; }        // m3, c2, rc3, r
inline AbsorberDesign paper_optimum_design() { return {0.0507, 0.0009, 0.1031, 0.6013}; }

}  // namespace absorber
