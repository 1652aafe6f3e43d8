#include "absorber/analysis/calibration.hpp"

#include <algorithm>
#include <cmath>

#include "absorber/core/error.hpp"
#include "absorber/dynamics/simulate.hpp"

namespace absorber {

namespace {

// The uncontrolled run's result; the model's own reference is not known yet, so reductions are
// relative to this run's own peak (none).
SimulationResult uncontrolled_run(const Model& m, Workspace& ws) {
  SimulateOptions o;
  o.reference_peak_m = 0.0;
  SimulationResult r = simulate(m, ws, std::nullopt, o);
  if (!r.ok) throw SimulationError("uncontrolled simulation failed: " + r.failure);
  return r;
}

// The impact speed whose uncontrolled peak is the target, and the secant iterations it took.
// The uncontrolled arm (m3 = 0) is linear in phi1, so the peak is affine in the impact speed
// (impact response plus a small forced response): a secant iteration converges in a few steps.
// Starts from the printed speed.
std::pair<double, int> calibrated_impact_speed(const Model& raw, Workspace& ws, double target) {
  const double tolerance = std::min(1e-4, std::max(1e-6, 10.0 * raw.scenario().simulation.rtol));
  auto peak = [&](double v, int it) {
    return uncontrolled_run(raw.with_calibration(v, it, {}), ws).metrics.peak_endpoint_deflection_m;
  };
  double v0 = 0.3;
  double p0 = peak(v0, 0);
  double v1 = v0 * target / p0;
  double best_v = v0, best_err = std::abs(p0 / target - 1.0);
  int iterations = 0;
  for (int it = 1; it <= 12; ++it) {
    iterations = it;
    const double p1 = peak(v1, it);
    const double err = std::abs(p1 / target - 1.0);
    if (err < best_err) {
      best_err = err;
      best_v = v1;
    }
    // Above the integration noise of the peak (~rtol), far inside the 0.1 % asked.
    if (err < tolerance) break;
    const double v2 = (p1 != p0) ? v1 + (target - p1) * (v1 - v0) / (p1 - p0) : v1 * target / p1;
    v0 = v1;
    p0 = p1;
    v1 = v2;
    if (!(v1 > 0.0) || !std::isfinite(v1)) throw SimulationError("impact calibration diverged");
  }
  // The peak estimate carries a little noise (more with several modes, whose sum is not one
  // sinusoid): the best iterate is kept if it is within the 0.1 % promised.
  if (best_err > 1e-3) throw SimulationError("impact calibration did not reach the target peak within 0.1 %");
  return {best_v, iterations};
}

}  // namespace

Model build_model(const Scenario& scenario) {
  const Model raw = Model::uncalibrated(scenario);
  Workspace ws(raw);
  double speed = raw.impact_speed_m_s();
  int iterations = 0;
  if (scenario.impact.target_peak_m)
    std::tie(speed, iterations) = calibrated_impact_speed(raw, ws, *scenario.impact.target_peak_m);

  // The uncontrolled reference at the resolved speed. A relative threshold is a fraction of this
  // very peak, so its t_a needs a second run once the peak is known.
  const Model at_speed = raw.with_calibration(speed, iterations, {});
  SimulationResult unc = uncontrolled_run(at_speed, ws);
  UncontrolledReference ref;
  ref.peak_endpoint_deflection_m = unc.metrics.peak_endpoint_deflection_m;
  if (scenario.metrics.threshold_relative) unc = uncontrolled_run(raw.with_calibration(speed, iterations, ref), ws);
  ref.attenuation_time_s = unc.metrics.attenuation.time_s;
  ref.censored = unc.metrics.attenuation.censored;
  ref.residual_deflection_m = unc.metrics.residual_deflection_m;
  return raw.with_calibration(speed, iterations, ref);
}

}  // namespace absorber
