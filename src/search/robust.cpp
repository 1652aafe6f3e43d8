#include "absorber/search/robust.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>
#include <stdexcept>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/impact.hpp"
#include "absorber/search/optimize.hpp"
#include "core/json_reader.hpp"
#include "absorber/model/absorber_family.hpp"
#include "search/ensemble_batch.hpp"
#include "search/swarm.hpp"

namespace absorber {

std::string to_string(Sampling s) {
  switch (s) {
    case Sampling::Sobol: return "sobol";
    case Sampling::LatinHypercube: return "latin-hypercube";
    case Sampling::Random: return "random";
  }
  return "?";
}

std::string to_string(RobustStatistic s) {
  switch (s) {
    case RobustStatistic::Mean: return "mean";
    case RobustStatistic::Worst: return "worst";
    case RobustStatistic::Cvar: return "cvar";
  }
  return "?";
}

double robust_statistic(const std::vector<double>& values, const RobustOptions& o) {
  if (values.empty()) throw std::invalid_argument("robust_statistic: no values");
  if (o.statistic == RobustStatistic::Mean) return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  std::vector<double> v = values;
  std::sort(v.begin(), v.end(), std::greater<>());
  if (o.statistic == RobustStatistic::Worst) return v.front();
  // CVaR: tail mass m = (1 - alpha) K values from the top, the last one by its fraction.
  const double m = (1.0 - o.alpha) * static_cast<double>(v.size());
  if (!(m > 0.0)) return v.front();  // alpha = 1: the worst
  const auto whole = static_cast<std::size_t>(std::floor(m));
  double sum = 0.0;
  for (std::size_t i = 0; i < whole && i < v.size(); ++i) sum += v[i];
  if (whole < v.size()) sum += (m - static_cast<double>(whole)) * v[whole];
  return sum / m;
}

namespace {

// Joe and Kuo (2008), new-joe-kuo-6.21201, dimensions 2-7: degree s, coefficients a, initial m.
struct Direction {
  unsigned s, a;
  std::array<unsigned, 4> m;
};
constexpr Direction kDirections[6] = {{1, 0, {1, 0, 0, 0}}, {2, 1, {1, 3, 0, 0}}, {3, 1, {1, 3, 1, 0}}, {3, 2, {1, 1, 1, 0}},
                                      {4, 1, {1, 1, 3, 3}}, {4, 4, {1, 3, 5, 13}}};

std::array<std::uint32_t, 32> direction_numbers(std::size_t dim) {
  std::array<std::uint32_t, 32> v{};
  if (dim == 0) {
    for (unsigned k = 0; k < 32; ++k) v[k] = 1u << (31 - k);
    return v;
  }
  const Direction& d = kDirections[dim - 1];
  for (unsigned k = 0; k < d.s; ++k) v[k] = d.m[k] << (31 - k);
  for (unsigned k = d.s; k < 32; ++k) {
    std::uint32_t x = v[k - d.s] ^ (v[k - d.s] >> d.s);
    for (unsigned j = 1; j < d.s; ++j)
      if ((d.a >> (d.s - 1 - j)) & 1u) x ^= v[k - j];
    v[k] = x;
  }
  return v;
}

}  // namespace

std::vector<std::vector<double>> sobol_points(std::size_t n, std::size_t dims, std::uint64_t seed) {
  if (dims < 1 || dims > 7) throw std::invalid_argument("sobol_points: 1 to 7 dimensions");
  std::vector<std::array<std::uint32_t, 32>> v(dims);
  std::vector<std::uint32_t> shift(dims, 0u), x(dims, 0u);
  detail::Uniform rnd(seed);
  for (std::size_t d = 0; d < dims; ++d) {
    v[d] = direction_numbers(d);
    if (seed != 0) shift[d] = static_cast<std::uint32_t>(rnd() * 4294967296.0);
  }
  std::vector<std::vector<double>> out(n, std::vector<double>(dims));
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {  // Gray code: flip the direction of the lowest zero bit of i - 1
      unsigned c = 0;
      for (std::size_t b = i - 1; b & 1u; b >>= 1) ++c;
      for (std::size_t d = 0; d < dims; ++d) x[d] ^= v[d][c];
    }
    for (std::size_t d = 0; d < dims; ++d) out[i][d] = static_cast<double>(x[d] ^ shift[d]) * 0x1.0p-32;
  }
  return out;
}

