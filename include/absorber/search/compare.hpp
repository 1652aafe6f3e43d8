#pragma once
// Is the 2:1 rod worth it? Every registered absorber family at equal
// added mass, each at its own optimum for the design impact (optimize() on its bounds file with
// the mass pinned), then with their springs and dampers fixed (a built absorber does not retune):
//   - t_a against the impact level (the uncontrolled peak from 1 mm to 0.2 m, the impact speed
//     calibrated to each level); with the rod's activation threshold (slow flow) beside it;
//   - t_a against the payload (tip mass 0.5x to 2x; the design impact's speed);
//   - t_a against the added mass (each family re-optimised at each mass);
//   - the share of the impact's energy each absorber's own damper has dissipated by a given time;
//   - t_a against the link's structural damping (each family re-optimised, the bare arm beside);
//   - t_a against a travel budget (each family re-optimised with its stroke or swing limited);
//   - winner maps: the fastest family per cell of (travel budget x impact level) and (travel
//     budget x payload), each family re-optimised in every cell, with the winner's margin;
//   - the link mode's effective damping ratio against its amplitude in the recorded run of each
//     optimum and of the bare arm (effective_damping.hpp).
// Under a travel budget every search limits the absorber's largest coordinate; a design whose
// measured coordinate exceeds the budget is reported infeasible, never as a result.
// Every simulation that fails is kept with its reason; nothing is written as NaN.
//
//   const absorber::ComparisonProblem p = absorber::read_comparison_problem("bounds/paper.json",
//       "bounds/tmd.json", "bounds/nes.json");
//   const absorber::ComparisonResult r = absorber::compare_families(p, {});
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absorber/analysis/effective_damping.hpp"
#include "absorber/analysis/frequency_response.hpp"
#include "absorber/analysis/slow_flow.hpp"
#include "absorber/search/hardware_checks.hpp"
#include "absorber/search/optimize.hpp"

