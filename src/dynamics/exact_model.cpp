// ExactArm's construction: the points (beam nodes, tip, absorber, link 1) with their masses and
// mode-shape values, the stiffness and damping, the tuning at rest, and the mass matrices from the
// points' Jacobians. The oracle's equations of motion are in exact_model_equations.cpp.
#include "dynamics/exact_model.hpp"

#include <array>
#include <cmath>

#include "absorber/model/absorber_family.hpp"
#include "dynamics/exact_model_kinematics.hpp"

namespace absorber {

using exact_ad::jacobians;
using exact_ad::kMaxPoints;
using exact_ad::Mat;

namespace {

// The mode shapes at the points xs: values and slopes ([point][mode]) and C ([point][i][j] =
// int_0^x u_i' u_j', on the model's fine rule).
void shape_tables(const GaussLegendreRule& fine, const std::vector<ModeShape>& shapes, const std::vector<double>& xs,
                  std::vector<double>& u, std::vector<double>& du, std::vector<double>& C) {
  const int N = static_cast<int>(shapes.size()), n = static_cast<int>(xs.size());
  auto c = [&](double x, int i, int j) {
    return integrate(fine, 0.0, x, [&](double z) { return shapes[i].du(z) * shapes[j].du(z); });
  };
  u.resize(n * N);
  du.resize(n * N);
  C.resize(n * N * N);
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < N; ++i) {
      u[k * N + i] = shapes[i].u(xs[k]);
      du[k * N + i] = shapes[i].du(xs[k]);
      for (int j = 0; j < N; ++j) C[(k * N + i) * N + j] = c(xs[k], i, j);
    }
}

// The beam's stiffness from its strain energy (docs/model.md): EI int_0^L u_i'' u_j'', in the
// top-left N x N block of a dofs x dofs matrix.
Eigen::MatrixXd beam_stiffness(const GaussLegendreRule& fine, const std::vector<ModeShape>& shapes, double EI, double L, int dofs) {
  const int N = static_cast<int>(shapes.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(dofs, dofs);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j)
      K(i, j) = EI * integrate(fine, 0.0, L, [&](double x) { return shapes[i].d2u(x) * shapes[j].d2u(x); });
  return K;
}

}  // namespace

