#include "absorber/analysis/effective_damping.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "absorber/core/error.hpp"

namespace absorber {

namespace {

// The link's cycles: upward zero crossings of q (linear interpolation between samples) and the
// mean energy over each cycle (the trapezoidal integral of the sampled energy, its ends
// interpolated), so that the mean is taken over exactly one period of q.
struct Cycles {
  std::vector<double> mid_s, mean_energy_J;
};

Cycles cycles_of(const std::vector<double>& t, const std::vector<double>& q, const std::vector<double>& e, double after_s) {
  Cycles c;
  const std::size_t n = t.size();
  std::vector<double> integral(n, 0.0);  // of e from t[0]
  for (std::size_t i = 1; i < n; ++i) integral[i] = integral[i - 1] + 0.5 * (e[i] + e[i - 1]) * (t[i] - t[i - 1]);
  double last_t = 0.0, last_int = 0.0;
  bool have = false;
  for (std::size_t i = 1; i < n; ++i) {
    if (!(q[i - 1] < 0.0 && q[i] >= 0.0) || t[i] <= after_s) continue;
    const double w = -q[i - 1] / (q[i] - q[i - 1]);
    const double tc = t[i - 1] + w * (t[i] - t[i - 1]);
    if (tc <= after_s) continue;
    const double ec = e[i - 1] + w * (e[i] - e[i - 1]);
    const double ic = integral[i - 1] + 0.5 * (e[i - 1] + ec) * (tc - t[i - 1]);
    if (have && tc > last_t) {
      c.mid_s.push_back(0.5 * (last_t + tc));
      c.mean_energy_J.push_back((ic - last_int) / (tc - last_t));
    }
    last_t = tc;
    last_int = ic;
    have = true;
  }
  return c;
}

}  // namespace

bool EffectiveDampingOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (window_cycles < 1) return fail("window_cycles must be >= 1");
  if (skip_cycles < 0) return fail("skip_cycles must be >= 0");
  if (!(floor_fraction >= 0.0 && floor_fraction < 1.0)) return fail("floor_fraction must be in [0, 1)");
  if (!std::isfinite(start_time_s)) return fail("start_time_s must be finite");
  return true;
}

EffectiveDampingCurve effective_damping(const std::vector<double>& t_s, const std::vector<double>& q_m,
                                        const std::vector<double>& q_rate_m_s, double k_N_per_m, double m_kg,
                                        double tip_per_q, const EffectiveDampingOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw InputError("the effective damping's options", "", error);
  if (t_s.size() != q_m.size() || t_s.size() != q_rate_m_s.size())
    throw InputError("the effective damping's response", std::to_string(t_s.size()) + " times", "needs as many q and q' samples");
  if (!(k_N_per_m > 0.0) || !(m_kg > 0.0))
    throw InputError("the effective damping's mode", "k " + std::to_string(k_N_per_m) + ", m " + std::to_string(m_kg), "must both be > 0");
  EffectiveDampingCurve curve;
  curve.window_cycles = o.window_cycles;
  std::vector<double> e(t_s.size());
  for (std::size_t i = 0; i < e.size(); ++i) e[i] = 0.5 * (k_N_per_m * q_m[i] * q_m[i] + m_kg * q_rate_m_s[i] * q_rate_m_s[i]);
  const Cycles all = cycles_of(t_s, q_m, e, o.start_time_s);
  auto amplitude = [&](double energy) { return std::abs(tip_per_q) * std::sqrt(2.0 * std::max(energy, 0.0) / k_N_per_m); };
  // The cycles above the floor, after the skipped ones.
  std::vector<double> mid, mean;
  double largest = 0.0;
  for (std::size_t k = static_cast<std::size_t>(o.skip_cycles); k < all.mean_energy_J.size(); ++k) {
    const double a = amplitude(all.mean_energy_J[k]);
    largest = std::max(largest, a);
    if (!(a > o.floor_fraction * largest) || !(a > 0.0)) {
      curve.reached_floor = true;
      break;
    }
    mid.push_back(all.mid_s[k]);
    mean.push_back(all.mean_energy_J[k]);
  }
  curve.floor_m = o.floor_fraction * largest;
  curve.cycles = static_cast<int>(mean.size());
  const std::size_t n = static_cast<std::size_t>(o.window_cycles);
  for (std::size_t k = 0; k + n < mean.size(); ++k) {
    const double delta = std::log(mean[k] / mean[k + n]) / (2.0 * static_cast<double>(n));
    DampingPoint p;
    p.time_s = 0.5 * (mid[k] + mid[k + n]);
    p.energy_J = std::sqrt(mean[k] * mean[k + n]);
    p.amplitude_m = amplitude(p.energy_J);
    p.zeta_eff = delta / std::sqrt(4.0 * M_PI * M_PI + delta * delta);
    curve.points.push_back(p);
  }
  if (curve.points.empty()) {
    std::ostringstream os;
    os << "no window of " << n << " cycle(s): " << curve.cycles << " whole cycle(s) of the link above the floor after skipping "
       << o.skip_cycles << " (the link's motion needs " << n + 1 << ")";
    curve.note = os.str();
  }
  return curve;
}

