// Damping against amplitude (src/analysis/effective_damping.cpp). References:
//  - a linear damped mode x = A e^(-zeta w t) cos(w_d t): closed form, zeta at every amplitude;
//  - an envelope falling linearly in time (Coulomb-like): closed form, the instantaneous damping
//    ratio of an envelope, -A'/(w A) = b / (w A), rising as the amplitude falls;
//  - a mode that does not decay: zeta = 0;
//  - the bare arm of the exact model (one mode) at link damping 0.005: the linear limit of the
//    model, whose modal damping is that ratio by construction (an invariant of the model);
//  - the TMD's linear frequency response (frequency_response.cpp): Den Hartog's fixed points
//    (J. P. Den Hartog, Mechanical Vibrations, 4th ed., Sec 3.3), the bare arm's 1 / |1 - g^2|.
// The synthetic signals are sampled as the recorder samples: 32 samples a period from t = 0.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "absorber/analysis/calibration.hpp"
#include "absorber/analysis/effective_damping.hpp"
#include "absorber/analysis/frequency_response.hpp"
#include "absorber/model/coefficients.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/simulate.hpp"

namespace absorber {
namespace {

constexpr double kOmega = 2.0 * M_PI * 1.7;  // rad/s, an arbitrary link frequency
constexpr double kK = 250.0;                 // N/m
const double kM = kK / (kOmega * kOmega);    // kg: k / w^2, so sqrt(2E/k) is the amplitude

struct Signal {
  std::vector<double> t, q, v;
};
// Samples of x(t) and x'(t) at `per_period` a period of kOmega, offset by `phase` of a sample.
Signal sample(const std::function<double(double)>& x, const std::function<double(double)>& v, double t_end, int per_period = 32,
              double phase = 0.0) {
  Signal s;
  const double h = 2.0 * M_PI / kOmega / per_period;
  for (double t = phase * h; t <= t_end; t += h) {
    s.t.push_back(t);
    s.q.push_back(x(t));
    s.v.push_back(v(t));
  }
  return s;
}

EffectiveDampingCurve curve_of(const Signal& s, EffectiveDampingOptions o = {}) {
  return effective_damping(s.t, s.q, s.v, kK, kM, 1.0, o);
}

TEST(EffectiveDamping, LinearDecayGivesZetaAtEveryAmplitude) {
  for (double zeta : {0.005, 0.02, 0.1}) {
    for (double phase : {0.0, 0.37}) {
      const double wd = kOmega * std::sqrt(1.0 - zeta * zeta), a = 0.08;
      auto x = [&](double t) { return a * std::exp(-zeta * kOmega * t) * std::cos(wd * t); };
      auto v = [&](double t) {
        return a * std::exp(-zeta * kOmega * t) * (-zeta * kOmega * std::cos(wd * t) - wd * std::sin(wd * t));
      };
      // Long enough to reach the floor (1e-3 of the first cycle's amplitude: e^(-zeta w t) = 1e-3
      // after that cycle, 1.5 periods in), with 5 periods to spare.
      const double t_end = std::log(1e3) / (zeta * kOmega) + 5.0 * 2.0 * M_PI / kOmega;
      const EffectiveDampingCurve c = curve_of(sample(x, v, t_end, 32, phase));
      ASSERT_GT(c.points.size(), 5u) << "zeta " << zeta;
      EXPECT_TRUE(c.reached_floor);
      for (const DampingPoint& p : c.points) {
        EXPECT_NEAR(p.zeta_eff, zeta, 1e-3 * zeta) << "zeta " << zeta << " at " << p.amplitude_m << " m";
        // The amplitude: the envelope a e^(-zeta w t) at the window's centre, within the energy's
        // ripple over a cycle (of order zeta) and the mean over the window.
        EXPECT_NEAR(p.amplitude_m, a * std::exp(-zeta * kOmega * p.time_s), 2.0 * zeta * a * std::exp(-zeta * kOmega * p.time_s));
      }
      // From the largest amplitude down to the floor: the last window within two windows of it.
      EXPECT_LT(c.points.back().amplitude_m, 1e-3 * a * std::exp(2.0 * 4.0 * 2.0 * M_PI * zeta));
    }
  }
}

TEST(EffectiveDamping, CoulombLikeEnvelopeRisesAsTheAmplitudeFalls) {
  // x = (a - b t) cos(w t) until the envelope reaches 0: a constant drop b T a cycle, so the local
  // damping ratio is b / (w A). The window's own averaging (3 cycles, geometric centre) differs
  // from the local value by (x^2 / 3) with x = 3 b T / (2 A): under 0.2 % where x < 0.075, so the
  // comparison is at 0.5 % there.
  const double a = 0.1, b = 0.002;  // m, m/s: the envelope ends at 50 s
  auto env = [&](double t) { return std::max(a - b * t, 0.0); };
  auto x = [&](double t) { return env(t) * std::cos(kOmega * t); };
  auto v = [&](double t) { return t < a / b ? -b * std::cos(kOmega * t) - env(t) * kOmega * std::sin(kOmega * t) : 0.0; };
  EffectiveDampingOptions o;
  o.floor_fraction = 0.02;
  const EffectiveDampingCurve c = curve_of(sample(x, v, 60.0), o);
  ASSERT_GT(c.points.size(), 20u);
  EXPECT_TRUE(c.reached_floor);
  const double period = 2.0 * M_PI / kOmega;
  int checked = 0;
  for (const DampingPoint& p : c.points) {
    if (3.0 * b * period / (2.0 * p.amplitude_m) >= 0.075) continue;
    EXPECT_NEAR(p.zeta_eff, b / (kOmega * p.amplitude_m), 5e-3 * b / (kOmega * p.amplitude_m)) << "at " << p.amplitude_m << " m";
    ++checked;
  }
  EXPECT_GT(checked, 20);
  // And it rises: the smallest amplitude's zeta is several times the largest's (A falls from ~0.1
  // to ~0.01 m: b / (w A) rises tenfold).
  EXPECT_GT(c.points.back().zeta_eff, 5.0 * c.points.front().zeta_eff);
}

TEST(EffectiveDamping, NoDecayGivesZeroAndACensoredCurve) {
  const double a = 0.05;
  auto x = [&](double t) { return a * std::cos(kOmega * t + 0.3); };
  auto v = [&](double t) { return -a * kOmega * std::sin(kOmega * t + 0.3); };
  const EffectiveDampingCurve c = curve_of(sample(x, v, 20.0));
  ASSERT_GT(c.points.size(), 20u);
  EXPECT_FALSE(c.reached_floor);  // the run ended first: what it holds is reported
  for (const DampingPoint& p : c.points) {
    EXPECT_NEAR(p.zeta_eff, 0.0, 1e-6);
    EXPECT_NEAR(p.amplitude_m, a, 1e-3 * a);  // q^2 + (q'/w)^2 = a^2 at every instant
  }
}

TEST(EffectiveDamping, StartSkipsTheFirstCycleAndShortRunsSayWhy) {
  const double zeta = 0.01, a = 0.08;
  auto x = [&](double t) { return a * std::exp(-zeta * kOmega * t) * std::cos(kOmega * t); };
  auto v = [&](double t) { return a * std::exp(-zeta * kOmega * t) * (-zeta * kOmega * std::cos(kOmega * t) - kOmega * std::sin(kOmega * t)); };
  const double period = 2.0 * M_PI / kOmega;
  EffectiveDampingOptions o;
  o.start_time_s = 10.0 * period + 0.1 * period;
  const EffectiveDampingCurve c = curve_of(sample(x, v, 40.0 * period), o);
  ASSERT_FALSE(c.points.empty());
  // The first cycle starts at the first upward crossing after the start (3/4 of a period on), the
  // first whole cycle is skipped: the first window's centre is (1 + 1/2 + 3/2) periods later still.
  EXPECT_NEAR(c.points.front().time_s, 10.75 * period + 3.0 * period, 0.05 * period);
  // 4 cycles of a 3-cycle window are needed: 4 periods after the start give none, and say so.
  const EffectiveDampingCurve short_run = curve_of(sample(x, v, 4.0 * period));
  EXPECT_TRUE(short_run.points.empty());
  EXPECT_NE(short_run.note.find("no window of 3 cycle(s)"), std::string::npos) << short_run.note;
  EffectiveDampingOptions bad;
  bad.window_cycles = 0;
  EXPECT_THROW(curve_of(sample(x, v, 4.0 * period), bad), InputError);
}

TEST(EffectiveDamping, BareArmOfTheExactModelHasItsLinkDampingAtEveryAmplitude) {
  Scenario s = default_scenario();  // the calibrated impact (an endpoint peak of centimetres), Sec 8 motion
  s.model = "exact";
  s.modes = 1;
  s.arm.link_damping_ratio = 0.005;
  s.simulation.t_end_s = 60.0;
  const Model m = build_model(s);
  Workspace ws(m);
  SimulateOptions so;
  so.record = true;
  const SimulationResult run = simulate(m, ws, std::nullopt, so);
  ASSERT_TRUE(run.ok) << run.failure;
  EffectiveDampingOptions o;
  o.start_time_s = m.scenario().impact.time_s;
  const EffectiveDampingCurve c = effective_damping(run, o);
  ASSERT_GT(c.points.size(), 20u) << c.note;
  // From the impact's amplitude (centimetres) over the decay the run holds.
  EXPECT_GT(c.points.front().amplitude_m, 3.0 * c.points.back().amplitude_m);
  for (const DampingPoint& p : c.points) EXPECT_NEAR(p.zeta_eff, 0.005, 0.02 * 0.005) << "at " << p.amplitude_m << " m, t " << p.time_s;
}

// For a primary mode of modal mass M and a TMD of mass m at a point of mode-shape value u(r):
// mu = m u(r)^2 / M, and the fixed points' frequencies (over the primary's) solve
//   g^4 - 2 g^2 (1 + f^2 + mu f^2) / (2 + mu) + 2 f^2 / (2 + mu) = 0,
// where every damping's curve has the amplitude of the locked system (c -> infinity),
// 1 / |1 - g^2 (1 + mu)|; at f = 1 / (1 + mu) both are sqrt(1 + 2 / mu).
TEST(FrequencyResponse, TmdCurvesPassThroughDenHartogsFixedPoints) {
  Scenario s = default_scenario();
  s.model = "paper";
  s.motion = MotionKind::None;
  s.arm.link_damping_ratio = 0.0;  // Den Hartog's primary is undamped
  s.arm.modal_damping_ratios.clear();
  const Model m = build_model(s);
  const double r = 0.9 * s.arm.l2_m, mass = 0.05;
  const Coefficients arm = compute_coefficients(m, std::nullopt);
  const double u = m.mode().u(r), mu = mass * u * u / arm.m11_kg;
  for (double f : {1.0 / (1.0 + mu), 0.9}) {
    SCOPED_TRACE("f = " + std::to_string(f));
    const double p = 2.0 * (1.0 + f * f + mu * f * f) / (2.0 + mu), q = 2.0 * f * f / (2.0 + mu);
    const double g1 = std::sqrt(0.5 * p - std::sqrt(0.25 * p * p - q)), g2 = std::sqrt(0.5 * p + std::sqrt(0.25 * p * p - q));
    const std::array<FixedPoint, 2> code = den_hartog_fixed_points(mu, f);
    EXPECT_NEAR(code[0].frequency_ratio, g1, 1e-12);
    EXPECT_NEAR(code[1].frequency_ratio, g2, 1e-12);
    if (f != 0.9) {  // Den Hartog's closed form at optimal tuning: g^2 = (1 -+ sqrt(mu / (2 + mu))) / (1 + mu)
      EXPECT_NEAR(code[0].frequency_ratio, std::sqrt((1.0 - std::sqrt(mu / (2.0 + mu))) / (1.0 + mu)), 1e-12);
      EXPECT_NEAR(code[1].frequency_ratio, std::sqrt((1.0 + std::sqrt(mu / (2.0 + mu))) / (1.0 + mu)), 1e-12);
    }
    std::vector<std::vector<double>> curves;
    FrequencyResponse last;
    for (double zeta : {0.02, 0.1, 0.5}) {
      AbsorberDesign d;
      d.family = AbsorberFamily::Tmd;
      d.point.m_kg = mass;
      d.point.r_m = r;
      d.point.frequency_ratio = f;
      d.point.damping_ratio = zeta;
      last = tip_frequency_response(m, d, {g1, g2, 0.5, 1.5});
      ASSERT_TRUE(last.ok) << last.failure;
      curves.push_back(last.with_absorber);
    }
    for (int i = 0; i < 2; ++i) {
      const double g = i == 0 ? g1 : g2, locked = 1.0 / std::abs(1.0 - g * g * (1.0 + mu));
      for (const auto& c : curves) EXPECT_NEAR(c[i], locked, 1e-4 * locked) << "fixed point " << i + 1 << " at g = " << g;
      if (f != 0.9) EXPECT_NEAR(curves[0][i], std::sqrt(1.0 + 2.0 / mu), 1e-4 * std::sqrt(1.0 + 2.0 / mu));
    }
    // Away from them the damping matters (the test can tell curves apart).
    EXPECT_GT(std::abs(curves[0][3] - curves[2][3]), 1e-3 * curves[2][3]);
    // The bare arm: an undamped mode, 1 / |1 - g^2|.
    for (std::size_t i = 0; i < last.frequency_ratio.size(); ++i) {
      const double g = last.frequency_ratio[i];
      EXPECT_NEAR(last.bare_arm[i], 1.0 / std::abs(1.0 - g * g), 1e-6 / std::abs(1.0 - g * g));
    }
  }
}

}  // namespace
}  // namespace absorber