ExactArm::ExactArm(const Model& model, const std::optional<AbsorberDesign>& design) : model_(model), design_(design) {
  const Scenario& s = model.scenario();
  const ArmParameters& a = s.arm;
  const int N = s.modes;
  const double L = a.l2_m, rho2 = a.mass_per_length_kg_m(), mu = a.tip_mass_kg / (rho2 * L);
  for (int i = 1; i <= N; ++i) shapes_.emplace_back(s.mode_shape, L, mu, i);

  // Beam nodes: enough Gauss points for products of two mode shapes (frequencies up to lambda_N).
  const GaussLegendreRule beam = gauss_legendre(4 + 6 * N);
  n_beam_ = static_cast<int>(beam.nodes.size());
  i_tip_ = n_beam_;
  i_impact_ = n_beam_ + 1;
  i_rod_ = n_beam_ + 2;
  i_link1_ = n_beam_ + 4;
  n_points_ = n_beam_ + 6;
  node_x_.resize(n_beam_ + 2);
  mass_.assign(n_points_, 0.0);
  for (int k = 0; k < n_beam_; ++k) {
    node_x_[k] = 0.5 * L * (1.0 + beam.nodes[k]);
    mass_[k] = rho2 * 0.5 * L * beam.weights[k];
  }
  node_x_[i_tip_] = L;
  mass_[i_tip_] = a.tip_mass_kg;
  node_x_[i_impact_] = model.impact_position_m();  // massless: only its partial velocities are used
  const GaussLegendreRule& fine = model.rule();
  shape_tables(fine, shapes_, node_x_, node_u_, node_du_, node_C_);
  // Link 1 as a rigid rod: two Gauss points of half its mass each (exact kinetic energy), plus its
  // section's own inertia about z (used only in the full eq 18).
  const double m1 = a.link1_mass_kg();
  mass_[i_link1_] = mass_[i_link1_ + 1] = 0.5 * m1;
  link1_extra_inertia_ = m1 * a.s1_m * a.s1_m / 12.0;

  std::optional<PointAbsorberConstants> point;
  if (design_) point = point_constants_of(model, *design_);
  if (point) {
    point_ = true;
    r_m_ = point->r_m;
    mass_[i_rod_] = point->m_kg;  // one point; the second rod point stays massless
    c22_ = point->c_N_s_per_m;
    k3_ = point->k3_N_per_m3;
    stops_ = *point;
  } else if (design_) {
    r_m_ = design_->r_m;
  }
  if (design_) shape_tables(fine, shapes_, {r_m_}, r_u_, r_du_, r_C_);
  if (design_ && !point_) {
    const double rc = design_->rc3_m;
    s_rod_[0] = rc * (1.0 - 1.0 / std::sqrt(3.0));
    s_rod_[1] = rc * (1.0 + 1.0 / std::sqrt(3.0));
    mass_[i_rod_] = mass_[i_rod_ + 1] = 0.5 * design_->m3_kg;
    c22_ = design_->c2_N_m_s_per_rad;
  }

  // Stiffness: strain energy of the beam (docs/model.md), and the absorber spring.
  K_ = beam_stiffness(fine, shapes_, a.flexural_rigidity_N_m2(), L, dofs());
  u_tip_ = Eigen::VectorXd::Zero(N);
  for (int i = 0; i < N; ++i) u_tip_(i) = shapes_[i].u(L);

  // Linear frequencies at rest; 2:1 tuning to this model's own first link frequency.
  std::vector<double> zero(dofs(), 0.0);
  const Eigen::MatrixXd M0 = flexible_mass_matrix(zero.data());
  const Eigen::MatrixXd Kp = K_.topLeftCorner(N, N);
  Eigen::MatrixXd Mp = M0.topLeftCorner(N, N);
  // A point absorber is tuned to the arm without it (absorber_family.hpp): at rest its mass moves
  // with the beam point, u_a(r) per mode, which is what it adds to the link's block.
  if (point) Mp -= point->m_kg * Eigen::Map<const Eigen::VectorXd>(r_u_.data(), N) * Eigen::Map<const Eigen::VectorXd>(r_u_.data(), N).transpose();
  omega_phi_ = std::sqrt(Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(Kp, Mp).eigenvalues()(0));
  if (point) {
    K_(N, N) = point->k_N_per_m;  // 0 for the nes: its spring is cubic_force()
    omega_beta_ = point->omega_absorber_rad_s > 0.0 ? point->omega_absorber_rad_s : omega_phi_;
  } else if (design_) {
    const double m22 = M0(N, N);
    if (s.absorber.tuning == TuningKind::FrequencyRatio)
      k22_ = m22 * std::pow(omega_phi_ / s.absorber.frequency_ratio, 2);
    else
      k22_ = s.absorber.k22_N_m_per_rad;
    K_(N, N) = k22_;
    omega_beta_ = std::sqrt(k22_ / m22);
  } else {
    K_(N, N) = 1.0;  // beta is a dummy coordinate without the absorber
  }
  D_ = Eigen::MatrixXd::Zero(dofs(), dofs());
  for (int i = 0; i < N; ++i) D_(i, i) = 2.0 * a.damping_ratio(i) * std::sqrt(K_(i, i) * M0(i, i));
  D_(N, N) = c22_;
  energy_gain_ = u_tip_.dot(Kp.ldlt().solve(u_tip_));
}

