#pragma once
// The "exact" model: the same arm without the truncations of eqs (25)-(26).
// Kinematics written once, exactly: link 2's frame turned by q1 + q2 at the end of link 1; a beam
// point at (x + v(x), delta(x)) with delta = sum u_i phi_i over N modes and the foreshortening v of
// eq (23); the tip mass; the absorber rod at x2 = r, turned by the exact slope angle of the beam
// there and by beta about the beam's axis (rotation, no small-angle step). Everything with mass is
// a point: the beam by Gauss-Legendre nodes (weights rho2 w_k), the tip, and the uniform rod by
// its two Gauss points (m3/2 each at rc3 (1 +- 1/sqrt 3)), which carry its kinetic energy exactly
// (the rod's speed is linear along it), rotary inertia m3 (2 rc3)^2 / 12 included.
// A point absorber (tmd, nes) is one point of mass m at the beam point x2 = r displaced
// by its stroke w along the beam's exact normal there: its coordinate is w in place of beta, its
// spring k w^2 / 2 + k3 w^4 / 4 and damper c (the constants of absorber_family.hpp).
// Equations of motion: Lagrange's equations of T = 1/2 sum m |p_dot|^2 and V = 1/2 EI int delta''^2
// + 1/2 k22 beta^2, written as sum m J^T (J eta_ddot + a0) + dV/deta = Q, where the Jacobians J and
// the convective accelerations a0 (including the prescribed joint accelerations) come from
// forward-mode automatic differentiation of the point positions: nothing is differentiated by hand.
#include <Eigen/Dense>
#include <cmath>
#include <optional>
#include <vector>

#include "absorber/dynamics/impact.hpp"
#include "absorber/model/absorber_family.hpp"
#include "absorber/model/model.hpp"
#include "absorber/model/motion.hpp"

namespace absorber {

namespace detail {
class FloatingFrameArm;
}

class ExactArm {
 public:
  static constexpr int kMaxModes = 5;
  ExactArm(const Model& model, const std::optional<AbsorberDesign>& design);

  int modes() const { return static_cast<int>(shapes_.size()); }
  int dofs() const { return modes() + 1; }  // phi_1..phi_N, beta
  bool has_absorber() const { return design_.has_value(); }
  bool point_absorber() const { return point_; }  // the last coordinate is a stroke w [m], not beta

  // Flexible block: M_ff(eta) eta_ddot = rhs(...). Joint motion is prescribed.
  Eigen::MatrixXd flexible_mass_matrix(const double* eta) const;
  // Mass matrix of eq (18) over chi = (q1, q2, phi_1..phi_N, beta), link 1 included.
  Eigen::MatrixXd arm_mass_matrix(double q1, double q2, const double* eta) const;
  // Generalised accelerations; false with a message if the mass matrix is not positive definite.
  bool accelerations(const JointState& j, const double* eta, const double* eta_dot, double pulse_force_N,
                     double* eta_ddot, std::string* error) const;
  // Free joints: accelerations of chi = (q1, q2, phi_1..phi_N, beta) under joint torques tau.
  bool free_accelerations(const double* chi, const double* chi_dot, const double tau[2], double pulse_force_N,
                          double* chi_ddot, std::string* error) const;
  // Total energy with free joints: T(chi, chi_dot) + V.
  double free_energy(const double* chi, const double* chi_dot) const;
  // Lagrange residual sum m J^T (J eta_ddot + a0) + K eta (no damping, no pulse): for checks.
  Eigen::VectorXd residual(const JointState& j, const double* eta, const double* eta_dot, const double* eta_ddot) const;

  // Partial velocities of the impact point dotted with the impulse direction, over chi (2 + dofs).
  Eigen::VectorXd impulse_partials(double q1, double q2, const double* eta) const;
  ImpactOutcome apply_impact(const JointState& j, const double* eta, double* eta_dot) const;

  double tip_deflection(const double* eta) const;
  double tip_rate(const double* eta_dot) const;
  double energy(const double* eta, const double* eta_dot) const;  // joints at rest: T + V
  double tip_amplitude_for_energy(double e) const;                // max |delta(l2)| with V = e

  double omega_phi_rad_s() const { return omega_phi_; }
  double omega_beta_rad_s() const { return omega_beta_; }
  double k22_N_m_per_rad() const { return k22_; }
  const Eigen::MatrixXd& stiffness() const { return K_; }
  const Eigen::MatrixXd& damping() const { return D_; }
  double k3_N_per_m3() const { return k3_; }  // the point absorber's cubic spring (nes), else 0
  // The point absorber's end stops (PointAbsorberConstants' stop_* fields; none: an infinite gap).
  // The equations (FloatingFrameArm) apply them; this class's own oracle equations do not.
  const PointAbsorberConstants& stops() const { return stops_; }
  // Linear natural frequencies of the flexible block at rest (joints at rest), ascending.
  Eigen::VectorXd linear_frequencies_rad_s() const;

  template <class S>
  void positions(const S& q1, const S& q2, const S* eta, S* x, S* y, S* z, bool with_link1, bool with_impact) const;

 private:
  friend class detail::FloatingFrameArm;  // reads the nodes, shapes and matrices it sums once
  Eigen::Vector3d impulse_direction(double theta) const;
  double cubic_force(const double* eta) const { return point_ ? k3_ * eta[modes()] * eta[modes()] * eta[modes()] : 0.0; }
  double cubic_energy(const double* eta) const { return 0.25 * eta[modes()] * cubic_force(eta); }
  const Model& model_;
  std::optional<AbsorberDesign> design_;
  std::vector<ModeShape> shapes_;
  // Points: beam nodes, the tip, two rod points, the impact point (massless), two link-1 points.
  std::vector<double> node_x_, mass_;
  std::vector<double> node_u_, node_du_;  // [point][mode] at the beam nodes, tip and impact point
  std::vector<double> node_C_;            // [point][i][j] = int_0^x u_i' u_j'
  std::vector<double> r_u_, r_du_, r_C_;  // at the absorber joint
  int n_beam_ = 0, i_tip_ = 0, i_rod_ = 0, i_impact_ = 0, i_link1_ = 0, n_points_ = 0;
  double s_rod_[2] = {0, 0};
  Eigen::MatrixXd K_, D_;
  Eigen::VectorXd u_tip_;
  double omega_phi_ = 0, omega_beta_ = 0, k22_ = 0, c22_ = 0, energy_gain_ = 0, link1_extra_inertia_ = 0;
  bool point_ = false;
  double r_m_ = 0, k3_ = 0;  // the absorber's joint (rod) or mass (point) on the beam; the nes spring
  PointAbsorberConstants stops_;  // the end stops (stop_* fields; none by default)
};

}  // namespace absorber
