// Metric definitions (docs/model.md, Metrics) on synthetic signals with known answers:
// a decaying sine A e^{-t/tau} sin(w t) falls below L for good at tau ln(A/L) (to within the
// quarter period where the last peak above L sits); a beating signal that rises again must give
// the *last* time at or above L; a constant-amplitude signal is censored.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "absorber/dynamics/metrics.hpp"

using namespace absorber;

namespace {
constexpr double kW = 2 * std::numbers::pi * 36.0;  // about the link's frequency

MetricsConfig config(double t_end) {
  MetricsConfig c;
  c.impact_time_s = 10.0;
  c.t_end_s = t_end;
  c.threshold_m = 0.01;
  c.residual_window_s = 5.0;
  c.censor_window_s = 2 * 2 * std::numbers::pi / kW;
  c.omega_rad_s = kW;
  return c;
}

// Feeds delta and its rate (central difference of the closed form) at a step of `dt`,
// irregular by +-20 % like an integrator's steps.
template <class F>
Metrics run(const MetricsConfig& c, F&& delta, double dt = 0.5 * 2 * std::numbers::pi / kW / 9) {
  MetricsAccumulator acc(c);
  auto at = [&](double t) { return t < c.impact_time_s ? 0.0 : delta(t - c.impact_time_s); };
  long k = 0;
  for (double t = 0; t <= c.t_end_s; t += dt * (1.0 + 0.2 * std::sin(1.7 * k++))) {
    const double e = 1e-7;
    acc.add(t, at(t), (at(t + e) - at(t - e)) / (2 * e), 0.0);
  }
  return acc.finish();
}
}  // namespace

TEST(Metrics, DecayingSine) {
  const double A = 0.08, tau = 3.0;
  const MetricsConfig c = config(40.0);
  const Metrics m = run(c, [&](double s) { return A * std::exp(-s / tau) * std::sin(kW * s); });
  const double period = 2 * std::numbers::pi / kW;
  EXPECT_TRUE(m.attenuation.ever_reached);
  EXPECT_FALSE(m.attenuation.censored);
  EXPECT_NEAR(m.attenuation.time_s, tau * std::log(A / 0.01), 0.5 * period);
  // Peak: first crest at w s = atan(w tau); the crest model is good to ~1e-5 at ~18 steps a period.
  const double s_peak = std::atan(kW * tau) / kW;
  EXPECT_NEAR(m.peak_endpoint_deflection_m, A * std::exp(-s_peak / tau) * std::sin(kW * s_peak), 2e-5 * A);
  // Residual over the last 5 s: the envelope at t = 25 s after the impact (30 s from start... of window).
  EXPECT_NEAR(m.residual_deflection_m, A * std::exp(-25.0 / tau), 0.01 * A * std::exp(-25.0 / tau));
}

TEST(Metrics, BeatingSignalThatRisesAgainGivesTheLastTime) {
  // Envelope 0.02 |cos(pi s / 20)|: below 0.01 from ~6.7 s to ~13.3 s, above again until ~26.7 s.
  const MetricsConfig c = config(40.0);
  const Metrics m = run(c, [](double s) { return 0.02 * std::abs(std::cos(std::numbers::pi * s / 20.0)) * std::sin(kW * s) *
                                                 (s < 30.0 ? 1.0 : 0.0); });
  const double last = 20.0 / std::numbers::pi * (std::numbers::pi - std::acos(0.5)) + 0.0;  // 13.33 s: first re-fall
  const double second = 20.0 + 20.0 / std::numbers::pi * std::acos(0.5);                    // 26.67 s: for good
  EXPECT_GT(m.attenuation.time_s, last + 5.0);
  EXPECT_NEAR(m.attenuation.time_s, second, 0.05);
}

TEST(Metrics, ConstantAmplitudeIsCensored) {
  const MetricsConfig c = config(30.0);
  const Metrics m = run(c, [](double s) { return 0.03 * std::sin(kW * s); });
  EXPECT_TRUE(m.attenuation.censored);
  EXPECT_DOUBLE_EQ(m.attenuation.time_s, 20.0);  // t_end - impact: a lower bound
  EXPECT_NEAR(m.residual_deflection_m, 0.03, 1e-6);
}

