// ExactArm's own equations of motion, the oracle of the fast kernel (floating_frame.cpp):
// Lagrange's equations from the points' Jacobians and convective accelerations
// (exact_model_kinematics.hpp), with prescribed or free joints, the Lagrange residual, the energy
// and the impact of eq (18).
#include <array>
#include <cmath>

#include "dynamics/exact_model.hpp"
#include "dynamics/exact_model_kinematics.hpp"

namespace absorber {

using exact_ad::Dual;
using exact_ad::Hyper;
using exact_ad::hyper;
using exact_ad::jacobians;
using exact_ad::kMaxCols;
using exact_ad::kMaxPoints;
using exact_ad::Mat;
using exact_ad::Vec;

namespace {

// Solves M a = f for a positive definite M (the mass matrix); false with a message otherwise.
bool solve_positive(const Mat& M, const Vec& f, double* a, std::string* error) {
  const Eigen::LDLT<Mat> ldlt(M);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.vectorD().minCoeff() > 1e-14 * M.diagonal().maxCoeff())) {
    if (error) *error = "the exact model's mass matrix is not positive definite";
    return false;
  }
  Eigen::Map<Eigen::VectorXd>(a, M.rows()) = ldlt.solve(f);
  return true;
}

// M and the right-hand side -sum m J^T a0 of the prescribed-joint equations, assembled straight
// from the dual numbers (no Jacobian matrices: at 2-6 columns their bookkeeping cost more than
// the arithmetic). W = number of flexible coordinates.
template <int W>
void assemble_prescribed(const ExactArm& A, const std::vector<double>& mass, int n_points, const JointState& j,
                         const double* eta, const double* eta_dot, bool impact, Mat& M, Vec& f, Eigen::Vector3d* impact_row,
                         int i_impact) {
  using D = Dual<double, W>;
  std::array<D, kMaxCols> je;
  for (int i = 0; i < W; ++i) {
    je[i] = D(eta[i]);
    je[i].d[i] = 1.0;
  }
  std::array<D, kMaxPoints> x, y, z;
  A.positions(D(j.q1), D(j.q2), je.data(), x.data(), y.data(), z.data(), false, impact);
  std::array<Hyper, kMaxCols> he;
  for (int i = 0; i < W; ++i) he[i] = hyper(eta[i], eta_dot[i], 0.0);
  std::array<Hyper, kMaxPoints> hx, hy, hz;
  A.positions(hyper(j.q1, j.q1_rate, j.q1_acc), hyper(j.q2, j.q2_rate, j.q2_acc), he.data(), hx.data(), hy.data(), hz.data(),
              false, false);
  double m[W][W] = {}, r[W] = {};
  for (int k = 0; k < n_points; ++k) {
    const double mk = mass[k];
    if (!(mk > 0.0)) continue;
    const double ax = hx[k].d[0].d[0], ay = hy[k].d[0].d[0], az = hz[k].d[0].d[0];
    for (int a = 0; a < W; ++a) {
      const double ja_x = mk * x[k].d[a], ja_y = mk * y[k].d[a], ja_z = mk * z[k].d[a];
      r[a] -= ja_x * ax + ja_y * ay + ja_z * az;
      for (int b = a; b < W; ++b) m[a][b] += ja_x * x[k].d[b] + ja_y * y[k].d[b] + ja_z * z[k].d[b];
    }
  }
  M.resize(W, W);
  f.resize(W);
  for (int a = 0; a < W; ++a) {
    f(a) = r[a];
    for (int b = a; b < W; ++b) M(a, b) = M(b, a) = m[a][b];
  }
  if (impact) {
    // The impact point's partial velocities (columns of its Jacobian), for the pulse force.
    for (int a = 0; a < W; ++a) impact_row[a] = Eigen::Vector3d(x[i_impact].d[a], y[i_impact].d[a], z[i_impact].d[a]);
  }
}

}  // namespace

