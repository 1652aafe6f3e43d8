#pragma once
// Secs 5-7 of the paper as code: the scaled equations (34)-(35), the slow flow of the 2:1
// internal resonance (modulation equations 56-61) in Cartesian and polar form, the invariant
// E = a1^2 + v a2^2 (66), the equilibria a1 = a2 = 0 and their Jacobian (70)-(71), and, beyond the
// paper, the activation threshold: the link amplitude above which the absorber's state a2 = 0 is
// unstable, so that the absorber engages at all.
//
// All of it is built on the coefficients of eqs (25)-(26) (the paper model), whatever model a run
// simulates. Amplitudes are reported in physical units: a1 as the endpoint deflection amplitude in
// metres, a2 in radians; the bookkeeping epsilon of eqs (30), (33), (49) cancels from them.
#include <Eigen/Dense>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "absorber/model/coefficients.hpp"
#include "absorber/dynamics/impact.hpp"
#include "absorber/dynamics/metrics.hpp"
#include "absorber/model/model.hpp"

namespace absorber {

// The constants of the slow flow for one design, unscaled (epsilon = 1: eqs 28-29 units:
// x = phi1 / l2, y = beta, t* = omega_beta t). The scaled ones are eta / epsilon, sigma / epsilon.
struct SlowFlowParameters {
  NondimensionalCoefficients nd;  // d1..d12, eta11, eta22, omega_phi_beta, v
  double omega = 2.0;             // omega_phi_beta (2 when tuned)
  double detuning = 0.0;          // epsilon sigma of eq (49): 2 - omega_phi_beta
  double omega_beta_rad_s = 1.0;
  double l2_m = 1.0;
  double metres_per_x = 1.0;  // endpoint deflection per unit x: l2 u1(l2)
  MotionKind motion = MotionKind::Sec8;
};
// Throws InputError without an absorber (there is no slow flow of one mode).
SlowFlowParameters slow_flow_parameters(const Model& model, const Coefficients& c);

// The slowly varying terms of the joint motion at time t (unscaled, per t*): g2, g3 of eqs (47)-(48)
// times epsilon, and the quasi-static deflections.
struct SlowForcing {
  double G2 = 0.0, G3 = 0.0;
  double x_static_g1 = 0.0;  // -2 g1 epsilon: the O(1) quasi-static x of eq (45) (b6, b7 terms)
  double x_static = 0.0;     // plus the centripetal b8, b9 terms: what the reconstruction adds
};
SlowForcing slow_forcing(const SlowFlowParameters& p, double t_s);

// Complex modal amplitudes z1 = 2 A1 = a1 exp(j theta1), z2 = 2 A2 = a2 exp(j theta2) (eqs 54-55),
// unscaled, and the map to and from the physical state of eqs (25)-(26) at time t:
//   x = x_static + Re(z1 exp(j w t*)),  y = Re(z2 exp(j t*)).
struct ModalAmplitudes {
  std::complex<double> z1, z2;
};
ModalAmplitudes modal_amplitudes_from_state(const SlowFlowParameters& p, const SlowForcing& f, double t_s,
                                            const FlexState& x);
FlexState state_from_modal_amplitudes(const SlowFlowParameters& p, const SlowForcing& f, double t_s,
                                      const ModalAmplitudes& z);

enum class SlowFlowForm { Cartesian, Polar };

struct SlowFlowOptions {
  double epsilon = 0.01;  // bookkeeping; the results in metres, radians, seconds do not depend on it
  SlowFlowForm form = SlowFlowForm::Cartesian;  // polar: singular at a1 = 0 (used after the impact only)
  bool undamped = false;  // zeta11 = zeta22 = 0 (the paper's Fig 7)
  double rtol = 1e-8;  // the flow's own error is O(epsilon) of the amplitudes: far larger
  double sample_interval_s = 0.05;  // grid of the recorded amplitudes and of the envelope metrics
  bool record = true;               // keep the samples (the metrics are computed either way)
  // Samples between the integrator's steps: 3 = cubic Hermite from the step ends (free; E of
  // eq 66 within ~3e-5 relative on the grid at rtol 1e-8: enough for the envelope metrics),
  // 5 = ARKODE's quintic (~4 extra right-hand sides per sample, ~2e-6; what absorber-sim writes).
  // The step points themselves, where the invariant is checked, are unaffected.
  int sample_interpolant_degree = 3;
};

struct ModalSample {
  double t_s = 0.0;
  double a1_m = 0.0;       // link amplitude as endpoint deflection amplitude
  double a2_rad = 0.0;     // absorber amplitude
  double gamma_rad = 0.0;  // eq (60), wrapped to (-pi, pi]
  double energy = 0.0;     // E = a1^2 + v a2^2 of eq (66), unscaled (x units)
  double envelope_m = 0.0;  // crest of |delta(l2, t)|: |static| + a1
  ModalAmplitudes z;
};

// Beyond the paper: linearising the slow flow about a2 = 0 at link amplitude a1 (no link
// damping) gives a2 growth rate lambda = -eta22/2 + sqrt(nu^2 - delta^2) per t*, with
// nu = d12 w^2 a1 / 4 and delta the effective detuning; a2 grows iff a1 exceeds
// a1_th = 4 sqrt(delta^2 + eta22^2 / 4) / (d12 w^2). From a small start a2_0 on the growing
// direction, the first full exchange (a1 minimum) comes after ln(2 a2_max / a2_0) / lambda with
// a2_max = a1 / sqrt(v) (the sech solution of the undamped resonant flow).
struct ActivationEstimate {
  double threshold_m = 0.0;         // endpoint amplitude above which the absorber engages
  double link_amplitude_m = 0.0;    // the link's amplitude just after the impact
  bool engages = false;
  double growth_rate_per_s = 0.0;   // of a2 at that amplitude (negative: it decays)
  double absorber_amplitude_rad = 0.0;  // a2 at the impact, on the growing direction
  std::optional<double> first_exchange_time_s;  // predicted, after the impact (engaging only)
  std::string failure;  // non-empty: the slow flow to the impact failed and nothing above holds
};
ActivationEstimate activation_estimate(const SlowFlowParameters& p, const SlowForcing& f, double t_s,
                                       const ModalAmplitudes& z, bool undamped = false);

// Eqs (67)-(71): the Jacobian of the polar flow (a1, a2, gamma) at a1 = a2 = 0, by central
// differences (exact here: the flow is linear and quadratic in the amplitudes), and of the
// Cartesian flow (p1, q1, p2, q2); in the scaled slow time T1 = epsilon t*.
struct EquilibriumAnalysis {
  Eigen::Matrix3d polar_jacobian;
  Eigen::Vector3cd polar_eigenvalues;
  Eigen::Matrix4d cartesian_jacobian;
  Eigen::Vector4cd cartesian_eigenvalues;
  double mu1 = 0.0, mu2 = 0.0;  // -zeta11 / 2, -zeta22 / 2 (eq 71)
};

struct SlowFlowResult {
  bool ok = false;
  std::string failure;
  double epsilon = 0.0;
  SlowFlowParameters parameters;
  Coefficients coefficients;  // of eqs (25)-(26) for the design
  ImpactOutcome impact;
  ActivationEstimate activation;
  std::vector<ModalSample> samples;  // on the sample grid, from t = 0
  Metrics metrics;                   // of the envelope (peak, t_a, residual, reductions, max a2)
  std::optional<double> first_exchange_time_s;  // first a1 minimum after the impact, in this flow
  double energy_after_impact = 0.0;
  double max_relative_energy_change = 0.0;  // of E at the step points after the impact (undamped: ~0)
  EquilibriumAnalysis equilibria;  // about gamma = 0 at the impact time (eqs 70-71), for the summary
  long rhs_evaluations = 0, steps = 0;
};

// The slow flow from t = 0 (beta = beta0, at rest) through the impact (the same impulsive velocity
// jump as simulate(): eq 18 on the reconstructed state) to t_end. A pulse impact is treated as
// impulsive. Never throws for a failed integration.
SlowFlowResult run_slow_flow(const Model& model, const std::optional<AbsorberDesign>& design,
                             const SlowFlowOptions& options = {});

// Only up to the impact: the activation estimate of a design (cheap; every summary reports it).
// Never throws for a failed integration: the estimate says so in `failure`.
ActivationEstimate activation_at_impact(const Model& model, const std::optional<AbsorberDesign>& design);

// Eqs (34)-(35) integrated directly (scaled variables phi, psi, time t*, the phi_ddot terms of
// the epsilon bracket moved to the left as inertia), recorded in physical units on the sample grid.
struct ScaledRun {
  bool ok = false;
  std::string failure;
  std::vector<double> t_s, phi1_m, phi1_rate_m_s, beta_rad, beta_rate_rad_s;
};
ScaledRun integrate_scaled_equations(const Model& model, const AbsorberDesign& design, double epsilon,
                                     double sample_interval_s, double rtol = 1e-10);

EquilibriumAnalysis equilibrium_analysis(const SlowFlowParameters& p, double epsilon, double gamma_rad,
                                         double t_s = 0.0);

}  // namespace absorber
