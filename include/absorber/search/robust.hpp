#pragma once
// Robust design over uncertain impacts and payloads. A bounds file's "uncertainty"
// draws K scenarios once (common random numbers: every design meets the same K), each a copy of
// the nominal scenario with some of the impact speed, position, time, beta0, tip mass, link
// damping ratio and link mode count changed; its "robust" names the statistic of the objective
// over them that the search minimises.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absorber/search/objective.hpp"

namespace absorber {

enum class Sampling { Sobol, LatinHypercube, Random };
std::string to_string(Sampling s);

struct UncertainRange {
  double lower = 0.0, upper = 0.0;
};

// One scenario of the set: every uncertain quantity's value (the nominal one where not uncertain).
struct ScenarioSample {
  double impact_speed_scale = 1.0;  // times the nominal (calibrated) impact speed
  double impact_position_m = 0.0;   // along link 2
  double impact_time_s = 0.0;
  double beta0_rad = 0.0;
  double tip_mass_kg = 0.0;
  double link_damping_ratio = 0.0;  // every mode's (the scenario's per-mode list is replaced)
  int modes = 1;                    // the link's modes in the exact model (the paper's equations have one)
  // A position drawn from a range: its unit coordinate u in [0, 1) (none for the nominal or a listed
  // one). With exclude_absorber_footprint each design maps this u onto its own allowed set.
  std::optional<double> impact_position_u;
};
inline constexpr std::array<const char*, 7> kUncertainNames = {"impact_speed_scale", "impact_position_m", "impact_time_s", "beta0_rad",
                                                               "tip_mass_kg",        "link_damping_ratio", "modes"};
inline constexpr std::size_t kUncertainModes = 6;  // the mode count's index in kUncertainNames (an integer range)

// The most link modes a scenario of this model may have: 1 in the paper's equations, kMaxModesAccepted
// in the exact model.
int max_link_modes(const Scenario& s);
std::string max_link_modes_reason(const Scenario& s);  // why, for a message
// The integer of [lower, upper] a unit coordinate u in [0, 1) draws, each with probability
// 1 / (upper - lower + 1): floor(lower + u (upper - lower + 1)), clamped to [lower, upper].
int draw_mode_count(double u, int lower, int upper);

struct UncertaintyOptions {
  int samples = 0;  // K (0: no uncertainty)
  std::uint64_t seed = 1;
  Sampling sampling = Sampling::Sobol;
  // Ranges, in kUncertainNames order; beta0 is drawn log-uniformly (t_a goes roughly like
  // log(1 / beta0), docs/model.md), the mode count uniformly over the integers of its range
  // (draw_mode_count), the others uniformly.
  std::array<std::optional<UncertainRange>, kUncertainNames.size()> ranges{};
  std::vector<ScenarioSample> scenarios;  // an explicit list instead (then samples = its size)
  // impact_position_m's "exclude_absorber_footprint": each design's impacts are drawn on the range
  // minus its own joint footprint (the absorber is shielded), the same u per scenario for every
  // design (placed_impact_position_m).
  bool exclude_absorber_footprint = false;
  // The fresh sample the report validates the robust and the nominal optima on (not used in the search).
  int validation_samples = 64;
  std::uint64_t validation_seed = 1000003;
  // samples "auto" (sample average approximation validated): the whole search is run with K =
  // samples, 2 K, 4 K, ... until the optimum's statistic on the validation sample and on its
  // search sample agree within auto_tolerance (relative to the validation one), or K would pass
  // auto_max_samples. Every round is reported (OptimizeSummary::Robust::rounds).
  bool auto_samples = false;
  int auto_max_samples = 128;
  double auto_tolerance = 0.1;
  // samples "auto": the nominal companion search's optimum, once its first round has run. The
  // nominal search does not depend on K, so the later rounds reuse it instead of searching again.
  std::optional<DesignEvaluation> nominal_optimum;
  bool active() const { return samples > 0; }
};

// One round of samples "auto": its K, its optimum, the optimum's statistic in and out of sample.
struct SampleRound {
  int samples = 0;
  std::vector<double> optimum_x;  // the optimum's design vector
  double in_sample_s = 0.0, validation_s = 0.0;
  bool agree = false;       // |validation - in sample| <= tolerance * |validation|
  long simulations = 0;     // the round's search and its validation
  double wall_time_s = 0.0;
};

enum class RobustStatistic { Mean, Worst, Cvar };
std::string to_string(RobustStatistic s);
struct RobustOptions {
  RobustStatistic statistic = RobustStatistic::Cvar;
  double alpha = 0.9;  // CVaR: the mean of the worst (1 - alpha) fraction
};

// The statistic of equally weighted values. CVaR_alpha (Rockafellar and Uryasev 2000) of K values:
// the mean of the upper (1 - alpha) K of them, the boundary one counted by its fraction.
double robust_statistic(const std::vector<double>& values, const RobustOptions& options);

// Sobol points (Joe and Kuo 2008 direction numbers, dimensions 1-7), the first n including the
// origin, each dimension XOR-shifted by a seed-derived 32-bit word (seed 0: unshifted). In [0, 1).
std::vector<std::vector<double>> sobol_points(std::size_t n, std::size_t dims, std::uint64_t seed);
// Latin hypercube: each dimension's n strata each hold one point, uniform within.
std::vector<std::vector<double>> latin_hypercube_points(std::size_t n, std::size_t dims, std::uint64_t seed);

// Placement rules. The point at arc length u L of [lower, upper] minus the open interval
// `excluded` (L: the allowed length): monotone in u, measure preserving (a uniform u gives a
// uniform position on the allowed set), the excluded interval skipped. None when L <= 0.
std::optional<double> position_on_allowed_set(double u, const UncertainRange& range, const std::optional<std::pair<double, double>>& excluded);
double allowed_length_m(const UncertainRange& range, const std::optional<std::pair<double, double>>& excluded);
// A scenario's impact position for one design: the drawn one, or with exclude_absorber_footprint
// its u on the range minus the design's joint footprint (never on the housing). None when the
// footprint covers the whole range (the scenario is then not modelled for this design).
std::optional<double> placed_impact_position_m(const ScenarioSample& s, const UncertaintyOptions& u, const AbsorberDesign& design,
                                               const ArmParameters& arm);
// Why such a scenario is not modelled, for its reason.
std::string footprint_covers_range_reason(const UncertaintyOptions& u, const AbsorberDesign& design, const ArmParameters& arm);

// What a robust evaluation needs to place each design's impacts (exclude_absorber_footprint):
// the nominal model (to build a scenario at another position) and the scenarios' draws.
struct ScenarioPlacement {
  const Model* nominal = nullptr;
  UncertaintyOptions uncertainty;
  std::vector<ScenarioSample> samples;
};
// The placement of these samples, or none when the options place no impact per design.
std::optional<ScenarioPlacement> footprint_placement(const Model& nominal, const UncertaintyOptions& u, const std::vector<ScenarioSample>& samples);

// The K scenarios of the options (drawn, or the explicit list) around the nominal scenario.
std::vector<ScenarioSample> draw_scenarios(const UncertaintyOptions& u, const Scenario& nominal, int count, std::uint64_t seed);
ScenarioSample nominal_sample(const Scenario& nominal);
// The nominal scenario with a sample's values, the impact speed fixed to scale x nominal_speed:
// never recalibrated, so that every scenario (another mode count too) meets the same impulse.
Scenario apply_sample(const Scenario& nominal, double nominal_speed_m_s, const ScenarioSample& s);

// The models of a scenario set, built once (each its own uncontrolled reference). Throws InputError
// naming the sample for one that cannot be built (a mode count above max_link_modes at /uncertainty/modes).
std::vector<Model> build_scenario_models(const Model& nominal, const std::vector<ScenarioSample>& samples);

// Evaluates each design in every scenario ((design x scenario) runs spread over the threads, one
// workspace per thread and scenario) and reduces them per design: objective = the statistic of
// the per-scenario objectives (censored and failed runs ranked as in a nominal search), metrics =
// the worst scenario's, violations = the largest in any scenario. The result does not depend on
// the thread count.
//
// With a placement (exclude_absorber_footprint) a design meets scenario k at its own impact
// position: scenario k's model where that is the drawn position, else a model of scenario k built
// at the design's position (with its own bare-arm reference, one more simulation).
class RobustBatchEvaluator {
 public:
  RobustBatchEvaluator(const std::vector<Model>& models, int threads, EvaluationOptions options, RobustOptions robust,
                       std::optional<ScenarioPlacement> placement = std::nullopt);
  std::vector<DesignEvaluation> evaluate(const std::vector<AbsorberDesign>& designs);
  // One design's runs in every scenario, unreduced.
  std::vector<DesignEvaluation> runs(const AbsorberDesign& design);
  long simulations() const { return simulations_; }

