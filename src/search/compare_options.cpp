// absorber-compare's options and inputs: their checks, the axes' default values, the bounds files.
#include "absorber/search/compare.hpp"

#include <cmath>

#include "search/compare_maps.hpp"

namespace absorber {

bool ComparisonOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(added_mass_kg > 0.0) || !std::isfinite(added_mass_kg)) return fail("added_mass_kg must be > 0");
  for (double p : impact_peaks_m)
    if (!(p > 0.0) || !std::isfinite(p)) return fail("every impact peak must be > 0 m");
  for (double f : payload_factors)
    if (!(f > 0.0) || !std::isfinite(f)) return fail("every payload factor must be > 0");
  for (double m : added_masses_kg)
    if (!(m > 0.0) || !std::isfinite(m)) return fail("every added mass must be > 0 kg");
  if (!(energy_horizon_s > 0.01)) return fail("energy_horizon_s must be > 0.01 s");
  if (threads < 1) return fail("threads must be >= 1");
  if (pso_iterations && *pso_iterations < 1) return fail("pso_iterations must be >= 1");
  auto positive = [](const std::optional<double>& v) { return !v || (*v > 0.0 && std::isfinite(*v)); };
  if (!positive(max_stroke_m)) return fail("max_stroke_m must be > 0 m");
  if (!positive(max_swing_rad)) return fail("max_swing_rad must be > 0 rad");
  for (double z : link_damping_ratios)
    if (!(z >= 0.0 && z < 1.0)) return fail("every link damping ratio must be in [0, 1)");
  for (double b : budget_strokes_m)
    if (!(b > 0.0) || !std::isfinite(b)) return fail("every stroke budget must be > 0 m");
  for (double b : budget_swings_rad)
    if (!(b > 0.0) || !std::isfinite(b)) return fail("every swing budget must be > 0 rad");
  if (const std::string e = detail::winner_map_options_error(*this); !e.empty()) return fail(e);
  return true;
}

const std::vector<double>& default_link_damping_ratios() {
  static const std::vector<double> z{0.0, 0.002, 0.005, 0.01};
  return z;
}
const std::vector<double>& default_budget_strokes_m() {
  static const std::vector<double> b{0.01, 0.02, 0.05, 0.10, 0.25};
  return b;
}
const std::vector<double>& default_budget_swings_rad() {
  static const std::vector<double> b{M_PI / 4.0, M_PI / 2.0, M_PI, 2.0 * M_PI};
  return b;
}

ComparisonProblem read_comparison_problem(const std::vector<std::string>& files) {
  ComparisonProblem p;
  for (const std::string& f : files) p.families.push_back(read_bounds_file(f));
  return p;
}

ComparisonProblem read_comparison_problem(const std::string& rod_file, const std::string& tmd_file,
                                          const std::string& nes_file) {
  return read_comparison_problem(std::vector<std::string>{rod_file, tmd_file, nes_file});
}

}  // namespace absorber