EffectiveDampingCurve effective_damping(const SimulationResult& run, const EffectiveDampingOptions& options) {
  const Response& r = run.response;
  if (r.t_s.empty()) {
    EffectiveDampingCurve c;
    c.window_cycles = options.window_cycles;
    c.note = run.ok ? "the run was not recorded" : "the run failed: " + run.failure;
    return c;
  }
  const Coefficients& c = run.coefficients;
  return effective_damping(r.t_s, r.phi1_m, r.phi1_rate_m_s, c.k11_N_per_m, c.m11_kg, c.u1_tip, options);
}

std::optional<DampingPoint> damping_at_fraction(const EffectiveDampingCurve& c, double fraction) {
  if (c.points.empty()) return std::nullopt;
  const double target = fraction * c.points.front().amplitude_m;
  for (const DampingPoint& p : c.points)
    if (p.amplitude_m <= target * (1.0 + 1e-12)) return p;
  return std::nullopt;
}

const std::vector<double>& damping_summary_fractions() {
  static const std::vector<double> f{0.5, 0.1, 0.01};
  return f;
}

namespace {
nlohmann::json point_json(const DampingPoint& p) {
  return {{"time_s", p.time_s}, {"amplitude_m", p.amplitude_m}, {"energy_J", p.energy_J}, {"zeta_eff", p.zeta_eff}};
}
}  // namespace

nlohmann::json to_json(const EffectiveDampingCurve& c, bool with_points) {
  nlohmann::json j = {{"windows", c.points.size()}, {"cycles", c.cycles}, {"window_cycles", c.window_cycles},
                      {"reached_floor", c.reached_floor}, {"floor_m", c.floor_m}};
  if (c.points.empty()) {
    j["note"] = c.note;
    return j;
  }
  j["first"] = point_json(c.points.front());
  j["last"] = point_json(c.points.back());
  nlohmann::json fr = nlohmann::json::array();
  for (double f : damping_summary_fractions()) {
    const std::optional<DampingPoint> p = damping_at_fraction(c, f);
    fr.push_back({{"fraction", f}, {"window", p ? point_json(*p) : nlohmann::json(nullptr)}});
  }
  j["at_fraction_of_first"] = fr;
  const auto [lo, hi] = std::minmax_element(c.points.begin(), c.points.end(),
                                            [](const DampingPoint& a, const DampingPoint& b) { return a.zeta_eff < b.zeta_eff; });
  j["zeta_eff_min"] = lo->zeta_eff;
  j["zeta_eff_max"] = hi->zeta_eff;
  if (with_points) {
    nlohmann::json pts = nlohmann::json::array();
    for (const DampingPoint& p : c.points) pts.push_back(point_json(p));
    j["points"] = pts;
  }
  return j;
}

}  // namespace absorber
