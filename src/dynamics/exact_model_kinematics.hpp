#pragma once
// The exact model's kinematics, internal to ExactArm's two files: the point positions, written
// once for every number type (ExactArm::positions), the forward-mode dual numbers that
// differentiate them, and the points' Jacobians. exact_model.cpp builds the arm and its mass
// matrices from them; exact_model_equations.cpp, the oracle's equations of motion and the impact.
#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "dynamics/exact_model.hpp"

namespace absorber::exact_ad {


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

inline Hyper hyper(double x, double xd, double xdd) {
  Hyper h;
  h.v.v = x;
  h.v.d[0] = xd;
  h.d[0].v = xd;
  h.d[0].d[0] = xdd;
  return h;
}

// Jacobians of every point: columns (q1, q2, eta) when `joints`, else eta only (exact_model.cpp).
void jacobians(const ExactArm& A, int n_points, double q1, double q2, const double* eta, bool joints, bool link1,
               bool impact, Mat* J);

}  // namespace absorber::exact_ad

namespace absorber {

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

}  // namespace absorber
