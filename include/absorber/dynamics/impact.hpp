#pragma once
// The impact of Sec 2, eq (18): an impulse M0 v0 at a point P of link 2 changes the velocities.
// Eqs (25)-(26) derive from the kinetic energy
//   T = 1/2 (m11 - b4 phi) phi_dot^2 - b5 beta beta_dot phi_dot + 1/2 m22 beta_dot^2 + (joint terms)
// (b4 = 2 b3 makes the phi_dot^2 and phi phi_ddot terms exactly its Lagrange terms), so the
// flexible mass matrix and the generalised momenta below are those of the printed equations.
#include <Eigen/Dense>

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

}  // namespace absorber
