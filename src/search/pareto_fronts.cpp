// The Pareto fronts of the single-objective search: (t_a, added mass) and (t_a, residual), on exact values.
#include "optimization.hpp"

#include <algorithm>
#include <limits>

namespace absorber {

std::vector<ParetoPoint> pareto_front(const std::vector<std::pair<double, double>>& pts) {
  std::vector<std::size_t> order(pts.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return pts[a].first < pts[b].first || (pts[a].first == pts[b].first && pts[a].second < pts[b].second);
  });
  std::vector<ParetoPoint> front;
  double best_second = std::numeric_limits<double>::infinity();
  for (std::size_t i : order) {
    if (pts[i].second < best_second) {  // strictly better in the second: not dominated, no duplicate
      front.push_back({i, pts[i].first, pts[i].second, false});
      best_second = pts[i].second;
    }
  }
  if (front.empty()) return front;
  // Knee: farthest from the chord between the two ends, in coordinates scaled to the span.
  const double x0 = front.front().objective_s, x1 = front.back().objective_s;
  const double y0 = front.front().other, y1 = front.back().other;
  const double sx = x1 > x0 ? x1 - x0 : 1.0, sy = y0 > y1 ? y0 - y1 : 1.0;
  std::size_t knee = 0;
  double best = -1.0;
  for (std::size_t k = 0; k < front.size(); ++k) {
    const double u = (front[k].objective_s - x0) / sx, v = (front[k].other - y1) / sy;
    const double dist = 1.0 - u - v;  // distance (times 1/sqrt 2) below the chord u + v = 1
    if (dist > best) {
      best = dist;
      knee = k;
    }
  }
  front[knee].knee = true;
  return front;
}

namespace detail {

// The front of (t_a, m3) or (t_a, residual) over the evaluations, on exact values only: a point
// whose t_a is a lower bound is dominated for good if it is dominated on it; the others are
// re-run in full until the front is all exact (each round turns at least one point exact, so
// this ends; in practice one or two rounds).
std::vector<ParetoPoint> Optimization::front_of(bool residual) {
  for (;;) {
    std::vector<std::pair<double, double>> pts;
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < s_.evaluations.size(); ++i) {
      const auto& e = s_.evaluations[i];
      if (!usable(e) || (residual && !e.residual_exact)) continue;
      pts.emplace_back(e.objective, residual ? e.metrics.residual_deflection_m : added_mass_kg(e.design));
      idx.push_back(i);
    }
    std::vector<ParetoPoint> front = pareto_front(pts);
    std::vector<std::size_t> stale;
    for (auto& p : front) {
      p.evaluation = idx[p.evaluation];
      if (s_.evaluations[p.evaluation].status != EvaluationStatus::Exact) stale.push_back(p.evaluation);
    }
    if (stale.empty()) return front;
    std::vector<AbsorberDesign> ds;
    for (std::size_t i : stale) ds.push_back(s_.evaluations[i].design);
    const auto redo = rerun(*eval_->nominal, ds);
    for (std::size_t k = 0; k < stale.size(); ++k) s_.evaluations[stale[k]] = redo[k];
    ++s_.pareto_reruns;
  }
}

// (t_a, residual): the residual needs the whole horizon, which early stopping skips for designs
// that settle. A settled design's residual has no lower bound but 0, so the front of every
// evaluation would need them all re-run. Instead the best kParetoResidualReruns distinct
// designs by t_a are re-run in full (one parallel batch), and the front is taken over the
// designs whose residual is known: exact values, over that stated subset.
void Optimization::rerun_best_for_residual() {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < s_.evaluations.size(); ++i)
    if (usable(s_.evaluations[i]) && s_.evaluations[i].status == EvaluationStatus::Exact) order.push_back(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return s_.evaluations[a].objective < s_.evaluations[b].objective; });
  std::vector<std::size_t> redo_idx;
  std::vector<AbsorberDesign> ds;
  auto same = [&](const AbsorberDesign& a, const AbsorberDesign& b) {
    return design_vector(a) == design_vector(b);
  };
  std::size_t distinct = 0;
  for (std::size_t i : order) {
    if (distinct >= static_cast<std::size_t>(kParetoResidualReruns)) break;
    bool seen = false;
    for (std::size_t j : order) {
      if (j == i) break;
      if (same(s_.evaluations[j].design, s_.evaluations[i].design)) seen = true;
    }
    if (seen) continue;
    ++distinct;
    if (!s_.evaluations[i].residual_exact) {
      redo_idx.push_back(i);
      ds.push_back(s_.evaluations[i].design);
    }
  }
  const auto redo = rerun(*eval_->nominal, ds);
  for (std::size_t k = 0; k < redo_idx.size(); ++k) s_.evaluations[redo_idx[k]] = redo[k];
}

void Optimization::pareto_fronts() {
  s_.pareto_mass = front_of(false);
  rerun_best_for_residual();
  s_.pareto_residual = front_of(true);
}

}  // namespace detail
}  // namespace absorber
