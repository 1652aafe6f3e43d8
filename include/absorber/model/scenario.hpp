#pragma once
// A scenario: every input of one simulation, in SI units, with units in the names.
// Parsed from JSON (schema in docs/scenario.md) over the embedded default, which is Table 1 of the
// paper + the Sec 8 motion and impact + the default absorber (docs/model.md).
#include <nlohmann/json.hpp>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absorber/model/mode_shape.hpp"

namespace absorber {

struct ArmParameters {
  double l1_m = 1.0;              // rigid link 1 (steel)
  double s1_m = 0.05;             // square side of link 1 (only its joint inertia, full eq 18)
  double rho1_kg_m3 = 7850.0;     // steel; Table 1 names the material, not the density
  double l2_m = 1.0;              // flexible link 2 (aluminium)
  double h2_m = 0.05;             // side along y2, the bending direction: I = b h^3 / 12
  double b2_m = 0.03;
  double E2_Pa = 71e9;
  double rho2_kg_m3 = 2710.0;
  double tip_mass_kg = 0.3;
  // Structural damping of link 2 as modal damping ratios (docs/model.md, "Structural damping").
  // The paper gives none (0, its idealisation); real links have 0.1-2 %. Mode i (from 0) takes
  // modal_damping_ratios[i] where the list has it and link_damping_ratio otherwise.
  double link_damping_ratio = 0.0;
  std::vector<double> modal_damping_ratios;
  double damping_ratio(int mode) const {
    return mode >= 0 && mode < static_cast<int>(modal_damping_ratios.size()) ? modal_damping_ratios[static_cast<std::size_t>(mode)]
                                                                           : link_damping_ratio;
  }