std::vector<std::vector<double>> latin_hypercube_points(std::size_t n, std::size_t dims, std::uint64_t seed) {
  detail::Uniform rnd(seed);
  std::vector<std::vector<double>> out(n, std::vector<double>(dims));
  std::vector<std::size_t> strata(n);
  for (std::size_t d = 0; d < dims; ++d) {
    std::iota(strata.begin(), strata.end(), std::size_t{0});
    for (std::size_t i = n; i > 1; --i) std::swap(strata[i - 1], strata[rnd.index(i)]);  // Fisher-Yates
    for (std::size_t i = 0; i < n; ++i) out[i][d] = (static_cast<double>(strata[i]) + rnd()) / static_cast<double>(n);
  }
  return out;
}

int max_link_modes(const Scenario& s) { return s.model == "exact" ? kMaxModesAccepted : 1; }

std::string max_link_modes_reason(const Scenario& s) {
  if (s.model == "exact") return kModesLimitWhy;
  return "the paper model has one mode; \"model\": \"exact\" has up to " + std::to_string(kMaxModesAccepted);
}

int draw_mode_count(double u, int lower, int upper) {
  const double n = std::floor(static_cast<double>(lower) + u * static_cast<double>(upper - lower + 1));
  return std::clamp(static_cast<int>(n), lower, upper);  // u just below 1 may round up to upper + 1
}

ScenarioSample nominal_sample(const Scenario& s) {
  // The paper's equations have one mode whatever the scenario's (unused) mode count says.
  return {1.0, s.impact.position_m.value_or(s.arm.l2_m), s.impact.time_s, s.absorber.beta0_rad, s.arm.tip_mass_kg, s.arm.link_damping_ratio,
          link_modes(s), std::nullopt};
}

namespace {

// A mode count range within what the nominal model can run, checked when it is drawn: the
// scenario may have changed since the bounds file was read (--model, --set).
void check_modes_range(const UncertainRange& r, const Scenario& nominal) {
  const int most = max_link_modes(nominal);
  if (!(r.lower >= 1.0 && r.lower == std::floor(r.lower)))
    throw InputError("/uncertainty/modes/lower", detail::show(r.lower), "must be an integer >= 1");
  if (!(r.upper >= r.lower && r.upper <= most && r.upper == std::floor(r.upper)))
    throw InputError("/uncertainty/modes/upper", detail::show(r.upper),
                     "must be an integer in [lower, " + std::to_string(most) + "] (" + max_link_modes_reason(nominal) + ")");
}

}  // namespace

std::vector<ScenarioSample> draw_scenarios(const UncertaintyOptions& u, const Scenario& nominal, int count, std::uint64_t seed) {
  if (!u.scenarios.empty() && seed == u.seed) return u.scenarios;
  std::vector<std::size_t> uncertain;
  for (std::size_t k = 0; k < kUncertainNames.size(); ++k)
    if (u.ranges[k]) uncertain.push_back(k);
  const auto n = static_cast<std::size_t>(count);
  std::vector<std::vector<double>> p;
  if (uncertain.empty()) p.assign(n, {});
  else if (u.sampling == Sampling::Sobol) p = sobol_points(n, uncertain.size(), seed);
  else if (u.sampling == Sampling::LatinHypercube) p = latin_hypercube_points(n, uncertain.size(), seed);
  else {
    detail::Uniform rnd(seed);
    p.assign(n, std::vector<double>(uncertain.size()));
    for (auto& q : p)
      for (double& x : q) x = rnd();
  }
  if (u.ranges[kUncertainModes]) check_modes_range(*u.ranges[kUncertainModes], nominal);
  std::vector<ScenarioSample> out(n, nominal_sample(nominal));
  for (std::size_t i = 0; i < n; ++i) {
    double* fields[kUncertainModes] = {&out[i].impact_speed_scale, &out[i].impact_position_m, &out[i].impact_time_s,
                                       &out[i].beta0_rad,          &out[i].tip_mass_kg,       &out[i].link_damping_ratio};
    for (std::size_t j = 0; j < uncertain.size(); ++j) {
      const std::size_t k = uncertain[j];
      const UncertainRange& r = *u.ranges[k];
      const double t = p[i][j];
      if (k == 1) out[i].impact_position_u = t;  // the placement rules map it per design
      if (k == kUncertainModes) out[i].modes = draw_mode_count(t, static_cast<int>(r.lower), static_cast<int>(r.upper));
      else *fields[k] = k == 3 ? std::exp(std::log(r.lower) + t * (std::log(r.upper) - std::log(r.lower))) : r.lower + t * (r.upper - r.lower);
    }
  }
  return out;
}