TEST(Metrics, NeverAboveThresholdGivesZero) {
  const MetricsConfig c = config(30.0);
  const Metrics m = run(c, [](double s) { return 0.005 * std::sin(kW * s); });
  EXPECT_FALSE(m.attenuation.ever_reached);
  EXPECT_EQ(m.attenuation.time_s, 0.0);
}

TEST(Metrics, ReductionTimesAgainstAReferencePeak) {
  MetricsConfig c = config(40.0);
  c.reference_peak_m = 0.1;  // the uncontrolled peak
  const double A = 0.1, tau = 4.0;
  const Metrics m = run(c, [&](double s) { return A * std::exp(-s / tau) * std::sin(kW * s); });
  const double period = 2 * std::numbers::pi / kW;
  const double fractions[3] = {0.5, 0.25, 0.1};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(m.reductions[k].level_m, fractions[k] * 0.1, 1e-15);
    EXPECT_NEAR(m.reductions[k].time_s, tau * std::log(1.0 / fractions[k]), 0.5 * period) << k;
  }
}

TEST(Metrics, CrestBetweenSamplesIsRecoveredForTheThreshold) {
  // Crests of 0.010003 m halfway between samples 6 a period apart: the samples reach only
  // 0.010003 cos(pi/6) = 0.00866 m; the crest model recovers the crest, and so the level.
  MetricsConfig c = config(20.0);
  const double dt = 2 * std::numbers::pi / kW / 6;
  MetricsAccumulator acc(c);
  double sampled_max = 0;
  const double offset = 0.5 * kW * dt + 0.01;  // crests nearly halfway; no sample on a zero
  const double s_cut = (72.5 * std::numbers::pi - offset) / kW;  // a zero of the signal, ~1 s
  for (long k = 0; k * dt <= c.t_end_s; ++k) {
    const double t = k * dt, s = t - c.impact_time_s, ph = kW * s + offset;
    const bool on = s >= 0 && s < s_cut;
    const double d = on ? 0.010003 * std::cos(ph) : 0.0, rate = on ? -0.010003 * kW * std::sin(ph) : 0.0;
    sampled_max = std::max(sampled_max, std::abs(d));
    acc.add(t, d, rate, 0.0);
  }
  const Metrics m = acc.finish();
  EXPECT_LT(sampled_max, 0.0088);
  EXPECT_TRUE(m.attenuation.ever_reached);
  EXPECT_NEAR(m.peak_endpoint_deflection_m, 0.010003, 1e-12);
  // The last crest is at w s + offset = 72 pi; it stays above 0.01 until acos(0.01 / 0.010003) / w later.
  const double last = (72 * std::numbers::pi - offset + std::acos(0.01 / 0.010003)) / kW;
  EXPECT_NEAR(m.attenuation.time_s, last, 1e-9);
}

TEST(Metrics, EnvelopeAndDecayIntegralOfAKnownEnvelope) {
  // delta = A e^{-s/tau} sin(w s): hypot(delta, delta'/w) = A e^{-s/tau} (1 + O(1/(w tau))), here
  // 1/(w tau) = 1.5e-3. Its crossing of L is at tau ln(A/L) (no quarter-period quantisation, unlike
  // t_a), and the integral of its square over [0, T] is A^2 tau / 2 (1 - e^{-2T/tau}).
  const double A = 0.08, tau = 3.0, T = 30.0;
  const MetricsConfig c = config(10.0 + T);
  const Metrics m = run(c, [&](double s) { return A * std::exp(-s / tau) * std::sin(kW * s); });
  const double t_star = tau * std::log(A / 0.01);
  EXPECT_FALSE(m.envelope_attenuation.censored);
  EXPECT_NEAR(m.envelope_attenuation.time_s, t_star, 3e-3 * t_star);
  const double integral = 0.5 * A * A * tau * (1.0 - std::exp(-2.0 * T / tau));
  EXPECT_NEAR(m.decay_integral_m2_s, integral, 3e-3 * integral);
  // The envelope is at or above |delta|: its time is never less than t_a.
  EXPECT_GE(m.envelope_attenuation.time_s, m.attenuation.time_s);
}

TEST(Metrics, EnvelopeOfAConstantAmplitudeIsCensored) {
  const MetricsConfig c = config(30.0);
  const Metrics m = run(c, [](double s) { return 0.03 * std::sin(kW * s); });
  EXPECT_TRUE(m.envelope_attenuation.censored);
  EXPECT_NEAR(m.decay_integral_m2_s, 0.03 * 0.03 * 20.0, 1e-3 * 0.03 * 0.03 * 20.0);  // A^2 T
}