  double mass_per_length_kg_m() const { return rho2_kg_m3 * h2_m * b2_m; }
  double flexural_rigidity_N_m2() const { return E2_Pa * b2_m * h2_m * h2_m * h2_m / 12.0; }
  double link1_mass_kg() const { return rho1_kg_m3 * s1_m * s1_m * l1_m; }
};

// The absorber families: the paper's rod tuned 2:1 (default), a linear tuned mass
// damper and a nonlinear energy sink, both a point mass at x2 = r moving along y2 relative to the
// beam, on a linear spring and damper (TMD) or a purely cubic spring and a damper (NES).
enum class AbsorberFamily { Rod2to1, Tmd, Nes };
std::string to_string(AbsorberFamily family);
const std::vector<std::string>& absorber_family_names();  // "rod-2to1", "tmd", "nes" in enum order

// The design of a point absorber (tmd, nes).
struct PointAbsorberDesign {
  double m_kg = 0.05;
  std::optional<double> r_m;  // mounting point along link 2; default the tip, l2
  // TMD: its frequency over omega_phi of the arm without absorber and its damping ratio (of its
  // own frequency), or its spring and damper; neither: Warburton's optimum for an impulse.
  std::optional<double> frequency_ratio, damping_ratio;
  std::optional<double> k_N_per_m;
  std::optional<double> c_N_s_per_m;  // TMD (with k_N_per_m) and NES
  double k3_N_per_m3 = 1e5;           // NES: force k3 z^3 (default: a good sink for the calibrated impact, docs/findings.md)
  // A family's own design data by name, read, checked, written and used by that family alone
  // (tmd-end-stops keeps its gap_m, restitution and stop_stiffness_N_per_m here): a family with
  // data of its own adds no field to this file. A name not set is absent.
  // Fixed size and trivially copyable, as the whole design (absorber-compare sends a built design
  // to other processes as its bytes).
  struct OwnValues {
    static constexpr std::size_t kCapacity = 6, kNameLength = 31;
    struct Entry {
      std::array<char, kNameLength + 1> name{};
      double value = 0.0;
    };
    std::array<Entry, kCapacity> entries{};
    std::size_t count = 0;
    std::optional<double> get(std::string_view name) const {
      for (std::size_t i = 0; i < count; ++i)
        if (name == entries[i].name.data()) return entries[i].value;
      return std::nullopt;
    }
    // Throws std::length_error past kCapacity names or kNameLength characters (a family's bug).
    void set(std::string_view name, double value);
  } own;
};
inline constexpr double kNesDefaultDamping_N_s_per_m = 0.05;

// The design variables: the four of Sec 8 for the rod, or a point absorber's.
struct AbsorberDesign {
  AbsorberDesign() = default;
  // The rod's four (the order of Sec 8).
  AbsorberDesign(double m3, double c2, double rc3, double r) : m3_kg(m3), c2_N_m_s_per_rad(c2), rc3_m(rc3), r_m(r) {}
  double m3_kg = 0.1;
  double c2_N_m_s_per_rad = 0.001;  // c22 of eq (26); the paper's "c2"
  double rc3_m = 0.2;               // centroid from the absorber joint; the rod is 2 rc3 long
  double r_m = 0.5;                 // mounting point along link 2
  AbsorberFamily family = AbsorberFamily::Rod2to1;
  PointAbsorberDesign point;        // family tmd or nes
  bool is_rod() const { return family == AbsorberFamily::Rod2to1; }
};

enum class TuningKind { FrequencyRatio, ExplicitStiffness };

struct AbsorberSettings {
  bool enabled = true;
  AbsorberDesign design;
  double beta0_rad = 1e-3;  // beta = 0 is invariant: the absorber needs a start (docs/model.md)
  TuningKind tuning = TuningKind::FrequencyRatio;
  double frequency_ratio = 2.0;       // omega_phi / omega_beta; 2 is the 2:1 internal resonance
  double k22_N_m_per_rad = 0.0;       // used with ExplicitStiffness
};

enum class ImpactMode {
  JointsLocked,  // eq (18) reduced to M dphi = h_II (default)
  Full,          // full eq (18); reports dq_dot, then the joints go on with the prescribed motion
  Pulse,         // a rectangular force pulse of given duration carrying the same impulse
};
std::string to_string(ImpactMode mode);

// How big the impact is: one of these kinds (docs/scenario.md, "impact"). Every kind but the
// calibration is resolved to speed_m_s, the impulse over mass_kg, when the scenario is read
// (resolve_impact), so the dynamics always apply the impulse M0 v0 of eq (18).
struct ImpactSettings {
  bool enabled = true;
  double time_s = 10.0;
  double mass_kg = 0.05;
  double speed_m_s = 0.3;          // relative speed; resolved by calibration when target given
  std::optional<double> target_peak_m;  // calibrate speed so the uncontrolled peak equals this
  std::optional<double> impulse_N_s;    // an impulse at position_m
  std::optional<double> peak_force_N;   // a half-sine force pulse of pulse_duration_s: impulse 2 F d / pi
  // The bare arm's first-mode tip amplitude: the impulse that gives it (m11 omega d / (u(xp) u(l2)),
  // the same first-mode energy as a release from this static deflection).
  std::optional<double> initial_tip_deflection_m;
  std::optional<double> position_m;  // along link 2 (x2); default (empty) the endpoint l2
  double direction_x2 = 0.0;       // unit direction of the impulse in the link-2 frame;
  double direction_y2 = 1.0;       // default perpendicular to x2, in plane
  ImpactMode mode = ImpactMode::JointsLocked;
  double pulse_duration_s = 0.05;  // Sec 8: "impact time period is 0.05 s"
};

// Sec8: prescribed (perfect tracking); None: joints held at 0; Free: joints free under the
// constant torques joint_torques_N_m (exact model only).
enum class MotionKind { Sec8, None, Free };

// The ODE integrator. The explicit pairs run in SUNDIALS' ARKStep with the table given
// explicitly; ErkStepFehlberg78 is ERKStep with Fehlberg 7(8), the kernel of earlier versions, kept
// for comparison: SUNDIALS 6.4.1's ERKStep takes every table whose last node is 1 as
// first-same-as-last, which Fehlberg 7(8) is not (docs/model.md, "The integrator").
// EnsembleVerner98 (the default) is Verner 9(8) (with its own controller, not SUNDIALS') on the
// ensemble integrator, W designs per SIMD register, each with its own step (src/dynamics/ensemble/);
// Verner98 is the same pair in ARKStep, the tests' oracle.
enum class IntegratorKind { CvodeAdams, ErkStepFehlberg78, Fehlberg78, PrinceDormand87, Verner87, Verner98, EnsembleVerner98 };
std::string to_string(IntegratorKind kind);
// Every kind by its scenario name, in enum order.
const std::vector<std::string>& integrator_names();

struct SimulationSettings {
  double t_end_s = 100.0;
  double rtol = 1e-6;  // with Verner 9(8): the old ERKStep default's accuracy at half its cost (bench/README)
  // Verner 9(8), chosen by a work-precision diagram (bench/README), on the ensemble integrator: in
  // ARKStep's error class, faster, and a single run is one lane of the search's (docs/model.md).
  IntegratorKind integrator = IntegratorKind::EnsembleVerner98;
  int samples_per_period = 32;  // samples per linear link period; peaks refined by a parabola
};

struct MetricSettings {
  double threshold_m = 0.01;                 // absolute threshold for t_a
  std::optional<double> threshold_relative;  // or: fraction of the uncontrolled peak
  double residual_window_s = 5.0;
};

struct Scenario {
  std::string model = "paper";  // which equations: "paper" = eqs (25)-(26); "exact" (exact_model.hpp)
  int modes = 1;                // assumed modes of the exact model (the paper model has one)
  std::string description;
  ArmParameters arm;
  ModeShapeKind mode_shape = ModeShapeKind::TipMass;
  AbsorberSettings absorber;
  ImpactSettings impact;
  MotionKind motion = MotionKind::Sec8;
  double joint_torques_N_m[2] = {0.0, 0.0};  // with motion "free"
  SimulationSettings simulation;
  MetricSettings metrics;
};

// Stated limits on what a scenario may ask for (accepted inputs have bounded cost).
// Each exact-model mode brings a frequency ~7 times the last for the explicit integrator: 3 modes
// take ~5 s per 100 s simulation, 4 would take minutes.
inline constexpr int kMaxModesAccepted = 3;
inline constexpr const char* kModesLimitWhy = "each mode's frequency is ~7 times the last: 4 modes take minutes a run";
inline constexpr double kMaxHorizonS = 10000.0;
inline constexpr int kMaxModalDampingRatios = 8;

// The one default of every program and of Python (absorber-sim without a scenario, a scenario
// file's missing keys, absorber.Model({})): the main job's scenario, Table 1 + the Sec 8 motion and
// absorber in the exact-kinematics model with the impact calibrated so that the arm alone peaks at
// the paper's 0.0881 m. The Scenario struct's own member defaults are the paper as printed (eqs
// (25)-(26), 0.05 kg at 0.3 m/s): paper_scenario(), one scenario file or --set away.
inline constexpr double kDefaultTargetPeak_m = 0.0881;  // Fig 5's uncontrolled peak
// The link's modes in the scenario's model: the exact model's `modes`, the paper model's one.
inline int link_modes(const Scenario& s) { return s.model == "exact" ? s.modes : 1; }

Scenario default_scenario();
Scenario paper_scenario();

// The default as JSON (also what `absorber-sim --print-default` shows).
const nlohmann::json& default_scenario_json();

// The names of the impact's size, of which a scenario gives one.
const std::vector<std::string>& impact_kind_keys();  // speed_m_s, target_peak_m, impulse_N_s, ...

// Resolves an impulse, force pulse or tip deflection to impact.speed_m_s (the one place; the
// deflection needs the arm's first mode). parse_scenario calls it; a program that sets one of them
// on a Scenario calls it before building the Model. Throws InputError.
void resolve_impact(Scenario& s, const std::string& pointer_prefix = "");

// The impulse of a half-sine force pulse: 2 F d / pi.
double half_sine_impulse_N_s(double peak_force_N, double duration_s);

class Model;
// The impulse across link 2 at the impact point per metre of the bare arm's first-mode tip
// amplitude: m11 omega / (u(xp) u(l2)), the arm at rest, joints held (eq 18). Infinite for an
// impact along the link.
double impulse_per_tip_deflection_N_s_per_m(const Model& model);

// Parses `j` over default_scenario(); every key is checked (unknown keys, types, ranges).
// `pointer_prefix` is prepended to JSON pointers in errors (e.g. "/scenario" in a bounds file).
// Throws InputError.
Scenario parse_scenario(const nlohmann::json& j, const std::string& pointer_prefix = "");

// The scenario as JSON, in the schema parse_scenario reads (round-trips).
nlohmann::json to_json(const Scenario& s);

// Reads a JSON file; a parse error becomes InputError naming the file and position.
nlohmann::json read_json_file(const std::string& path);

// The checks that do not depend on how the scenario was written (also run after --set).
void validate(const Scenario& s, const std::string& pointer_prefix = "");

// Design overrides from the command line: name=value with name one of m3_kg, c2 (or
// c2_N_m_s_per_rad), rc3_m, r_m, beta0_rad (the rod); m_kg, r_m, frequency_ratio, damping_ratio,
// k_N_per_m, c_N_s_per_m, k3_N_per_m3 (tmd, nes); speed_m_s. Throws InputError naming the flag.
void apply_override(Scenario& s, const std::string& assignment);

}  // namespace absorber
