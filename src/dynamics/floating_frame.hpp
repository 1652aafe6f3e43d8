#pragma once
// The exact model's equations of motion with prescribed joints, from inertia invariants
//. The beam and tip mass enter the kinetic energy only through integrals of the mode
// shapes, computed once: the floating-frame-of-reference "inertia shape integrals" (Shabana,
// Dynamics of Multibody Systems, Ch. 5), here over the very nodes and weights of ExactArm:
//   mu_a = sum m u_a,        mxu_a = sum m x u_a,      Muu_ab = sum m u_a u_b,
//   Mc_ab = sum m C_ab,      Mxc_ab = sum m x C_ab,    P_abc = sum m C_ab u_c,
//   Q_abcd = sum m C_ab C_cd,   C_ab(x) = int_0^x u_a' u_b'  (the foreshortening of eq 23).
// A right-hand side is then O(N^4) products plus the rod's trigonometry, with no loop over nodes.
// The rod is a rigid body (mass m3, first moment m3 rc3, second moment 4/3 m3 rc3^2 along its axis,
// exactly what ExactArm's two Gauss points carry), turned by the beam's exact slope angle and beta.
// A point absorber is the same body with one point at s = w, its stroke along the beam's normal.
// ExactArm (automatic differentiation over every point) stays the oracle: test_floating_frame.cpp.
#include <string>
#include <vector>

#include "dynamics/exact_model.hpp"
#include "dynamics/floating_frame_kernel.hpp"
#include "absorber/model/motion.hpp"

namespace absorber::detail {

struct V3 {
  double x = 0, y = 0, z = 0;
};

class FloatingFrameArm {
 public:
  explicit FloatingFrameArm(const ExactArm& arm);

  int modes() const { return n_; }
  int dofs() const { return n_ + 1; }
  // M(eta), row-major dofs x dofs (joint motion does not enter the flexible block).
  void mass_matrix(const double* eta, double* M) const;
  // The same contract as ExactArm::accelerations.
  bool accelerations(const JointState& j, const double* eta, const double* eta_dot, double pulse_force_N,
                     double* eta_ddot, std::string* error) const;
  // Joints at rest: T + V, as ExactArm::energy.
  double energy(const double* eta, const double* eta_dot) const;
  // Free joints, the same contracts as ExactArm's: chi = (q1, q2, eta); M row-major (dofs + 2)^2
  // (link 1 included; it does not depend on q1); impulse partials over chi.
  bool free_accelerations(const double* chi, const double* chi_dot, const double tau[2], double pulse_force_N,
                          double* chi_ddot, std::string* error) const;
  double free_energy(const double* chi, const double* chi_dot) const;
  // The numbers the right-hand side reads (floating_frame_kernel.hpp), with one lane; point_ and
  // absorber_ as flags. The ensemble packs these per lane.
  ff::FFData data() const;
  void arm_mass_matrix(double q2, const double* eta, double* M) const;
  void impulse_partials(double q2, const double* eta, double* h) const;

 private:
  // M and the generalised forces without stiffness, damping and pulse.
  void assemble(const JointState& j, const double* eta, const double* eta_dot, double* M, double* f) const;
  template <int N>
  bool accelerations_n(const JointState& j, const double* eta, const double* eta_dot, double pulse_force_N,
                       double* eta_ddot, std::string* error) const;
  struct BeamRow {
    double q_pdd = 0, q_ppp = 0, p_pd = 0, p_pd_t = 0, p_pp = 0, p_pp_t = 0;
  };
  template <int N>
  BeamRow beam_row(int a, const double* phi, const double* phid, double* M_row) const;
  template <int N>
  struct RodKinematics {
    V3 P, P_d, e, e_d, JP_conv, Je_conv;
    V3 JP[N + 1], Je[N + 1];
    double m = 0, h = 0, I2 = 0;  // sum m_j, sum m_j s_j, sum m_j s_j^2 over the body's points P + s_j e
  };
  template <int N>
  RodKinematics<N> rod_kinematics(const double* eta, const double* eta_dot) const;
  template <int N>
  void assemble_free_n(const double* chi, const double* chi_dot, double* M, double* f) const;
  template <int N>
  bool free_accelerations_n(const double* chi, const double* chi_dot, const double tau[2], double pulse_force_N,
                            double* chi_ddot, std::string* error) const;
  template <int N>
  void impulse_partials_n(double q2, const double* eta, double* h) const;
  template <int N>
  void assemble_n(const JointState& j, const double* eta, const double* eta_dot, double* M, double* f) const;
  int n_ = 0;
  bool absorber_ = false, point_ = false;
  double k3_ = 0.0;  // the nes's cubic spring
  EndStops<double> stops_{HUGE_VAL, 0.0, 0.0, 0.0};  // the point mass's end stops (none: an infinite gap)
  double l1_ = 0.0;
  std::vector<double> mu_, mxu_, Muu_, Mc_, Mxc_, P_, Q_;
  std::vector<double> imp_u_, imp_C_;        // the impact point (massless): pulse direction
  std::vector<double> r_u_, r_du_, r_C_;     // the rod's joint on the beam
  double r_ = 0.0, rod_m_ = 0.0, rod_h_ = 0.0, rod_I2_ = 0.0;
  double beam_mass_ = 0.0, Sx_ = 0.0, Ixx_ = 0.0;  // sum m, sum m x, sum m x^2 (beam and tip)
  double link1_inertia_ = 0.0;                     // of link 1 about the base joint
  double imp_x_ = 0.0;                             // the impact point's x2
  std::vector<double> K_, D_;                // row-major dofs x dofs
  double dir_x_ = 0.0, dir_y_ = 1.0;
};

}  // namespace absorber::detail
