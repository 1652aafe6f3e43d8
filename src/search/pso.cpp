#include "absorber/search/pso.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "search/swarm.hpp"

namespace absorber {

namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

bool PsoOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& field, const std::string& value, const std::string& rule) {
    if (error) *error = "PsoOptions::" + field + " = " + value + ": " + rule;
    return false;
  };
  if (swarm_size < 2) return bad("swarm_size", std::to_string(swarm_size), "must be >= 2");
  if (iterations < 1) return bad("iterations", std::to_string(iterations), "must be >= 1");
  if (!(cognitive >= 0.0) || !std::isfinite(cognitive)) return bad("cognitive", fmt(cognitive), "must be finite and >= 0");
  if (!(social >= 0.0) || !std::isfinite(social)) return bad("social", fmt(social), "must be finite and >= 0");
  if (!(inertia_start >= 0.0 && inertia_start <= 1.0)) return bad("inertia_start", fmt(inertia_start), "must be in [0, 1]");
  if (!(inertia_end >= 0.0 && inertia_end <= 1.0)) return bad("inertia_end", fmt(inertia_end), "must be in [0, 1]");
  if (!(velocity_clamp_fraction > 0.0 && velocity_clamp_fraction <= 1.0))
    return bad("velocity_clamp_fraction", fmt(velocity_clamp_fraction), "must be in (0, 1]");
  if (stall_iterations < 0) return bad("stall_iterations", std::to_string(stall_iterations), "must be >= 0");
  return true;
}

double inertia_weight(const PsoOptions& o, int k, int n) {
  if (n <= 1) return o.inertia_start;
  return o.inertia_start + (o.inertia_end - o.inertia_start) * static_cast<double>(k - 1) / (n - 1);
}

PsoResult pso_minimize(const PsoOptions& o, const Box& box, const BatchEvaluator& evaluate, const PsoObserver& observer,
                       const std::atomic<bool>* stop, const PsoCheckpoint& checkpoint, const PsoState* resume) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  const std::size_t n = static_cast<std::size_t>(o.swarm_size);
  detail::check_box(box, "pso_minimize");
  detail::Uniform rnd(o.seed);
  detail::Swarm sw = detail::initial_swarm(o, box, rnd);
  std::vector<std::vector<double>>& x = sw.x;

  PsoResult res;
  std::vector<double> f(n), cutoff(n, HUGE_VAL);
  std::vector<std::vector<double>> pbest;
  std::vector<double> pbest_f, gbest;
  double gbest_f = 0.0;
  int stalled = 0, first = 1;
  auto mean_of = [&] {
    double s = 0;
    for (double fi : f) s += fi;
    return s / static_cast<double>(n);
  };
  auto state = [&](int k) {
    return PsoState{k, x, sw.v, pbest, pbest_f, gbest, gbest_f, stalled, rnd.state(), res.history, res.evaluations};
  };
  res.stop_reason = "iterations";
  if (resume) {
    const PsoState& r = *resume;
    const std::size_t d = box.dim();
    auto fits = [&](const std::vector<std::vector<double>>& m) {
      return m.size() == n && std::all_of(m.begin(), m.end(), [&](const auto& row) { return row.size() == d; });
    };
    if (!fits(r.x) || !fits(r.v) || !fits(r.pbest) || r.pbest_f.size() != n || r.gbest.size() != d || r.iteration < 0 ||
        r.iteration > o.iterations)
      throw std::invalid_argument("pso_minimize: the state to resume does not match the swarm and box");
    x = r.x;
    sw.v = r.v;
    pbest = r.pbest;
    pbest_f = r.pbest_f;
    gbest = r.gbest;
    gbest_f = r.gbest_f;
    stalled = r.stalled;
    rnd.set_state(r.rng);
    res.history = r.history;
    res.evaluations = r.evaluations;
    res.iterations_done = r.iteration;
    first = r.iteration + 1;
    // The uninterrupted run would have stopped here for a stall: so does the resumed one.
    if (o.stall_iterations > 0 && stalled >= o.stall_iterations && r.iteration > 0) res.stop_reason = "stall";
  } else {
    evaluate(x, cutoff, f);
    res.evaluations += static_cast<long>(n);
    pbest = x;
    pbest_f = f;
    std::size_t g = 0;
    for (std::size_t i = 1; i < n; ++i)
      if (f[i] < f[g]) g = i;
    gbest = x[g];
    gbest_f = f[g];
    res.history.push_back({0, gbest_f, mean_of(), 0.0});
    if (checkpoint) checkpoint(state(0));
    if (observer && !observer(res.history.back(), res.evaluations)) res.stop_reason = "interrupted";
  }

  for (int k = first; k <= o.iterations && res.stop_reason == "iterations"; ++k) {
    if (stop && stop->load()) {
      res.stop_reason = "interrupted";
      break;
    }
    const double w = inertia_weight(o, k, o.iterations);
    for (std::size_t i = 0; i < n; ++i) {
      detail::move_particle(o, box, w, pbest[i], gbest, sw.vmax, x[i], sw.v[i], rnd);
      cutoff[i] = pbest_f[i];
    }
    evaluate(x, cutoff, f);
    res.evaluations += static_cast<long>(n);
    const double before = gbest_f;
    for (std::size_t i = 0; i < n; ++i) {
      if (f[i] < pbest_f[i]) {
        pbest_f[i] = f[i];
        pbest[i] = x[i];
      }
      if (f[i] < gbest_f) {
        gbest_f = f[i];
        gbest = x[i];
      }
    }
    res.iterations_done = k;
    res.history.push_back({k, gbest_f, mean_of(), w});
    stalled = gbest_f < before ? 0 : stalled + 1;
    if (checkpoint) checkpoint(state(k));
    if (observer && !observer(res.history.back(), res.evaluations)) res.stop_reason = "interrupted";
    if (o.stall_iterations > 0 && stalled >= o.stall_iterations && res.stop_reason == "iterations") res.stop_reason = "stall";
  }
  res.best_x = gbest;
  res.best_f = gbest_f;
  res.final_positions = x;
  return res;
}

}  // namespace absorber