namespace exact_ad {

// Jacobians of every point: columns (q1, q2, eta) when `joints`, else eta only. W is the number
// of columns, fixed at compile time so that a one-mode model carries 2 derivatives, not 8.
template <int W>
void jacobians_w(const ExactArm& A, int n_points, double q1, double q2, const double* eta, bool joints, bool link1,
                 bool impact, Mat* J) {
  using D = Dual<double, W>;
  const int n = A.dofs(), off = joints ? 2 : 0, cols = n + off;
  D jq1(q1), jq2(q2);
  if (joints) {
    jq1.d[0] = 1.0;
    jq2.d[1] = 1.0;
  }
  std::array<D, kMaxCols> je;
  for (int i = 0; i < n; ++i) {
    je[i] = D(eta[i]);
    je[i].d[off + i] = 1.0;
  }
  std::array<D, kMaxPoints> x, y, z;
  A.positions(jq1, jq2, je.data(), x.data(), y.data(), z.data(), link1, impact);
  for (int k = 0; k < n_points; ++k) {
    J[k].resize(3, cols);
    for (int c = 0; c < cols; ++c) {
      J[k](0, c) = x[k].d[c];
      J[k](1, c) = y[k].d[c];
      J[k](2, c) = z[k].d[c];
    }
  }
}

void jacobians(const ExactArm& A, int n_points, double q1, double q2, const double* eta, bool joints, bool link1,
               bool impact, Mat* J) {
  switch (A.dofs() + (joints ? 2 : 0)) {
    case 2: return jacobians_w<2>(A, n_points, q1, q2, eta, joints, link1, impact, J);
    case 3: return jacobians_w<3>(A, n_points, q1, q2, eta, joints, link1, impact, J);
    case 4: return jacobians_w<4>(A, n_points, q1, q2, eta, joints, link1, impact, J);
    case 5: return jacobians_w<5>(A, n_points, q1, q2, eta, joints, link1, impact, J);
    case 6: return jacobians_w<6>(A, n_points, q1, q2, eta, joints, link1, impact, J);
    case 7: return jacobians_w<7>(A, n_points, q1, q2, eta, joints, link1, impact, J);
    default: return jacobians_w<kMaxCols>(A, n_points, q1, q2, eta, joints, link1, impact, J);
  }
}

}  // namespace exact_ad

Eigen::MatrixXd ExactArm::flexible_mass_matrix(const double* eta) const {
  std::array<Mat, kMaxPoints> J;
  jacobians(*this, n_points_, 0.0, 0.0, eta, false, false, false, J.data());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(dofs(), dofs());
  for (int k = 0; k < n_points_; ++k)
    if (mass_[k] > 0.0) M += mass_[k] * J[k].transpose() * J[k];
  if (!design_) M(dofs() - 1, dofs() - 1) = 1.0;
  return M;
}

Eigen::MatrixXd ExactArm::arm_mass_matrix(double q1, double q2, const double* eta) const {
  std::array<Mat, kMaxPoints> J;
  jacobians(*this, n_points_, q1, q2, eta, true, true, true, J.data());
  const int n = dofs() + 2;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n_points_; ++k)
    if (mass_[k] > 0.0) M += mass_[k] * J[k].transpose() * J[k];
  M(0, 0) += link1_extra_inertia_;
  if (!design_) M(n - 1, n - 1) = 1.0;
  return M;
}

double ExactArm::tip_deflection(const double* eta) const {
  return u_tip_.dot(Eigen::Map<const Eigen::VectorXd>(eta, modes()));
}
double ExactArm::tip_rate(const double* eta_dot) const { return tip_deflection(eta_dot); }

double ExactArm::tip_amplitude_for_energy(double e) const { return std::sqrt(2.0 * std::max(e, 0.0) * energy_gain_); }

Eigen::VectorXd ExactArm::linear_frequencies_rad_s() const {
  std::vector<double> zero(dofs(), 0.0);
  const Eigen::MatrixXd M0 = flexible_mass_matrix(zero.data());
  const int n = design_ ? dofs() : modes();
  const Eigen::VectorXd l =
      Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(K_.topLeftCorner(n, n), M0.topLeftCorner(n, n)).eigenvalues();
  return l.cwiseSqrt();
}

}  // namespace absorber
