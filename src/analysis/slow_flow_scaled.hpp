#pragma once
// The slow flow in its scaled variables (internal to slow_flow*.cpp): the damping and detuning
// over epsilon, the slow time T1, and the Cartesian flow of the scaled amplitudes, which both the
// runs (slow_flow.cpp) and the equilibrium analysis at the origin (slow_flow_equilibria.cpp) use.
#include <complex>

#include "absorber/analysis/slow_flow.hpp"

namespace absorber::slow_scaled {

using cd = std::complex<double>;
constexpr cd kJ{0.0, 1.0};

// Damping of the flow in scaled slow time: zeta = eta / epsilon (eq 33).
struct Scaled {
  const SlowFlowParameters& p;
  double eps, zeta11, zeta22, sigma;
  Scaled(const SlowFlowParameters& par, double e, bool undamped)
      : p(par), eps(e), zeta11(undamped ? 0.0 : par.nd.eta11 / e), zeta22(undamped ? 0.0 : par.nd.eta22 / e),
        sigma(par.detuning / e) {}
  double time_s(double T1) const { return T1 / (eps * p.omega_beta_rad_s); }
  double slow_time(double t_s) const { return eps * p.omega_beta_rad_s * t_s; }
};

// The phase rate of the link's own (joint-motion) terms, Gamma1 = (G2 - d4 w^2 x_s) / (2 w), unscaled.
// Our solvability condition of eq (47) gives -d4 w^2 x_s = 2 d4 w^2 g1 where eq (52) prints
// d4 g1 w^2: x0 x0'' carries the quasi-static part -2 g1 (eq 45 with its "+ cc") times -w^2 A1.
// The factor only moves the phase under joint acceleration (|d4 x_s| ~ 1e-8 here).
inline double gamma1(const SlowFlowParameters& p, const SlowForcing& f) {
  const double w = p.omega;
  return (f.G2 - p.nd.d4 * w * w * f.x_static_g1) / (2.0 * w);
}

// Cartesian slow flow, eqs (52)-(53) divided through, with Z = z / epsilon and T1 = epsilon t*:
//   Z1' = (-zeta11/2 - j Gamma1/eps) Z1 + j d5/(2w) Z2^2 exp(j sigma T1)
//   Z2' = (-zeta22/2 - j G3/(2 eps)) Z2 + j d12 w^2/4 Z1 conj(Z2) exp(-j sigma T1)
inline void cartesian_rhs(const Scaled& s, double T1, const double* y, double* dy) {
  const SlowFlowParameters& p = s.p;
  const SlowForcing f = slow_forcing(p, s.time_s(T1));
  const double w = p.omega;
  const cd Z1{y[0], y[1]}, Z2{y[2], y[3]};
  const cd e = std::polar(1.0, s.sigma * T1);
  const cd dZ1 = (-0.5 * s.zeta11 - kJ * gamma1(p, f) / s.eps) * Z1 + kJ * (p.nd.d5 / (2.0 * w)) * Z2 * Z2 * e;
  const cd dZ2 = (-0.5 * s.zeta22 - kJ * (0.5 * f.G3 / s.eps)) * Z2 + kJ * (p.nd.d12 * w * w / 4.0) * Z1 * std::conj(Z2) * std::conj(e);
  dy[0] = dZ1.real();
  dy[1] = dZ1.imag();
  dy[2] = dZ2.real();
  dy[3] = dZ2.imag();
}

}  // namespace absorber::slow_scaled
