#include "search/compare_maps.hpp"

#include <algorithm>
#include <cmath>

namespace absorber {

namespace {

bool feasible(const ComparisonPoint& p) { return p.ok && p.infeasible.empty(); }
bool has_nominal(const std::vector<double>& factors) { return std::find(factors.begin(), factors.end(), 1.0) != factors.end(); }

// A column's scenario: the design scenario (its calibrated speed explicit) with the impact's
// impulse M0 v0 scaled (the same impactor, its speed times the factor) or the tip mass scaled
// (the design impact's speed, as the payload sweep keeps it).
Scenario column_scenario(const ComparisonResult& r, const std::string& axis, double factor) {
  Scenario s = r.scenario;
  if (axis == "impact_level") {
    s.impact.target_peak_m.reset();
    s.impact.impulse_N_s.reset();
    s.impact.peak_force_N.reset();
    s.impact.initial_tip_deflection_m.reset();
    s.impact.speed_m_s = r.design_speed_m_s * factor;
  } else {
    s.arm.tip_mass_kg *= factor;
  }
  return s;
}

std::string list_error(const std::vector<double>& v, const char* what, const char* unit) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] > 0.0) || !std::isfinite(v[i])) return std::string("every ") + what + " must be > 0" + unit;
    if (std::find(v.begin(), v.begin() + static_cast<long>(i), v[i]) != v.begin() + static_cast<long>(i))
      return std::string("the ") + what + "s must be distinct";
  }
  return "";
}

}  // namespace

void rank_winner_cell(WinnerCell* c) {
  c->winner = c->runner_up = -1;
  c->margin = 0.0;
  c->margin_bound = "none";
  const int n = static_cast<int>(c->families.size());
  auto t = [c](int f) { return c->families[static_cast<std::size_t>(f)].attenuation_time_s; };
  auto attenuated = [c](int f) { return feasible(c->families[static_cast<std::size_t>(f)]) && !c->families[static_cast<std::size_t>(f)].censored; };
  for (int f = 0; f < n; ++f)
    if (attenuated(f) && (c->winner < 0 || t(f) < t(c->winner))) c->winner = f;
  if (c->winner < 0 || !(t(c->winner) > 0.0)) return;
  for (int f = 0; f < n; ++f)
    if (f != c->winner && attenuated(f) && (c->runner_up < 0 || t(f) < t(c->runner_up))) c->runner_up = f;
  if (c->runner_up >= 0) {
    c->margin = t(c->runner_up) / t(c->winner);
    c->margin_bound = "exact";
    return;
  }
  // Only censored rivals: the horizon bounds their t_a from below, so the margin is a bound.
  for (int f = 0; f < n; ++f)
    if (f != c->winner && feasible(c->families[static_cast<std::size_t>(f)]) && (c->runner_up < 0 || t(f) < t(c->runner_up))) c->runner_up = f;
  if (c->runner_up < 0) return;
  c->margin = t(c->runner_up) / t(c->winner);
  c->margin_bound = "at least";
}

const std::vector<double>& default_map_strokes_m() {
  static const std::vector<double> b{0.02, 0.05, 0.10};
  return b;
}
const std::vector<double>& default_map_swings_rad() {
  static const std::vector<double> b{M_PI / 2.0, M_PI, 2.0 * M_PI};
  return b;
}

namespace detail {

std::string winner_map_options_error(const ComparisonOptions& o) {
  if (o.map_strokes_m.size() != o.map_swings_rad.size())
    return "the winner maps' rows pair a travel with a swing: map_strokes_m (" + std::to_string(o.map_strokes_m.size()) +
           ") and map_swings_rad (" + std::to_string(o.map_swings_rad.size()) + ") must have as many values";
  if (o.map_strokes_m.empty()) return "";
  if (o.map_impact_factors.empty() || o.map_payload_factors.empty()) return "the winner maps need at least one impact level and one payload";
  for (const std::string& e : {list_error(o.map_strokes_m, "map travel budget", " m"), list_error(o.map_swings_rad, "map swing budget", " rad"),
                               list_error(o.map_impact_factors, "map impact level", " (times the design impulse)"),
                               list_error(o.map_payload_factors, "map payload factor", " (times the tip mass)")})
    if (!e.empty()) return e;
  return "";
}

int winner_map_searches(const ComparisonOptions& o, std::size_t families) {
  if (o.map_strokes_m.empty()) return 0;
  const std::size_t shared = has_nominal(o.map_impact_factors) && has_nominal(o.map_payload_factors) ? 1 : 0;
  return static_cast<int>(o.map_strokes_m.size() * (o.map_impact_factors.size() + o.map_payload_factors.size() - shared) * families);
}

WinnerMaps winner_maps(const ComparisonResult& r, const CellSearch& search) {
  WinnerMaps out;
  out.strokes_m = r.options.map_strokes_m;
  out.swings_rad = r.options.map_swings_rad;
  if (out.strokes_m.empty()) return out;
  // The nominal column (1x impulse, 1x payload) is one scenario: searched once per row.
  const bool share = has_nominal(r.options.map_impact_factors) && has_nominal(r.options.map_payload_factors);
  std::vector<WinnerCell> nominal(out.strokes_m.size());
  const std::pair<std::string, const std::vector<double>*> axes[] = {{"impact_level", &r.options.map_impact_factors},
                                                                      {"payload", &r.options.map_payload_factors}};
  for (const auto& [axis, factors] : axes) {
    WinnerMap m;
    m.axis = axis;
    m.factors = *factors;
    for (std::size_t row = 0; row < out.strokes_m.size(); ++row)
      for (double factor : m.factors) {
        if (share && factor == 1.0 && axis == "payload") {
          m.cells.push_back(nominal[row]);
          continue;
        }
        WinnerCell c;
        c.row = row;
        c.factor = factor;
        c.shared = share && factor == 1.0;
        const Scenario s = column_scenario(r, axis, factor);
        for (std::size_t f = 0; f < r.families.size(); ++f) {
          std::optional<double> limit;
          const double budget = r.families[f].budget_unit == "m" ? out.strokes_m[row] : out.swings_rad[row];
          c.families.push_back(search(f, s, factor, budget, &limit));
          const ComparisonPoint& p = c.families.back();
          c.limits.push_back(limit);
          c.budget_active.push_back(limit && feasible(p) && p.max_abs_coordinate >= 0.99 * *limit);
          ++out.searches;
        }
        rank_winner_cell(&c);
        if (c.shared) nominal[row] = c;
        m.cells.push_back(std::move(c));
      }
    out.maps.push_back(std::move(m));
  }
  return out;
}

}  // namespace detail
}  // namespace absorber
