#include "absorber/search/landscape.hpp"

#include <algorithm>
#include <cmath>

#include "absorber/search/evaluator.hpp"
#include "absorber/search/optimize.hpp"

namespace absorber {

namespace {

bool is_length(AbsorberFamily family, int k) {
  const std::string n = variable_names(family)[static_cast<std::size_t>(k)];
  return n == "r_m" || n == "rc3_m";
}

// Exact runs of the designs at xs (the family's vectors), in order, through the one evaluation
// interface (evaluator.hpp) on the options' threads; no constraints: a map shows the measures.
std::vector<DesignEvaluation> evaluate_all(const Model& model, const DesignBounds& bounds,
                                           const std::vector<std::vector<double>>& xs, const LandscapeOptions& o) {
  // The executor fills a design's other fields from the model's scenario: every centre is made
  // that way (bounds.to_design over the scenario's design).
  SearchModels models;
  models.nominal = &model;
  OptimizeOptions opt;
  opt.bounds = bounds;
  opt.objective = o.objective;
  opt.threads = std::max(1, std::min<int>(o.threads, static_cast<int>(xs.size())));
  const std::unique_ptr<RunEvaluators> ev = make_evaluators(models, opt);
  std::vector<DesignEvaluation> out;
  out.reserve(xs.size());
  const long total = static_cast<long>(xs.size());
  for (long at = 0; at < total; at += kLandscapeChunk) {
    const long end = std::min(total, at + kLandscapeChunk);
    const std::vector<std::vector<double>> chunk(xs.begin() + at, xs.begin() + end);
    for (DesignEvaluation& e : ev->nominal->evaluate(chunk, RunMode::Exact)) out.push_back(std::move(e));
    if (o.progress) o.progress(end, total);
  }
  return out;
}

bool usable(const DesignEvaluation& e) { return e.status == EvaluationStatus::Exact; }

}  // namespace

double local_step(AbsorberFamily family, int k, double value) {
  return is_length(family, k) ? 1e-3 : 0.01 * std::abs(value);
}

std::string local_step_text(AbsorberFamily family, int k) {
  return std::string(variable_names(family)[static_cast<std::size_t>(k)]) + (is_length(family, k) ? " +-1 mm" : " +-1 %");
}

std::optional<Jump> nearest_jump(const Scan1D& s) {
  std::vector<double> steps;
  for (std::size_t i = 0; i + 1 < s.points.size(); ++i)
    if (usable(s.points[i]) && usable(s.points[i + 1]))
      steps.push_back(std::abs(s.points[i + 1].metrics.attenuation.time_s - s.points[i].metrics.attenuation.time_s));
  if (steps.empty()) return std::nullopt;
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::optional<Jump> best;
  for (std::size_t i = 0; i + 1 < s.points.size(); ++i) {
    if (!usable(s.points[i]) || !usable(s.points[i + 1])) continue;
    const double d = s.points[i + 1].metrics.attenuation.time_s - s.points[i].metrics.attenuation.time_s;
    if (!(std::abs(d) > 0.05 && std::abs(d) > 5.0 * median)) continue;
    Jump j;
    j.at = 0.5 * (s.x[i] + s.x[i + 1]);
    j.distance = std::abs(j.at - s.center);
    j.size_s = d;
    if (!best || j.distance < best->distance) best = j;
  }
  return best;
}

std::vector<Scan1D> scans_through(const Model& model, const DesignBounds& bounds, const AbsorberDesign& center,
                                  const LandscapeOptions& o) {
  const std::vector<double> c = design_vector(center);
  const Box box = bounds.box();
  const auto& names = variable_names(bounds.family);
  std::vector<Scan1D> scans;
  std::vector<std::vector<double>> xs;
  const int n_vars = static_cast<int>(c.size());
  for (int fine = 0; fine < 2; ++fine)
    for (int k = 0; k < n_vars; ++k) {
      Scan1D s;
      s.variable = k;
      s.name = names[static_cast<std::size_t>(k)];
      s.center = c[static_cast<std::size_t>(k)];
      s.fine = fine == 1;
      const int n = s.fine ? o.fine_points : o.coarse_points;
      if (n < 1) continue;
      const double h = local_step(bounds.family, k, s.center);
      const double lo = s.fine ? s.center - 5.0 * h : box.lower[static_cast<std::size_t>(k)];
      const double hi = s.fine ? s.center + 5.0 * h : box.upper[static_cast<std::size_t>(k)];
      for (int i = 0; i < n; ++i) {
        std::vector<double> x = c;
        x[static_cast<std::size_t>(k)] = n == 1 ? s.center : lo + (hi - lo) * i / (n - 1);
        s.x.push_back(x[static_cast<std::size_t>(k)]);
        xs.push_back(x);
      }
      scans.push_back(s);
    }
  const std::vector<DesignEvaluation> e = evaluate_all(model, bounds, xs, o);
  std::size_t at = 0;
  for (Scan1D& s : scans)
    for (std::size_t i = 0; i < s.x.size(); ++i) s.points.push_back(e[at++]);
  return scans;
}

LocalRobustness local_robustness(const Model& model, const DesignBounds& bounds, const AbsorberDesign& center,
                                 const LandscapeOptions& o) {
  const std::vector<double> c = design_vector(center);
  // The design, its 2n axis neighbours and its 2^n corners (n variables: 4 for the built-in families).
  const int n_vars = static_cast<int>(c.size());
  std::vector<double> h(c.size());
  for (int k = 0; k < n_vars; ++k) h[static_cast<std::size_t>(k)] = local_step(bounds.family, k, c[static_cast<std::size_t>(k)]);
  std::vector<std::vector<double>> xs;
  xs.push_back(c);  // the design itself, run the same way
  for (int k = 0; k < n_vars; ++k)
    for (double sgn : {-1.0, 1.0}) {
      std::vector<double> x = c;
      x[static_cast<std::size_t>(k)] += sgn * h[static_cast<std::size_t>(k)];
      xs.push_back(x);
    }
  for (int corner = 0; corner < (1 << n_vars); ++corner) {
    std::vector<double> x = c;
    for (int k = 0; k < n_vars; ++k)
      x[static_cast<std::size_t>(k)] += ((corner >> k) & 1 ? 1.0 : -1.0) * h[static_cast<std::size_t>(k)];
    xs.push_back(x);
  }
  std::vector<DesignEvaluation> e = evaluate_all(model, bounds, xs, o);
  LocalRobustness r;
  const DesignEvaluation self = e.front();
  r.neighbours.assign(e.begin() + 1, e.end());
  r.center_attenuation_time_s = self.metrics.attenuation.time_s;
  double sum_t = 0.0, sum_o = 0.0;
  int n_t = 0;
  for (const DesignEvaluation& d : r.neighbours) {
    r.worst_objective = std::max(r.worst_objective, d.objective);
    sum_o += d.objective;
    if (!usable(d)) {
      ++r.failed;
      continue;
    }
    // A censored neighbour counts at the horizon (its t_a, a lower bound).
    r.worst_attenuation_time_s = std::max(r.worst_attenuation_time_s, d.metrics.attenuation.time_s);
    sum_t += d.metrics.attenuation.time_s;
    ++n_t;
  }
  r.mean_objective = sum_o / static_cast<double>(r.neighbours.size());
  r.mean_attenuation_time_s = n_t ? sum_t / n_t : 0.0;
  r.on_cliff = r.failed > 0 || r.worst_attenuation_time_s > (1.0 + kCliffFraction) * r.center_attenuation_time_s;
  return r;
}

Landscape2D landscape_grid(const Model& model, const DesignBounds& bounds, const AbsorberDesign& center, int a, int b,
                           int n, const LandscapeOptions& o) {
  const std::vector<double> c = design_vector(center);
  const Box box = bounds.box();
  Landscape2D g;
  g.a = a;
  g.b = b;
  auto axis = [&](int k) {
    std::vector<double> v;
    const double lo = box.lower[static_cast<std::size_t>(k)], hi = box.upper[static_cast<std::size_t>(k)];
    for (int i = 0; i < n; ++i) v.push_back(n == 1 ? c[static_cast<std::size_t>(k)] : lo + (hi - lo) * i / (n - 1));
    return v;
  };
  g.xa = axis(a);
  g.xb = axis(b);
  std::vector<std::vector<double>> xs;
  for (double u : g.xa)
    for (double v : g.xb) {
      std::vector<double> x = c;
      x[static_cast<std::size_t>(a)] = u;
      x[static_cast<std::size_t>(b)] = v;
      xs.push_back(x);
    }
  g.points = evaluate_all(model, bounds, xs, o);
  return g;
}

}  // namespace absorber