Eigen::Vector3d ExactArm::impulse_direction(double theta) const {
  // The impulse's direction is given in link 2's frame; in the base frame it turns with q1 + q2.
  const ImpactSettings& im = model_.scenario().impact;
  return {std::cos(theta) * im.direction_x2 - std::sin(theta) * im.direction_y2,
          std::sin(theta) * im.direction_x2 + std::cos(theta) * im.direction_y2, 0.0};
}

bool ExactArm::accelerations(const JointState& j, const double* eta, const double* eta_dot, double pulse_force_N,
                             double* eta_ddot, std::string* error) const {
  const int n = dofs();
  const bool pulse = pulse_force_N != 0.0;
  Mat M;
  Vec f;
  std::array<Eigen::Vector3d, kMaxCols> impact_cols;
  switch (n) {
#define ABSORBER_ASSEMBLE(W)                                                                                             \
  case W:                                                                                                                \
    assemble_prescribed<W>(*this, mass_, n_points_, j, eta, eta_dot, pulse, M, f, impact_cols.data(), i_impact_);        \
    break;
    ABSORBER_ASSEMBLE(2)
    ABSORBER_ASSEMBLE(3)
    ABSORBER_ASSEMBLE(4)
    ABSORBER_ASSEMBLE(5)
    ABSORBER_ASSEMBLE(6)
#undef ABSORBER_ASSEMBLE
    default:
      if (error) *error = "unsupported number of modes";
      return false;
  }
  Eigen::Map<const Eigen::VectorXd> e(eta, n), ed(eta_dot, n);
  f -= K_ * e + D_ * ed;
  f(n - 1) -= cubic_force(eta);
  if (pulse) {
    const Eigen::Vector3d d = impulse_direction(j.q1 + j.q2);
    for (int a = 0; a < n; ++a) f(a) += pulse_force_N * impact_cols[a].dot(d);
  }
  if (!design_) {
    M.row(n - 1).setZero();
    M.col(n - 1).setZero();
    M(n - 1, n - 1) = 1.0;
    f(n - 1) = 0.0;
  }
  return solve_positive(M, f, eta_ddot, error);
}

bool ExactArm::free_accelerations(const double* chi, const double* chi_dot, const double tau[2], double pulse_force_N,
                                  double* chi_ddot, std::string* error) const {
  const int n = dofs(), m = n + 2;
  const double* eta = chi + 2;
  std::array<Mat, kMaxPoints> J;
  jacobians(*this, n_points_, chi[0], chi[1], eta, true, true, pulse_force_N != 0.0, J.data());
  std::array<Hyper, kMaxCols> he;
  for (int i = 0; i < n; ++i) he[i] = hyper(eta[i], chi_dot[2 + i], 0.0);
  std::array<Hyper, kMaxPoints> x, y, z;
  positions(hyper(chi[0], chi_dot[0], 0.0), hyper(chi[1], chi_dot[1], 0.0), he.data(), x.data(), y.data(), z.data(), true,
            false);
  Mat M = Mat::Zero(m, m);
  Vec f = Vec::Zero(m);
  for (int k = 0; k < n_points_; ++k) {
    if (!(mass_[k] > 0.0)) continue;
    const Eigen::Vector3d a0(x[k].d[0].d[0], y[k].d[0].d[0], z[k].d[0].d[0]);
    M.noalias() += mass_[k] * J[k].transpose() * J[k];
    f.noalias() -= mass_[k] * J[k].transpose() * a0;
  }
  M(0, 0) += link1_extra_inertia_;
  Eigen::Map<const Eigen::VectorXd> e(eta, n), ed(chi_dot + 2, n);
  f.tail(n) -= K_ * e + D_ * ed;
  f(m - 1) -= cubic_force(eta);
  f(0) += tau[0];
  f(1) += tau[1];
  if (pulse_force_N != 0.0) f.noalias() += pulse_force_N * J[i_impact_].transpose() * impulse_direction(chi[0] + chi[1]);
  if (!design_) {
    M.row(m - 1).setZero();
    M.col(m - 1).setZero();
    M(m - 1, m - 1) = 1.0;
    f(m - 1) = 0.0;
  }
  return solve_positive(M, f, chi_ddot, error);
}

