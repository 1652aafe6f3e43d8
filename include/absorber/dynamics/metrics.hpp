#pragma once
// Attenuation metrics of Sec 8 as docs/model.md defines them, computed while the samples
// stream in (no stored response needed), so the optimiser pays nothing for them.
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace absorber {

struct LevelCrossing {
  double level_m = 0.0;
  bool ever_reached = false;  // |delta| was at or above the level after the impact
  double time_s = 0.0;        // last time at or above the level, minus the impact time
  bool censored = false;      // still at or above it at the end of the horizon
};

struct Metrics {
  double peak_endpoint_deflection_m = 0.0;  // max |delta(l2,t)| after the impact
  double peak_time_s = 0.0;
  LevelCrossing attenuation;                // the threshold of t_a
  double residual_deflection_m = 0.0;       // max |delta| over the last residual window
  // 50 %, 25 %, 10 % of the uncontrolled peak; empty level (0) when no reference is known.
  std::array<LevelCrossing, 3> reductions{};
  double max_abs_beta_rad = 0.0;
  // The smooth measures beside t_a. The link mode's amplitude from its energy,
  // A(t) = u1(l2) sqrt(2 E_link / k11) = hypot(delta, delta' / omega_phi) with
  // E_link = 1/2 m11 phi'^2 + 1/2 k11 phi^2 (one mode; with more, the same formula on the
  // endpoint's signal at the first mode's frequency): unlike |delta| it has no crests, so its last
  // crossing of the threshold moves continuously with the design where t_a jumps by a crest.
  LevelCrossing envelope_attenuation;  // the last time A(t) is at or above the threshold
  // The integral of A(t)^2 after the impact [m^2 s]: (2 u1(l2)^2 / k11) times the integral of
  // E_link, twice the integral of delta^2 for a slowly decaying oscillation. A run stopped early
  // holds the integral so far (a lower bound).
  double decay_integral_m2_s = 0.0;
};

inline constexpr std::array<double, 3> kReductionFractions{0.5, 0.25, 0.1};

struct MetricsConfig {
  double impact_time_s = 0.0;
  double t_end_s = 0.0;
  double threshold_m = 0.01;
  double reference_peak_m = 0.0;  // uncontrolled peak for reduction times (0: none)
  double residual_window_s = 5.0;
  // A level still reached within this span before t_end counts as not yet attenuated (censored).
  double censor_window_s = 0.0;
  // Frequencies of the crest models: the link's omega_phi, the absorber's omega_beta.
  double omega_rad_s = 1.0;
  double omega_beta_rad_s = 1.0;
  // The endpoint's signal between step points: with one link mode the local sinusoid at
  // omega_rad_s (exact for a pure oscillation); with several (false) a sum of modes, which no
  // one sinusoid fits, so the cubic Hermite interpolant of delta and its rate between step
  // points, whose steps the fastest mode sets (error O(h^4)).
  bool one_mode = true;
};

// The crossing of a level from the last (absolute) time the response was at or above it, -inf if
// never: the one censoring rule of every metric here (the full response's crests, the slow flow's
// envelope). A level still reached within censor_window_s of t_end is not attenuated (censored)
// and its time is the horizon, t_end - impact time.
LevelCrossing level_crossing(double level_m, double last_above_s, const MetricsConfig& config);

// The censor window of every model here: two linear link periods, 2 (2 pi / omega_phi).
inline double censor_window_s(double omega_phi_rad_s) { return 2.0 * (2.0 * std::numbers::pi / omega_phi_rad_s); }

// Streaming accumulator, fed the integrator's own step points (irregular, ~18 a period).
// Samples must come in increasing time. One link mode: at each sample that is a local maximum
// of |delta| the crest is reconstructed from delta and its rate with the local sinusoid model
// delta(t1 + s) = A cos(w s - psi): A = hypot(delta, rate / w), exact for a pure oscillation at w
// wherever the sample falls, and the level crossing after it at acos(L / A) / w. A frequency
// error e of the model costs at most sin^2(w h / 2) e in A (h the step), ~0.03 e here.
// Several modes (MetricsConfig::one_mode false): the crests and the level crossings are those of
// the cubic Hermite interpolant through each step's two ends (delta and its rate at both).
class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(const MetricsConfig& config);
  void add(double t_s, double delta_m, double delta_rate_m_s, double beta_rad, double beta_rate_rad_s = 0.0);
  Metrics finish() const;
  // The last time |delta| was at or above the threshold so far (absolute time; -inf if never).
  double last_above_threshold_s() const { return last_above_[0]; }
  double decay_integral_so_far_m2_s() const { return integral_; }

 private:
  void crest(double t, double delta, double rate);
  void hermite_interval(double t, double delta, double rate);
  MetricsConfig cfg_;
  std::vector<double> levels_;      // [threshold, reductions...]
  std::vector<double> last_above_;  // absolute times
  std::vector<bool> above_now_;
  double t_prev_[2]{}, d_prev_[2]{}, r_prev_[2]{}, b_prev_[2]{}, br_prev_[2]{};
  int count_ = 0;
  double peak_ = 0.0, peak_time_ = 0.0, residual_ = 0.0, max_beta_ = 0.0;
  void envelope(double t, double A);
  double env_last_above_ = -HUGE_VAL, env_t_prev_ = 0.0, env_prev_ = 0.0, integral_ = 0.0;
  bool env_have_prev_ = false, env_above_ = false;
};

// Convenience for tests and post-processing: metrics of a stored signal.
Metrics compute_metrics(const MetricsConfig& config, const std::vector<double>& t_s, const std::vector<double>& delta_m,
                        const std::vector<double>& delta_rate_m_s, const std::vector<double>& beta_rad = {});

}  // namespace absorber
