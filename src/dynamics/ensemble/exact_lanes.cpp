#include "dynamics/ensemble/exact_lanes.hpp"

namespace absorber::detail::ensemble {

ExactLanePack::ExactLanePack(int width, int modes) : W_(width), N_(modes) {
  const int N = modes, n = modes + 1;
  auto sized = [&](std::vector<double>& v, int len) { v.assign(static_cast<std::size_t>(len * W_), 0.0); };
  sized(mu_, N), sized(mxu_, N), sized(Muu_, N * N), sized(Mc_, N * N), sized(Mxc_, N * N), sized(P_, N * N * N);
  sized(Q_, N * N * N * N), sized(imp_u_, N), sized(imp_C_, N * N), sized(r_u_, N), sized(r_du_, N), sized(r_C_, N * N);
  sized(K_, n * n), sized(D_, n * n);
  for (auto* v : {&l1_, &r_, &rod_m_, &rod_h_, &rod_I2_, &k3_, &dir_x_, &dir_y_, &pulse_, &stop_gap_, &stop_k_, &stop_c_, &stop_w_}) sized(*v, 1);
  d_.mu = mu_.data(), d_.mxu = mxu_.data(), d_.Muu = Muu_.data(), d_.Mc = Mc_.data(), d_.Mxc = Mxc_.data();
  d_.P = P_.data(), d_.Q = Q_.data(), d_.imp_u = imp_u_.data(), d_.imp_C = imp_C_.data(), d_.r_u = r_u_.data();
  d_.r_du = r_du_.data(), d_.r_C = r_C_.data(), d_.K = K_.data(), d_.D = D_.data(), d_.l1 = l1_.data(), d_.r = r_.data();
  d_.rod_m = rod_m_.data(), d_.rod_h = rod_h_.data(), d_.rod_I2 = rod_I2_.data(), d_.k3 = k3_.data();
  d_.dir_x = dir_x_.data(), d_.dir_y = dir_y_.data();
  d_.stop_gap = stop_gap_.data(), d_.stop_k = stop_k_.data(), d_.stop_c = stop_c_.data(), d_.stop_w = stop_w_.data();
}

namespace {
template <int N>
bool one_lane_n(const ff::FFData& arm, bool sec8, double pulse_force_N, double t, const double* y, double* f) {
  constexpr int n = N + 1;
  for (int i = 0; i < n; ++i) f[i] = y[n + i];
  return ff::accelerations<double, N>(arm, ff::joint_motion<double>(sec8, t), y, y + n, pulse_force_N, f + n);
}
}  // namespace

ExactOneLaneFn exact_one_lane(int modes) {
  switch (modes) {  // as FloatingFrameArm::accelerations: the mode count fixed at compile time
    case 1: return &one_lane_n<1>;
    case 2: return &one_lane_n<2>;
    case 3: return &one_lane_n<3>;
    case 4: return &one_lane_n<4>;
    case 5: return &one_lane_n<5>;
    default: return nullptr;
  }
}

bool ExactLanePack::pack(int l, const ff::FFData& a, bool sec8, double pulse_force_N, bool reset) {
  if (!kind_.admit({a.absorber, a.point, sec8}, reset)) return false;
  d_.absorber = a.absorber;
  d_.point = a.point;
  const int N = N_, n = N_ + 1;
  auto put = [&](std::vector<double>& dst, const double* src, int len) {
    for (int i = 0; i < len; ++i) dst[static_cast<std::size_t>(i * W_ + l)] = src ? src[i] : 0.0;
  };
  put(mu_, a.mu, N), put(mxu_, a.mxu, N), put(Muu_, a.Muu, N * N), put(Mc_, a.Mc, N * N), put(Mxc_, a.Mxc, N * N);
  put(P_, a.P, N * N * N), put(Q_, a.Q, N * N * N * N), put(imp_u_, a.imp_u, N), put(imp_C_, a.imp_C, N * N);
  if (a.absorber) put(r_u_, a.r_u, N), put(r_du_, a.r_du, N), put(r_C_, a.r_C, N * N);
  put(K_, a.K, n * n), put(D_, a.D, n * n);
  put(l1_, a.l1, 1), put(r_, a.r, 1), put(rod_m_, a.rod_m, 1), put(rod_h_, a.rod_h, 1), put(rod_I2_, a.rod_I2, 1);
  put(k3_, a.k3, 1), put(dir_x_, a.dir_x, 1), put(dir_y_, a.dir_y, 1);
  put(pulse_, &pulse_force_N, 1);
  put(stop_gap_, a.stop_gap, 1), put(stop_k_, a.stop_k, 1), put(stop_c_, a.stop_c, 1), put(stop_w_, a.stop_w, 1);
  return true;
}

}  // namespace absorber::detail::ensemble
