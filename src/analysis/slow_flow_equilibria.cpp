// The equilibrium analysis of the slow flow at the origin a1 = a2 = 0 (eqs 56-61): the Jacobians of
// its polar and Cartesian forms and their eigenvalues, in the scaled variables of slow_flow_scaled.hpp.
#include <cmath>

#include "absorber/analysis/slow_flow.hpp"
#include "analysis/slow_flow_scaled.hpp"

namespace absorber {

using slow_scaled::cartesian_rhs;
using slow_scaled::gamma1;
using slow_scaled::Scaled;


EquilibriumAnalysis equilibrium_analysis(const SlowFlowParameters& p, double eps, double gamma, double t_s) {
  const Scaled s(p, eps, false);
  const double T1 = s.slow_time(t_s);
  EquilibriumAnalysis e;
  e.mu1 = -0.5 * s.zeta11 + 0.0;  // + 0.0: no "-0" in the reports
  e.mu2 = -0.5 * s.zeta22 + 0.0;
  // Central differences: exact for the linear part, and the quadratic terms cancel at 0.
  const double h = 1e-6;
  // Polar (a1, a2, gamma) at a1 = a2 = 0. gamma' divides by a1; on the equilibria a2 = 0 that
  // term vanishes, so its row is taken along a2 = 0 (the a2 column of that row is then 0).
  const SlowForcing fo = slow_forcing(p, t_s);
  auto polar = [&](double a1, double a2, double g, double* f) {
    const double w = p.omega, d5 = p.nd.d5, d12 = p.nd.d12;
    f[0] = -0.5 * s.zeta11 * a1 + d5 / (2.0 * w) * a2 * a2 * std::sin(g);
    f[1] = -0.5 * s.zeta22 * a2 - d12 * w * w / 4.0 * a1 * a2 * std::sin(g);
    const double slow_term = (a1 == 0.0 || a2 == 0.0) ? 0.0 : d5 / (2.0 * w * a1) * a2 * a2 * std::cos(g);
    f[2] = -gamma1(p, fo) / eps + slow_term - 2.0 * (-0.5 * fo.G3 / eps + d12 * w * w / 4.0 * a1 * std::cos(g)) - s.sigma;
  };
  const double base[3] = {0.0, 0.0, gamma};
  for (int k = 0; k < 3; ++k) {
    double xp[3] = {base[0], base[1], base[2]}, xm[3] = {base[0], base[1], base[2]};
    xp[k] += h;
    xm[k] -= h;
    double fp[3], fm[3];
    if (k == 1) {  // along a2 at a1 = 0 only (56)-(57) are defined; gamma' is not
      polar(0.0, h, gamma, fp);
      polar(0.0, -h, gamma, fm);
      fp[2] = fm[2] = 0.0;
    } else {
      polar(xp[0], xp[1], xp[2], fp);
      polar(xm[0], xm[1], xm[2], fm);
    }
    for (int i = 0; i < 3; ++i) e.polar_jacobian(i, k) = (fp[i] - fm[i]) / (2.0 * h);
  }
  e.polar_eigenvalues = e.polar_jacobian.eigenvalues();
  for (int k = 0; k < 4; ++k) {
    double yp[4] = {0, 0, 0, 0}, ym[4] = {0, 0, 0, 0}, fp[4], fm[4];
    yp[k] = h;
    ym[k] = -h;
    cartesian_rhs(s, T1, yp, fp);
    cartesian_rhs(s, T1, ym, fm);
    for (int i = 0; i < 4; ++i) e.cartesian_jacobian(i, k) = (fp[i] - fm[i]) / (2.0 * h);
  }
  e.cartesian_eigenvalues = e.cartesian_jacobian.eigenvalues();
  return e;
}

}  // namespace absorber
