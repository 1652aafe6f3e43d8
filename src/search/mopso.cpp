#include "absorber/search/mopso.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "search/algorithms/mopso_algorithm.hpp"

namespace absorber {

bool MopsoOptions::IsValid(std::string* error) const {
  if (!pso.IsValid(error)) return false;
  if (archive_size < 2) {
    if (error) *error = "MopsoOptions::archive_size = " + std::to_string(archive_size) + ": must be >= 2";
    return false;
  }
  if (!(mutation_fraction >= 0.0 && mutation_fraction <= 1.0)) {
    if (error) *error = "MopsoOptions::mutation_fraction = " + std::to_string(mutation_fraction) + ": must be in [0, 1]";
    return false;
  }
  return true;
}

bool dominates(const std::vector<double>& a, const std::vector<double>& b) {
  bool better = false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k] > b[k]) return false;
    if (a[k] < b[k]) better = true;
  }
  return better;
}

bool constrained_dominates(const ObjectiveVector& a, const ObjectiveVector& b) {
  if (a.feasible() != b.feasible()) return a.feasible();
  if (!a.feasible()) return a.violation < b.violation;
  return dominates(a.f, b.f);
}

std::vector<double> crowding_distances(const std::vector<std::vector<double>>& f) {
  const std::size_t n = f.size();
  std::vector<double> d(n, 0.0);
  if (n == 0) return d;
  const std::size_t m = f[0].size();
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < m; ++k) {
    std::iota(order.begin(), order.end(), std::size_t{0});
    // Ties by index: the same order on every run.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return f[a][k] < f[b][k]; });
    const double span = f[order.back()][k] - f[order.front()][k];
    d[order.front()] = d[order.back()] = std::numeric_limits<double>::infinity();
    if (!(span > 0.0)) continue;
    for (std::size_t i = 1; i + 1 < n; ++i) d[order[i]] += (f[order[i + 1]][k] - f[order[i - 1]][k]) / span;
  }
  return d;
}

namespace {

// 2-D hypervolume of points already below the reference: sweep in the first objective.
double hypervolume_2d(std::vector<std::array<double, 2>> p, double r0, double r1) {
  std::sort(p.begin(), p.end());
  double hv = 0.0, y = r1;
  for (const auto& q : p) {
    if (q[1] >= y) continue;  // dominated by a point to its left
    hv += (r0 - q[0]) * (y - q[1]);
    y = q[1];
  }
  return hv;
}

}  // namespace

double hypervolume(const std::vector<std::vector<double>>& points, const std::vector<double>& ref) {
  const std::size_t m = ref.size();
  if (m != 2 && m != 3) throw std::invalid_argument("hypervolume: 2 or 3 objectives, not " + std::to_string(m));
  std::vector<std::vector<double>> in;
  for (const auto& p : points) {
    if (p.size() != m) throw std::invalid_argument("hypervolume: a point's size differs from the reference's");
    bool below = true;
    for (std::size_t k = 0; k < m; ++k) below = below && p[k] < ref[k];
    if (below) in.push_back(p);
  }
  if (m == 2) {
    std::vector<std::array<double, 2>> q;
    for (const auto& p : in) q.push_back({p[0], p[1]});
    return hypervolume_2d(std::move(q), ref[0], ref[1]);
  }
  // 3-D: slabs between consecutive values of the third objective; each slab's area is the 2-D
  // hypervolume of the points at or below it.
  std::sort(in.begin(), in.end(), [](const auto& a, const auto& b) { return a[2] < b[2]; });
  double hv = 0.0;
  std::vector<std::array<double, 2>> slab;
  for (std::size_t i = 0; i < in.size(); ++i) {
    slab.push_back({in[i][0], in[i][1]});
    const double top = i + 1 < in.size() ? in[i + 1][2] : ref[2];
    if (top > in[i][2]) hv += hypervolume_2d(slab, ref[0], ref[1]) * (top - in[i][2]);
  }
  return hv;
}