Scenario apply_sample(const Scenario& nominal, double nominal_speed_m_s, const ScenarioSample& s) {
  Scenario sc = nominal;
  sc.impact.target_peak_m.reset();  // the speed is the sample's, not recalibrated
  sc.impact.speed_m_s = s.impact_speed_scale * nominal_speed_m_s;
  sc.impact.position_m = s.impact_position_m;
  sc.impact.time_s = s.impact_time_s;
  sc.absorber.beta0_rad = s.beta0_rad;
  sc.arm.tip_mass_kg = s.tip_mass_kg;
  if (s.link_damping_ratio != nominal.arm.link_damping_ratio || !nominal.arm.modal_damping_ratios.empty()) {
    // A sampled damping ratio is every mode's; the nominal sample keeps the scenario's own.
    if (s.link_damping_ratio != nominal.arm.link_damping_ratio) sc.arm.modal_damping_ratios.clear();
    sc.arm.link_damping_ratio = s.link_damping_ratio;
  }
  // Another mode count is another model of the same arm: the impulse above stays the nominal one.
  if (s.modes != nominal_sample(nominal).modes) sc.modes = s.modes;
  return sc;
}

std::vector<Model> build_scenario_models(const Model& nominal, const std::vector<ScenarioSample>& samples) {
  std::vector<Model> models;
  models.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    try {
      const int most = max_link_modes(nominal.scenario());
      if (samples[i].modes < 1 || samples[i].modes > most)
        throw InputError("/modes", std::to_string(samples[i].modes),
                         "must be in [1, " + std::to_string(most) + "] (" + max_link_modes_reason(nominal.scenario()) + ")");
      Scenario sc = apply_sample(nominal.scenario(), nominal.impact_speed_m_s(), samples[i]);
      // A relative threshold stays the nominal's absolute one: every scenario is judged by the same level.
      sc.metrics.threshold_relative.reset();
      sc.metrics.threshold_m = nominal.threshold_m();
      models.push_back(build_model(sc));
    } catch (const InputError& e) {
      throw InputError("/uncertainty (scenario " + std::to_string(i) + ")", e.where() + " = " + e.value(), e.rule());
    }
  }
  return models;
}

namespace {

// The statistics of the values, in place (values must not be empty).
void fill_statistics(RobustStats& st, const std::vector<double>& v, const RobustOptions& robust) {
  st.statistic = robust_statistic(v, robust);
  st.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  st.worst = sorted.back();
  st.best = sorted.front();
  const std::size_t h = sorted.size() / 2;
  st.median = sorted.size() % 2 ? sorted[h] : 0.5 * (sorted[h - 1] + sorted[h]);
  double ss = 0.0;
  for (double x : v) ss += (x - st.mean) * (x - st.mean);
  st.spread = std::sqrt(ss / static_cast<double>(v.size()));
}

}  // namespace

DesignEvaluation reduce_runs(const std::vector<Model>& models, const std::vector<DesignEvaluation>& runs,
                             const EvaluationOptions& options, const RobustOptions& robust) {
  std::vector<const Model*> m;
  m.reserve(models.size());
  for (const Model& x : models) m.push_back(&x);
  return reduce_runs(m, runs, options, robust);
}

DesignEvaluation reduce_runs(const std::vector<const Model*>& models, const std::vector<DesignEvaluation>& runs,
                             const EvaluationOptions& options, const RobustOptions& robust) {
  RobustStats st;
  double worst_violation = 0.0;
  std::size_t worst = runs.size();
  bool all_exact = true;
  DesignEvaluation out = runs.front();
  std::vector<double> modelled;  // the objective in the scenarios that ran: the statistics' values
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const DesignEvaluation& e = runs[k];
    const bool ran = e.status == EvaluationStatus::Exact || e.status == EvaluationStatus::LowerBound;
    // The unranked objective in this scenario: what a nominal search compares before Deb's rule.
    const double v = ran ? objective_value(*models[k], e.metrics, options.objective) : failed_objective(*models[k], options.objective);
    st.values.push_back(v);
    if (!ran) {
      st.not_modelled.push_back(static_cast<int>(k));
    } else {
      modelled.push_back(v);
      if (e.metrics.attenuation.censored) ++st.censored;
      if (worst == runs.size() || v > st.values[worst]) worst = k;
    }
    all_exact = all_exact && e.residual_exact;
    if (e.violations.total() > worst_violation) {
      worst_violation = e.violations.total();
      out.violations = e.violations;
    }
    if (!ran && out.status != EvaluationStatus::Failed) {  // a failed run outranks a rejected one
      out.status = e.status;
      out.reason = "scenario " + std::to_string(k) + ": " + e.reason;
    }
  }
  // A scenario that could not be modelled is outside the statistics (counted in failed()), never
  // a 100 T inside a mean; with none modelled the statistics are the failed runs' rank.
  fill_statistics(st, modelled.empty() ? st.values : modelled, robust);
  if (st.failed() == 0) {
    const DesignEvaluation& w = runs[worst];
    out.status = EvaluationStatus::Exact;
    out.reason.clear();
    out.metrics = w.metrics;
    out.k22_N_m_per_rad = w.k22_N_m_per_rad;
  }
  out.residual_exact = all_exact;
  out.feasible = st.failed() == 0 && worst_violation <= 0.0;
  // The rank: a design not modelled in some scenario is ranked by the statistic of all its values,
  // the failed ones at 100 T (below every design modelled everywhere, as in a nominal search).
  out.objective = st.failed() > 0 ? robust_statistic(st.values, robust)
                                : (options.constraints.any() ? feasibility_ranked(st.statistic, worst_violation, failed_objective(*models.front(), options.objective))
                                                             : st.statistic);
  out.rhs_evaluations = 0;
  for (const auto& e : runs) out.rhs_evaluations += e.rhs_evaluations;
  out.robust = std::move(st);
  return out;
}