double ExactArm::free_energy(const double* chi, const double* chi_dot) const {
  const int n = dofs(), m = n + 2;
  Eigen::Map<const Eigen::VectorXd> v(chi_dot, m), e(chi + 2, n);
  Eigen::VectorXd w = v;
  Eigen::MatrixXd Kn = K_;
  if (!design_) {
    w(m - 1) = 0.0;
    Kn(n - 1, n - 1) = 0.0;
  }
  return 0.5 * w.dot(arm_mass_matrix(chi[0], chi[1], chi + 2) * w) + 0.5 * e.dot(Kn * e) + cubic_energy(chi + 2);
}

Eigen::VectorXd ExactArm::residual(const JointState& j, const double* eta, const double* eta_dot,
                                   const double* eta_ddot) const {
  const int n = dofs();
  std::array<Mat, kMaxPoints> J;
  jacobians(*this, n_points_, j.q1, j.q2, eta, false, false, false, J.data());
  std::array<Hyper, kMaxCols> he;
  for (int i = 0; i < n; ++i) he[i] = hyper(eta[i], eta_dot[i], 0.0);
  std::array<Hyper, kMaxPoints> x, y, z;
  positions(hyper(j.q1, j.q1_rate, j.q1_acc), hyper(j.q2, j.q2_rate, j.q2_acc), he.data(), x.data(), y.data(), z.data(),
            false, false);
  Eigen::Map<const Eigen::VectorXd> e(eta, n), edd(eta_ddot, n);
  Eigen::VectorXd r = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < n_points_; ++k) {
    if (!(mass_[k] > 0.0)) continue;
    const Eigen::Vector3d a0(x[k].d[0].d[0], y[k].d[0].d[0], z[k].d[0].d[0]);
    r += mass_[k] * J[k].transpose() * (J[k] * edd + a0);
  }
  Eigen::MatrixXd Kn = K_;
  if (!design_) Kn(n - 1, n - 1) = 0.0;
  r += Kn * e;
  r(n - 1) += cubic_force(eta);
  return r;
}

Eigen::VectorXd ExactArm::impulse_partials(double q1, double q2, const double* eta) const {
  std::array<Mat, kMaxPoints> J;
  jacobians(*this, n_points_, q1, q2, eta, true, true, true, J.data());
  return J[i_impact_].transpose() * impulse_direction(q1 + q2);
}

ImpactOutcome ExactArm::apply_impact(const JointState& j, const double* eta, double* eta_dot) const {
  const ImpactSettings& im = model_.scenario().impact;
  const int n = dofs();
  ImpactOutcome out;
  out.mode = im.mode;
  out.impulse_N_s = im.mass_kg * model_.impact_speed_m_s();
  out.h = out.impulse_N_s * impulse_partials(j.q1, j.q2, eta);
  if (im.mode == ImpactMode::Pulse) return out;
  Eigen::VectorXd d;
  if (im.mode == ImpactMode::JointsLocked) {
    d = flexible_mass_matrix(eta).ldlt().solve(out.h.tail(n));
  } else {
    const Eigen::VectorXd dchi = arm_mass_matrix(j.q1, j.q2, eta).ldlt().solve(out.h);
    out.dq1_rate_rad_s = dchi(0);
    out.dq2_rate_rad_s = dchi(1);
    d = dchi.tail(n);
  }
  if (!design_) d(n - 1) = 0.0;
  for (int i = 0; i < n; ++i) eta_dot[i] += d(i);
  out.dphi_rate_m_s = u_tip_.dot(d.head(modes()));
  out.dbeta_rate_rad_s = d(n - 1);
  return out;
}

double ExactArm::energy(const double* eta, const double* eta_dot) const {
  const int n = dofs();
  Eigen::Map<const Eigen::VectorXd> e(eta, n), ed(eta_dot, n);
  Eigen::MatrixXd Kn = K_;
  if (!design_) Kn(n - 1, n - 1) = 0.0;
  Eigen::VectorXd v = ed;
  if (!design_) v(n - 1) = 0.0;
  return 0.5 * v.dot(flexible_mass_matrix(eta) * v) + 0.5 * e.dot(Kn * e) + cubic_energy(eta);
}

}  // namespace absorber
