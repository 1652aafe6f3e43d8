// Placement rules of the robust search: impact_position_m's range minus each design's joint
// footprint (exclude_absorber_footprint). Every design meets scenario k with the same unit
// coordinate u_k (common random numbers), mapped onto its own allowed set by arc length, so a
// design is never struck on its housing and two designs differ only by where their housing is.
#include <algorithm>
#include <cmath>
#include <string>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/impact.hpp"
#include "absorber/search/robust.hpp"
#include "core/json_reader.hpp"
#include "search/ensemble_batch.hpp"
#include "search/parallel_runs.hpp"

namespace absorber {

namespace {

// The part of the open interval inside the range, as [a, b] with a <= b (a == b: nothing excluded).
std::pair<double, double> clipped(const UncertainRange& r, const std::optional<std::pair<double, double>>& ex) {
  if (!ex) return {r.upper, r.upper};
  const double a = std::max(r.lower, ex->first), b = std::min(r.upper, ex->second);
  return a < b ? std::make_pair(a, b) : std::make_pair(r.upper, r.upper);
}

}  // namespace

double allowed_length_m(const UncertainRange& r, const std::optional<std::pair<double, double>>& ex) {
  const auto [a, b] = clipped(r, ex);
  return (r.upper - r.lower) - (b - a);
}

std::optional<double> position_on_allowed_set(double u, const UncertainRange& r, const std::optional<std::pair<double, double>>& ex) {
  const auto [a, b] = clipped(r, ex);
  if (a == b) return r.lower + u * (r.upper - r.lower);  // nothing excluded: the draw of draw_scenarios, bit for bit
  const double length = (r.upper - r.lower) - (b - a);
  if (!(length > 0.0)) return std::nullopt;
  const double s = u * length;  // arc length on the allowed set
  const double below = a - r.lower;  // the allowed length below the footprint
  return s < below ? r.lower + s : std::min(r.upper, b + (s - below));
}

std::optional<double> placed_impact_position_m(const ScenarioSample& s, const UncertaintyOptions& u, const AbsorberDesign& d,
                                               const ArmParameters& arm) {
  const auto& range = u.ranges[1];
  if (!u.exclude_absorber_footprint || !s.impact_position_u || !range) return s.impact_position_m;
  const auto footprint = joint_housing_footprint_m(d, arm);
  std::optional<double> p = position_on_allowed_set(*s.impact_position_u, *range, footprint);
  if (!p || !footprint) return p;
  // Rounding at the footprint's ends (r +- b2/2 in floating point): step off the housing, to the
  // side the map put it on, so that strikes_joint_housing agrees with the map.
  const double toward = *p < d.r_m ? -HUGE_VAL : HUGE_VAL;
  for (int i = 0; i < 8 && strikes_joint_housing(*p, d, arm); ++i) *p = std::nextafter(*p, toward);
  if (strikes_joint_housing(*p, d, arm) || *p < range->lower || *p > range->upper) return std::nullopt;
  return p;
}

std::string footprint_covers_range_reason(const UncertaintyOptions& u, const AbsorberDesign& d, const ArmParameters& arm) {
  const auto fp = joint_housing_footprint_m(d, arm);
  const UncertainRange r = u.ranges[1].value_or(UncertainRange{});
  return "not modelled: the absorber's joint footprint [" + detail::show(fp ? fp->first : 0.0) + ", " + detail::show(fp ? fp->second : 0.0) +
         "] m covers the whole impact_position_m range [" + detail::show(r.lower) + ", " + detail::show(r.upper) +
         "] m, and exclude_absorber_footprint leaves no impact point";
}

int impacts_on_joint_housing(const std::vector<ScenarioSample>& samples, const UncertaintyOptions& u, const AbsorberDesign& d,
                             const ArmParameters& arm) {
  int n = 0;
  for (const ScenarioSample& x : samples) {
    const std::optional<double> p = placed_impact_position_m(x, u, d, arm);
    n += p && strikes_joint_housing(*p, d, arm) ? 1 : 0;
  }
  return n;
}

std::optional<ScenarioPlacement> footprint_placement(const Model& nominal, const UncertaintyOptions& u, const std::vector<ScenarioSample>& samples) {
  if (!u.exclude_absorber_footprint || !u.ranges[1]) return std::nullopt;
  return ScenarioPlacement{&nominal, u, samples};
}

namespace {

// Scenario k's model at another impact position: the same scenario (apply_sample), the nominal
// absolute threshold, its own bare-arm reference (build_model runs it).
Model model_at_position(const ScenarioPlacement& p, std::size_t k, double position_m) {
  ScenarioSample s = p.samples[k];
  s.impact_position_m = position_m;
  Scenario sc = apply_sample(p.nominal->scenario(), p.nominal->impact_speed_m_s(), s);
  sc.metrics.threshold_relative.reset();
  sc.metrics.threshold_m = p.nominal->threshold_m();
  return build_model(sc);
}

}  // namespace

PlacedRuns placed_runs(const ScenarioPlacement& p, const std::vector<Model>& scenarios, const std::vector<AbsorberDesign>& designs,
                       const EvaluationOptions& options, int threads) {
  const std::size_t k = scenarios.size();
  const ArmParameters& arm = p.nominal->scenario().arm;
  PlacedRuns out;
  out.runs.assign(designs.size(), std::vector<DesignEvaluation>(k));
  out.models.assign(designs.size(), std::vector<const Model*>(k));
  // Which runs need a model of their own (a position other than the drawn one), built in parallel.
  struct Move {
    std::size_t d, s;
    double position_m;
  };
  std::vector<Move> moves;
  std::vector<std::vector<bool>> covered(designs.size(), std::vector<bool>(k, false));
  for (std::size_t d = 0; d < designs.size(); ++d)
    for (std::size_t s = 0; s < k; ++s) {
      out.models[d][s] = &scenarios[s];
      const std::optional<double> x = placed_impact_position_m(p.samples[s], p.uncertainty, designs[d], arm);
      if (!x) covered[d][s] = true;
      else if (*x != scenarios[s].impact_position_m()) moves.push_back({d, s, *x});
    }
  out.built.resize(moves.size());
  std::vector<std::string> build_failure(moves.size());
  detail::parallel_runs(
      static_cast<long>(moves.size()), threads,
      [&](long i, int) {
        const Move& m = moves[static_cast<std::size_t>(i)];
        out.built[static_cast<std::size_t>(i)] = std::make_unique<Model>(model_at_position(p, m.s, m.position_m));
      },
      [&](long i, const std::string& why) { build_failure[static_cast<std::size_t>(i)] = why; });
  std::vector<std::vector<std::string>> failure(designs.size(), std::vector<std::string>(k));
  for (std::size_t i = 0; i < moves.size(); ++i) {
    if (out.built[i]) out.models[moves[i].d][moves[i].s] = out.built[i].get();
    else failure[moves[i].d][moves[i].s] = "the bare arm at impact position " + detail::show(moves[i].position_m) + " m: " + build_failure[i];
  }
  // The runs: the batch's other (design, scenario) pairs, on the ensemble or the threads.
  std::vector<detail::EnsembleRequest> req;
  std::vector<std::pair<std::size_t, std::size_t>> at;
  for (std::size_t d = 0; d < designs.size(); ++d)
    for (std::size_t s = 0; s < k; ++s) {
      if (covered[d][s] || !failure[d][s].empty()) {
        DesignEvaluation& e = out.runs[d][s];
        e = failed_evaluation(scenarios[s], designs[d],
                              covered[d][s] ? footprint_covers_range_reason(p.uncertainty, designs[d], arm) : failure[d][s], options.objective);
        if (covered[d][s]) e.status = EvaluationStatus::Rejected;  // a placement rule, not a failed simulation
        continue;
      }
      req.push_back({out.models[d][s], &designs[d], HUGE_VAL});
      at.emplace_back(d, s);
    }
  std::vector<Workspace> ws;
  for (int t = 0; t < std::max(1, threads); ++t) ws.emplace_back(*p.nominal);
  std::vector<DesignEvaluation> got;
  detail::evaluate_requests(req, options, ws, got);
  for (std::size_t j = 0; j < at.size(); ++j) out.runs[at[j].first][at[j].second] = std::move(got[j]);
  return out;
}

}  // namespace absorber