// Several modes (one_mode false): a two-tone signal, the first mode and one 6.27 times faster
// (a clamped-free beam's second), fed with its exact rate at steps of ~1/12 of the fast period
// (irregular, as an integrator's). The one-mode crest model would count the fast tone's rate as
// amplitude; the step's cubic Hermite interpolant must give the signal's true maximum and its
// last crossing of the threshold. Reference: the closed form, its maximum found on a 100 times
// finer grid refined by golden-section search, and its last crossing by bisection.
TEST(Metrics, SeveralModesCrestsAreTheSignalsMaximumAndLastCrossing) {
  MetricsConfig c = config(12.0);
  c.one_mode = false;
  const double w2 = 6.27 * kW, a1 = 0.0101, a2 = 0.002;
  // From rest at the impact, as a struck arm; decays so that its last time above 0.01 m falls
  // within the run.
  const auto d = [&](double s) { return std::exp(-s / 0.6) * (a1 * std::sin(kW * s) + a2 * std::sin(w2 * s)); };
  const auto rate = [&](double s) {
    const double e = std::exp(-s / 0.6);
    return e * (a1 * kW * std::cos(kW * s) + a2 * w2 * std::cos(w2 * s)) - d(s) / 0.6;
  };
  MetricsAccumulator acc(c);
  const double dt = 2 * std::numbers::pi / w2 / 12;
  long k = 0;
  for (double t = 0; t <= c.t_end_s; t += dt * (1.0 + 0.2 * std::sin(1.7 * k++))) {
    const double s = t - c.impact_time_s;
    acc.add(t, s < 0 ? 0.0 : d(s), s < 0 ? 0.0 : rate(s), 0.0);
  }
  const Metrics m = acc.finish();
  // The true maximum of |d| after the impact: a fine grid, then golden-section on its best cell.
  double best_s = 0, best = 0;
  for (double s = 0; s < 2.0; s += dt / 100)
    if (std::abs(d(s)) > best) best = std::abs(d(s)), best_s = s;
  double lo = best_s - dt / 100, hi = best_s + dt / 100;
  for (int i = 0; i < 100; ++i) {
    const double m1 = hi - 0.618 * (hi - lo), m2 = lo + 0.618 * (hi - lo);
    (std::abs(d(m1)) > std::abs(d(m2)) ? hi : lo) = std::abs(d(m1)) > std::abs(d(m2)) ? m2 : m1;
  }
  best = std::max(best, std::abs(d(0.5 * (lo + hi))));
  // A cubic Hermite interpolant's error on a step h: at most h^4 / 384 max|d''''| (the textbook
  // bound), with the longest step, 1.2 dt, and |d''''| <= a1 w^4 + a2 w2^4 (the decay aside).
  const double bound = std::pow(1.2 * dt, 4) / 384 * (a1 * std::pow(kW, 4) + a2 * std::pow(w2, 4));
  EXPECT_NEAR(m.peak_endpoint_deflection_m, best, bound);
  // The last time |d| >= 0.01: scan back from the end for the last fine cell above, then bisect.
  double s_hi = c.t_end_s - c.impact_time_s;
  while (std::abs(d(s_hi)) < 0.01 && s_hi > 0) s_hi -= dt / 100;
  double up = s_hi, down = s_hi + dt / 100;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (up + down);
    (std::abs(d(mid)) >= 0.01 ? up : down) = mid;
  }
  ASSERT_TRUE(m.attenuation.ever_reached);
  EXPECT_FALSE(m.attenuation.censored);
  // The crossing's error: the value bound over the signal's slope there (~1.6 m/s), under 1e-6 s.
  EXPECT_NEAR(m.attenuation.time_s, up, 1e-6);
  // The one-mode model on the same samples overstates the peak (the fast tone's rate / omega).
  c.one_mode = true;
  MetricsAccumulator one(c);
  k = 0;
  for (double t = 0; t <= c.t_end_s; t += dt * (1.0 + 0.2 * std::sin(1.7 * k++))) {
    const double s = t - c.impact_time_s;
    one.add(t, s < 0 ? 0.0 : d(s), s < 0 ? 0.0 : rate(s), 0.0);
  }
  EXPECT_GT(one.finish().peak_endpoint_deflection_m - best, 10 * bound);
}
