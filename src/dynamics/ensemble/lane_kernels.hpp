#pragma once
// The ensemble integrator's vector arithmetic: the Runge-Kutta combinations of one stage and of
// a step's end with its error norm, over W lanes at once. Layout: component i of lane l at
// [i * W + l]; the slope of stage j at K[(j * m + i) * W + l]. Every operation is lane-local
// (no sum across lanes) and in the same order for every W, and the files that instantiate this
// are compiled with -ffp-contract=off, so lane l's numbers are those of the W = 1 path, bit for
// bit, whatever the register width (AVX-512, AVX2 or none).
#include <cmath>

namespace absorber::detail::ensemble {

// The stage's state Y = y + h sum_{j<s} a_j K_j (zero coefficients skipped: the same in every width).
template <int W>
inline void stage_state(int m, int s, const double* a, const double* y, const double* K, const double* h, double* Y) {
  for (int i = 0; i < m; ++i) {
    double acc[W];
    for (int l = 0; l < W; ++l) acc[l] = 0.0;
    for (int j = 0; j < s; ++j) {
      if (a[j] == 0.0) continue;
      const double aj = a[j];
      const double* k = K + (j * m + i) * W;
      for (int l = 0; l < W; ++l) acc[l] = acc[l] + aj * k[l];
    }
    for (int l = 0; l < W; ++l) Y[i * W + l] = y[i * W + l] + h[l] * acc[l];
  }
}

// The step's end: y_new = y + h sum b_j K_j, the error estimate h sum (b_j - d_j) K_j, and its
// weighted RMS norm with the weights 1 / (rtol |y| + atol_i) of the step's start (ARKODE's).
template <int W>
inline void step_end(int m, int stages, const double* b, const double* e, const double* y, const double* K,
                     const double* h, double rtol, const double* atol, double* y_new, double* norm) {
  double sum[W];
  for (int l = 0; l < W; ++l) sum[l] = 0.0;
  for (int i = 0; i < m; ++i) {
    double acc_b[W], acc_e[W];
    for (int l = 0; l < W; ++l) acc_b[l] = acc_e[l] = 0.0;
    for (int j = 0; j < stages; ++j) {
      const double* k = K + (j * m + i) * W;
      if (b[j] != 0.0)
        for (int l = 0; l < W; ++l) acc_b[l] = acc_b[l] + b[j] * k[l];
      if (e[j] != 0.0)
        for (int l = 0; l < W; ++l) acc_e[l] = acc_e[l] + e[j] * k[l];
    }
    for (int l = 0; l < W; ++l) {
      const double yi = y[i * W + l];
      y_new[i * W + l] = yi + h[l] * acc_b[l];
      const double w = (h[l] * acc_e[l]) / (rtol * std::abs(yi) + atol[i * W + l]);
      sum[l] = sum[l] + w * w;
    }
  }
  for (int l = 0; l < W; ++l) norm[l] = std::sqrt(sum[l] / m);
}

// The kernels of one width, for the driver's run-time choice.
struct LaneKernels {
  int width = 1;
  void (*stage_state)(int, int, const double*, const double*, const double*, const double*, double*) = nullptr;
  void (*step_end)(int, int, const double*, const double*, const double*, const double*, const double*, double,
                   const double*, double*, double*) = nullptr;
};

LaneKernels lane_kernels_w1();
LaneKernels lane_kernels_w4();  // AVX2 (compiled with -mavx2)
LaneKernels lane_kernels_w8();  // AVX-512 (compiled with -mavx512f)

}  // namespace absorber::detail::ensemble
