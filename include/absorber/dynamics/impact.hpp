#pragma once
// The impact of Sec 2, eq (18): an impulse M0 v0 at a point P of link 2 changes the velocities.
// Eqs (25)-(26) derive from the kinetic energy
//   T = 1/2 (m11 - b4 phi) phi_dot^2 - b5 beta beta_dot phi_dot + 1/2 m22 beta_dot^2 + (joint terms)
// (b4 = 2 b3 makes the phi_dot^2 and phi phi_ddot terms exactly its Lagrange terms), so the
// flexible mass matrix and the generalised momenta below are those of the printed equations.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

#include "absorber/model/coefficients.hpp"
#include "absorber/model/motion.hpp"

namespace absorber {

// State of eqs (25)-(26): phi1 [m], beta [rad] and their rates.
struct FlexState {
  double phi_m = 0, phi_rate_m_s = 0, beta_rad = 0, beta_rate_rad_s = 0;
};

// Mass matrix of (phi1, beta).
Eigen::Matrix2d flexible_mass_matrix(const Coefficients& c, const FlexState& x);

// Generalised momenta (p_phi, p_beta) = flexible mass matrix * rates (joint rates excluded).
Eigen::Vector2d flexible_momentum(const Coefficients& c, const FlexState& x);

// Mass matrix M_s of eq (18) for chi = (q1, q2, phi1, beta). D (joint block) is the rigid arm's
// inertia, which the paper does not print; G and U = G^T come from the joint-acceleration terms
// of eqs (25)-(26).
Eigen::Matrix4d arm_mass_matrix(const Model& model, const Coefficients& c, double q2, const FlexState& x);

// h of eq (18) per unit impulse: the partial velocities of P (eqs 8-9, 14-15) dotted with the
// impulse direction, for chi = (q1, q2, phi1, beta).
Eigen::Vector4d impulse_partials(const Model& model, double q2, const FlexState& x);

// Whether the impact point lies in the rod's joint footprint (|xp - r| < b2 / 2): the object then
// strikes the joint housing, which impulse_partials treats as the beam's point xp (no rejection).
// A point absorber sits on the face opposite the impact: only the rod's joint can be struck.
bool strikes_joint_housing(double impact_position_m, const AbsorberDesign& design, const ArmParameters& arm);
// That footprint as an interval of link 2, [r - b2 / 2, r + b2 / 2] (open: its ends are outside the
// housing); none for a point absorber (never struck).
std::optional<std::pair<double, double>> joint_housing_footprint_m(const AbsorberDesign& design, const ArmParameters& arm);
// The same for the model's impact (none when the impact is disabled).
bool impact_on_joint_housing(const Model& model, const AbsorberDesign& design);

// Total energy of eqs (25)-(26) with the joints at rest: T + 1/2 k11 phi^2 + 1/2 k22 beta^2.
// Conserved without damping and joint motion (a test invariant).
double flexible_energy(const Coefficients& c, const FlexState& x);

struct ImpactOutcome {
  ImpactMode mode = ImpactMode::JointsLocked;
  double impulse_N_s = 0.0;                  // M0 v0
  Eigen::VectorXd h = Eigen::VectorXd::Zero(4);  // eq (18) right-hand side over chi (N s, N m s)
  double dphi_rate_m_s = 0.0, dbeta_rate_rad_s = 0.0;
  double dq1_rate_rad_s = 0.0, dq2_rate_rad_s = 0.0;  // Full mode only; then not applied
};

// Applies the impulsive impact (JointsLocked or Full) to x; for Pulse nothing is applied here
// and the outcome holds h and the impulse only (the force acts in the simulation).
ImpactOutcome apply_impact(const Model& model, const Coefficients& c, const JointState& joints, FlexState& x);

// The impact in a designer's terms, whatever the scenario gave it as (speed, calibration, impulse,
// force pulse, tip deflection): for every report and summary. The arm-side numbers are the bare
// arm's first mode at rest with the joints held, the same closed form that resolves a deflection
// (impulse_per_tip_deflection_N_s_per_m), so they do not depend on the design.
struct ImpactEquivalents {
  bool enabled = true;
  std::string given;                 // the scenario's key: speed_m_s, target_peak_m, impulse_N_s, ...
  double impulse_N_s = 0.0;          // M0 v0, as eq (18) applies it
  double position_m = 0.0;           // along link 2
  double impactor_mass_kg = 0.0, impactor_speed_m_s = 0.0;  // the scenario's impactor
  double tool_mass_kg = 2.0, tool_speed_m_s = 0.0;          // the same impulse from a 2 kg tool
  double tip_velocity_jump_m_s = 0.0;  // the bare arm's tip
  double tip_deflection_m = 0.0;       // the bare arm's first-mode tip amplitude
  double first_period_s = 0.0;         // the bare arm's first period, 2 pi / omega
  // A finite pulse against the instantaneous impulse: the residual first-mode amplitude it leaves,
  // as a fraction of the impulse's (closed form for an undamped mode). With "mode": "pulse" the
  // rectangle that is simulated; with peak_force_N otherwise the half-sine that the impulse stands for.
  std::optional<std::string> pulse_shape;
  std::optional<double> peak_force_N, pulse_duration_s, pulse_residual_factor;
};
ImpactEquivalents impact_equivalents(const Model& model);
nlohmann::json impact_equivalents_json(const ImpactEquivalents& e);
// One line: "an impulse of 26.2 N s at x2 = 1 m (0.05 kg at 523 m/s, or a 2 kg tool at 13.1 m/s): ...".
std::string impact_sentence(const ImpactEquivalents& e);

// Residual amplitude of an undamped oscillator of period T after a force pulse of duration d, over
// that after the impulse of the same area: |cos(pi d/T)| / |1 - (2 d/T)^2| for a half-sine (pi/4 at
// d = T/2), 2 |sin(pi d/T)| / (2 pi d/T) for a rectangle.
double half_sine_residual_factor(double duration_s, double period_s);
double rectangular_residual_factor(double duration_s, double period_s);

}  // namespace absorber
