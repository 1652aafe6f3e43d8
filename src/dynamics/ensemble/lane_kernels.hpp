#pragma once
// The ensemble integrator's vector arithmetic: the Runge-Kutta combinations of one stage and of
// a step's end with its error norm, over W lanes at once. Layout: component i of lane l at
// [i * W + l]; the slope of stage j at K[(j * m + i) * W + l]. Every operation is lane-local
// (no sum across lanes) and in the same order for every W, and the files that instantiate this
// are compiled with -ffp-contract=off, so lane l's numbers are those of the W = 1 path, bit for
// bit, whatever the register width (AVX-512, AVX2 or none).
#include <cmath>

namespace absorber::detail::ensemble {

// The most components a state has here (ensemble.cpp asserts its own bound fits).
constexpr int kMaxLaneComponents = 32;

// The stage's state Y = y + h sum_k a_k K_{j_k} over the stage's nonzero coefficients a_k (of
// stages j_k, ascending; the zeros skipped: the same in every width). The loop over the stages is
// the outer one, so the m W independent sums proceed side by side; each component's sum still
// runs over j in ascending order from 0.0, as it always did.
// M > 0: the component count known at compile time (the one-lane file instantiates the common
// ones: the same operations, unrolled); M = 0: m at run time.
template <int W, int M = 0>
inline void stage_state(int m_run, int nonzero, const int* j, const double* a, const double* y, const double* K,
                        const double* h, double* Y) {
  const int m = M > 0 ? M : m_run, n = m * W;
  double acc[(M > 0 ? M : kMaxLaneComponents) * W];  // exactly M W with M: kept in registers
  for (int q = 0; q < n; ++q) acc[q] = 0.0;
  for (int k = 0; k < nonzero; ++k) {
    const double ak = a[k];
    const double* Kj = K + j[k] * n;
    for (int q = 0; q < n; ++q) acc[q] = acc[q] + ak * Kj[q];
  }
  for (int i = 0; i < m; ++i)
    for (int l = 0; l < W; ++l) Y[i * W + l] = y[i * W + l] + h[l] * acc[i * W + l];
}

// The same sums with the component the outer loop (one register's lanes per sum, as the wide
// kernels had it): the same operations in the same order per lane; the 4- and 8-lane files use it.
template <int W>
inline void stage_state_by_component(int m, int nonzero, const int* j, const double* a, const double* y, const double* K,
                                     const double* h, double* Y) {
  for (int i = 0; i < m; ++i) {
    double acc[W];
    for (int l = 0; l < W; ++l) acc[l] = 0.0;
    for (int k = 0; k < nonzero; ++k) {
      const double ak = a[k];
      const double* Kj = K + (j[k] * m + i) * W;
      for (int l = 0; l < W; ++l) acc[l] = acc[l] + ak * Kj[l];
    }
    for (int l = 0; l < W; ++l) Y[i * W + l] = y[i * W + l] + h[l] * acc[l];
  }
}

// The step's end: y_new = y + h sum b_j K_j, the error estimate h sum (b_j - d_j) K_j, and its
// weighted RMS norm with the weights 1 / (rtol |y| + atol_i) of the step's start (ARKODE's).
// The sums over j in ascending order (j the outer loop, as in stage_state), the norm's over i.
template <int W, int M = 0>
inline void step_end(int m_run, int stages, const double* b, const double* e, const double* y, const double* K,
                     const double* h, double rtol, const double* atol, double* y_new, double* norm) {
  const int m = M > 0 ? M : m_run, n = m * W;
  double acc_b[(M > 0 ? M : kMaxLaneComponents) * W], acc_e[(M > 0 ? M : kMaxLaneComponents) * W];
  for (int q = 0; q < n; ++q) acc_b[q] = acc_e[q] = 0.0;
  for (int j = 0; j < stages; ++j) {
    const double* k = K + j * n;
    if (b[j] != 0.0) {
      const double bj = b[j];
      for (int q = 0; q < n; ++q) acc_b[q] = acc_b[q] + bj * k[q];
    }
    if (e[j] != 0.0) {
      const double ej = e[j];
      for (int q = 0; q < n; ++q) acc_e[q] = acc_e[q] + ej * k[q];
    }
  }
  double sum[W];
  for (int l = 0; l < W; ++l) sum[l] = 0.0;
  for (int i = 0; i < m; ++i) {
    for (int l = 0; l < W; ++l) {
      const double yi = y[i * W + l];
      y_new[i * W + l] = yi + h[l] * acc_b[i * W + l];
      const double w = (h[l] * acc_e[i * W + l]) / (rtol * std::abs(yi) + atol[i * W + l]);
      sum[l] = sum[l] + w * w;
    }
  }
  for (int l = 0; l < W; ++l) norm[l] = std::sqrt(sum[l] / m);
}

// The kernels of one width, for the driver's run-time choice.
struct LaneKernels {
  int width = 1;
  void (*stage_state)(int, int, const int*, const double*, const double*, const double*, const double*, double*) = nullptr;
  void (*step_end)(int, int, const double*, const double*, const double*, const double*, const double*, double,
                   const double*, double*, double*) = nullptr;
};

LaneKernels lane_kernels_w1();
LaneKernels lane_kernels_w4();  // AVX2 (compiled with -mavx2)
LaneKernels lane_kernels_w8();  // AVX-512 (compiled with -mavx512f)

// The step's end with the common component counts unrolled (the one-lane runs' 2 (modes + 1),
// 1 to 3 modes, and the modal models' 4), for every width, and the kernels of a register of W = 4
// or 8 lanes (the stage's state by component). Each width is instantiated in its own file only
// (lane_kernels_w1.cpp, _w4.cpp, _w8.cpp), compiled for its instruction set (CMakeLists.txt): the
// linker keeps one copy of each instance, and one compiled for another instruction set would run
// there.
template <int W>
void step_end_unrolled(int m, int stages, const double* b, const double* e, const double* y, const double* K, const double* h,
                       double rtol, const double* atol, double* y_new, double* norm) {
  switch (m) {
    case 4: return step_end<W, 4>(m, stages, b, e, y, K, h, rtol, atol, y_new, norm);
    case 6: return step_end<W, 6>(m, stages, b, e, y, K, h, rtol, atol, y_new, norm);
    case 8: return step_end<W, 8>(m, stages, b, e, y, K, h, rtol, atol, y_new, norm);
    default: return step_end<W>(m, stages, b, e, y, K, h, rtol, atol, y_new, norm);
  }
}

template <int W>
LaneKernels wide_lane_kernels() {
  return {W, &stage_state_by_component<W>, &step_end_unrolled<W>};
}

}  // namespace absorber::detail::ensemble
