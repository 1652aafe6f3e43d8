#include "absorber/search/mopso.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "search/swarm.hpp"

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

namespace {

class Archive {
 public:
  explicit Archive(std::size_t capacity) : capacity_(capacity) {}
  void restore(std::vector<ArchiveMember> members) { members_ = std::move(members); }

  // members_ keeps insertion order: among equally crowded members the older one leaves.
  void offer(const ArchiveMember& p) { offer_to_archive(members_, p, capacity_); }

  std::vector<std::size_t> leader_pool(const std::vector<double>& reference) const {
    std::vector<ObjectiveVector> v;
    for (const auto& a : members_) v.push_back(a.value);
    return absorber::leader_pool(v, reference);
  }
  const std::vector<double>& leader(const std::vector<std::size_t>& pool, detail::Uniform& rnd) const {
    return members_[pool[rnd.index(pool.size())]].x;
  }

  double hypervolume_of_feasible(const std::vector<double>& ref) const {
    std::vector<std::vector<double>> f;
    for (const auto& a : members_)
      if (a.value.feasible()) f.push_back(a.value.f);
    return hypervolume(f, ref);
  }
  std::size_t feasible() const {
    return static_cast<std::size_t>(std::count_if(members_.begin(), members_.end(), [](const auto& a) { return a.value.feasible(); }));
  }
  const std::vector<ArchiveMember>& members() const { return members_; }

 private:
  std::size_t capacity_;
  std::vector<ArchiveMember> members_;
};

}  // namespace

MopsoResult mopso_minimize(const MopsoOptions& o, const Box& box, std::size_t objectives, const std::vector<double>& reference,
                           const MultiBatchEvaluator& evaluate, const MopsoObserver& observer, const std::atomic<bool>* stop,
                           const MopsoCheckpoint& checkpoint, const MopsoState* resume) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  detail::check_box(box, "mopso_minimize");
  if (objectives != 2 && objectives != 3) throw std::invalid_argument("mopso_minimize: 2 or 3 objectives");
  if (reference.size() != objectives) throw std::invalid_argument("mopso_minimize: one reference value per objective");
  const std::size_t n = static_cast<std::size_t>(o.pso.swarm_size), d = box.dim();
  detail::Uniform rnd(o.pso.seed);
  detail::Swarm sw = detail::initial_swarm(o.pso, box, rnd);

  MopsoResult res;
  Archive archive(static_cast<std::size_t>(o.archive_size));
  std::vector<ObjectiveVector> f(n);
  auto run_batch = [&] {
    evaluate(sw.x, f);
    for (std::size_t i = 0; i < n; ++i) {
      if (f[i].f.size() != objectives) throw std::invalid_argument("mopso_minimize: the evaluator returned a wrong-sized vector");
      archive.offer({sw.x[i], f[i], res.evaluations + static_cast<long>(i)});
    }
    res.evaluations += static_cast<long>(n);
  };
  auto record = [&](int k, double w) {
    res.history.push_back({k, archive.members().size(), archive.feasible(), archive.hypervolume_of_feasible(reference), w});
    return !observer || observer(res.history.back(), res.evaluations);
  };

  std::vector<std::vector<double>> pbest;
  std::vector<ObjectiveVector> pbest_f;
  auto state = [&](int k) { return MopsoState{k, sw.x, sw.v, pbest, pbest_f, archive.members(), rnd.state(), res.history, res.evaluations}; };
  int first = 1;
  res.stop_reason = "iterations";
  if (resume) {
    const MopsoState& r = *resume;
    auto fits = [&](const std::vector<std::vector<double>>& m) {
      return m.size() == n && std::all_of(m.begin(), m.end(), [&](const auto& row) { return row.size() == d; });
    };
    if (!fits(r.x) || !fits(r.v) || !fits(r.pbest) || r.pbest_f.size() != n || r.iteration < 0 || r.iteration > o.pso.iterations)
      throw std::invalid_argument("mopso_minimize: the state to resume does not match the swarm and box");
    sw.x = r.x;
    sw.v = r.v;
    pbest = r.pbest;
    pbest_f = r.pbest_f;
    archive.restore(r.archive);
    rnd.set_state(r.rng);
    res.history = r.history;
    res.evaluations = r.evaluations;
    res.iterations_done = r.iteration;
    first = r.iteration + 1;
  } else {
    run_batch();
    pbest = sw.x;
    pbest_f = f;
    const bool go_on = record(0, 0.0);
    if (checkpoint) checkpoint(state(0));
    if (!go_on) res.stop_reason = "interrupted";
  }

  const double mutation_iterations = o.mutation_fraction * o.pso.iterations;
  for (int k = first; k <= o.pso.iterations && res.stop_reason == "iterations"; ++k) {
    if (stop && stop->load()) {
      res.stop_reason = "interrupted";
      break;
    }
    const double w = inertia_weight(o.pso, k, o.pso.iterations);
    const std::vector<std::size_t> pool = archive.leader_pool(reference);
    // Coello's mutation: probability and range (1 - progress)^1.5, to zero at mutation_iterations.
    const double progress = mutation_iterations > 0.0 ? (k - 1) / mutation_iterations : 1.0;
    const double strength = progress < 1.0 ? std::pow(1.0 - progress, 1.5) : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::vector<double> leader = archive.leader(pool, rnd);
      detail::move_particle(o.pso, box, w, pbest[i], leader, sw.vmax, sw.x[i], sw.v[i], rnd);
      if (strength > 0.0 && rnd() < strength) {
        const std::size_t j = rnd.index(d);
        const double range = strength * (box.upper[j] - box.lower[j]);
        const double lo = std::max(box.lower[j], sw.x[i][j] - range), hi = std::min(box.upper[j], sw.x[i][j] + range);
        sw.x[i][j] = lo + rnd() * (hi - lo);
      }
    }
    run_batch();
    // The own best moves to the new position unless it dominates it (MOPSO-CD's rule; Coello's
    // coin between two non-dominated ones converged more slowly on ZDT1/2: 0.96 of the true
    // hypervolume instead of 0.98 at the tests' budget).
    for (std::size_t i = 0; i < n; ++i) {
      if (!constrained_dominates(pbest_f[i], f[i])) {
        pbest[i] = sw.x[i];
        pbest_f[i] = f[i];
      }
    }
    res.iterations_done = k;
    const bool go_on = record(k, w);
    if (checkpoint) checkpoint(state(k));
    if (!go_on) res.stop_reason = "interrupted";
  }
  res.archive = archive.members();
  std::stable_sort(res.archive.begin(), res.archive.end(), [](const auto& a, const auto& b) { return a.value.f[0] < b.value.f[0]; });
  return res;
}

}  // namespace absorber
