#pragma once
// The objective's landscape around a design, from exact runs (no early stopping):
// 1-D scans along each variable (over the whole box, and finely around the design, where the
// nearest jump of t_a is found), a 2-D grid over two variables (absorber-landscape), and the local
// robustness of a design (its neighbours within manufacturing tolerances). Every point keeps all
// three measures (t_a, the envelope's time, the decay integral) whatever the search minimised.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absorber/search/objective.hpp"

namespace absorber {

struct DesignBounds;  // optimize.hpp, which holds a search's landscape results

struct LandscapeOptions {
  int threads = 1;
  ObjectiveKind objective = ObjectiveKind::AttenuationTime;
  int coarse_points = 17;  // a scan over the whole range of each variable (0: none)
  int fine_points = 21;    // and one over +-5 local steps (local_step()) around the design
  // Called as the runs of one call finish (runs done, runs in the call), from the calling thread:
  // a map is run in chunks of kLandscapeChunk designs so that a long one reports as it goes.
  std::function<void(long done, long total)> progress;
};
inline constexpr long kLandscapeChunk = 64;

// The local step of variable k of a family: 1 mm for lengths (r_m, rc3_m), 1 % of the value for
// the others (masses, dampers, ratios, k3): a manufacturing tolerance, not a search setting.
double local_step(AbsorberFamily family, int k, double value);
std::string local_step_text(AbsorberFamily family, int k);

struct Scan1D {
  int variable = 0;  // index into variable_names(family)
  std::string name;
  double center = 0.0;
  std::vector<double> x;                 // ascending
  std::vector<DesignEvaluation> points;  // at x, the other variables at the design's
  bool fine = false;                     // the local scan (+-5 steps)
};

// A jump of t_a between two neighbouring points of a fine scan: a step above 0.05 s and above
// 5 times the scan's median step (a crest or an exchange beat crossing the threshold).
struct Jump {
  double at = 0.0;        // midpoint of the two points
  double distance = 0.0;  // from the design, in the variable's unit
  double size_s = 0.0;    // t_a after minus before (signed, along increasing x)
};
std::optional<Jump> nearest_jump(const Scan1D& fine);

std::vector<Scan1D> scans_through(const Model& model, const DesignBounds& bounds, const AbsorberDesign& center,
                                  const LandscapeOptions& options);

struct LocalRobustness {
  std::vector<DesignEvaluation> neighbours;  // 2n one-at-a-time +-steps, then the 2^n corners (n variables)
  double center_attenuation_time_s = 0.0;
  double worst_attenuation_time_s = 0.0, mean_attenuation_time_s = 0.0;
  double worst_objective = 0.0, mean_objective = 0.0;
  int failed = 0;  // neighbours that failed or were rejected (ranked at the failed objective)
  // The worst neighbour's t_a exceeds the design's by more than kCliffFraction of it.
  bool on_cliff = false;
};
inline constexpr double kCliffFraction = 0.02;
LocalRobustness local_robustness(const Model& model, const DesignBounds& bounds, const AbsorberDesign& center,
                                 const LandscapeOptions& options);

struct Landscape2D {
  int a = 0, b = 1;  // variable indices
  std::vector<double> xa, xb;            // the grid's axes, each over its whole range
  std::vector<DesignEvaluation> points;  // row-major: index i * xb.size() + j is (xa[i], xb[j])
};
Landscape2D landscape_grid(const Model& model, const DesignBounds& bounds, const AbsorberDesign& center, int a, int b,
                           int points_per_axis, const LandscapeOptions& options);

}  // namespace absorber
