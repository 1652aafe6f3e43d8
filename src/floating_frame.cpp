#include "floating_frame.hpp"

#include <cmath>

#include "fast_trig.hpp"

namespace absorber::detail {

namespace {
constexpr int kMax = ExactArm::kMaxModes + 1;

struct V3 {
  double x = 0, y = 0, z = 0;
};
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
  imp_u_.assign(&A.node_u_[A.i_impact_ * N], &A.node_u_[A.i_impact_ * N] + N);
  imp_C_.assign(&A.node_C_[A.i_impact_ * N * N], &A.node_C_[A.i_impact_ * N * N] + N * N);
  if (absorber_) {
    r_u_ = A.r_u_;
    r_du_ = A.r_du_;
    r_C_ = A.r_C_;
    r_ = A.design_->r_m;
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
    double q_pdd = 0.0, q_ppp = 0.0, p_pd = 0.0, p_pd_t = 0.0, p_pp = 0.0, p_pp_t = 0.0;
    for (int b = 0; b < N; ++b) {
      for (int c = 0; c < N; ++c) {
        const double Pabc = P_[(a * N + b) * N + c], Pbca = P_[(b * N + c) * N + a];
        p_pd += Pabc * phi[b] * phid[c];
        p_pd_t += Pbca * phi[b] * phid[c];
        p_pp += Pabc * phi[b] * phi[c];
        p_pp_t += Pbca * phi[b] * phi[c];
        for (int d = 0; d < N; ++d) {
          const double Qabcd = Q_[((a * N + b) * N + c) * N + d];
          q_pdd += Qabcd * phi[b] * phid[c] * phid[d];
          q_ppp += Qabcd * phi[b] * phi[c] * phi[d];
          M[a * W + c] += Q_[((a * N + b) * N + c) * N + d] * phi[b] * phi[d];
        }
      }
      M[a * W + b] += Muu_[a * N + b];
    }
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
  // The rod: joint point P on the beam, unit axis e(alpha, beta); alpha the exact slope angle of the
  // inextensible beam, atan2(sigma, 1 - sigma^2 / 2) with sigma = delta'(r) (as ExactArm).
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
  const double al_1 = (1.0 + 0.5 * sg2) / Dn;                        // d alpha / d sigma
  const double al_2 = sigma * (1.0 - sg2 - 0.25 * sg2 * sg2) / (Dn * Dn);  // d2 alpha / d sigma2
  const double beta = eta[N], beta_d = eta_dot[N];
  double sb, cb;
  sincos_fast(beta, &sb, &cb);
  const double al_d = al_1 * sigma_d;
  const V3 e{-cb * sa, cb * ca, sb};
  const V3 e_a{-cb * ca, -cb * sa, 0.0}, e_b{sb * sa, -sb * ca, cb};
  const V3 e_aa{cb * sa, -cb * ca, 0.0}, e_ab{sb * ca, sb * sa, 0.0};
  const V3 P{r_ + v, delta, 0.0}, P_d{v_d, delta_d, 0.0};
  const V3 e_d = al_d * e_a + beta_d * e_b;
  // Accelerations without the eta_ddot part, in link 2's frame (p = O + R (P + s e)).
  const V3 AP = g0 + V3{v_dd, 0.0, 0.0} + (2.0 * th_d) * S(P_d) + th_dd * S(P) + (-th_d * th_d) * planar(P);
  const V3 Je_conv = (al_2 * sigma_d * sigma_d) * e_a + (al_d * al_d) * e_aa + (2.0 * al_d * beta_d) * e_ab +
                     (-beta_d * beta_d) * e;
  const V3 Ae = Je_conv + (2.0 * th_d) * S(e_d) + th_dd * S(e) + (-th_d * th_d) * planar(e);
  V3 JP[W], Je[W];
  for (int a = 0; a < N; ++a) {
    JP[a] = {-Crphi[a], r_u_[a], 0.0};
    Je[a] = (al_1 * r_du_[a]) * e_a;
  }
  JP[N] = {};
  Je[N] = e_b;
  const double m = rod_m_, h = rod_h_, I2 = rod_I2_;
  for (int a = 0; a < W; ++a) {
    f[a] -= m * dot(JP[a], AP) + h * (dot(JP[a], Ae) + dot(Je[a], AP)) + I2 * dot(Je[a], Ae);
    for (int b = a; b < W; ++b) {
      const double mab = m * dot(JP[a], JP[b]) + h * (dot(JP[a], Je[b]) + dot(Je[a], JP[b])) + I2 * dot(Je[a], Je[b]);
      M[a * W + b] += mab;
      if (b != a) M[b * W + a] += mab;
    }
  }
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

template <int N>
bool FloatingFrameArm::accelerations_n(const JointState& j, const double* eta, const double* eta_dot,
                                       double pulse_force_N, double* eta_ddot, std::string* error) const {
  constexpr int W = N + 1;
  double M[W * W], f[W];
  assemble_n<N>(j, eta, eta_dot, M, f);
  for (int a = 0; a < W; ++a)
    for (int b = 0; b < W; ++b) f[a] -= K_[a * W + b] * eta[b] + D_[a * W + b] * eta_dot[b];
  if (pulse_force_N != 0.0) {
    for (int a = 0; a < N; ++a) {
      double Cphi = 0.0;
      for (int b = 0; b < N; ++b) Cphi += imp_C_[a * N + b] * eta[b];
      f[a] += pulse_force_N * (dir_x_ * -Cphi + dir_y_ * imp_u_[a]);
    }
  }
  if (!absorber_) f[N] = 0.0;
  if (!solve_spd<W>(M, f)) {
    if (error) *error = "the exact model's mass matrix is not positive definite";
    return false;
  }
  for (int a = 0; a < W; ++a) eta_ddot[a] = f[a];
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
  return e;
}

}  // namespace absorber::detail
