#pragma once
// Vector kernels for small ODE states (a few to a dozen components), installed through the
// N_Vector operation table (SUNDIALS' own extension point).
#include <nvector/nvector_serial.h>

namespace absorber::detail {

inline constexpr int kMaxSmallState = 16;

// Installs the kernels on v (integrators clone v, and with it these). Requires length <= kMaxSmallState.
void use_small_state_kernels(N_Vector v);

}  // namespace absorber::detail
