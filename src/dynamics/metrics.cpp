#include "absorber/dynamics/metrics.hpp"

#include <cmath>
#include <limits>

namespace absorber {

namespace {
constexpr double kNever = -std::numeric_limits<double>::infinity();
}

MetricsAccumulator::MetricsAccumulator(const MetricsConfig& config) : cfg_(config) {
  levels_.push_back(cfg_.threshold_m);
  for (double f : kReductionFractions) levels_.push_back(f * cfg_.reference_peak_m);
  last_above_.assign(levels_.size(), kNever);
  above_now_.assign(levels_.size(), false);
}

void MetricsAccumulator::crest(double t, double d, double rate) {
  // Fold the sign so that u > 0 near the crest: u(s) = A cos(w s - psi).
  const double w = cfg_.omega_rad_s;
  const double u = std::abs(d), v = (d < 0 ? -rate : rate) / w;
  const double A = std::hypot(u, v);
  const double t_crest = t + std::atan2(v, u) / w;
  if (A > peak_) {
    peak_ = A;
    peak_time_ = t_crest;
  }
  if (t_crest >= cfg_.t_end_s - cfg_.residual_window_s && t_crest <= cfg_.t_end_s) residual_ = std::max(residual_, A);
  for (std::size_t k = 0; k < levels_.size(); ++k) {
    const double level = levels_[k];
    if (!(level > 0.0) || A < level) continue;
    const double t_down = std::min(t_crest + std::acos(level / A) / w, cfg_.t_end_s);
    if (t_down > last_above_[k]) last_above_[k] = t_down;
  }
}

// The step from the last sample to (t, d, rate) with several modes: the cubic Hermite
// interpolant H(s) of delta through both ends, its largest |H| (at the ends or where H' = 0) for
// the peak and the residual, and for each level it reaches but the step's end does not, the
// time it falls below: on the monotone piece from the last point at or above the level to the
// next critical point or the end, by bisection.
void MetricsAccumulator::hermite_interval(double t, double d, double rate) {
  const double t0 = t_prev_[1], d0 = d_prev_[1], r0 = r_prev_[1], h = t - t0;
  if (!(h > 0.0)) return;
  const double slope = (d - d0) / h;
  const double c2 = (3.0 * slope - 2.0 * r0 - rate) / h, c3 = (r0 + rate - 2.0 * slope) / (h * h);
  const auto H = [&](double s) { return d0 + s * (r0 + s * (c2 + s * c3)); };
  // H'(s) = r0 + 2 c2 s + 3 c3 s^2: its roots inside the step, in order, between the two ends.
  double pts[4] = {0.0, 0.0, 0.0, 0.0};
  int n = 1;
  const double qa = 3.0 * c3, qb = 2.0 * c2, qc = r0;
  double roots[2];
  int nr = 0;
  if (qa == 0.0) {
    if (qb != 0.0) roots[nr++] = -qc / qb;
  } else if (const double disc = qb * qb - 4.0 * qa * qc; disc >= 0.0) {
    const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
    roots[nr++] = q / qa;
    if (q != 0.0) roots[nr++] = qc / q;
  }
  if (nr == 2 && roots[1] < roots[0]) std::swap(roots[0], roots[1]);
  for (int i = 0; i < nr; ++i)
    if (roots[i] > 0.0 && roots[i] < h) pts[n++] = roots[i];
  pts[n++] = h;
  // |H| at those points, the ends exactly the samples (H(h) may differ from d in the last bits).
  double vals[4];
  for (int i = 0; i < n; ++i) vals[i] = std::abs(H(pts[i]));
  vals[0] = std::abs(d0);
  vals[n - 1] = std::abs(d);
  double top = 0.0, s_top = 0.0;
  for (int i = 0; i < n; ++i)
    if (vals[i] > top) {
      top = vals[i];
      s_top = pts[i];
    }
  if (top > peak_) {
    peak_ = top;
    peak_time_ = t0 + s_top;
  }
  if (t0 + s_top >= cfg_.t_end_s - cfg_.residual_window_s) residual_ = std::max(residual_, top);
  for (std::size_t k = 0; k < levels_.size(); ++k) {
    const double level = levels_[k];
    if (!(level > 0.0) || top < level || std::abs(d) >= level) continue;
    int last = n - 2;  // the last point at or above the level (the end is below it)
    while (last > 0 && vals[last] < level) --last;
    if (vals[last] < level) continue;
    const double sign = H(pts[last]) < 0.0 ? -1.0 : 1.0;
    double lo = pts[last], hi = pts[last + 1];
    for (int i = 0; i < 48; ++i) {
      const double mid = 0.5 * (lo + hi);
      (sign * H(mid) >= level ? lo : hi) = mid;
    }
    last_above_[k] = std::max(last_above_[k], t0 + lo);
  }
}

// A(t) at a step point after the impact: its last time at or above the threshold (linear between
// step points, where A varies slowly) and the trapezoid rule for the integral of A^2.
void MetricsAccumulator::envelope(double t, double A) {
  const double level = cfg_.threshold_m;
  if (A >= level) {
    env_last_above_ = t;
    env_above_ = true;
  } else if (env_above_ && env_have_prev_) {
    env_last_above_ = std::max(env_last_above_, env_t_prev_ + (env_prev_ - level) / (env_prev_ - A) * (t - env_t_prev_));
    env_above_ = false;
  }
  if (env_have_prev_) integral_ += 0.5 * (env_prev_ * env_prev_ + A * A) * (t - env_t_prev_);
  env_t_prev_ = t;
  env_prev_ = A;
  env_have_prev_ = true;
}

void MetricsAccumulator::add(double t, double d, double rate, double beta, double beta_rate) {
  max_beta_ = std::max(max_beta_, std::abs(beta));
  const double a = std::abs(d);
  if (t >= cfg_.impact_time_s) {
    envelope(t, std::hypot(d, rate / cfg_.omega_rad_s));
    if (a > peak_) {
      peak_ = a;
      peak_time_ = t;
    }
    if (t >= cfg_.t_end_s - cfg_.residual_window_s) residual_ = std::max(residual_, a);
    if (!cfg_.one_mode) {
      for (std::size_t k = 0; k < levels_.size(); ++k)
        if (levels_[k] > 0.0 && a >= levels_[k]) last_above_[k] = std::max(last_above_[k], t);
      // The step's interpolant, on steps wholly after the impact (the rate jumps there).
      if (count_ > 0 && t_prev_[1] > cfg_.impact_time_s) hermite_interval(t, d, rate);
    }
    for (std::size_t k = 0; cfg_.one_mode && k < levels_.size(); ++k) {
      const double level = levels_[k];
      if (!(level > 0.0)) continue;
      if (a >= level) {
        last_above_[k] = std::max(last_above_[k], t);
        above_now_[k] = true;
      } else if (above_now_[k] && count_ > 0) {
        // Linear down-crossing between the samples (a lower bound; the crest model refines it).
        const double ap = std::abs(d_prev_[1]);
        const double f = (ap - level) / (ap - a);
        last_above_[k] = std::max(last_above_[k], t_prev_[1] + f * (t - t_prev_[1]));
        above_now_[k] = false;
      }
    }
  }
  // The middle of the last three samples is a crest sample of |delta|: reconstruct the crest.
  // Only triples wholly after the impact: the velocity jumps there.
  if (cfg_.one_mode && count_ >= 2 && t_prev_[0] >= cfg_.impact_time_s) {
    const double d0 = d_prev_[0], d1 = d_prev_[1];
    const bool crest_sample = std::abs(d1) >= std::abs(d0) && std::abs(d1) >= a && d1 * d0 > 0.0 && d1 * d >= 0.0;
    if (crest_sample) crest(t_prev_[1], d1, r_prev_[1]);
  }
  // The same crest model for the absorber angle, at omega_beta.
  if (count_ >= 2) {
    const double b0 = b_prev_[0], b1 = b_prev_[1];
    if (std::abs(b1) >= std::abs(b0) && std::abs(b1) >= std::abs(beta) && b1 * b0 > 0.0 && b1 * beta >= 0.0)
      max_beta_ = std::max(max_beta_, std::hypot(b1, br_prev_[1] / cfg_.omega_beta_rad_s));
  }
  t_prev_[0] = t_prev_[1];
  d_prev_[0] = d_prev_[1];
  r_prev_[0] = r_prev_[1];
  b_prev_[0] = b_prev_[1];
  br_prev_[0] = br_prev_[1];
  t_prev_[1] = t;
  d_prev_[1] = d;
  r_prev_[1] = rate;
  b_prev_[1] = beta;
  br_prev_[1] = beta_rate;
  ++count_;
}

LevelCrossing level_crossing(double level_m, double last_above_s, const MetricsConfig& cfg) {
  LevelCrossing c;
  c.level_m = level_m;
  if (!(level_m > 0.0) || !std::isfinite(last_above_s)) return c;
  c.ever_reached = true;
  c.censored = last_above_s >= cfg.t_end_s - cfg.censor_window_s;
  c.time_s = (c.censored ? cfg.t_end_s : last_above_s) - cfg.impact_time_s;
  return c;
}

Metrics MetricsAccumulator::finish() const {
  Metrics m;
  m.peak_endpoint_deflection_m = peak_;
  m.peak_time_s = peak_time_;
  m.residual_deflection_m = residual_;
  m.max_abs_beta_rad = max_beta_;
  auto crossing = [&](std::size_t k) { return level_crossing(levels_[k], last_above_[k], cfg_); };
  m.attenuation = crossing(0);
  m.envelope_attenuation = level_crossing(cfg_.threshold_m, env_last_above_, cfg_);
  m.decay_integral_m2_s = integral_;
  for (std::size_t k = 0; k < 3; ++k) m.reductions[k] = crossing(k + 1);
  return m;
}

Metrics compute_metrics(const MetricsConfig& config, const std::vector<double>& t, const std::vector<double>& d,
                        const std::vector<double>& rate, const std::vector<double>& beta) {
  MetricsAccumulator acc(config);
  for (std::size_t i = 0; i < t.size(); ++i) acc.add(t[i], d[i], rate[i], beta.empty() ? 0.0 : beta[i]);
  return acc.finish();
}

}  // namespace absorber
