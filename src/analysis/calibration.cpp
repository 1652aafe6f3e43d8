#include "absorber/analysis/calibration.hpp"

#include <algorithm>
#include <cmath>

#include "absorber/core/error.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "analysis/model_batch.hpp"
#include "dynamics/run_batch.hpp"

namespace absorber {

namespace detail {

namespace {

// The uncontrolled runs' options: the model's own reference is not known yet, so reductions are
// relative to this run's own peak (none).
SimulateOptions uncontrolled_options() {
  SimulateOptions o;
  o.reference_peak_m = 0.0;
  return o;
}

const SimulationResult& checked(const SimulationResult& r) {
  if (!r.ok) throw SimulationError("uncontrolled simulation failed: " + r.failure);
  return r;
}

}  // namespace

// The impact speed whose uncontrolled peak is the target, and the secant iterations it took.
// The uncontrolled arm (m3 = 0) is linear in phi1, so the peak is affine in the impact speed
// (impact response plus a small forced response): a secant iteration converges in a few steps.
// Starts from the printed speed. Then the uncontrolled reference at the resolved speed: that is
// the best iterate's own run (a bare-arm run reads the speed, not the iteration count), so it is
// not run again; a relative threshold is a fraction of its peak, so its t_a needs a second run.
Calibration::Calibration(const Scenario& scenario)
    : raw_(Model::uncalibrated(scenario)), target_(scenario.impact.target_peak_m.value_or(0.0)),
      tolerance_(std::min(1e-4, std::max(1e-6, 10.0 * scenario.simulation.rtol))) {
  if (scenario.impact.target_peak_m) {
    stage_ = Stage::FirstPeak;
    pending_.emplace(raw_.with_calibration(v0_, 0, {}));
  } else {
    speed_ = raw_.impact_speed_m_s();
    stage_ = Stage::Reference;
    pending_.emplace(raw_.with_calibration(speed_, 0, {}));
  }
}

SimulateOptions Calibration::options() { return uncontrolled_options(); }

void Calibration::take(const SimulationResult& run) {
  const SimulationResult& r = checked(run);
  switch (stage_) {
    case Stage::FirstPeak: {
      p0_ = r.metrics.peak_endpoint_deflection_m;
      v1_ = v0_ * target_ / p0_;
      best_v_ = v0_;
      best_err_ = std::abs(p0_ / target_ - 1.0);
      best_run_ = r;
      it_ = 1;
      stage_ = Stage::Secant;
      pending_.emplace(raw_.with_calibration(v1_, it_, {}));
      return;
    }
    case Stage::Secant: {
      iterations_ = it_;
      const double p1 = r.metrics.peak_endpoint_deflection_m;
      const double err = std::abs(p1 / target_ - 1.0);
      if (err < best_err_) {
        best_err_ = err;
        best_v_ = v1_;
        best_run_ = r;
        stalled_ = 0;
      } else {
        ++stalled_;
      }
      // Above the integration noise of the peak (~rtol), far inside the 0.1 % asked.
      if (err < tolerance_) return end_secant();
      // A peak with noise above that tolerance would keep the secant wandering: an iterate no
      // better than the best, with the best inside the 0.1 % promised, says the noise is reached;
      // more iterates would only sample it (each a bare-arm run to the horizon), so the best is kept.
      if (stalled_ >= 1 && best_err_ <= 1e-3) return end_secant();
      const double v2 = (p1 != p0_) ? v1_ + (target_ - p1) * (v1_ - v0_) / (p1 - p0_) : v1_ * target_ / p1;
      v0_ = v1_;
      p0_ = p1;
      v1_ = v2;
      if (!(v1_ > 0.0) || !std::isfinite(v1_)) throw SimulationError("impact calibration diverged");
      if (it_ == kMaxIterations) return end_secant();
      ++it_;
      pending_.emplace(raw_.with_calibration(v1_, it_, {}));
      return;
    }
    case Stage::Reference: return reference(r);
    case Stage::Relative: return finish(r);
    case Stage::Done: return;
  }
}

void Calibration::end_secant() {
  // The peak estimate carries a little integration noise: the best iterate is kept if it is
  // within the 0.1 % promised.
  if (best_err_ > 1e-3) throw SimulationError("impact calibration did not reach the target peak within 0.1 %");
  speed_ = best_v_;
  reference(best_run_);
}

void Calibration::reference(const SimulationResult& unc) {
  ref_.peak_endpoint_deflection_m = unc.metrics.peak_endpoint_deflection_m;
  if (raw_.scenario().metrics.threshold_relative) {
    stage_ = Stage::Relative;
    pending_.emplace(raw_.with_calibration(speed_, iterations_, ref_));
    return;
  }
  finish(unc);
}

void Calibration::finish(const SimulationResult& unc) {
  ref_.attenuation_time_s = unc.metrics.attenuation.time_s;
  ref_.censored = unc.metrics.attenuation.censored;
  ref_.residual_deflection_m = unc.metrics.residual_deflection_m;
  model_.emplace(raw_.with_calibration(speed_, iterations_, ref_));
  stage_ = Stage::Done;
}

std::vector<ModelOutcome> build_models(const std::vector<Scenario>& scenarios, int threads, const std::atomic<bool>* abandon) {
  std::vector<ModelOutcome> out(scenarios.size());
  std::vector<std::optional<Calibration>> cal(scenarios.size());
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    try {
      cal[i].emplace(scenarios[i]);
    } catch (...) {
      out[i].error = std::current_exception();
    }
  }
  // Step by step: every calibration's next bare-arm run in one batch.
  for (;;) {
    if (abandon && abandon->load()) {
      for (std::size_t i = 0; i < cal.size(); ++i)
        if (cal[i] && !cal[i]->done()) {
          out[i].error = std::make_exception_ptr(SimulationError("calibration abandoned: the run ended"));
          cal[i].reset();
        }
      break;
    }
    std::vector<RunSpec> runs;
    std::vector<std::size_t> who;
    for (std::size_t i = 0; i < cal.size(); ++i)
      if (cal[i] && !cal[i]->done()) {
        runs.push_back({&cal[i]->pending(), std::nullopt, Calibration::options()});
        who.push_back(i);
      }
    if (runs.empty()) break;
    std::vector<std::exception_ptr> errors;
    const std::vector<SimulationResult> got = simulate_runs(runs, threads, &errors);
    for (std::size_t k = 0; k < who.size(); ++k) {
      const std::size_t i = who[k];
      try {
        if (errors[k]) std::rethrow_exception(errors[k]);
        cal[i]->take(got[k]);
      } catch (...) {
        out[i].error = std::current_exception();
        cal[i].reset();
      }
    }
  }
  for (std::size_t i = 0; i < cal.size(); ++i)
    if (cal[i]) out[i].model.emplace(cal[i]->model());
  return out;
}

}  // namespace detail

Model build_model(const Scenario& scenario) {
  detail::Calibration c(scenario);
  Workspace ws(c.pending());
  while (!c.done()) c.take(simulate(c.pending(), ws, std::nullopt, detail::Calibration::options()));
  return c.model();
}

}  // namespace absorber
