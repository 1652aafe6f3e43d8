#include "absorber/metrics.hpp"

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

void MetricsAccumulator::consider_level_peak(double t_peak, double value, double curvature, double t_next) {
  // A peak of |delta| between samples: the level is held from before the peak until the
  // parabola falls back through it.
  for (std::size_t k = 0; k < levels_.size(); ++k) {
    const double level = levels_[k];
    if (!(level > 0.0) || value < level) continue;
    double t_down = t_peak;
    if (curvature < 0.0) t_down += std::sqrt((value - level) / -curvature);
    // The parabola is only trusted up to the next sample; the samples' own crossing takes over.
    if (t_down > t_next) t_down = t_next;
    if (t_down > last_above_[k]) last_above_[k] = t_down;
  }
}

void MetricsAccumulator::add(double t, double d, double beta) {
  max_beta_ = std::max(max_beta_, std::abs(beta));
  const bool after = t >= cfg_.impact_time_s;
  const double a = std::abs(d);
  if (after) {
    if (a > peak_) {
      peak_ = a;
      peak_time_ = t;
    }
    if (t >= cfg_.t_end_s - cfg_.residual_window_s) residual_ = std::max(residual_, a);
    for (std::size_t k = 0; k < levels_.size(); ++k) {
      const double level = levels_[k];
      if (!(level > 0.0)) continue;
      if (a >= level) {
        last_above_[k] = t;
        above_now_[k] = true;
      } else if (above_now_[k] && count_ > 0) {
        // Linear interpolation of the down-crossing between the previous sample and this one.
        const double ap = std::abs(d_prev_[1]);
        const double f = (ap - level) / (ap - a);
        last_above_[k] = std::max(last_above_[k], t_prev_[1] + f * (t - t_prev_[1]));
        above_now_[k] = false;
      }
    }
  }
  // Parabola through the last three samples: refine an extremum of delta at the middle one.
  if (count_ >= 2) {
    const double t0 = t_prev_[0], t1 = t_prev_[1], t2 = t;
    const double d0 = d_prev_[0], d1 = d_prev_[1], d2 = d;
    const bool is_max = d1 >= d0 && d1 >= d2 && d1 > 0.0;
    const bool is_min = d1 <= d0 && d1 <= d2 && d1 < 0.0;
    // Only triples wholly after the impact: the velocity jumps there, so a parabola across it lies.
    if ((is_max || is_min) && t0 >= cfg_.impact_time_s) {
      // Newton divided differences of the quadratic through the three points.
      const double f01 = (d1 - d0) / (t1 - t0), f12 = (d2 - d1) / (t2 - t1);
      const double c2 = (f12 - f01) / (t2 - t0);
      double tv = t1, dv = d1;
      if (c2 != 0.0) {
        tv = 0.5 * (t0 + t1) - f01 / (2.0 * c2);
        if (tv >= t0 && tv <= t2) {
          dv = d0 + f01 * (tv - t0) + c2 * (tv - t0) * (tv - t1);
        } else {
          tv = t1;
          dv = d1;
        }
      }
      const double av = std::abs(dv);
      if (av > peak_) {
        peak_ = av;
        peak_time_ = tv;
      }
      if (tv >= cfg_.t_end_s - cfg_.residual_window_s) residual_ = std::max(residual_, av);
      // Curvature of |delta| at the vertex (negative at a peak).
      consider_level_peak(tv, av, is_max ? c2 : -c2, t2);
    }
  }
  t_prev_[0] = t_prev_[1];
  d_prev_[0] = d_prev_[1];
  t_prev_[1] = t;
  d_prev_[1] = d;
  ++count_;
}

Metrics MetricsAccumulator::finish() const {
  Metrics m;
  m.peak_endpoint_deflection_m = peak_;
  m.peak_time_s = peak_time_;
  m.residual_deflection_m = residual_;
  m.max_abs_beta_rad = max_beta_;
  auto crossing = [&](std::size_t k) {
    LevelCrossing c;
    c.level_m = levels_[k];
    if (!(levels_[k] > 0.0) || last_above_[k] == kNever) return c;
    c.ever_reached = true;
    c.censored = last_above_[k] >= cfg_.t_end_s - cfg_.censor_window_s;
    c.time_s = (c.censored ? cfg_.t_end_s : last_above_[k]) - cfg_.impact_time_s;
    return c;
  };
  m.attenuation = crossing(0);
  for (std::size_t k = 0; k < 3; ++k) m.reductions[k] = crossing(k + 1);
  return m;
}

Metrics compute_metrics(const MetricsConfig& config, const std::vector<double>& t, const std::vector<double>& d,
                        const std::vector<double>& beta) {
  MetricsAccumulator acc(config);
  for (std::size_t i = 0; i < t.size(); ++i) acc.add(t[i], d[i], beta.empty() ? 0.0 : beta[i]);
  return acc.finish();
}

}  // namespace absorber