std::size_t knee_index(const std::vector<std::vector<double>>& f) {
  if (f.empty()) throw std::invalid_argument("knee_index: empty front");
  const std::size_t m = f[0].size();
  std::vector<double> lo(m, std::numeric_limits<double>::infinity()), hi(m, -std::numeric_limits<double>::infinity());
  for (const auto& p : f)
    for (std::size_t k = 0; k < m; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  std::size_t best = 0;
  double best_sum = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < f.size(); ++i) {
    double s = 0.0;
    for (std::size_t k = 0; k < m; ++k) s += hi[k] > lo[k] ? (f[i][k] - lo[k]) / (hi[k] - lo[k]) : 0.0;
    if (s < best_sum) {
      best_sum = s;
      best = i;
    }
  }
  return best;
}

std::vector<double> hypervolume_contributions(const std::vector<std::vector<double>>& points, const std::vector<double>& reference) {
  const double all = hypervolume(points, reference);
  std::vector<double> c(points.size());
  std::vector<std::vector<double>> rest;
  for (std::size_t i = 0; i < points.size(); ++i) {
    rest.assign(points.begin(), points.end());
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i));
    c[i] = std::max(0.0, all - hypervolume(rest, reference));
  }
  return c;
}

std::vector<std::size_t> leader_pool(const std::vector<ObjectiveVector>& members, const std::vector<double>& reference) {
  std::vector<std::size_t> cand;
  for (std::size_t i = 0; i < members.size(); ++i) {
    bool inside = members[i].feasible() && members[i].f.size() == reference.size();
    for (std::size_t k = 0; inside && k < reference.size(); ++k) inside = members[i].f[k] < reference[k];
    if (inside) cand.push_back(i);
  }
  const bool any_inside = !cand.empty();
  if (!any_inside) {
    cand.resize(members.size());
    std::iota(cand.begin(), cand.end(), std::size_t{0});
  }
  std::vector<std::vector<double>> f;
  for (std::size_t i : cand) f.push_back(members[i].f);
  // Larger first: the hypervolume contribution inside the box, else the crowding distance.
  const std::vector<double> score = any_inside ? hypervolume_contributions(f, reference) : crowding_distances(f);
  std::vector<std::size_t> order(cand.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return score[a] > score[b]; });
  std::size_t top = std::min(order.size(), std::max<std::size_t>(1, cand.size() / 10));
  while (top < order.size() && score[order[top]] == score[order[top - 1]]) ++top;
  std::vector<std::size_t> pool;
  for (std::size_t j = 0; j < top; ++j) pool.push_back(cand[order[j]]);
  return pool;
}

void offer_to_archive(std::vector<ArchiveMember>& members, const ArchiveMember& p, std::size_t capacity) {
  for (const auto& a : members)
    if (constrained_dominates(a.value, p.value) || (a.value.f == p.value.f && a.value.violation == p.value.violation)) return;
  std::erase_if(members, [&](const ArchiveMember& a) { return constrained_dominates(p.value, a.value); });
  members.push_back(p);
  if (members.size() > capacity) {
    std::vector<std::vector<double>> f;
    for (const auto& a : members) f.push_back(a.value.f);
    const std::vector<double> d = crowding_distances(f);
    members.erase(members.begin() + (std::min_element(d.begin(), d.end()) - d.begin()));
  }
}

// The MOPSO as an algorithm type in the one search loop (algorithm.hpp); a whole run, its archive
// sorted by objective 1. A checkpoint or resume goes through optimize() (the algorithm's state).
MopsoResult mopso_minimize(const MopsoOptions& o, const Box& box, std::size_t objectives, const std::vector<double>& reference,
                           const MultiBatchEvaluator& evaluate, const MopsoObserver& observer, const std::atomic<bool>* stop) {
  detail::MopsoAlgorithm a(o, box, objectives, reference);
  const ObjectiveBatchEvaluator batch = [&](const std::vector<std::vector<double>>& xs, const std::vector<double>&,
                                            std::vector<ObjectiveVector>& out) { evaluate(xs, out); };
  std::function<bool(const SearchAlgorithm&)> observed;
  if (observer) observed = [&](const SearchAlgorithm&) { return observer(a.history().back(), a.evaluations()); };
  const StopReason reason = run_iterations(a, batch, observed, stop);
  MopsoResult r;
  r.archive = a.archive_by_first_objective();
  r.history = a.history();
  r.evaluations = a.evaluations();
  r.iterations_done = a.iterations_done();
  r.stop_reason = to_string(reason);
  return r;
}

}  // namespace absorber
