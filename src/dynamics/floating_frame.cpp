#include "dynamics/floating_frame.hpp"

#include <cmath>

#include "core/fast_trig.hpp"

namespace absorber::detail {

namespace {
constexpr int kMax = ExactArm::kMaxModes + 1;

inline double dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator*(double s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
// The frame's rotation rate turns in-plane vectors: S v = (-v_y, v_x, 0); S^2 = -(in-plane part).
inline V3 S(const V3& v) { return {-v.y, v.x, 0.0}; }
inline V3 planar(const V3& v) { return {v.x, v.y, 0.0}; }

// Cholesky of the (symmetric positive definite) mass matrix, in place; false if not definite.
template <int n>
bool solve_spd(double* M, double* f) {
  double dmax = 0.0;
  for (int i = 0; i < n; ++i) dmax = std::max(dmax, M[i * n + i]);
  for (int k = 0; k < n; ++k) {
    double d = M[k * n + k];
    for (int p = 0; p < k; ++p) d -= M[k * n + p] * M[k * n + p];
    if (!(d > 1e-14 * dmax)) return false;
    d = std::sqrt(d);
    M[k * n + k] = d;
    for (int i = k + 1; i < n; ++i) {
      double s = M[i * n + k];
      for (int p = 0; p < k; ++p) s -= M[i * n + p] * M[k * n + p];
      M[i * n + k] = s / d;
    }
  }
  for (int i = 0; i < n; ++i) {  // L y = f
    double s = f[i];
    for (int p = 0; p < i; ++p) s -= M[i * n + p] * f[p];
    f[i] = s / M[i * n + i];
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = y
    double s = f[i];
    for (int p = i + 1; p < n; ++p) s -= M[p * n + i] * f[p];
    f[i] = s / M[i * n + i];
  }
  return true;
}
}  // namespace

FloatingFrameArm::FloatingFrameArm(const ExactArm& A) {
  const int N = A.modes();
  n_ = N;
  absorber_ = A.has_absorber();
  point_ = A.point_absorber();
  k3_ = A.k3_;
  stops_ = {A.stops_.stop_gap_m, A.stops_.stop_stiffness_N_per_m, A.stops_.stop_damping_N_s_per_m,
            A.stops_.stop_rate_limit_1_per_s};
  l1_ = A.model_.scenario().arm.l1_m;
  mu_.assign(N, 0.0);
  mxu_.assign(N, 0.0);
  Muu_.assign(N * N, 0.0);
  Mc_.assign(N * N, 0.0);
  Mxc_.assign(N * N, 0.0);
  P_.assign(N * N * N, 0.0);
  Q_.assign(N * N * N * N, 0.0);
  // The beam's Gauss nodes and the tip mass: the points with mass of ExactArm's beam.
  for (int k = 0; k <= A.i_tip_; ++k) {
    const double m = A.mass_[k], x = A.node_x_[k];
    const double* u = &A.node_u_[k * N];
    const double* C = &A.node_C_[k * N * N];
    beam_mass_ += m;
    Sx_ += m * x;
    Ixx_ += m * x * x;
    for (int a = 0; a < N; ++a) {
      mu_[a] += m * u[a];
      mxu_[a] += m * x * u[a];
      for (int b = 0; b < N; ++b) {
        Muu_[a * N + b] += m * u[a] * u[b];
        Mc_[a * N + b] += m * C[a * N + b];
        Mxc_[a * N + b] += m * x * C[a * N + b];
        for (int c = 0; c < N; ++c) {
          P_[(a * N + b) * N + c] += m * C[a * N + b] * u[c];
          for (int d = 0; d < N; ++d) Q_[((a * N + b) * N + c) * N + d] += m * C[a * N + b] * C[c * N + d];
        }
      }
    }
  }
  imp_x_ = A.node_x_[A.i_impact_];
  for (int j = 0; j < 2; ++j) {
    const double t = 0.5 * l1_ * (1.0 + (j == 0 ? -1.0 : 1.0) / std::sqrt(3.0));  // ExactArm's link-1 points
    link1_inertia_ += A.mass_[A.i_link1_ + j] * t * t;
  }
  link1_inertia_ += A.link1_extra_inertia_;
  imp_u_.assign(&A.node_u_[A.i_impact_ * N], &A.node_u_[A.i_impact_ * N] + N);
  imp_C_.assign(&A.node_C_[A.i_impact_ * N * N], &A.node_C_[A.i_impact_ * N * N] + N * N);
  if (absorber_) {
    r_u_ = A.r_u_;
    r_du_ = A.r_du_;
    r_C_ = A.r_C_;
    r_ = A.r_m_;
    for (int j = 0; j < 2; ++j) {
      const double m = A.mass_[A.i_rod_ + j], s = A.s_rod_[j];
      rod_m_ += m;
      rod_h_ += m * s;
      rod_I2_ += m * s * s;
    }
  }
  const int W = dofs();
  K_.assign(W * W, 0.0);
  D_.assign(W * W, 0.0);
  for (int a = 0; a < W; ++a)
    for (int b = 0; b < W; ++b) {
      K_[a * W + b] = A.K_(a, b);
      D_[a * W + b] = A.D_(a, b);
    }
  const ImpactSettings& im = A.model_.scenario().impact;
  dir_x_ = im.direction_x2;
  dir_y_ = im.direction_y2;
}

void FloatingFrameArm::assemble(const JointState& j, const double* eta, const double* eta_dot, double* M,
                                double* f) const {
  switch (n_) {  // the mode count fixed at compile time: the small loops unroll
    case 1: return assemble_n<1>(j, eta, eta_dot, M, f);
    case 2: return assemble_n<2>(j, eta, eta_dot, M, f);
    case 3: return assemble_n<3>(j, eta, eta_dot, M, f);
    case 4: return assemble_n<4>(j, eta, eta_dot, M, f);
    default: return assemble_n<5>(j, eta, eta_dot, M, f);
  }
}

// Row a of the beam's sums: the contractions of P and Q with phi and phi' that its forces need, and
// its mass-matrix row sum_bd Q_abcd phi_b phi_d + Muu_ac added into M_row[c].
template <int N>
FloatingFrameArm::BeamRow FloatingFrameArm::beam_row(int a, const double* phi, const double* phid, double* M_row) const {
  BeamRow r;
  for (int b = 0; b < N; ++b) {
    for (int c = 0; c < N; ++c) {
      const double Pabc = P_[(a * N + b) * N + c], Pbca = P_[(b * N + c) * N + a];
      r.p_pd += Pabc * phi[b] * phid[c];
      r.p_pd_t += Pbca * phi[b] * phid[c];
      r.p_pp += Pabc * phi[b] * phi[c];
      r.p_pp_t += Pbca * phi[b] * phi[c];
      for (int d = 0; d < N; ++d) {
        const double Qabcd = Q_[((a * N + b) * N + c) * N + d];
        r.q_pdd += Qabcd * phi[b] * phid[c] * phid[d];
        r.q_ppp += Qabcd * phi[b] * phi[c] * phi[d];
        M_row[c] += Qabcd * phi[b] * phi[d];
      }
    }
    M_row[b] += Muu_[a * N + b];
  }
  return r;
}

template <int N>
void FloatingFrameArm::assemble_n(const JointState& j, const double* eta, const double* eta_dot, double* M,
                                  double* f) const {
  constexpr int W = N + 1;
  const double* phi = eta;
  const double* phid = eta_dot;
  const double th_d = j.q1_rate + j.q2_rate, th_dd = j.q1_acc + j.q2_acc;
  double s2, c2;
  sincos_fast(j.q2, &s2, &c2);
  // Acceleration of link 2's origin (the end of link 1) in link 2's frame.
  const V3 g0{l1_ * (j.q1_acc * s2 - j.q1_rate * j.q1_rate * c2), l1_ * (j.q1_acc * c2 + j.q1_rate * j.q1_rate * s2), 0.0};
  for (int i = 0; i < W * W; ++i) M[i] = 0.0;
  for (int i = 0; i < W; ++i) f[i] = 0.0;

  // Beam and tip: J_a = (-(C phi)_a, u_a) at each point; the sums over points are the invariants.
  double Mc_phi[N] = {}, Mxc_phi[N] = {}, Muu_phi[N] = {};
  for (int a = 0; a < N; ++a)
    for (int b = 0; b < N; ++b) {
      Mc_phi[a] += Mc_[a * N + b] * phi[b];
      Mxc_phi[a] += Mxc_[a * N + b] * phi[b];
      Muu_phi[a] += Muu_[a * N + b] * phi[b];
    }
  for (int a = 0; a < N; ++a) {
    const BeamRow r = beam_row<N>(a, phi, phid, &M[a * W]);
    const double q_pdd = r.q_pdd, q_ppp = r.q_ppp, p_pd = r.p_pd, p_pd_t = r.p_pd_t, p_pp = r.p_pp, p_pp_t = r.p_pp_t;
    const double t_g = -g0.x * Mc_phi[a] + g0.y * mu_[a];
    const double t_cor = 2.0 * th_d * (p_pd - p_pd_t);
    const double t_eul = th_dd * (p_pp + mxu_[a] - 0.5 * p_pp_t);
    const double t_cen = -th_d * th_d * (-Mxc_phi[a] + 0.5 * q_ppp + Muu_phi[a]);
    f[a] = -(t_g + q_pdd + t_cor + t_eul + t_cen);
  }

  if (!absorber_) {
    M[W * W - 1] = 1.0;  // beta is a dummy coordinate without the absorber
    return;
  }
  const RodKinematics<N> k = rod_kinematics<N>(eta, eta_dot);
  // Accelerations without the eta_ddot part, in link 2's frame (p = O + R (P + s e)).
  const V3 AP = g0 + k.JP_conv + (2.0 * th_d) * S(k.P_d) + th_dd * S(k.P) + (-th_d * th_d) * planar(k.P);
  const V3 Ae = k.Je_conv + (2.0 * th_d) * S(k.e_d) + th_dd * S(k.e) + (-th_d * th_d) * planar(k.e);
  const double m = k.m, h = k.h, I2 = k.I2;
  for (int a = 0; a < W; ++a) {
    const V3 &JPa = k.JP[a], &Jea = k.Je[a];
    f[a] -= m * dot(JPa, AP) + h * (dot(JPa, Ae) + dot(Jea, AP)) + I2 * dot(Jea, Ae);
    for (int b = a; b < W; ++b) {
      const double mab = m * dot(JPa, k.JP[b]) + h * (dot(JPa, k.Je[b]) + dot(Jea, k.JP[b])) + I2 * dot(Jea, k.Je[b]);
      M[a * W + b] += mab;
      if (b != a) M[b * W + a] += mab;
    }
  }
}

// The rod: joint point P on the beam, unit axis e(alpha, beta); alpha the exact slope angle of the
// inextensible beam, atan2(sigma, 1 - sigma^2 / 2) with sigma = delta'(r) (as ExactArm), with their
// Jacobians over eta and convective terms (the part of P'' and e'' without eta'').
template <int N>
FloatingFrameArm::RodKinematics<N> FloatingFrameArm::rod_kinematics(const double* eta, const double* eta_dot) const {
  const double* phi = eta;
  const double* phid = eta_dot;
  RodKinematics<N> k;
  double Crphi[N] = {}, delta = 0.0, sigma = 0.0, sigma_d = 0.0, delta_d = 0.0, v = 0.0, v_d = 0.0, v_dd = 0.0;
  for (int a = 0; a < N; ++a) {
    for (int b = 0; b < N; ++b) {
      Crphi[a] += r_C_[a * N + b] * phi[b];
      v_dd -= r_C_[a * N + b] * phid[a] * phid[b];
    }
    delta += r_u_[a] * phi[a];
    delta_d += r_u_[a] * phid[a];
    sigma += r_du_[a] * phi[a];
    sigma_d += r_du_[a] * phid[a];
  }
  for (int a = 0; a < N; ++a) {
    v -= 0.5 * Crphi[a] * phi[a];
    v_d -= Crphi[a] * phid[a];
  }
  const double sg2 = sigma * sigma, Dn = 1.0 + 0.25 * sg2 * sg2, nD = std::sqrt(Dn);
  const double ca = (1.0 - 0.5 * sg2) / nD, sa = sigma / nD;
  const double al_1 = (1.0 + 0.5 * sg2) / Dn;                              // d alpha / d sigma
  const double al_2 = sigma * (1.0 - sg2 - 0.25 * sg2 * sg2) / (Dn * Dn);  // d2 alpha / d sigma2
  const double beta = point_ ? 0.0 : eta[N], beta_d = point_ ? 0.0 : eta_dot[N];
  double sb, cb;
  sincos_fast(beta, &sb, &cb);
  const double al_d = al_1 * sigma_d;
  k.e = {-cb * sa, cb * ca, sb};
  const V3 e_a{-cb * ca, -cb * sa, 0.0}, e_b{sb * sa, -sb * ca, cb};
  const V3 e_aa{cb * sa, -cb * ca, 0.0}, e_ab{sb * ca, sb * sa, 0.0};
  k.P = {r_ + v, delta, 0.0};
  k.P_d = {v_d, delta_d, 0.0};
  k.e_d = al_d * e_a + beta_d * e_b;
  k.JP_conv = {v_dd, 0.0, 0.0};
  k.Je_conv = (al_2 * sigma_d * sigma_d) * e_a + (al_d * al_d) * e_aa + (2.0 * al_d * beta_d) * e_ab + (-beta_d * beta_d) * k.e;
  for (int a = 0; a < N; ++a) {
    k.JP[a] = {-Crphi[a], r_u_[a], 0.0};
    k.Je[a] = (al_1 * r_du_[a]) * e_a;
  }
  k.JP[N] = {};
  k.Je[N] = e_b;
  k.m = rod_m_;
  k.h = rod_h_;
  k.I2 = rod_I2_;
  if (point_) {
    // One point at P + w e, e the normal (beta = 0 above): its column over w is e itself, and its
    // velocity P' + w' e + w e' adds w' e to P' and the relative Coriolis 2 w' e' to P''.
    const double w = eta[N], w_d = eta_dot[N];
    k.JP[N] = k.e;
    k.Je[N] = {};
    k.P_d = k.P_d + w_d * k.e;
    k.JP_conv = k.JP_conv + (2.0 * w_d) * k.e_d;
    k.h = rod_m_ * w;
    k.I2 = rod_m_ * w * w;
  }
  return k;
}

// Free joints: chi = (q1, q2, eta). Columns in link 2's frame: q1 -> g1 + S rho (g1 = l1 (sin q2,
// cos q2), the end of link 1 moving), q2 -> S rho, eta_a -> J_a. M_ij = sum m c_i . c_j; the forces
// are -sum m c_i . conv, conv being the acceleration without the chi_ddot terms:
// -l1 q1'^2 (cos q2, -sin q2) + J' eta' + 2 theta' S rho' - theta'^2 rho. Link 1 adds m1 l1^2 / 3 and
// its section's inertia to M_q1q1 (its centripetal acceleration is normal to its only column).
template <int N>
void FloatingFrameArm::assemble_free_n(const double* chi, const double* chi_dot, double* M, double* f) const {
  constexpr int W = N + 1, n = W + 2;
  const double* eta = chi + 2;
  const double* eta_dot = chi_dot + 2;
  const double* phi = eta;
  const double* phid = eta_dot;
  const double q1d = chi_dot[0], th_d = chi_dot[0] + chi_dot[1];
  double s2, c2;
  sincos_fast(chi[1], &s2, &c2);
  const V3 g1{l1_ * s2, l1_ * c2, 0.0};
  const V3 g0c{-l1_ * q1d * q1d * c2, l1_ * q1d * q1d * s2, 0.0};
  for (int i = 0; i < n * n; ++i) M[i] = 0.0;
  for (int i = 0; i < n; ++i) f[i] = 0.0;
  auto m_at = [&](int i, int k) -> double& { return M[i * n + k]; };

  double Mc_phi[N] = {}, Mxc_phi[N] = {}, Muu_phi[N] = {}, Mc_phid[N] = {}, Mxc_phid[N] = {}, Muu_phid[N] = {};
  for (int a = 0; a < N; ++a)
    for (int b = 0; b < N; ++b) {
      Mc_phi[a] += Mc_[a * N + b] * phi[b];
      Mxc_phi[a] += Mxc_[a * N + b] * phi[b];
      Muu_phi[a] += Muu_[a * N + b] * phi[b];
      Mc_phid[a] += Mc_[a * N + b] * phid[b];
      Mxc_phid[a] += Mxc_[a * N + b] * phid[b];
      Muu_phid[a] += Muu_[a * N + b] * phid[b];
    }
  double phiMcphi = 0, phiMxcphi = 0, phiMuuphi = 0, phidMcphid = 0, phiMcphid = 0, phiMxcphid = 0, phiMuuphid = 0;
  double mu_phi = 0, mu_phid = 0, Qpppp = 0, Qpppd = 0, Pddp = 0;
  for (int a = 0; a < N; ++a) {
    phiMcphi += phi[a] * Mc_phi[a];
    phiMxcphi += phi[a] * Mxc_phi[a];
    phiMuuphi += phi[a] * Muu_phi[a];
    phidMcphid += phid[a] * Mc_phid[a];
    phiMcphid += phi[a] * Mc_phid[a];
    phiMxcphid += phi[a] * Mxc_phid[a];
    phiMuuphid += phi[a] * Muu_phid[a];
    mu_phi += mu_[a] * phi[a];
    mu_phid += mu_[a] * phid[a];
    for (int b = 0; b < N; ++b)
      for (int c = 0; c < N; ++c) {
        Pddp += P_[(a * N + b) * N + c] * phid[a] * phid[b] * phi[c];
        for (int d = 0; d < N; ++d) {
          const double Q = Q_[((a * N + b) * N + c) * N + d];
          Qpppp += Q * phi[a] * phi[b] * phi[c] * phi[d];
          Qpppd += Q * phi[a] * phi[b] * phi[c] * phid[d];
        }
      }
  }
  // Beam and tip: the sums of the text above, each an invariant contracted with phi and phi'.
  const double I0 = Ixx_ - phiMxcphi + 0.25 * Qpppp + phiMuuphi;  // sum m |rho|^2
  const V3 Srho{-mu_phi, Sx_ - 0.5 * phiMcphi, 0.0};                 // sum m S rho
  const V3 rho_sum{Sx_ - 0.5 * phiMcphi, mu_phi, 0.0};               // sum m rho
  const V3 Srhod{-mu_phid, -phiMcphid, 0.0};                          // sum m S rho'
  const V3 Jdd_sum{-phidMcphid, 0.0, 0.0};                            // sum m J' eta'
  const V3 conv_sum = beam_mass_ * g0c + Jdd_sum + (2.0 * th_d) * Srhod + (-th_d * th_d) * rho_sum;
  // sum m S rho . conv: g0c . sum m S rho + sum m Y phi'^T C phi' + 2 theta' sum m rho . rho'.
  const double Srho_conv = dot(g0c, Srho) + Pddp + 2.0 * th_d * (-phiMxcphid + 0.5 * Qpppd + phiMuuphid);
  m_at(1, 1) += I0;
  m_at(0, 1) += I0 + dot(g1, Srho);
  m_at(0, 0) += I0 + 2.0 * dot(g1, Srho) + beam_mass_ * l1_ * l1_ + link1_inertia_;
  f[1] -= Srho_conv;
  f[0] -= Srho_conv + dot(g1, conv_sum);
  for (int a = 0; a < N; ++a) {
    const BeamRow r = beam_row<N>(a, phi, phid, &m_at(2 + a, 2));
    const double q_pdd = r.q_pdd, q_ppp = r.q_ppp, p_pd = r.p_pd, p_pd_t = r.p_pd_t, p_pp = r.p_pp, p_pp_t = r.p_pp_t;
    const double E = p_pp + mxu_[a] - 0.5 * p_pp_t;  // sum m S rho . J_a
    const V3 J_sum{-Mc_phi[a], mu_[a], 0.0};          // sum m J_a
    m_at(1, 2 + a) += E;
    m_at(0, 2 + a) += E + dot(g1, J_sum);
    const double t_g = -g0c.x * Mc_phi[a] + g0c.y * mu_[a];
    const double t_cor = 2.0 * th_d * (p_pd - p_pd_t);
    const double t_cen = -th_d * th_d * (-Mxc_phi[a] + 0.5 * q_ppp + Muu_phi[a]);
    f[2 + a] = -(t_g + q_pdd + t_cor + t_cen);
  }
  if (absorber_) {
    const RodKinematics<N> k = rod_kinematics<N>(eta, eta_dot);
    const V3 AP = g0c + k.JP_conv + (2.0 * th_d) * S(k.P_d) + (-th_d * th_d) * planar(k.P);
    const V3 Ae = k.Je_conv + (2.0 * th_d) * S(k.e_d) + (-th_d * th_d) * planar(k.e);
    const double m = k.m, h = k.h, I2 = k.I2;
    const V3 SP = S(k.P), Se = S(k.e);
    // Sums over the rod's points P + s e: sum m_j (A + s_j B) . (C + s_j D) = m A.C + h (A.D + B.C) + I2 B.D.
    auto rod_sum2 = [&](const V3& A, const V3& B, const V3& C, const V3& D) { return m * dot(A, C) + h * (dot(A, D) + dot(B, C)) + I2 * dot(B, D); };
    const double rod_q2q2 = rod_sum2(SP, Se, SP, Se);
    const V3 rod_Sum = m * SP + h * Se;
    m_at(1, 1) += rod_q2q2;
    m_at(0, 1) += rod_q2q2 + dot(g1, rod_Sum);
    m_at(0, 0) += rod_q2q2 + 2.0 * dot(g1, rod_Sum) + m * l1_ * l1_;
    const double rod_q2f = rod_sum2(SP, Se, AP, Ae);
    f[1] -= rod_q2f;
    f[0] -= rod_q2f + dot(g1, m * AP + h * Ae);
    for (int a = 0; a < W; ++a) {
      const double Mq2a = rod_sum2(SP, Se, k.JP[a], k.Je[a]);
      m_at(1, 2 + a) += Mq2a;
      m_at(0, 2 + a) += Mq2a + dot(g1, m * k.JP[a] + h * k.Je[a]);
      f[2 + a] -= rod_sum2(k.JP[a], k.Je[a], AP, Ae);
      for (int b = a; b < W; ++b) {
        const double mab = rod_sum2(k.JP[a], k.Je[a], k.JP[b], k.Je[b]);
        m_at(2 + a, 2 + b) += mab;
        if (b != a) m_at(2 + b, 2 + a) += mab;
      }
    }
  } else {
    m_at(n - 1, n - 1) = 1.0;  // beta is a dummy coordinate without the absorber
  }
  for (int i = 0; i < 2; ++i)
    for (int k = 2; k < n; ++k) m_at(k, i) = m_at(i, k);
  m_at(1, 0) = m_at(0, 1);
}

bool FloatingFrameArm::free_accelerations(const double* chi, const double* chi_dot, const double tau[2],
                                          double pulse_force_N, double* chi_ddot, std::string* error) const {
  switch (n_) {
    case 1: return free_accelerations_n<1>(chi, chi_dot, tau, pulse_force_N, chi_ddot, error);
    case 2: return free_accelerations_n<2>(chi, chi_dot, tau, pulse_force_N, chi_ddot, error);
    case 3: return free_accelerations_n<3>(chi, chi_dot, tau, pulse_force_N, chi_ddot, error);
    case 4: return free_accelerations_n<4>(chi, chi_dot, tau, pulse_force_N, chi_ddot, error);
    default: return free_accelerations_n<5>(chi, chi_dot, tau, pulse_force_N, chi_ddot, error);
  }
}

template <int N>
bool FloatingFrameArm::free_accelerations_n(const double* chi, const double* chi_dot, const double tau[2],
                                            double pulse_force_N, double* chi_ddot, std::string* error) const {
  constexpr int W = N + 1, n = W + 2;
  double M[n * n], f[n];
  assemble_free_n<N>(chi, chi_dot, M, f);
  for (int a = 0; a < W; ++a)
    for (int b = 0; b < W; ++b) f[2 + a] -= K_[a * W + b] * chi[2 + b] + D_[a * W + b] * chi_dot[2 + b];
  if (point_) f[n - 1] -= k3_ * chi[n - 1] * chi[n - 1] * chi[n - 1];
  if (point_) add_end_stop_force(stops_, chi[n - 1], chi_dot[n - 1], &f[n - 1]);
  f[0] += tau[0];
  f[1] += tau[1];
  if (pulse_force_N != 0.0) {
    double h[n];
    impulse_partials_n<N>(chi[1], chi + 2, h);
    for (int i = 0; i < n; ++i) f[i] += pulse_force_N * h[i];
  }
  if (!absorber_) f[n - 1] = 0.0;
  if (!solve_spd<n>(M, f)) {
    if (error) *error = "the exact model's mass matrix is not positive definite";
    return false;
  }
  for (int i = 0; i < n; ++i) chi_ddot[i] = f[i];
  return true;
}

// The impact point's partial velocities dotted with the impulse's direction (both in link 2's
// frame), over chi: q1 -> (g1 + S rho), q2 -> S rho, phi_a -> (-(C phi)_a, u_a), beta -> 0.
template <int N>
void FloatingFrameArm::impulse_partials_n(double q2, const double* eta, double* h) const {
  double s2, c2;
  sincos_fast(q2, &s2, &c2);
  double delta = 0.0, v = 0.0;
  for (int a = 0; a < N; ++a) {
    delta += imp_u_[a] * eta[a];
    for (int b = 0; b < N; ++b) v -= 0.5 * imp_C_[a * N + b] * eta[a] * eta[b];
  }
  const V3 d{dir_x_, dir_y_, 0.0}, rho{imp_x_ + v, delta, 0.0};
  h[1] = dot(S(rho), d);
  h[0] = h[1] + dot(V3{l1_ * s2, l1_ * c2, 0.0}, d);
  for (int a = 0; a < N; ++a) {
    double Cphi = 0.0;
    for (int b = 0; b < N; ++b) Cphi += imp_C_[a * N + b] * eta[b];
    h[2 + a] = dot(V3{-Cphi, imp_u_[a], 0.0}, d);
  }
  h[2 + N] = 0.0;
}

void FloatingFrameArm::arm_mass_matrix(double q2, const double* eta, double* M) const {
  const int n = dofs() + 2;
  std::vector<double> chi(n, 0.0), zero(n, 0.0), f(n);
  chi[1] = q2;
  for (int i = 0; i < dofs(); ++i) chi[2 + i] = eta[i];
  switch (n_) {
    case 1: return assemble_free_n<1>(chi.data(), zero.data(), M, f.data());
    case 2: return assemble_free_n<2>(chi.data(), zero.data(), M, f.data());
    case 3: return assemble_free_n<3>(chi.data(), zero.data(), M, f.data());
    case 4: return assemble_free_n<4>(chi.data(), zero.data(), M, f.data());
    default: return assemble_free_n<5>(chi.data(), zero.data(), M, f.data());
  }
}

void FloatingFrameArm::impulse_partials(double q2, const double* eta, double* h) const {
  switch (n_) {
    case 1: return impulse_partials_n<1>(q2, eta, h);
    case 2: return impulse_partials_n<2>(q2, eta, h);
    case 3: return impulse_partials_n<3>(q2, eta, h);
    case 4: return impulse_partials_n<4>(q2, eta, h);
    default: return impulse_partials_n<5>(q2, eta, h);
  }
}

double FloatingFrameArm::free_energy(const double* chi, const double* chi_dot) const {
  const int W = dofs(), n = W + 2;
  std::vector<double> M(n * n), v(chi_dot, chi_dot + n);
  arm_mass_matrix(chi[1], chi + 2, M.data());
  if (!absorber_) v[n - 1] = 0.0;
  double e = 0.0;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) e += 0.5 * v[i] * M[i * n + k] * v[k];
  for (int a = 0; a < W; ++a)
    for (int b = 0; b < W; ++b)
      if (absorber_ || (a < W - 1 && b < W - 1)) e += 0.5 * chi[2 + a] * K_[a * W + b] * chi[2 + b];
  if (point_) e += 0.25 * k3_ * std::pow(chi[n - 1], 4);
  if (point_) add_end_stop_energy(stops_, chi[n - 1], &e);
  return e;
}

void FloatingFrameArm::mass_matrix(const double* eta, double* M) const {
  double f[kMax], zero[kMax] = {};  // M does not depend on the rates or the joints
  assemble(JointState{}, eta, zero, M, f);
}

bool FloatingFrameArm::accelerations(const JointState& j, const double* eta, const double* eta_dot, double pulse_force_N,
                                     double* eta_ddot, std::string* error) const {
  switch (n_) {
    case 1: return accelerations_n<1>(j, eta, eta_dot, pulse_force_N, eta_ddot, error);
    case 2: return accelerations_n<2>(j, eta, eta_dot, pulse_force_N, eta_ddot, error);
    case 3: return accelerations_n<3>(j, eta, eta_dot, pulse_force_N, eta_ddot, error);
    case 4: return accelerations_n<4>(j, eta, eta_dot, pulse_force_N, eta_ddot, error);
    default: return accelerations_n<5>(j, eta, eta_dot, pulse_force_N, eta_ddot, error);
  }
}

ff::FFData FloatingFrameArm::data() const {
  ff::FFData d;
  d.absorber = absorber_;
  d.point = point_;
  d.mu = mu_.data();
  d.mxu = mxu_.data();
  d.Muu = Muu_.data();
  d.Mc = Mc_.data();
  d.Mxc = Mxc_.data();
  d.P = P_.data();
  d.Q = Q_.data();
  d.imp_u = imp_u_.data();
  d.imp_C = imp_C_.data();
  d.r_u = r_u_.data();
  d.r_du = r_du_.data();
  d.r_C = r_C_.data();
  d.K = K_.data();
  d.D = D_.data();
  d.l1 = &l1_;
  d.r = &r_;
  d.rod_m = &rod_m_;
  d.rod_h = &rod_h_;
  d.rod_I2 = &rod_I2_;
  d.k3 = &k3_;
  d.stop_gap = &stops_.gap_m;
  d.stop_k = &stops_.stiffness_N_per_m;
  d.stop_c = &stops_.damping_N_s_per_m;
  d.stop_w = &stops_.rate_limit_1_per_s;
  d.dir_x = &dir_x_;
  d.dir_y = &dir_y_;
  return d;
}

// The scalar instance of the one templated right-hand side (floating_frame_kernel.hpp), which the
// ensemble's lanes run too.
template <int N>
bool FloatingFrameArm::accelerations_n(const JointState& j, const double* eta, const double* eta_dot,
                                       double pulse_force_N, double* eta_ddot, std::string* error) const {
  const ff::JointsT<double> jt{j.q1, j.q2, j.q1_rate, j.q2_rate, j.q1_acc, j.q2_acc};
  if (!ff::accelerations<double, N>(data(), jt, eta, eta_dot, pulse_force_N, eta_ddot)) {
    if (error) *error = "the exact model's mass matrix is not positive definite";
    return false;
  }
  return true;
}

double FloatingFrameArm::energy(const double* eta, const double* eta_dot) const {
  const int W = dofs();
  double M[kMax * kMax], v[kMax];
  mass_matrix(eta, M);
  for (int a = 0; a < W; ++a) v[a] = eta_dot[a];
  if (!absorber_) v[W - 1] = 0.0;
  double e = 0.0;
  for (int a = 0; a < W; ++a)
    for (int b = 0; b < W; ++b) {
      e += 0.5 * v[a] * M[a * W + b] * v[b];
      if (absorber_ || (a < W - 1 && b < W - 1)) e += 0.5 * eta[a] * K_[a * W + b] * eta[b];
    }
  if (point_) e += 0.25 * k3_ * std::pow(eta[W - 1], 4);
  if (point_) add_end_stop_energy(stops_, eta[W - 1], &e);
  return e;
}

}  // namespace absorber::detail