 private:
  std::vector<std::vector<DesignEvaluation>> all_runs(const std::vector<AbsorberDesign>& designs);
  const std::vector<Model>& models_;
  int threads_;
  EvaluationOptions options_;
  RobustOptions robust_;
  std::optional<ScenarioPlacement> placement_;
  std::vector<Workspace> workspaces_;  // a thread's, for any scenario's model
  long simulations_ = 0;
};

// The reduction the evaluator applies, for a design's runs in each scenario.
DesignEvaluation reduce_runs(const std::vector<Model>& models, const std::vector<DesignEvaluation>& runs,
                             const EvaluationOptions& options, const RobustOptions& robust);
DesignEvaluation reduce_runs(const std::vector<const Model*>& models, const std::vector<DesignEvaluation>& runs,
                             const EvaluationOptions& options, const RobustOptions& robust);

// A batch of designs in every scenario of a placement, each at its own impact positions (the
// exclude_absorber_footprint path of both robust evaluators): runs[d][k], and the models they ran
// on (where the footprint covers the range, the scenario's own model: that run is Rejected with
// the reason, and the model is never null). `built`
// keeps the models made for moved positions; `built_count` how many (each one bare-arm run).
struct PlacedRuns {
  std::vector<std::vector<DesignEvaluation>> runs;
  std::vector<std::vector<const Model*>> models;
  std::vector<std::unique_ptr<Model>> built;
};
PlacedRuns placed_runs(const ScenarioPlacement& placement, const std::vector<Model>& scenarios, const std::vector<AbsorberDesign>& designs,
                       const EvaluationOptions& options, int threads);

// The robust optimum against the nominal one on the same sample: in how many of the scenarios both
// modelled each is faster (a tie counts for neither), and whether the robust optimum's statistic
// (over the scenarios it modelled) is no worse than the nominal optimum's.
struct ValidationComparison {
  int both_modelled = 0, robust_faster = 0, nominal_faster = 0;
  bool robust_statistic_no_worse = false;
};
ValidationComparison compare_on_sample(const DesignEvaluation& robust_optimum, const DesignEvaluation& nominal_optimum);
// How many of the samples' impacts strike the design's joint housing (strikes_joint_housing).
int impacts_on_joint_housing(const std::vector<ScenarioSample>& samples, const AbsorberDesign& design, const ArmParameters& arm);
// The same at the design's placed positions (placed_impact_position_m: none with exclude_absorber_footprint).
int impacts_on_joint_housing(const std::vector<ScenarioSample>& samples, const UncertaintyOptions& u, const AbsorberDesign& design,
                             const ArmParameters& arm);

}  // namespace absorber
