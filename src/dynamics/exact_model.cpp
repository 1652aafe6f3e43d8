#include "dynamics/exact_model.hpp"

#include <array>
#include <cmath>
#include <sstream>

#include "absorber/model/absorber_family.hpp"

namespace absorber {

namespace {

// Forward-mode dual number with N directions over the scalar T (double, or a dual itself for
// second derivatives).
template <class T, int N>
struct Dual {
  T v{};
  std::array<T, N> d{};
  Dual() = default;
  Dual(double c) : v(c) {  // NOLINT: constants mix with duals
    for (auto& x : d) x = T(0.0);
  }
};
template <class T, int N>
Dual<T, N> operator+(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r;
  r.v = a.v + b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
  return r;
}
template <class T, int N>
Dual<T, N> operator-(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r;
  r.v = a.v - b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
  return r;
}
template <class T, int N>
Dual<T, N> operator-(const Dual<T, N>& a) {
  Dual<T, N> r;
  r.v = -a.v;
  for (int i = 0; i < N; ++i) r.d[i] = -a.d[i];
  return r;
}
template <class T, int N>
Dual<T, N> operator*(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r;
  r.v = a.v * b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  return r;
}
template <class T, int N>
Dual<T, N> operator*(double a, const Dual<T, N>& b) {
  Dual<T, N> r;
  r.v = a * b.v;
  for (int i = 0; i < N; ++i) r.d[i] = a * b.d[i];
  return r;
}
template <class T, int N>
Dual<T, N> operator+(double a, const Dual<T, N>& b) {
  Dual<T, N> r = b;
  r.v = a + b.v;
  return r;
}
template <class T, int N>
Dual<T, N> operator/(const Dual<T, N>& a, const Dual<T, N>& b) {
  Dual<T, N> r;
  r.v = a.v / b.v;
  for (int i = 0; i < N; ++i) r.d[i] = (a.d[i] - r.v * b.d[i]) / b.v;
  return r;
}
template <class T, int N>
Dual<T, N> sin(const Dual<T, N>& a) {
  using std::cos;
  using std::sin;
  Dual<T, N> r;
  r.v = sin(a.v);
  const T c = cos(a.v);
  for (int i = 0; i < N; ++i) r.d[i] = c * a.d[i];
  return r;
}
template <class T, int N>
Dual<T, N> cos(const Dual<T, N>& a) {
  using std::cos;
  using std::sin;
  Dual<T, N> r;
  r.v = cos(a.v);
  const T s = -sin(a.v);
  for (int i = 0; i < N; ++i) r.d[i] = s * a.d[i];
  return r;
}
template <class T, int N>
Dual<T, N> sqrt(const Dual<T, N>& a) {
  using std::sqrt;
  Dual<T, N> r;
  r.v = sqrt(a.v);
  const T h = 0.5 / r.v;
  for (int i = 0; i < N; ++i) r.d[i] = h * a.d[i];
  return r;
}
// double op dual where T = dual: route through T
template <class T, int N>
Dual<T, N> operator/(double a, const Dual<T, N>& b) {
  return Dual<T, N>(a) / b;
}


constexpr int kMaxCols = 2 + ExactArm::kMaxModes + 1;
constexpr int kMaxPoints = 48;
using Hyper = Dual<Dual<double, 1>, 1>;  // second directional derivative
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCols, kMaxCols>;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxCols, 1>;

Hyper hyper(double x, double xd, double xdd) {
  Hyper h;
  h.v.v = x;
  h.v.d[0] = xd;
  h.d[0].v = xd;
  h.d[0].d[0] = xdd;
  return h;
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
  auto C = [&](double x, int i, int j) {
    return integrate(fine, 0.0, x, [&](double z) { return shapes_[i].du(z) * shapes_[j].du(z); });
  };
  node_u_.resize((n_beam_ + 2) * N);
  node_du_.resize((n_beam_ + 2) * N);
  node_C_.resize((n_beam_ + 2) * N * N);
  for (int k = 0; k < n_beam_ + 2; ++k)
    for (int i = 0; i < N; ++i) {
      node_u_[k * N + i] = shapes_[i].u(node_x_[k]);
      node_du_[k * N + i] = shapes_[i].du(node_x_[k]);
      for (int j = 0; j < N; ++j) node_C_[(k * N + i) * N + j] = C(node_x_[k], i, j);
    }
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
  if (design_) {
    const double r = r_m_;
    r_u_.resize(N);
    r_du_.resize(N);
    r_C_.resize(N * N);
    for (int i = 0; i < N; ++i) {
      r_u_[i] = shapes_[i].u(r);
      r_du_[i] = shapes_[i].du(r);
      for (int j = 0; j < N; ++j) r_C_[i * N + j] = C(r, i, j);
    }
  }
  if (design_ && !point_) {
    const double rc = design_->rc3_m;
    s_rod_[0] = rc * (1.0 - 1.0 / std::sqrt(3.0));
    s_rod_[1] = rc * (1.0 + 1.0 / std::sqrt(3.0));
    mass_[i_rod_] = mass_[i_rod_ + 1] = 0.5 * design_->m3_kg;
    c22_ = design_->c2_N_m_s_per_rad;
  }

  // Stiffness: strain energy of the beam (docs/model.md), and the absorber spring.
  const double EI = a.flexural_rigidity_N_m2();
  K_ = Eigen::MatrixXd::Zero(dofs(), dofs());
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j)
      K_(i, j) = EI * integrate(fine, 0.0, L, [&](double x) { return shapes_[i].d2u(x) * shapes_[j].d2u(x); });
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

template <class S>
void ExactArm::positions(const S& q1, const S& q2, const S* eta, S* x, S* y, S* z, bool with_link1,
                         bool with_impact) const {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const int N = modes();
  const double l1 = model_.scenario().arm.l1_m;
  const S th = q1 + q2;
  const S c1 = cos(q1), s1 = sin(q1), c = cos(th), s = sin(th);
  const S ox = l1 * c1, oy = l1 * s1;
  auto place = [&](int k, const S& X, const S& Y, const S& Z) {
    x[k] = ox + c * X - s * Y;
    y[k] = oy + s * X + c * Y;
    z[k] = Z;
  };
  // Beam point at x: (x + v, delta), v = -1/2 sum C_ij phi_i phi_j (eq 23), delta = sum u_i phi_i.
  auto beam_point = [&](const double* u, const double* Cm, double x0, S& X, S& Y) {
    S delta(0.0), v(0.0);
    for (int i = 0; i < N; ++i) {
      delta = delta + u[i] * eta[i];
      for (int j = 0; j < N; ++j) v = v + (-0.5 * Cm[i * N + j]) * (eta[i] * eta[j]);
    }
    X = x0 + v;
    Y = delta;
  };
  // The massless impact point only where its partial velocities are needed (eq 18, the pulse).
  const int beam_points = with_link1 || with_impact ? n_beam_ + 2 : n_beam_ + 1;
  for (int k = 0; k < beam_points; ++k) {
    S X, Y;
    beam_point(&node_u_[k * N], &node_C_[k * N * N], node_x_[k], X, Y);
    place(k, X, Y, S(0.0));
  }
  if (beam_points == n_beam_ + 1) x[i_impact_] = y[i_impact_] = z[i_impact_] = S(0.0);
  if (design_) {
    S X, Y, slope(0.0);
    beam_point(r_u_.data(), r_C_.data(), r_m_, X, Y);
    for (int i = 0; i < N; ++i) slope = slope + r_du_[i] * eta[i];
    // Exact tangent of the inextensible beam: (1 + v', delta') with v' = -delta'^2 / 2.
    const S one = 1.0 + (-0.5) * (slope * slope);
    const S norm = sqrt(one * one + slope * slope);
    const S ca = one / norm, sa = slope / norm;
    if (point_) {  // the mass at its stroke w along the beam's normal (-sin alpha, cos alpha)
      place(i_rod_, X + eta[N] * (-sa), Y + eta[N] * ca, S(0.0));
      x[i_rod_ + 1] = y[i_rod_ + 1] = z[i_rod_ + 1] = S(0.0);
    } else {
      const S cb = cos(eta[N]), sb = sin(eta[N]);
      for (int j = 0; j < 2; ++j) {
        // Rod along the beam's normal at beta = 0, turned by beta about the beam's tangent.
        const S along = s_rod_[j] * cb;
        place(i_rod_ + j, X + along * (-sa), Y + along * ca, s_rod_[j] * sb);
      }
    }
  } else {
    for (int j = 0; j < 2; ++j) x[i_rod_ + j] = y[i_rod_ + j] = z[i_rod_ + j] = S(0.0);
  }
  for (int j = 0; j < 2; ++j) {
    if (with_link1) {
      const double t = 0.5 * l1 * (1.0 + (j == 0 ? -1.0 : 1.0) / std::sqrt(3.0));
      x[i_link1_ + j] = t * c1;
      y[i_link1_ + j] = t * s1;
    } else {
      x[i_link1_ + j] = y[i_link1_ + j] = S(0.0);
    }
    z[i_link1_ + j] = S(0.0);
  }
}

namespace {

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

}  // namespace

Eigen::Vector3d ExactArm::impulse_direction(double theta) const {
  // The impulse's direction is given in link 2's frame; in the base frame it turns with q1 + q2.
  const ImpactSettings& im = model_.scenario().impact;
  return {std::cos(theta) * im.direction_x2 - std::sin(theta) * im.direction_y2,
          std::sin(theta) * im.direction_x2 + std::cos(theta) * im.direction_y2, 0.0};
}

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

namespace {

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

double ExactArm::tip_deflection(const double* eta) const {
  return u_tip_.dot(Eigen::Map<const Eigen::VectorXd>(eta, modes()));
}
double ExactArm::tip_rate(const double* eta_dot) const { return tip_deflection(eta_dot); }

double ExactArm::energy(const double* eta, const double* eta_dot) const {
  const int n = dofs();
  Eigen::Map<const Eigen::VectorXd> e(eta, n), ed(eta_dot, n);
  Eigen::MatrixXd Kn = K_;
  if (!design_) Kn(n - 1, n - 1) = 0.0;
  Eigen::VectorXd v = ed;
  if (!design_) v(n - 1) = 0.0;
  return 0.5 * v.dot(flexible_mass_matrix(eta) * v) + 0.5 * e.dot(Kn * e) + cubic_energy(eta);
}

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