int impacts_on_joint_housing(const std::vector<ScenarioSample>& samples, const AbsorberDesign& d, const ArmParameters& arm) {
  int n = 0;
  for (const ScenarioSample& x : samples) n += strikes_joint_housing(x.impact_position_m, d, arm) ? 1 : 0;
  return n;
}

ValidationComparison compare_on_sample(const DesignEvaluation& robust_optimum, const DesignEvaluation& nominal_optimum) {
  ValidationComparison c;
  if (!robust_optimum.robust || !nominal_optimum.robust) return c;
  const RobustStats &a = *robust_optimum.robust, &b = *nominal_optimum.robust;
  auto modelled = [](const RobustStats& r, std::size_t i) {
    return std::find(r.not_modelled.begin(), r.not_modelled.end(), static_cast<int>(i)) == r.not_modelled.end();
  };
  for (std::size_t i = 0; i < a.values.size() && i < b.values.size(); ++i) {
    if (!modelled(a, i) || !modelled(b, i)) continue;
    ++c.both_modelled;
    if (a.values[i] < b.values[i]) ++c.robust_faster;
    else if (b.values[i] < a.values[i]) ++c.nominal_faster;
  }
  c.robust_statistic_no_worse = a.statistic <= b.statistic;
  return c;
}

RobustBatchEvaluator::RobustBatchEvaluator(const std::vector<Model>& models, int threads, EvaluationOptions options,
                                           RobustOptions robust, std::optional<ScenarioPlacement> placement)
    : models_(models), threads_(std::max(1, threads)), options_(options), robust_(robust), placement_(std::move(placement)) {
  if (models.empty()) throw std::invalid_argument("RobustBatchEvaluator: no scenarios");
  for (int t = 0; t < threads_; ++t) workspaces_.emplace_back(models_.front());
}

std::vector<std::vector<DesignEvaluation>> RobustBatchEvaluator::all_runs(const std::vector<AbsorberDesign>& designs) {
  const std::size_t k = models_.size();
  const long n = static_cast<long>(designs.size() * k);
  if (placement_) {  // each design at its own impact positions (robust_placement.cpp)
    PlacedRuns placed = placed_runs(*placement_, models_, designs, options_, threads_);
    simulations_ += n + static_cast<long>(placed.built.size());  // a moved position's bare-arm run too
    return std::move(placed.runs);
  }
  // Every (design, scenario) pair as one batch: on the ensemble's lanes (a lane's run is the run
  // alone, so the numbers are evaluate_design()'s) or one run a thread at a time.
  std::vector<detail::EnsembleRequest> req;
  req.reserve(static_cast<std::size_t>(n));
  for (std::size_t d = 0; d < designs.size(); ++d)
    for (std::size_t s = 0; s < k; ++s) req.push_back({&models_[s], &designs[d], HUGE_VAL});
  std::vector<DesignEvaluation> got;
  detail::evaluate_requests(req, options_, workspaces_, got);
  std::vector<std::vector<DesignEvaluation>> out(designs.size());
  for (std::size_t d = 0; d < designs.size(); ++d)
    out[d].assign(std::make_move_iterator(got.begin() + static_cast<long>(d * k)), std::make_move_iterator(got.begin() + static_cast<long>((d + 1) * k)));
  simulations_ += n;
  return out;
}

