#include "dynamics/small_nvector.hpp"

#include <cmath>

namespace absorber::detail {

namespace {

// Vector kernels for the few states here. SUNDIALS' serial kernels are generic loops whose call
// overhead dominates at this size (callgrind: 46 % of all instructions in the stage sums); these
// replace them through the vector's operation table, SUNDIALS' own extension point. Results are
// accumulated locally first, so z may alias any input, as the interface allows.
template <int N>
void combine(int nvec, const sunrealtype* c, N_Vector* X, double* out) {
  double acc[N] = {};
  for (int i = 0; i < nvec; ++i) {
    const double* x = NV_DATA_S(X[i]);
    const double ci = c[i];
    for (int k = 0; k < N; ++k) acc[k] += ci * x[k];
  }
  for (int k = 0; k < N; ++k) out[k] = acc[k];
}

int linear_combination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  const int n = static_cast<int>(NV_LENGTH_S(z));
  double* out = NV_DATA_S(z);
  // The state sizes of the models (2 (dofs)): a compile-time length keeps acc in registers.
  switch (n) {
    case 4: combine<4>(nvec, c, X, out); return 0;
    case 6: combine<6>(nvec, c, X, out); return 0;
    case 8: combine<8>(nvec, c, X, out); return 0;
    default: break;
  }
  double acc[kMaxSmallState] = {};
  for (int i = 0; i < nvec; ++i) {
    const double* x = NV_DATA_S(X[i]);
    for (int k = 0; k < n; ++k) acc[k] += c[i] * x[k];
  }
  for (int k = 0; k < n; ++k) out[k] = acc[k];
  return 0;
}

void linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const int n = static_cast<int>(NV_LENGTH_S(z));
  const double* xd = NV_DATA_S(x);
  const double* yd = NV_DATA_S(y);
  double* zd = NV_DATA_S(z);
  for (int i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}

sunrealtype wrms_norm(N_Vector x, N_Vector w) {
  const int n = static_cast<int>(NV_LENGTH_S(x));
  const double* xd = NV_DATA_S(x);
  const double* wd = NV_DATA_S(w);
  double s = 0;
  for (int i = 0; i < n; ++i) s += (xd[i] * wd[i]) * (xd[i] * wd[i]);
  return std::sqrt(s / n);
}

}  // namespace

void use_small_state_kernels(N_Vector v) {
  v->ops->nvlinearcombination = linear_combination;
  v->ops->nvlinearsum = linear_sum;
  v->ops->nvwrmsnorm = wrms_norm;
}


}  // namespace absorber::detail
