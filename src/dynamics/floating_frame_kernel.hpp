#pragma once
// The exact model's right-hand side with prescribed joints (floating_frame.hpp), templated over
// the number type: T = double for the scalar path (FloatingFrameArm, every SUNDIALS run and one
// lane), T = a SIMD register for the ensemble's lanes (ensemble/exact_lanes_simd.hpp). One source,
// the same operations in the same order for both, so a lane's slopes are the scalar path's bit
// for bit. The arm's numbers come through FFData: each array laid out [index * W + lane], W the
// lane count (1 for the scalar path), so the scalar arm and a lane pack share the code.
#include <numbers>

#include "dynamics/end_stops.hpp"
#include "dynamics/lane_math.hpp"

namespace absorber::detail::ff {

struct FFData {
  bool absorber = false, point = false;
  const double *mu = nullptr, *mxu = nullptr, *Muu = nullptr, *Mc = nullptr, *Mxc = nullptr, *P = nullptr, *Q = nullptr;
  const double *imp_u = nullptr, *imp_C = nullptr, *r_u = nullptr, *r_du = nullptr, *r_C = nullptr, *K = nullptr, *D = nullptr;
  const double *l1 = nullptr, *r = nullptr, *rod_m = nullptr, *rod_h = nullptr, *rod_I2 = nullptr, *k3 = nullptr;
  const double *dir_x = nullptr, *dir_y = nullptr;
  const double *stop_gap = nullptr, *stop_k = nullptr, *stop_c = nullptr, *stop_w = nullptr;  // the point mass's end stops
};

template <class T>
struct JointsT {
  T q1 = T(0.0), q2 = T(0.0), q1_rate = T(0.0), q2_rate = T(0.0), q1_acc = T(0.0), q2_acc = T(0.0);
};

template <class T>
struct V3 {
  T x = T(0.0), y = T(0.0), z = T(0.0);
};
template <class T>
inline T dot(const V3<T>& a, const V3<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T>
inline V3<T> operator+(const V3<T>& a, const V3<T>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class T>
inline V3<T> operator*(const T& s, const V3<T>& a) { return {s * a.x, s * a.y, s * a.z}; }
// The frame's rotation rate turns in-plane vectors: S v = (-v_y, v_x, 0); S^2 = -(in-plane part).
template <class T>
inline V3<T> S(const V3<T>& v) { return {-v.y, v.x, T(0.0)}; }
template <class T>
inline V3<T> planar(const V3<T>& v) { return {v.x, v.y, T(0.0)}; }

template <class T>
inline T ld(const double* p, int i) {
  return lanes::Traits<T>::load(p + i * lanes::Traits<T>::width);
}

// Cholesky of the (symmetric positive definite) mass matrix, in place; false where not definite.
template <class T, int n>
typename lanes::Traits<T>::Mask solve_spd(T* M, T* f) {
  using L = lanes::Traits<T>;
  T dmax(0.0);
  for (int i = 0; i < n; ++i) dmax = L::select(dmax < M[i * n + i], M[i * n + i], dmax);
  auto ok = !(dmax != dmax);  // all true
  for (int k = 0; k < n; ++k) {
    T d = M[k * n + k];
    for (int p = 0; p < k; ++p) d -= M[k * n + p] * M[k * n + p];
    ok = ok && (d > 1e-14 * dmax);
    d = L::sqrt(d);
    M[k * n + k] = d;
    for (int i = k + 1; i < n; ++i) {
      T s = M[i * n + k];
      for (int p = 0; p < k; ++p) s -= M[i * n + p] * M[k * n + p];
      M[i * n + k] = s / d;
    }
  }
  for (int i = 0; i < n; ++i) {  // L y = f
    T s = f[i];
    for (int p = 0; p < i; ++p) s -= M[i * n + p] * f[p];
    f[i] = s / M[i * n + i];
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = y
    T s = f[i];
    for (int p = i + 1; p < n; ++p) s -= M[p * n + i] * f[p];
    f[i] = s / M[i * n + i];
  }
  return ok;
}

template <class T>
struct BeamRow {
  T q_pdd = T(0.0), q_ppp = T(0.0), p_pd = T(0.0), p_pd_t = T(0.0), p_pp = T(0.0), p_pp_t = T(0.0);
};

// Row a of the beam's sums: the contractions of P and Q with phi and phi' that its forces need, and
// its mass-matrix row sum_bd Q_abcd phi_b phi_d + Muu_ac added into M_row[c].
template <class T, int N>
BeamRow<T> beam_row(const FFData& A, int a, const T* phi, const T* phid, T* M_row) {
  BeamRow<T> r;
  for (int b = 0; b < N; ++b) {
    for (int c = 0; c < N; ++c) {
      const T Pabc = ld<T>(A.P, (a * N + b) * N + c), Pbca = ld<T>(A.P, (b * N + c) * N + a);
      r.p_pd += Pabc * phi[b] * phid[c];
      r.p_pd_t += Pbca * phi[b] * phid[c];
      r.p_pp += Pabc * phi[b] * phi[c];
      r.p_pp_t += Pbca * phi[b] * phi[c];
      for (int d = 0; d < N; ++d) {
        const T Qabcd = ld<T>(A.Q, ((a * N + b) * N + c) * N + d);
        r.q_pdd += Qabcd * phi[b] * phid[c] * phid[d];
        r.q_ppp += Qabcd * phi[b] * phi[c] * phi[d];
        M_row[c] += Qabcd * phi[b] * phi[d];
      }
    }
    M_row[b] += ld<T>(A.Muu, a * N + b);
  }
  return r;
}

template <class T, int N>
struct RodKinematics {
  V3<T> P, P_d, e, e_d, JP_conv, Je_conv;
  V3<T> JP[N + 1], Je[N + 1];
  T m = T(0.0), h = T(0.0), I2 = T(0.0);  // sum m_j, sum m_j s_j, sum m_j s_j^2 over the body's points P + s_j e
};

// The rod: joint point P on the beam, unit axis e(alpha, beta); alpha the exact slope angle of the
// inextensible beam, atan2(sigma, 1 - sigma^2 / 2) with sigma = delta'(r) (as ExactArm), with their
// Jacobians over eta and convective terms (the part of P'' and e'' without eta'').
template <class T, int N>
RodKinematics<T, N> rod_kinematics(const FFData& A, const T* eta, const T* eta_dot) {
  using L = lanes::Traits<T>;
  const T* phi = eta;
  const T* phid = eta_dot;
  RodKinematics<T, N> k;
  T Crphi[N], delta(0.0), sigma(0.0), sigma_d(0.0), delta_d(0.0), v(0.0), v_d(0.0), v_dd(0.0);
  for (int a = 0; a < N; ++a) Crphi[a] = T(0.0);
  for (int a = 0; a < N; ++a) {
    for (int b = 0; b < N; ++b) {
      Crphi[a] += ld<T>(A.r_C, a * N + b) * phi[b];
      v_dd -= ld<T>(A.r_C, a * N + b) * phid[a] * phid[b];
    }
    delta += ld<T>(A.r_u, a) * phi[a];
    delta_d += ld<T>(A.r_u, a) * phid[a];
    sigma += ld<T>(A.r_du, a) * phi[a];
    sigma_d += ld<T>(A.r_du, a) * phid[a];
  }
  for (int a = 0; a < N; ++a) {
    v -= 0.5 * Crphi[a] * phi[a];
    v_d -= Crphi[a] * phid[a];
  }
  const T sg2 = sigma * sigma, Dn = 1.0 + 0.25 * sg2 * sg2, nD = L::sqrt(Dn);
  const T ca = (1.0 - 0.5 * sg2) / nD, sa = sigma / nD;
  const T al_1 = (1.0 + 0.5 * sg2) / Dn;                              // d alpha / d sigma
  const T al_2 = sigma * (1.0 - sg2 - 0.25 * sg2 * sg2) / (Dn * Dn);  // d2 alpha / d sigma2
  const T beta = A.point ? T(0.0) : eta[N], beta_d = A.point ? T(0.0) : eta_dot[N];
  T sb, cb;
  lanes::sincos(beta, &sb, &cb);
  const T al_d = al_1 * sigma_d;
  const T zero(0.0);
  k.e = {-cb * sa, cb * ca, sb};
  const V3<T> e_a{-cb * ca, -cb * sa, zero}, e_b{sb * sa, -sb * ca, cb};
  const V3<T> e_aa{cb * sa, -cb * ca, zero}, e_ab{sb * ca, sb * sa, zero};
  k.P = {ld<T>(A.r, 0) + v, delta, zero};
  k.P_d = {v_d, delta_d, zero};
  k.e_d = al_d * e_a + beta_d * e_b;
  k.JP_conv = {v_dd, zero, zero};
  k.Je_conv = (al_2 * sigma_d * sigma_d) * e_a + (al_d * al_d) * e_aa + (2.0 * al_d * beta_d) * e_ab + (-beta_d * beta_d) * k.e;
  for (int a = 0; a < N; ++a) {
    k.JP[a] = {-Crphi[a], ld<T>(A.r_u, a), zero};
    k.Je[a] = (al_1 * ld<T>(A.r_du, a)) * e_a;
  }
  k.JP[N] = {};
  k.Je[N] = e_b;
  k.m = ld<T>(A.rod_m, 0);
  k.h = ld<T>(A.rod_h, 0);
  k.I2 = ld<T>(A.rod_I2, 0);
  if (A.point) {
    // One point at P + w e, e the normal (beta = 0 above): its column over w is e itself, and its
    // velocity P' + w' e + w e' adds w' e to P' and the relative Coriolis 2 w' e' to P''.
    const T w = eta[N], w_d = eta_dot[N];
    k.JP[N] = k.e;
    k.Je[N] = {};
    k.P_d = k.P_d + w_d * k.e;
    k.JP_conv = k.JP_conv + (2.0 * w_d) * k.e_d;
    k.h = ld<T>(A.rod_m, 0) * w;
    k.I2 = ld<T>(A.rod_m, 0) * w * w;
  }
  return k;
}

// M and the generalised forces without stiffness, damping and pulse.
template <class T, int N>
void assemble(const FFData& A, const JointsT<T>& j, const T* eta, const T* eta_dot, T* M, T* f) {
  constexpr int W = N + 1;
  const T* phi = eta;
  const T* phid = eta_dot;
  const T th_d = j.q1_rate + j.q2_rate, th_dd = j.q1_acc + j.q2_acc;
  T s2, c2;
  lanes::sincos(j.q2, &s2, &c2);
  const T l1 = ld<T>(A.l1, 0), zero(0.0);
  // Acceleration of link 2's origin (the end of link 1) in link 2's frame.
  const V3<T> g0{l1 * (j.q1_acc * s2 - j.q1_rate * j.q1_rate * c2), l1 * (j.q1_acc * c2 + j.q1_rate * j.q1_rate * s2), zero};
  for (int i = 0; i < W * W; ++i) M[i] = zero;
  for (int i = 0; i < W; ++i) f[i] = zero;

  // Beam and tip: J_a = (-(C phi)_a, u_a) at each point; the sums over points are the invariants.
  T Mc_phi[N], Mxc_phi[N], Muu_phi[N];
  for (int a = 0; a < N; ++a) Mc_phi[a] = Mxc_phi[a] = Muu_phi[a] = zero;
  for (int a = 0; a < N; ++a)
    for (int b = 0; b < N; ++b) {
      Mc_phi[a] += ld<T>(A.Mc, a * N + b) * phi[b];
      Mxc_phi[a] += ld<T>(A.Mxc, a * N + b) * phi[b];
      Muu_phi[a] += ld<T>(A.Muu, a * N + b) * phi[b];
    }
  for (int a = 0; a < N; ++a) {
    const BeamRow<T> r = beam_row<T, N>(A, a, phi, phid, &M[a * W]);
    const T q_pdd = r.q_pdd, q_ppp = r.q_ppp, p_pd = r.p_pd, p_pd_t = r.p_pd_t, p_pp = r.p_pp, p_pp_t = r.p_pp_t;
    const T t_g = -g0.x * Mc_phi[a] + g0.y * ld<T>(A.mu, a);
    const T t_cor = 2.0 * th_d * (p_pd - p_pd_t);
    const T t_eul = th_dd * (p_pp + ld<T>(A.mxu, a) - 0.5 * p_pp_t);
    const T t_cen = -th_d * th_d * (-Mxc_phi[a] + 0.5 * q_ppp + Muu_phi[a]);
    f[a] = -(t_g + q_pdd + t_cor + t_eul + t_cen);
  }

  if (!A.absorber) {
    M[W * W - 1] = T(1.0);  // beta is a dummy coordinate without the absorber
    return;
  }
  const RodKinematics<T, N> k = rod_kinematics<T, N>(A, eta, eta_dot);
  // Accelerations without the eta_ddot part, in link 2's frame (p = O + R (P + s e)).
  const V3<T> AP = g0 + k.JP_conv + T(2.0 * th_d) * S(k.P_d) + th_dd * S(k.P) + T(-th_d * th_d) * planar(k.P);
  const V3<T> Ae = k.Je_conv + T(2.0 * th_d) * S(k.e_d) + th_dd * S(k.e) + T(-th_d * th_d) * planar(k.e);
  const T m = k.m, h = k.h, I2 = k.I2;
  for (int a = 0; a < W; ++a) {
    const V3<T>&JPa = k.JP[a], &Jea = k.Je[a];
    f[a] -= m * dot(JPa, AP) + h * (dot(JPa, Ae) + dot(Jea, AP)) + I2 * dot(Jea, Ae);
    for (int b = a; b < W; ++b) {
      const T mab = m * dot(JPa, k.JP[b]) + h * (dot(JPa, k.Je[b]) + dot(Jea, k.JP[b])) + I2 * dot(Jea, k.Je[b]);
      M[a * W + b] += mab;
      if (b != a) M[b * W + a] += mab;
    }
  }
}

// The point mass's end stops on its generalised force (end_stops.hpp's law, the scalar paths'
// too): only the lanes past their gap change, so a lane without stops (an infinite gap) keeps
// its operations.
template <class T>
inline void add_end_stop(const FFData& A, const T& z, const T& zd, T* f) {
  add_end_stop_force<T>({ld<T>(A.stop_gap, 0), ld<T>(A.stop_k, 0), ld<T>(A.stop_c, 0), ld<T>(A.stop_w, 0)}, z, zd, f);
}

// eta'' from eta, eta', the joints and the pulse force (0 without); false where the mass matrix
// is not positive definite.
template <class T, int N>
typename lanes::Traits<T>::Mask accelerations(const FFData& A, const JointsT<T>& j, const T* eta, const T* eta_dot,
                                              const T& pulse_force_N, T* eta_ddot) {
  using L = lanes::Traits<T>;
  constexpr int W = N + 1;
  T M[W * W], f[W];
  assemble<T, N>(A, j, eta, eta_dot, M, f);
  for (int a = 0; a < W; ++a)
    for (int b = 0; b < W; ++b) f[a] -= ld<T>(A.K, a * W + b) * eta[b] + ld<T>(A.D, a * W + b) * eta_dot[b];
  if (A.point) f[N] -= ld<T>(A.k3, 0) * eta[N] * eta[N] * eta[N];
  if (A.point) add_end_stop<T>(A, eta[N], eta_dot[N], &f[N]);
  const auto pulsed = pulse_force_N != 0.0;
  if (L::any(pulsed)) {
    const T dx = ld<T>(A.dir_x, 0), dy = ld<T>(A.dir_y, 0);
    for (int a = 0; a < N; ++a) {
      T Cphi(0.0);
      for (int b = 0; b < N; ++b) Cphi += ld<T>(A.imp_C, a * N + b) * eta[b];
      f[a] = L::select(pulsed, f[a] + pulse_force_N * (dx * -Cphi + dy * ld<T>(A.imp_u, a)), f[a]);
    }
  }
  if (!A.absorber) f[N] = T(0.0);
  const auto ok = solve_spd<T, W>(M, f);
  for (int a = 0; a < W; ++a) eta_ddot[a] = f[a];
  return ok;
}

// The joints' prescribed motion (model/motion.cpp's joint_motion, operation for operation):
// the paper's Sec 8 motion when sec8, else held.
template <class T>
JointsT<T> joint_motion(bool sec8, const T& t) {
  JointsT<T> j;
  if (!sec8) return j;
  constexpr double w1 = std::numbers::pi / 7.0, w2 = std::numbers::sqrt2 / 5.0, a = 0.1;
  T s1, c1, s2, c2;
  lanes::sincos(T(w1 * t), &s1, &c1);
  lanes::sincos(T(w2 * t), &s2, &c2);
  j.q1 = a * s1;
  j.q1_rate = a * w1 * c1;
  j.q1_acc = -a * w1 * w1 * s1;
  j.q2 = a * c2;
  j.q2_rate = -a * w2 * s2;
  j.q2_acc = -a * w2 * w2 * c2;
  return j;
}

}  // namespace absorber::detail::ff