std::vector<DesignEvaluation> RobustBatchEvaluator::evaluate(const std::vector<AbsorberDesign>& designs) {
  if (placement_) {  // reduced on the models each design ran on (a moved position has its own bare arm)
    const PlacedRuns placed = placed_runs(*placement_, models_, designs, options_, threads_);
    simulations_ += static_cast<long>(designs.size() * models_.size() + placed.built.size());
    std::vector<DesignEvaluation> out;
    for (std::size_t d = 0; d < designs.size(); ++d) out.push_back(reduce_runs(placed.models[d], placed.runs[d], options_, robust_));
    return out;
  }
  const auto runs = all_runs(designs);
  std::vector<DesignEvaluation> out;
  out.reserve(designs.size());
  for (const auto& r : runs) out.push_back(reduce_runs(models_, r, options_, robust_));
  return out;
}

std::vector<DesignEvaluation> RobustBatchEvaluator::runs(const AbsorberDesign& design) { return all_runs({design}).front(); }

}  // namespace absorber

namespace absorber {

// samples "auto": the whole search per K, K doubling, each round's optimum checked on the one
// validation sample (drawn once: every round's optimum meets the same fresh impacts). With sobol
// or random sampling a round's K scenarios are the first K of one sequence (same seed), so K and
// 2 K share their first K impacts; within a round every design meets the same K. The nominal
// companion search does not depend on K: the first round's optimum is reused by the later ones.
OptimizeSummary optimize_auto_samples(const Model& model, const OptimizeOptions& options,
                                      const std::function<void(const OptimizeProgress&)>& progress, const std::atomic<bool>* stop) {
  const UncertaintyOptions& u = options.uncertainty;
  if (options.executor)
    throw InputError("/uncertainty/samples", "auto", "is not built under mpirun (each round draws another K): give a number of samples");
  if (options.checkpoint || !options.resume.is_null())
    throw InputError("/uncertainty/samples", "auto", "does not checkpoint or resume its rounds: give a number of samples");
  const std::vector<ScenarioSample> validation = draw_scenarios(u, model.scenario(), u.validation_samples, u.validation_seed);
  const std::vector<Model> vm = build_scenario_models(model, validation);
  std::vector<SampleRound> rounds;
  long earlier_simulations = 0;
  std::optional<DesignEvaluation> nominal_optimum;
  for (int k = u.samples;; k *= 2) {
    OptimizeOptions o = options;
    o.uncertainty.auto_samples = false;
    o.uncertainty.samples = k;
    o.uncertainty.nominal_optimum = nominal_optimum;
    OptimizeSummary s = optimize(model, o, progress, stop);
    // The companion runs' nominal search ran to its end (it fills the nominal optimum on the sample).
    if (!nominal_optimum && !s.interrupted && s.robust && s.robust->nominal_optimum_on_sample.robust)
      nominal_optimum = s.robust->nominal_optimum;
    SampleRound r;
    r.samples = k;
    r.optimum_x = design_vector(s.optimum.design);
    r.in_sample_s = s.optimum.robust ? s.optimum.robust->statistic : s.optimum.objective;
    long validation_runs = 0;
    if (s.robust && s.robust->robust_on_validation.robust) {
      r.validation_s = s.robust->robust_on_validation.robust->statistic;  // the companion runs validated it
    } else {
      RobustBatchEvaluator ve(vm, options.threads, {false, options.objective, options.constraints}, options.robust,
                              footprint_placement(model, u, validation));
      const DesignEvaluation e = ve.evaluate({s.optimum.design}).front();
      r.validation_s = e.robust->statistic;
      validation_runs = ve.simulations();
    }
    r.agree = std::abs(r.validation_s - r.in_sample_s) <= u.auto_tolerance * std::abs(r.validation_s);
    r.simulations = s.simulations + validation_runs;
    r.wall_time_s = s.wall_time_s;
    rounds.push_back(r);
    std::string why;
    if (r.agree) why = "the optimum's validation and in-sample statistics agree within " + detail::show(100.0 * u.auto_tolerance) + " % at K = " + std::to_string(k);
    else if (s.interrupted) why = "interrupted at K = " + std::to_string(k);
    else if (2 * k > u.auto_max_samples)
      why = "budget: K = " + std::to_string(2 * k) + " would pass auto_max_samples = " + std::to_string(u.auto_max_samples) +
            "; the statistics still differ by more than " + detail::show(100.0 * u.auto_tolerance) + " % at K = " + std::to_string(k);
    if (!why.empty()) {
      if (s.robust) {
        s.robust->rounds = std::move(rounds);
        s.robust->rounds_stop = why;
      }
      s.simulations += earlier_simulations + validation_runs;
      return s;
    }
    earlier_simulations += r.simulations;
  }
}

}  // namespace absorber
