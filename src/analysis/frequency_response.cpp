#include "absorber/analysis/frequency_response.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <optional>

#include "absorber/analysis/calibration.hpp"
#include "absorber/dynamics/simulate.hpp"

namespace absorber {

namespace {

// The linear system about rest: y' = A y + B f (f the force of the impact's direction, per N),
// tip = C y.
struct Linear {
  Eigen::MatrixXd a;
  Eigen::VectorXd b, c;
};

// A by central differences of the right-hand side about y = 0 (at rest with the joints held, the
// right-hand side is autonomous); B from the impact's velocity jump per unit impulse (a short run
// to just after the impact); C the tip's mode-shape value on phi1.
std::optional<Linear> linearise(const Scenario& base, const std::optional<AbsorberDesign>& design, std::string* failure) {
  // B and C below take the first mode's rate and coordinate: with more modes the "tip" would be
  // the first mode's share only, so say it cannot be drawn rather than draw it.
  if (base.modes > 1) {
    *failure = "the linear response is drawn for one beam mode (this scenario has " + std::to_string(base.modes) + ")";
    return std::nullopt;
  }
  Scenario s = base;
  s.motion = MotionKind::None;
  s.impact.target_peak_m.reset();
  s.impact.mode = ImpactMode::JointsLocked;
  s.simulation.t_end_s = s.impact.time_s + 0.05;
  s.metrics.residual_window_s = 0.01;
  const Model m = build_model(s);
  Workspace ws(m);
  const SimulationResult run = simulate(m, ws, design, SimulateOptions{});
  if (!run.ok) {
    *failure = "the impact's run failed: " + run.failure;
    return std::nullopt;
  }
  RightHandSide rhs(m, design);
  const int n = rhs.size(), dof = n / 2;
  Linear l;
  l.a.resize(n, n);
  std::vector<double> y(n, 0.0), up(n), down(n);
  // Steps on the scale of the impact's response (the deflection's and the rates'), where the
  // model's geometric terms are ~1e-12 of the linear ones.
  const double scale = 1e-6;
  for (int j = 0; j < n; ++j) {
    const double h = j < dof ? scale : scale * std::max(1.0, run.omega_phi_rad_s);
    std::string error;
    y[j] = h;
    if (!rhs(0.0, y.data(), up.data(), &error)) {
      *failure = error;
      return std::nullopt;
    }
    y[j] = -h;
    if (!rhs(0.0, y.data(), down.data(), &error)) {
      *failure = error;
      return std::nullopt;
    }
    y[j] = 0.0;
    for (int i = 0; i < n; ++i) l.a(i, j) = (up[i] - down[i]) / (2.0 * h);
  }
  l.b = Eigen::VectorXd::Zero(n);
  const double impulse = run.impact.impulse_N_s;
  if (!(impulse > 0.0)) {
    *failure = "the scenario has no impact to give the force's direction";
    return std::nullopt;
  }
  l.b(dof) = run.impact.dphi_rate_m_s / impulse;
  if (design) l.b(n - 1) = run.impact.dbeta_rate_rad_s / impulse;
  l.c = Eigen::VectorXd::Zero(n);
  l.c(0) = run.coefficients.u1_tip;
  return l;
}

double magnitude(const Linear& l, double w) {
  const Eigen::Index n = l.a.rows();
  const Eigen::MatrixXcd m = std::complex<double>(0.0, w) * Eigen::MatrixXcd::Identity(n, n) - l.a.cast<std::complex<double>>();
  const Eigen::VectorXcd x = m.partialPivLu().solve(l.b.cast<std::complex<double>>());
  return std::abs(l.c.cast<std::complex<double>>().dot(x));
}

}  // namespace

FrequencyResponse tip_frequency_response(const Model& model, const AbsorberDesign& design, const std::vector<double>& g) {
  FrequencyResponse r;
  if (model.scenario().motion == MotionKind::Free) {
    r.failure = "the frequency response holds the joints: free joints are another system";
    return r;
  }
  try {
    const std::optional<Linear> bare = linearise(model.scenario(), std::nullopt, &r.failure);
    if (!bare) return r;
    const std::optional<Linear> with = linearise(model.scenario(), design, &r.failure);
    if (!with) return r;
    const Coefficients arm = compute_coefficients(model, std::nullopt);
    r.omega_primary_rad_s = std::sqrt(arm.k11_N_per_m / arm.m11_kg);
    // The static tip at a frequency 1e-6 of the link's (the bare arm's state may hold a free,
    // uncoupled absorber coordinate, which makes A itself singular): 1 + O(1e-12) of the static.
    const double stat = magnitude(*bare, 1e-6 * r.omega_primary_rad_s);
    for (double x : g) {
      r.frequency_ratio.push_back(x);
      r.bare_arm.push_back(magnitude(*bare, x * r.omega_primary_rad_s) / stat);
      r.with_absorber.push_back(magnitude(*with, x * r.omega_primary_rad_s) / stat);
    }
    r.ok = true;
  } catch (const std::exception& e) {
    r.failure = e.what();
  }
  return r;
}

std::array<FixedPoint, 2> den_hartog_fixed_points(double mu, double f) {
  const double p = 2.0 * (1.0 + f * f + mu * f * f) / (2.0 + mu), q = 2.0 * f * f / (2.0 + mu);
  const double root = std::sqrt(std::max(0.25 * p * p - q, 0.0));
  std::array<FixedPoint, 2> out;
  for (int i = 0; i < 2; ++i) {
    const double g = std::sqrt(0.5 * p + (i == 0 ? -root : root));
    out[static_cast<std::size_t>(i)] = {g, 1.0 / std::abs(1.0 - g * g * (1.0 + mu))};
  }
  return out;
}

}  // namespace absorber