namespace absorber {

class SharedExecutor;  // shared_executor.hpp
class LocalRuns;

struct ComparisonOptions {
  double added_mass_kg = 0.05;                 // the equal mass of the headline comparison
  std::vector<double> impact_peaks_m;          // empty: 9 levels, log-spaced from 1 mm to 0.2 m
  std::vector<double> payload_factors{0.5, 0.75, 1.0, 1.25, 1.5, 2.0};  // times the scenario's tip mass
  std::vector<double> added_masses_kg{0.05, 0.1, 0.2, 0.3};            // added_mass_kg is added if missing
  double energy_horizon_s = 30.0;              // the energy-share curve: this long after the impact
  int threads = 1;
  std::optional<int> pso_iterations;           // overrides the bounds files' (a quick look)
  // Travel budgets (the room a housing gives): every search limits each family's largest
  // coordinate, the tighter of this and its bounds file's constraint. A point absorber's travel
  // [m], the rod's swing [rad]. nullopt: no budget (the bounds files' constraints only).
  std::optional<double> max_stroke_m, max_swing_rad;
  // The damping axis: at each link damping ratio (every mode's; the impact calibrated to the same
  // bare-arm peak) each family re-optimised at added_mass_kg, its design-impact optimum re-run,
  // and the bare arm. Empty: no damping axis.
  std::vector<double> link_damping_ratios;
  // The budget sweep: each family re-optimised at added_mass_kg under each budget of its
  // coordinate's kind (the point absorbers' strokes, the rod's swings). Both empty: none.
  std::vector<double> budget_strokes_m, budget_swings_rad;
  // The winner maps: row k is a housing's room, the point absorbers' travel map_strokes_m[k] and
  // the rod's swing map_swings_rad[k] (paired: equal lengths); a column is an impact level (the
  // design impulse times the factor) or a payload (the tip mass times the factor, the design
  // impact's speed). Every family is re-optimised at added_mass_kg in every cell. No rows: none.
  std::vector<double> map_strokes_m, map_swings_rad;
  std::vector<double> map_impact_factors{0.5, 1.0, 2.0}, map_payload_factors{0.5, 1.0, 2.0};
  // Called after each step of the study (a family's search, a sweep, the recorded runs) with
  // phase "compare", the step and the planned steps, and the simulations so far (best NaN).
  std::function<void(const OptimizeProgress&)> progress;
  // Where every search's and every sweep's runs happen: one executor for the whole study
  // (shared_executor.hpp; absorber-compare under mpirun: the ranks). Empty: this process's threads.
  // The recorded runs (energy, bare arm, frequency response) stay on this process.
  std::shared_ptr<SharedExecutor> executor;
  bool IsValid(std::string* error) const;
};
// The damping axis and the budget sweep's values when asked for without values.
const std::vector<double>& default_link_damping_ratios();  // 0, 0.2, 0.5, 1 %
const std::vector<double>& default_budget_strokes_m();     // 1, 2, 5, 10, 25 cm
const std::vector<double>& default_budget_swings_rad();    // pi/4, pi/2, pi, 2 pi
const std::vector<double>& default_map_strokes_m();        // 2, 5, 10 cm (rows of the winner maps)
const std::vector<double>& default_map_swings_rad();       // pi/2, pi, 2 pi (paired with them)

// Every registered family's search bounds, in the registry's order (absorber_family_names());
// the first file gives the scenario every comparison runs on.
struct ComparisonProblem {
  std::vector<OptimizeProblem> families;
};
// One bounds file per registered family, in the registry's order.
ComparisonProblem read_comparison_problem(const std::vector<std::string>& files);
// The built-in three (rod-2to1, tmd, nes) when no other family is registered.
ComparisonProblem read_comparison_problem(const std::string& rod_file, const std::string& tmd_file,
                                          const std::string& nes_file);

// One simulation of a sweep: x is the impact level [m], the payload factor or the added mass [kg].
struct ComparisonPoint {
  double x = 0.0;
  bool ok = false;
  std::string failure;                 // when !ok
  double attenuation_time_s = 0.0;     // t_a to the scenario's threshold
  bool censored = false;
  double reduction_10_s = 0.0;         // to 10 % of this level's uncontrolled peak
  bool reduction_10_censored = false;
  double peak_m = 0.0;                 // after the impact
  double max_abs_coordinate = 0.0;     // rod: |beta| [rad]; tmd, nes: the stroke [m]
  double uncontrolled_peak_m = 0.0;    // of this scenario
  std::optional<AbsorberDesign> design;  // the mass sweep: that mass's optimum
  // Why the point breaks the travel budget or the bounds file's constraints (empty: it does not):
  // its measured largest coordinate over the budget, or a search that found no feasible design.
  std::string infeasible;
  // Against the bare arm of the point's own scenario (the damping axis; the headline optimum).
  std::optional<Benefit> benefit;
};

// The arm without absorber in one scenario of a sweep (the damping axis).
struct BareArmPoint {
  double x = 0.0;
  bool ok = false;
  std::string failure;
  UncontrolledReference bare_arm;
  double impact_speed_m_s = 0.0;  // as calibrated in that scenario
};

struct EnergySharePoint {
  double time_after_impact_s = 0.0;
  double absorber_share = 0.0;  // of the impact's input energy, by the absorber's own damper
  double all_dampers_share = 0.0;  // link damping included
};

// A built absorber with a linear spring (the TMD's) on the design scenario: the tip's linear
// frequency response with and without it (frequency_response.hpp) and Den Hartog's fixed points
// for its mass ratio and tuning beside the curve's values there (exact with an undamped link).
struct LinearResponse {
  FrequencyResponse curve;  // 200 g from 0.5 to 1.5 of the bare arm's frequency (midpoints: never 1 itself)
  double mu = 0.0, tuning = 0.0;  // m u(r)^2 / M; the absorber's frequency over the bare arm's
  std::array<FixedPoint, 2> den_hartog{};
  std::array<double, 2> measured{};  // the curve with the absorber at den_hartog's frequencies
};

struct FamilyComparison {
  AbsorberFamily family{};  // the registry's first (rod-2to1) until set
  DesignEvaluation optimum;  // at ComparisonOptions::added_mass_kg, the design impact
  // The built absorber of the sweeps: the rod's k22, the TMD's k and c made explicit.
  AbsorberDesign fixed_design;
  double k22_N_m_per_rad = 0.0;  // rod
  std::optional<PointAbsorberConstants> point_constants;  // tmd, nes
  std::vector<ComparisonPoint> impact, payload, mass;
  // The damping axis (x: link damping ratio): re-optimised at each, and the optimum above re-run.
  std::vector<ComparisonPoint> damping, damping_rerun;
  // The budget sweep (x: the budget of this family's coordinate, budget_unit's).
  std::vector<ComparisonPoint> budget_sweep;
  std::optional<double> budget;  // the limit every search of this family ran under
  std::string budget_unit;       // "m" (travel) or "rad" (swing)
  std::string infeasible;        // why the optimum breaks the budget (empty: it meets it, or none)
  double recorded_coordinate = 0.0;  // the largest coordinate in the recorded (energy) run
  std::string budget_note;       // the recorded run over the budget while the search's run is within it
  Benefit benefit;               // the optimum against the bare arm (when the optimum ran)
  std::vector<EnergySharePoint> energy;
  bool energy_ok = false;
  std::string energy_failure;
  double absorber_share_at_end = 0.0;  // of the run's input energy, by the horizon's end
  // Damping against amplitude: the link mode's zeta_eff over the decay of the recorded run above.
  EffectiveDampingCurve amplitude_damping;
  std::optional<LinearResponse> linear_response;  // a point absorber with a linear spring
};

// One cell of a winner map: every family's optimum under the row's budget in the column's
// scenario. The winner is the smallest t_a among the runs that attenuate within the horizon and
// meet their budget; a censored, infeasible or failed run never wins and never gets a number.
struct WinnerCell {
  std::size_t row = 0;     // index of the budget pair
  double factor = 1.0;     // the column: impact level or payload factor
  std::vector<ComparisonPoint> families;       // the registry's order (x: the factor)
  std::vector<std::optional<double>> limits;   // each family's limit there (with its bounds file's)
  std::vector<bool> budget_active;             // its optimum uses >= 99 % of its limit
  int winner = -1, runner_up = -1;             // into families; -1: none
  // The runner-up's t_a over the winner's (>= 1). "exact"; "at least" when the runner-up is
  // censored (its t_a a lower bound); "none" when no other family has a feasible run.
  double margin = 0.0;
  std::string margin_bound = "none";
  bool shared = false;  // the nominal cell, searched once for both maps (the same scenario)
};
struct WinnerMap {
  std::string axis;              // "impact_level" or "payload"
  std::vector<double> factors;   // the columns
  std::vector<WinnerCell> cells; // row-major: every factor of row 0, then of row 1, ...
  const WinnerCell& at(std::size_t row, std::size_t column) const { return cells[row * factors.size() + column]; }
};
// The winner and margin of a cell from its points (the rule above).
void rank_winner_cell(WinnerCell* cell);
// The study's rows, the cost of the maps.
struct WinnerMaps {
  std::vector<double> strokes_m, swings_rad;
  std::vector<WinnerMap> maps;  // impact level, payload
  long simulations = 0;
  int searches = 0;
};

struct ComparisonResult {
  ComparisonOptions options;
  Scenario scenario;  // the design scenario (the rod's bounds file), calibrated speed made explicit
  double design_speed_m_s = 0.0, design_uncontrolled_peak_m = 0.0, threshold_m = 0.0;
  UncontrolledReference bare_arm;  // the arm without absorber at the design impact (same scenario)
  EffectiveDampingCurve bare_arm_amplitude_damping;  // its damping against amplitude (a recorded run)
  std::vector<BareArmPoint> bare_damping;  // the bare arm at each link damping ratio of the axis
  std::vector<FamilyComparison> families;  // rod-2to1, tmd, nes
  std::optional<ActivationEstimate> rod_activation;  // at the design impact
  WinnerMaps winner_maps;  // no maps when not asked for
  long simulations = 0, failed = 0;
  double wall_time_s = 0.0;
};

ComparisonResult compare_families(const ComparisonProblem& problem, const ComparisonOptions& options);
// A worker process's side of compare_families under ComparisonOptions::executor: the runs of a
// context the driving process opened, from its description. The problem and options must be the
// driver's (under mpirun every rank reads the same files and flags); the executor field aside.
std::shared_ptr<LocalRuns> comparison_runs(const ComparisonProblem& problem, const ComparisonOptions& options, const std::string& context);

}  // namespace absorber
