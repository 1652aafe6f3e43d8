#include "absorber/search/optimize.hpp"

#include "absorber/search/executor.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <type_traits>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/model/paper.hpp"
#include "core/json_reader.hpp"

namespace absorber {

const std::array<const char*, 4>& variable_names(AbsorberFamily family) {
  static const std::array<const char*, 4> rod{"m3_kg", "c2_N_m_s_per_rad", "rc3_m", "r_m"};
  static const std::array<const char*, 4> tmd{"m_kg", "r_m", "frequency_ratio", "damping_ratio"};
  static const std::array<const char*, 4> nes{"m_kg", "r_m", "k3_N_per_m3", "c_N_s_per_m"};
  switch (family) {
    case AbsorberFamily::Tmd: return tmd;
    case AbsorberFamily::Nes: return nes;
    case AbsorberFamily::Rod2to1: break;
  }
  return rod;
}

const char* variable_unit(const std::string& name) {
  if (name == "m3_kg" || name == "m_kg") return "kg";
  if (name == "c2_N_m_s_per_rad") return "N m s/rad";
  if (name == "rc3_m" || name == "r_m") return "m";
  if (name == "k3_N_per_m3") return "N/m^3";
  if (name == "c_N_s_per_m") return "N s/m";
  return "1";
}

Box DesignBounds::box() const {
  if (family != AbsorberFamily::Rod2to1)
    return {{point[0].lower, point[1].lower, point[2].lower, point[3].lower},
            {point[0].upper, point[1].upper, point[2].upper, point[3].upper}};
  return {{m3_kg.lower, c2_N_m_s_per_rad.lower, rc3_m.lower, r_m.lower},
          {m3_kg.upper, c2_N_m_s_per_rad.upper, rc3_m.upper, r_m.upper}};
}

AbsorberDesign DesignBounds::to_design(const std::vector<double>& x, const AbsorberDesign& base) const {
  if (family == AbsorberFamily::Rod2to1) return absorber::to_design(x);
  AbsorberDesign d = base;
  d.family = family;
  PointAbsorberDesign& p = d.point;
  p.m_kg = x[0];
  p.r_m = x[1];
  if (family == AbsorberFamily::Tmd) {
    p.frequency_ratio = x[2];
    p.damping_ratio = x[3];
    p.k_N_per_m.reset();
    p.c_N_s_per_m.reset();
  } else {
    p.k3_N_per_m3 = x[2];
    p.c_N_s_per_m = x[3];
  }
  return d;
}

std::vector<double> design_vector(const AbsorberDesign& d) {
  if (d.is_rod()) return to_vector(d);
  const PointAbsorberDesign& p = d.point;
  const double r = p.r_m.value_or(0.0);
  if (d.family == AbsorberFamily::Tmd) return {p.m_kg, r, p.frequency_ratio.value_or(0.0), p.damping_ratio.value_or(0.0)};
  return {p.m_kg, r, p.k3_N_per_m3, p.c_N_s_per_m.value_or(kNesDefaultDamping_N_s_per_m)};
}

AbsorberDesign resolve_design(const Model& model, const AbsorberDesign& d) {
  if (d.is_rod()) return d;
  AbsorberDesign out = d;
  const PointAbsorberConstants k = point_absorber_constants(model, d);
  out.point.r_m = k.r_m;
  if (d.family == AbsorberFamily::Tmd && !d.point.k_N_per_m) {
    out.point.frequency_ratio = k.frequency_ratio;
    out.point.damping_ratio = k.damping_ratio;
  }
  if (d.family == AbsorberFamily::Nes) out.point.c_N_s_per_m = k.c_N_s_per_m;
  return out;
}

AbsorberDesign to_design(const std::vector<double>& x) { return {x[0], x[1], x[2], x[3]}; }
std::vector<double> to_vector(const AbsorberDesign& d) { return {d.m3_kg, d.c2_N_m_s_per_rad, d.rc3_m, d.r_m}; }
double added_mass_kg(const AbsorberDesign& d) { return d.is_rod() ? d.m3_kg : d.point.m_kg; }

bool OptimizeOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& field, const std::string& value, const std::string& rule) {
    if (error) *error = "OptimizeOptions::" + field + " = " + value + ": " + rule;
    return false;
  };
  std::string pso_error;
  if (!pso.IsValid(&pso_error)) {
    if (error) *error = pso_error;
    return false;
  }
  if (threads < 1) return bad("threads", std::to_string(threads), "must be >= 1");
  // Every evaluation is kept for the reports (evaluations.csv, the fronts): bounded work and memory.
  if (const double n = static_cast<double>(pso.swarm_size) * (static_cast<double>(pso.iterations) + 1.0); n > kMaxEvaluations)
    return bad("pso.swarm_size x (pso.iterations + 1)", detail::show(n),
               "must be <= " + detail::show(kMaxEvaluations) + " (every evaluation is kept for the reports)");
  const Box b = bounds.box();
  for (std::size_t j = 0; j < 4; ++j) {
    if (!std::isfinite(b.lower[j]) || !std::isfinite(b.upper[j]) || !(b.lower[j] < b.upper[j]))
      return bad(std::string("bounds.") + variable_names(bounds.family)[j], detail::show(b.lower[j]) + ".." + detail::show(b.upper[j]),
                 "must be finite with lower < upper");
  }
  if (polish.max_evaluations < 0) return bad("polish.max_evaluations", std::to_string(polish.max_evaluations), "must be >= 0");
  if (!(polish.initial_step_fraction > 0.0 && polish.initial_step_fraction <= 0.5))
    return bad("polish.initial_step_fraction", detail::show(polish.initial_step_fraction), "must be in (0, 0.5]");
  if (!(polish.xtol_rel > 0.0)) return bad("polish.xtol_rel", detail::show(polish.xtol_rel), "must be > 0");
  if (uncertainty.active()) {
    if (multi.active()) return bad("uncertainty", "with objectives", "a robust multi-objective search is not built: one objective");
    if (uncertainty.samples > 4096) return bad("uncertainty.samples", std::to_string(uncertainty.samples), "must be <= 4096");
    if (!(robust.alpha >= 0.0 && robust.alpha < 1.0)) return bad("robust.alpha", detail::show(robust.alpha), "must be in [0, 1)");
    if (uncertainty.validation_samples < 0) return bad("uncertainty.validation_samples", std::to_string(uncertainty.validation_samples), "must be >= 0");
  }
  if (!multi.objectives.empty()) {
    if (multi.objectives.size() > 3)
      return bad("multi.objectives", std::to_string(multi.objectives.size()) + " names", "one, two or three objectives");
    const std::vector<std::string> allowed = design_objective_names(bounds.family);
    for (std::size_t k = 0; k < multi.objectives.size(); ++k) {
      const std::string& n = multi.objectives[k];
      if (std::find(allowed.begin(), allowed.end(), n) == allowed.end())
        return bad("multi.objectives[" + std::to_string(k) + "]", n, "not an objective of family " + to_string(bounds.family));
      for (std::size_t j = 0; j < k; ++j)
        if (multi.objectives[j] == n) return bad("multi.objectives[" + std::to_string(k) + "]", n, "named twice");
    }
    if (!multi.reference.empty() && multi.reference.size() != multi.objectives.size())
      return bad("multi.reference", std::to_string(multi.reference.size()) + " values", "one per objective or none");
    if (multi.archive_size < 2) return bad("multi.archive_size", std::to_string(multi.archive_size), "must be >= 2");
    if (!(multi.mutation_fraction >= 0.0 && multi.mutation_fraction <= 1.0))
      return bad("multi.mutation_fraction", detail::show(multi.mutation_fraction), "must be in [0, 1]");
  }
  return true;
}

bool OptimizeSummary::absorber_engages(double beta0_rad) const {
  return optimum.metrics.max_abs_beta_rad > 10.0 * std::abs(beta0_rad);
}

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

namespace {

class Clock {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

namespace {

// One run of optimize(), in named phases that share the summary, the evaluators and the counters.
class Optimization {
 public:
  Optimization(const Model& model, const OptimizeOptions& options,
               const std::function<void(const OptimizeProgress&)>& progress, const std::atomic<bool>* stop)
      : model_(model), options_(options), progress_(progress), stop_(stop),
        evaluator_(model, options.threads, {options.early_stopping, options.objective, options.constraints}) {
    s_.options = options;
    s_.beta0_rad_ = model.scenario().absorber.beta0_rad;
    if (options.uncertainty.active()) {  // the K scenarios, drawn once for every design (common random numbers)
      s_.robust.emplace();
      s_.robust->scenarios = draw_scenarios(options.uncertainty, model.scenario(), options.uncertainty.samples, options.uncertainty.seed);
      scenario_models_ = build_scenario_models(model, s_.robust->scenarios);
      robust_ = std::make_unique<RobustBatchEvaluator>(scenario_models_, options.threads, search_run(), options.robust);
    }
  }

  OptimizeSummary run() {
    evaluate_reference_designs();
    s_.nothing_to_attenuate = model_.uncontrolled().peak_endpoint_deflection_m < model_.threshold_m();
    if (s_.nothing_to_attenuate) {
      // Every design has t_a = 0: there is nothing to search. Report the scenario's own design.
      s_.stop_reason = "nothing to attenuate: the uncontrolled peak is below the threshold";
      s_.optimum = s_.scenario_design;
      s_.pso_best = s_.scenario_design;
      s_.polish_result = "skipped";
      s_.pso.stop_reason = "not run";
      return finish();
    }
    if (options_.multi.active()) {
      search_multi();
    } else {
      search();
      polish();
      rerun_bests();
    }
    evaluate_classical_tunings();
    if (options_.companion_runs) {
      evaluate_in_other_model();
      evaluate_beta0_sensitivity();
      check_hardware();
      if (robust_) {
        // The nominal landscape and residual front would describe another objective than the
        // robust statistic: a robust search reports its validation instead.
        validate_robust();
        find_active_bounds();
        s_.pareto_mass = front_of(false);
      } else {
        local_landscape();
        find_active_bounds();
        pareto_fronts();
      }
    } else if (robust_) {
      s_.robust->optimum_runs = RobustBatchEvaluator(scenario_models_, options_.threads, exact_run(), options_.robust).runs(s_.optimum.design);
    }
    return finish();
  }

 private:
  AbsorberDesign design_at(const std::vector<double>& x) const {
    return options_.bounds.to_design(x, model_.scenario().absorber.design);
  }

  void count(const DesignEvaluation& e) {
    ++s_.simulations;  // a robust design's other K - 1 runs are added where it is evaluated
    if (e.status == EvaluationStatus::Failed) ++s_.failed;
    if (e.status == EvaluationStatus::Rejected) ++s_.rejected;
    if (e.status == EvaluationStatus::LowerBound || !e.residual_exact) ++s_.stopped_early;
  }

  // Exact, full-length runs (reference designs, the optimum, Pareto points).
  std::vector<DesignEvaluation> exact(const std::vector<AbsorberDesign>& ds) const {
    BatchDesignEvaluator full(model_, std::min<int>(options_.threads, static_cast<int>(ds.size())), exact_run());
    return full.evaluate(ds, {});
  }

  void evaluate_reference_designs() {
    const auto refs = exact({paper_optimum_design(), resolve_design(model_, model_.scenario().absorber.design)});
    s_.paper_optimum = refs[0];
    s_.scenario_design = refs[1];
    s_.simulations += 2;
  }

  // PSO over the box; the batch evaluator is all it sees.
  void search() {
    const BatchEvaluator batch = [&](const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff,
                                     std::vector<double>& f) {
      std::vector<AbsorberDesign> ds;
      for (const auto& x : xs) ds.push_back(design_at(x));
      // A robust search compares exact statistics (no cutoff: a statistic has no per-run bound).
      const auto results = options_.executor ? execute(xs, cutoff) : robust_ ? robust_->evaluate(ds) : evaluator_.evaluate(ds, cutoff);
      if (robust_) s_.simulations += static_cast<long>(ds.size() * (scenario_models_.size() - 1));
      for (std::size_t i = 0; i < results.size(); ++i) {
        f[i] = results[i].objective;
        count(results[i]);
        s_.evaluations.push_back(results[i]);
      }
    };
    const PsoObserver observer = [&](const PsoIteration& it, long evaluations) {
      if (progress_) progress_({"pso", it.iteration, options_.pso.iterations, it.best, evaluations});
      return !(stop_ && stop_->load());
    };
    std::optional<PsoState> resumed;
    if (!options_.resume.is_null()) resumed = restore_checkpoint(options_.resume);
    PsoCheckpoint checkpoint;
    if (options_.checkpoint) checkpoint = [&](const PsoState& st) { options_.checkpoint(checkpoint_json(st)); };
    s_.pso = pso_minimize(options_.pso, options_.bounds.box(), batch, observer, stop_, checkpoint, resumed ? &*resumed : nullptr);
    s_.interrupted = s_.pso.stop_reason == "interrupted";
    s_.stop_reason = s_.pso.stop_reason;
    best_x_ = s_.pso.best_x;
    best_f_ = s_.pso.best_f;
  }

  // The multi-objective PSO over the box (issue 15): exact values (no cutoff; the settled stop
  // only where it leaves every objective exact), the archive's knee re-run in full as the optimum.
  void search_multi() {
    const MultiObjectiveOptions& mo = options_.multi;
    MultiObjectiveSummary m;
    m.objectives = mo.objectives;
    for (std::size_t k = 0; k < mo.objectives.size(); ++k) {
      const std::optional<double> r = k < mo.reference.size() && mo.reference[k] ? mo.reference[k]
                                                                                  : default_hypervolume_reference(model_, options_, mo.objectives[k]);
      if (!r) throw InputError("/hypervolume_reference/" + mo.objectives[k], "missing", "no default without its constraint: give a value");
      m.reference.push_back(*r);
    }
    m.early_stopping = multi_objective_early_stopping(options_);
    BatchDesignEvaluator ev(model_, options_.threads, {m.early_stopping, ObjectiveKind::AttenuationTime, options_.constraints});
    const std::size_t first = s_.evaluations.size();
    const MultiBatchEvaluator batch = [&](const std::vector<std::vector<double>>& xs, std::vector<ObjectiveVector>& out) {
      std::vector<AbsorberDesign> ds;
      for (const auto& x : xs) ds.push_back(design_at(x));
      const auto results = ev.evaluate(ds, {});
      for (std::size_t i = 0; i < results.size(); ++i) {
        const DesignEvaluation& e = results[i];
        out[i].f.clear();
        for (const std::string& name : mo.objectives) out[i].f.push_back(design_objective_value(model_, e, name));
        out[i].violation = usable(e) ? e.violations.total() : kFailedViolation;
        count(e);
        s_.evaluations.push_back(e);
      }
    };
    const MopsoObserver observer = [&](const MopsoIteration& it, long evaluations) {
      if (progress_) progress_({"mopso", it.iteration, options_.pso.iterations, it.hypervolume, evaluations});
      return !(stop_ && stop_->load());
    };
    MopsoOptions o;
    o.pso = options_.pso;
    o.archive_size = mo.archive_size;
    o.mutation_fraction = mo.mutation_fraction;
    std::optional<MopsoState> resumed;
    if (!options_.resume.is_null()) resumed = restore_mopso_checkpoint(options_.resume);
    MopsoCheckpoint checkpoint;
    if (options_.checkpoint) checkpoint = [&](const MopsoState& st) { options_.checkpoint(mopso_checkpoint_json(st)); };
    const MopsoResult r = mopso_minimize(o, options_.bounds.box(), mo.objectives.size(), m.reference, batch, observer, stop_, checkpoint,
                                         resumed ? &*resumed : nullptr);
    s_.pso.evaluations = r.evaluations;
    s_.pso.iterations_done = r.iterations_done;
    s_.pso.stop_reason = r.stop_reason;
    s_.interrupted = r.stop_reason == "interrupted";
    s_.stop_reason = r.stop_reason;
    std::vector<ArchiveMember> front = r.archive;
    s_.polish_result = "skipped";
    if (!s_.interrupted) polish_front_ends(m, front, batch, first);
    std::stable_sort(front.begin(), front.end(), [](const auto& a, const auto& b) { return a.value.f[0] < b.value.f[0]; });
    // The knee among the members the hypervolume counts (feasible, inside the reference box: a
    // censored design beyond the horizon would stretch the normalisation), else among the feasible.
    std::vector<std::vector<double>> counted, feasible;
    std::vector<std::size_t> counted_at, feasible_at;
    for (const ArchiveMember& a : front) {
      m.archive.push_back(first + static_cast<std::size_t>(a.evaluation));
      m.values.push_back(a.value.f);
      m.feasible.push_back(a.value.feasible());
      if (!a.value.feasible()) continue;
      feasible.push_back(a.value.f);
      feasible_at.push_back(m.archive.size() - 1);
      bool inside = true;
      for (std::size_t k = 0; k < m.reference.size(); ++k) inside = inside && a.value.f[k] < m.reference[k];
      if (!inside) continue;
      counted.push_back(a.value.f);
      counted_at.push_back(m.archive.size() - 1);
    }
    if (!counted.empty()) m.knee = counted_at[knee_index(counted)];
    else if (!feasible.empty()) m.knee = feasible_at[knee_index(feasible)];
    m.history = r.history;
    m.hypervolume = hypervolume(feasible, m.reference);
    // The optimum the other reports describe: the knee (or, with nothing feasible, the archive's
    // least violating member), re-run in full.
    const std::size_t pick = m.archive[m.knee.value_or(0)];
    const auto full = exact({s_.evaluations[pick].design});
    s_.simulations += 1;
    s_.optimum = full[0];
    s_.pso_best = full[0];
    best_x_ = design_vector(s_.optimum.design);
    best_f_ = s_.optimum.objective;
    s_.multi = std::move(m);
  }

  // Each objective's end of the front polished with NLopt on that objective alone, the others held
  // no worse than the start member's (a local epsilon-constraint search): the swarm leaves the
  // front's ends coarse (bounds/wide.json: the fast end's polish goes from 3.74 s to 3.57 s, past
  // the single-objective search's 3.78 s). Every polish evaluation is offered to the archive, which so stays the
  // non-dominated set of all evaluations. A design out of bounds (infeasible, or worse in another
  // objective) scores above the start, so the polish never returns one.
  void polish_front_ends(MultiObjectiveSummary& m, std::vector<ArchiveMember>& front, const MultiBatchEvaluator& batch,
                         std::size_t first) {
    const std::size_t capacity = static_cast<std::size_t>(options_.multi.archive_size);
    for (std::size_t k = 0; k < m.objectives.size() && !s_.interrupted; ++k) {
      const ArchiveMember* start = nullptr;  // the feasible member inside the reference box best in k
      for (const ArchiveMember& a : front) {
        bool inside = a.value.feasible();
        for (std::size_t j = 0; inside && j < m.reference.size(); ++j) inside = a.value.f[j] < m.reference[j];
        if (inside && (!start || a.value.f[k] < start->value.f[k])) start = &a;
      }
      if (!start) continue;
      const ObjectiveVector s0 = start->value;  // copies: the front changes below
      const std::vector<double> x0 = start->x;
      int done = 0;
      double best = s0.f[k];
      const auto scalar = [&](const std::vector<double>& x) {
        std::vector<ObjectiveVector> out(1);
        batch({x}, out);
        const ObjectiveVector& v = out[0];
        offer_to_archive(front, {x, v, static_cast<long>(s_.evaluations.size() - 1 - first)}, capacity);
        double excess = v.violation;
        for (std::size_t j = 0; j < v.f.size(); ++j)
          if (j != k) excess += std::max(0.0, v.f[j] - s0.f[j]) / m.reference[j];
        const double value = excess > 0.0 ? s0.f[k] + 1.0 + excess : v.f[k];
        best = std::min(best, value);
        if (progress_) progress_({"polish", ++done, options_.polish.max_evaluations, best, s_.simulations});
        return value;
      };
      const PolishResult p = polish_minimize(options_.polish, options_.bounds.box(), scalar, x0, s0.f[k], stop_);
      if (p.result == "skipped") return;  // no polish configured
      m.polished_ends.push_back({m.objectives[k], s0.f[k], p.f, p.evaluations, p.result});
      s_.polish_evaluations += p.evaluations;
      s_.polish_result = "front ends polished";
      if (p.interrupted) {
        s_.interrupted = true;
        s_.stop_reason = "interrupted";
      }
    }
  }

  // NLopt polish from the PSO best. No cutoff here: the simplex compares exact values. The
  // settled stop stays on (it leaves t_a exact).
  void polish() {
    if (s_.interrupted) {
      s_.polish_result = "skipped";
      return;
    }
    Workspace ws(model_);  // NLopt is sequential: its callback runs on this thread
    const auto f = [&](const std::vector<double>& x) {
      const DesignEvaluation e = options_.executor ? execute({x}, {}).front()
                                 : robust_         ? robust_->evaluate({design_at(x)}).front()
                                                   : evaluate_design(model_, ws, design_at(x), HUGE_VAL, search_run());
      if (robust_) s_.simulations += static_cast<long>(scenario_models_.size() - 1);
      count(e);
      s_.evaluations.push_back(e);
      if (progress_)
        progress_({"polish", static_cast<int>(s_.evaluations.size() - s_.pso.evaluations), options_.polish.max_evaluations,
                   std::min(best_f_, e.objective), s_.simulations});
      return e.objective;
    };
    const PolishResult p = polish_minimize(options_.polish, options_.bounds.box(), f, best_x_, best_f_, stop_);
    s_.polish_result = p.result;
    s_.polish_evaluations = p.evaluations;
    best_x_ = p.x;
    best_f_ = p.f;
    if (p.interrupted) {
      s_.interrupted = true;
      s_.stop_reason = "interrupted";
    }
  }

  // Exact full-length runs of the two bests (the residual needs the whole horizon).
  void rerun_bests() {
    const auto r = robust_ ? robust_exact({design_at(s_.pso.best_x), design_at(best_x_)}) : exact({design_at(s_.pso.best_x), design_at(best_x_)});
    s_.pso_best = r[0];
    s_.optimum = r[1].objective <= r[0].objective ? r[1] : r[0];  // the polish never makes it worse
    s_.polish_gain_s = s_.pso_best.objective - s_.optimum.objective;
    s_.simulations += 2;
  }

  // What a checkpoint must match to be resumed: the problem and the search's settings.
  nlohmann::json fingerprint() const {
    const Scenario& sc = model_.scenario();
    const Box b = options_.bounds.box();
    const PsoOptions& p = options_.pso;
    const DesignConstraints& c = options_.constraints;
    const UncertaintyOptions& u = options_.uncertainty;
    nlohmann::json ranges = nlohmann::json::array();
    for (const auto& r : u.ranges) ranges.push_back(r ? nlohmann::json{r->lower, r->upper} : nlohmann::json(nullptr));
    return {{"model", sc.model}, {"modes", sc.modes}, {"impact_speed_m_s", model_.impact_speed_m_s()},
            {"threshold_m", model_.threshold_m()}, {"t_end_s", sc.simulation.t_end_s}, {"family", to_string(options_.bounds.family)},
            {"lower", b.lower}, {"upper", b.upper}, {"swarm_size", p.swarm_size}, {"iterations", p.iterations},
            {"weights", {p.cognitive, p.social, p.inertia_start, p.inertia_end, p.velocity_clamp_fraction}},
            {"stall_iterations", p.stall_iterations}, {"seed", p.seed}, {"objective", to_string(options_.objective)},
            {"early_stopping", options_.early_stopping},
            {"constraints", {c.max_abs_beta_rad.value_or(0.0), c.max_spring_torque_N_m.value_or(0.0), c.max_added_mass_kg.value_or(0.0),
                             c.rod_fits_on_link}},
            {"uncertainty", {u.samples, u.seed, to_string(u.sampling), ranges, u.scenarios.size()}},
            {"robust", {to_string(options_.robust.statistic), options_.robust.alpha}},
            {"objectives", options_.multi.objectives},
            {"mopso", {options_.multi.archive_size, options_.multi.mutation_fraction}},
            {"hypervolume_reference", [&] {
               nlohmann::json r = nlohmann::json::array();
               for (const auto& v : options_.multi.reference) r.push_back(v ? nlohmann::json(*v) : nlohmann::json(nullptr));
               return r;
             }()},
            {"sizeof_metrics", sizeof(Metrics)}};
  }

  nlohmann::json checkpoint_json(const PsoState& st) const {
    nlohmann::json j = common_checkpoint_json();
    j["pso"] = {{"iteration", st.iteration}, {"x", st.x}, {"v", st.v}, {"pbest", st.pbest}, {"pbest_f", st.pbest_f},
                {"gbest", st.gbest}, {"gbest_f", st.gbest_f}, {"stalled", st.stalled}, {"rng", st.rng},
                {"evaluations", st.evaluations}};
    j["pso"]["history"] = nlohmann::json::array();
    for (const PsoIteration& h : st.history) j["pso"]["history"].push_back({h.iteration, h.best, h.mean, h.inertia});
    return j;
  }

  static std::string hex_of(const void* p, std::size_t n) {
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (std::size_t i = 0; i < n; ++i) {
      const auto b = static_cast<const unsigned char*>(p)[i];
      out += digits[b >> 4];
      out += digits[b & 15];
    }
    return out;
  }
  static void from_hex(const std::string& h, void* p, std::size_t n) {
    if (h.size() != 2 * n) throw InputError("--resume", "a metrics record of " + std::to_string(h.size() / 2) + " bytes", "not this build's");
    auto val = [](char c) { return c <= '9' ? c - '0' : c - 'a' + 10; };
    for (std::size_t i = 0; i < n; ++i) static_cast<unsigned char*>(p)[i] = static_cast<unsigned char>(val(h[2 * i]) * 16 + val(h[2 * i + 1]));
  }

  static nlohmann::json checkpoint_evaluation(const DesignEvaluation& e) {
    static_assert(std::is_trivially_copyable_v<Metrics>, "a checkpoint keeps Metrics as bytes");
    nlohmann::json j = {{"x", design_vector(e.design)}, {"status", static_cast<int>(e.status)}, {"reason", e.reason},
                        {"objective", e.objective}, {"metrics", hex_of(&e.metrics, sizeof(Metrics))},
                        {"residual_exact", e.residual_exact}, {"rhs", e.rhs_evaluations}, {"k22", e.k22_N_m_per_rad},
                        {"violations", {e.violations.beta, e.violations.torque, e.violations.mass, e.violations.fit}},
                        {"feasible", e.feasible}};
    if (e.robust) {
      const RobustStats& r = *e.robust;
      j["robust"] = {r.statistic, r.mean, r.median, r.worst, r.best, r.spread, r.censored, r.failed, r.values};
    }
    return j;
  }

  // Restores the evaluations and counters of a checkpoint; returns its swarm. Throws InputError
  // for a state of another problem or build.
  // The checkpoint's fingerprint against this run's, then its evaluations and counters into the summary.
  void restore_common(const nlohmann::json& j, const char* search) {
    if (j.value("format", "") != "absorber-opt checkpoint 1") throw InputError("--resume", j.value("format", "?"), "not an absorber-opt checkpoint");
    if (!j.contains(search)) throw InputError("--resume", "the checkpoint", std::string("holds no ") + search + " state (another kind of search)");
    const nlohmann::json mine = fingerprint(), theirs = j.at("fingerprint");
    for (auto it = mine.begin(); it != mine.end(); ++it)
      if (!theirs.contains(it.key()) || theirs.at(it.key()) != it.value())
        throw InputError("--resume", it.key() + " = " + (theirs.contains(it.key()) ? theirs.at(it.key()).dump() : "missing"),
                         "differs from this run's " + it.value().dump() + ": the checkpoint is of another problem, flags or build");
    const auto& c = j.at("counters");
    s_.simulations = c[0].get<long>();
    s_.failed = c[1].get<long>();
    s_.rejected = c[2].get<long>();
    s_.stopped_early = c[3].get<long>();
    s_.evaluations.clear();
    for (const auto& ej : j.at("evaluations")) s_.evaluations.push_back(restored_evaluation(ej));
  }

  nlohmann::json common_checkpoint_json() const {
    nlohmann::json j;
    j["format"] = "absorber-opt checkpoint 1";
    j["fingerprint"] = fingerprint();
    j["counters"] = {s_.simulations, s_.failed, s_.rejected, s_.stopped_early};
    j["evaluations"] = nlohmann::json::array();
    for (const DesignEvaluation& e : s_.evaluations) j["evaluations"].push_back(checkpoint_evaluation(e));
    return j;
  }

  static nlohmann::json objective_vector_json(const ObjectiveVector& v) { return {{"f", v.f}, {"violation", v.violation}}; }
  static ObjectiveVector objective_vector(const nlohmann::json& j) { return {j.at("f").get<std::vector<double>>(), j.at("violation").get<double>()}; }

  nlohmann::json mopso_checkpoint_json(const MopsoState& st) const {
    nlohmann::json j = common_checkpoint_json();
    nlohmann::json m = {{"iteration", st.iteration}, {"x", st.x}, {"v", st.v}, {"pbest", st.pbest}, {"rng", st.rng},
                        {"evaluations", st.evaluations}};
    m["pbest_f"] = nlohmann::json::array();
    for (const auto& v : st.pbest_f) m["pbest_f"].push_back(objective_vector_json(v));
    m["archive"] = nlohmann::json::array();
    for (const auto& a : st.archive) m["archive"].push_back({{"x", a.x}, {"value", objective_vector_json(a.value)}, {"evaluation", a.evaluation}});
    m["history"] = nlohmann::json::array();
    for (const auto& h : st.history) m["history"].push_back({h.iteration, h.archive_size, h.feasible, h.hypervolume, h.inertia});
    j["mopso"] = m;
    return j;
  }

  MopsoState restore_mopso_checkpoint(const nlohmann::json& j) {
    try {
      restore_common(j, "mopso");
      const nlohmann::json& m = j.at("mopso");
      MopsoState st;
      st.iteration = m.at("iteration").get<int>();
      st.x = m.at("x").get<std::vector<std::vector<double>>>();
      st.v = m.at("v").get<std::vector<std::vector<double>>>();
      st.pbest = m.at("pbest").get<std::vector<std::vector<double>>>();
      st.rng = m.at("rng").get<std::string>();
      st.evaluations = m.at("evaluations").get<long>();
      for (const auto& v : m.at("pbest_f")) st.pbest_f.push_back(objective_vector(v));
      for (const auto& a : m.at("archive"))
        st.archive.push_back({a.at("x").get<std::vector<double>>(), objective_vector(a.at("value")), a.at("evaluation").get<long>()});
      for (const auto& h : m.at("history"))
        st.history.push_back({h[0].get<int>(), h[1].get<std::size_t>(), h[2].get<std::size_t>(), h[3].get<double>(), h[4].get<double>()});
      return st;
    } catch (const nlohmann::json::exception& e) {
      throw InputError("--resume", "the checkpoint", std::string("is not a complete checkpoint: ") + e.what());
    }
  }

  PsoState restore_checkpoint(const nlohmann::json& j) {
    try {
      restore_common(j, "pso");
      const nlohmann::json& p = j.at("pso");
      PsoState st;
      st.iteration = p.at("iteration").get<int>();
      st.x = p.at("x").get<std::vector<std::vector<double>>>();
      st.v = p.at("v").get<std::vector<std::vector<double>>>();
      st.pbest = p.at("pbest").get<std::vector<std::vector<double>>>();
      st.pbest_f = p.at("pbest_f").get<std::vector<double>>();
      st.gbest = p.at("gbest").get<std::vector<double>>();
      st.gbest_f = p.at("gbest_f").get<double>();
      st.stalled = p.at("stalled").get<int>();
      st.rng = p.at("rng").get<std::string>();
      st.evaluations = p.at("evaluations").get<long>();
      for (const auto& h : p.at("history")) st.history.push_back({h[0].get<int>(), h[1].get<double>(), h[2].get<double>(), h[3].get<double>()});
      return st;
    } catch (const nlohmann::json::exception& e) {
      throw InputError("--resume", "the checkpoint", std::string("is not a complete checkpoint: ") + e.what());
    }
  }

  DesignEvaluation restored_evaluation(const nlohmann::json& ej) const {
    DesignEvaluation e;
    e.design = design_at(ej.at("x").get<std::vector<double>>());
    e.status = static_cast<EvaluationStatus>(ej.at("status").get<int>());
    e.reason = ej.at("reason").get<std::string>();
    e.objective = ej.at("objective").get<double>();
    from_hex(ej.at("metrics").get<std::string>(), &e.metrics, sizeof(Metrics));
    e.residual_exact = ej.at("residual_exact").get<bool>();
    e.rhs_evaluations = ej.at("rhs").get<long>();
    e.k22_N_m_per_rad = ej.at("k22").get<double>();
    const auto& v = ej.at("violations");
    e.violations = {v[0].get<double>(), v[1].get<double>(), v[2].get<double>(), v[3].get<double>()};
    e.feasible = ej.at("feasible").get<bool>();
    if (ej.contains("robust")) {
      const auto& r = ej.at("robust");
      e.robust = RobustStats{r[0].get<double>(), r[1].get<double>(), r[2].get<double>(), r[3].get<double>(), r[4].get<double>(),
                             r[5].get<double>(), r[6].get<int>(),    r[7].get<int>(),    r[8].get<std::vector<double>>()};
    }
    return e;
  }

  // A batch through the executor (executor.hpp): one run per design, or K for a robust search
  // (models 1..K, reduced here as RobustBatchEvaluator does).
  std::vector<DesignEvaluation> execute(const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff) {
    std::vector<RunRequest> req;
    const std::size_t k = scenario_models_.size();
    for (std::size_t i = 0; i < xs.size(); ++i) {
      if (!robust_) req.push_back({0, xs[i], cutoff.empty() ? HUGE_VAL : cutoff[i]});
      for (std::size_t s = 0; robust_ && s < k; ++s) req.push_back({static_cast<std::uint32_t>(1 + s), xs[i], HUGE_VAL});
    }
    std::vector<DesignEvaluation> runs = options_.executor->run(req);
    if (!robust_) return runs;
    std::vector<DesignEvaluation> out;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const std::vector<DesignEvaluation> mine(runs.begin() + static_cast<long>(i * k), runs.begin() + static_cast<long>((i + 1) * k));
      out.push_back(reduce_runs(scenario_models_, mine, search_run(), options_.robust));
    }
    return out;
  }

  // Robust evaluations in full (no settled stop): the optimum's statistic as reported.
  std::vector<DesignEvaluation> robust_exact(const std::vector<AbsorberDesign>& ds) {
    RobustBatchEvaluator full(scenario_models_, options_.threads, exact_run(), options_.robust);
    auto r = full.evaluate(ds);
    s_.simulations += static_cast<long>(ds.size() * (scenario_models_.size() - 1));  // the callers count one per design
    return r;
  }

  // The robust optimum beside the nominal one (issue 16): the nominal search with the same
  // settings, both optima's runs in the search's scenarios, and both on a fresh validation sample.
  void validate_robust() {
    OptimizeSummary::Robust& rb = *s_.robust;
    RobustBatchEvaluator full(scenario_models_, options_.threads, exact_run(), options_.robust);
    rb.optimum_runs = full.runs(s_.optimum.design);
    OptimizeOptions nominal = options_;
    nominal.uncertainty = {};
    nominal.companion_runs = false;
    const OptimizeSummary ns = optimize(model_, nominal);
    s_.simulations += ns.simulations + 2 * static_cast<long>(scenario_models_.size());
    rb.nominal_optimum = ns.optimum;
    rb.nominal_optimum_on_sample = full.evaluate({ns.optimum.design}).front();
    if (options_.uncertainty.validation_samples == 0 || !options_.uncertainty.scenarios.empty()) return;
    rb.validation = draw_scenarios(options_.uncertainty, model_.scenario(), options_.uncertainty.validation_samples,
                                   options_.uncertainty.validation_seed);
    const std::vector<Model> vm = build_scenario_models(model_, rb.validation);
    RobustBatchEvaluator ve(vm, options_.threads, exact_run(), options_.robust);
    const auto r = ve.evaluate({s_.optimum.design, ns.optimum.design});
    rb.robust_on_validation = r[0];
    rb.nominal_on_validation = r[1];
    s_.simulations += ve.simulations();
  }

  // The two optima in the other model, same impulse (the speed is fixed, not recalibrated).
  void evaluate_in_other_model() {
    Scenario other = model_.scenario();
    other.model = other.model == "exact" ? "paper" : "exact";
    other.impact.target_peak_m.reset();
    other.impact.speed_m_s = model_.impact_speed_m_s();
    s_.other_model = other.model;
    // A scenario the other model cannot take (free joints are the exact model's alone) leaves
    // these two evaluations failed with the reason; the search's own result stands.
    try {
      const Model other_model = build_model(other);
      BatchDesignEvaluator ev(other_model, std::min(options_.threads, 2), exact_run());
      const auto r = ev.evaluate({s_.optimum.design, paper_optimum_design()}, {});
      s_.optimum_other_model = r[0];
      s_.paper_optimum_other_model = r[1];
      s_.simulations += 3;
    } catch (const InputError& e) {
      const std::string why = std::string("not evaluated in the ") + other.model + " model: " + e.what();
      s_.optimum_other_model = failed_evaluation(model_, s_.optimum.design, why, options_.objective);
      s_.paper_optimum_other_model = failed_evaluation(model_, paper_optimum_design(), why, options_.objective);
    }
  }

  // A TMD optimum beside the classical tunings at its own mass and position.
  void evaluate_classical_tunings() {
    if (options_.bounds.family != AbsorberFamily::Tmd || !s_.optimum.design.point.r_m) return;
    const PointAbsorberConstants k = point_absorber_constants(model_, s_.optimum.design);
    std::vector<AbsorberDesign> ds;
    for (const TmdTuning& t : {k.warburton, k.den_hartog}) {
      AbsorberDesign d = s_.optimum.design;
      d.point.frequency_ratio = t.frequency_ratio;
      d.point.damping_ratio = t.damping_ratio;
      ds.push_back(d);
    }
    const auto r = exact(ds);
    s_.classical_tunings = {{"warburton", r[0]}, {"den-hartog", r[1]}};
    s_.simulations += 2;
  }

  // The optimum at beta0 / 10 and beta0 * 10 (same impact speed); the rod's alone (a point
  // absorber starts at rest on its spring).
  void evaluate_beta0_sensitivity() {
    const double b0 = model_.scenario().absorber.beta0_rad;
    for (double f : {0.1, 1.0, 10.0}) {
      if (!s_.optimum.design.is_rod() && f != 1.0) continue;
      if (f == 1.0 || std::abs(b0 * f) >= 3.14159) {
        if (f == 1.0) s_.beta0_sensitivity.emplace_back(b0, s_.optimum);
        continue;
      }
      Scenario sc = model_.scenario();
      sc.absorber.beta0_rad = b0 * f;
      sc.impact.target_peak_m.reset();
      sc.impact.speed_m_s = model_.impact_speed_m_s();
      const Model mb = build_model(sc);
      Workspace ws(mb);
      s_.beta0_sensitivity.emplace_back(b0 * f, evaluate_design(mb, ws, s_.optimum.design, HUGE_VAL, exact_run()));
      s_.simulations += 2;
    }
  }

  // The optimum with more beam modes and over link damping ratios (hardware_checks.hpp).
  void check_hardware() {
    if (options_.modal_check_extra_modes > 0) {
      s_.modal_convergence = modal_convergence(model_, s_.optimum.design, options_.modal_check_extra_modes, options_.threads, options_.objective);
      s_.simulations += static_cast<long>(s_.modal_convergence->runs.size());
    }
    if (options_.damping_table) {
      s_.damping_sensitivity = damping_sensitivity(model_, s_.optimum.design, damping_table_ratios(), options_.threads, options_.objective);
      s_.simulations += static_cast<long>(s_.damping_sensitivity.size());
    }
  }

  static bool usable(const DesignEvaluation& e) {
    return e.status != EvaluationStatus::Failed && e.status != EvaluationStatus::Rejected;
  }

  // The front of (t_a, m3) or (t_a, residual) over the evaluations, on exact values only: a point
  // whose t_a is a lower bound is dominated for good if it is dominated on it; the others are
  // re-run in full until the front is all exact (each round turns at least one point exact, so
  // this ends; in practice one or two rounds).
  std::vector<ParetoPoint> front_of(bool residual) {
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
      const auto redo = exact(ds);
      for (std::size_t k = 0; k < stale.size(); ++k) s_.evaluations[stale[k]] = redo[k];
      s_.simulations += static_cast<long>(stale.size());
      ++s_.pareto_reruns;
    }
  }

  // (t_a, residual): the residual needs the whole horizon, which early stopping skips for designs
  // that settle. A settled design's residual has no lower bound but 0, so the front of every
  // evaluation would need them all re-run. Instead the best kParetoResidualReruns distinct
  // designs by t_a are re-run in full (one parallel batch), and the front is taken over the
  // designs whose residual is known: exact values, over that stated subset.
  void rerun_best_for_residual() {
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
    const auto redo = exact(ds);
    for (std::size_t k = 0; k < redo_idx.size(); ++k) s_.evaluations[redo_idx[k]] = redo[k];
    s_.simulations += static_cast<long>(redo_idx.size());
  }

  // The optimum's neighbourhood and the 1-D scans through it (issue 18): exact runs.
  // The optimum's variables on a bound, each with one exact run a step inside (issue 15).
  void find_active_bounds() {
    const Box box = options_.bounds.box();
    const auto& names = variable_names(options_.bounds.family);
    const std::vector<double> x = design_vector(s_.optimum.design);
    std::vector<AbsorberDesign> inside;
    for (int k = 0; k < 4; ++k) {
      const auto K = static_cast<std::size_t>(k);
      const double lo = box.lower[K], hi = box.upper[K], range = hi - lo;
      for (bool upper : {false, true}) {
        const double b = upper ? hi : lo;
        if (!(std::abs(x[K] - b) <= kActiveBoundTolerance * range)) continue;
        ActiveBound a;
        a.variable = names[K];
        a.upper = upper;
        a.bound = b;
        a.step = 0.01 * range;
        std::vector<double> xi = x;
        xi[K] = b + (upper ? -a.step : a.step);
        inside.push_back(design_at(xi));
        s_.active_bounds.push_back(a);
      }
    }
    if (inside.empty()) return;
    const std::vector<DesignEvaluation> r = robust_ ? robust_exact(inside) : exact(inside);
    for (std::size_t i = 0; i < r.size(); ++i) {
      ActiveBound& a = s_.active_bounds[i];
      count(r[i]);
      a.inward = r[i];
      a.attenuation_time_change_s = r[i].metrics.attenuation.time_s - s_.optimum.metrics.attenuation.time_s;
      a.objective_change = r[i].objective - s_.optimum.objective;
      a.slope_per_unit = a.objective_change / a.step;
    }
  }

  void local_landscape() {
    LandscapeOptions lo;
    lo.threads = options_.threads;
    lo.objective = options_.objective;
    lo.coarse_points = 0;  // the fine scans only: the report draws them; absorber-landscape has the whole box
    s_.local_robustness = local_robustness(model_, options_.bounds, s_.optimum.design, lo);
    s_.scans = scans_through(model_, options_.bounds, s_.optimum.design, lo);
    s_.simulations += static_cast<long>(s_.local_robustness->neighbours.size()) + 1;
    for (const Scan1D& sc : s_.scans) s_.simulations += static_cast<long>(sc.points.size());
  }

  void pareto_fronts() {
    s_.pareto_mass = front_of(false);
    rerun_best_for_residual();
    s_.pareto_residual = front_of(true);
  }

  // The slow flow's activation estimate of every evaluated design and of the optimum, for the
  // reports (which compute nothing themselves).
  void add_activation_estimates() {
    auto estimate = [&](DesignEvaluation& e) {
      if (e.status == EvaluationStatus::Rejected || !e.design.is_rod()) return;  // the slow flow is the rod's
      try {  // no exception may leave the parallel loop: one becomes the estimate's failure
        e.activation = activation_at_impact(model_, e.design);
      } catch (const std::exception& ex) {
        e.activation = ActivationEstimate{};
        e.activation->failure = ex.what();
      }
    };
    const long n = static_cast<long>(s_.evaluations.size());
    // Independent estimates, each into its own slot: the same result on any thread count.
#pragma omp parallel for num_threads(options_.threads) schedule(dynamic, 16)
    for (long i = 0; i < n; ++i) estimate(s_.evaluations[static_cast<std::size_t>(i)]);
    estimate(s_.optimum);
  }

  OptimizeSummary finish() {
    if (options_.companion_runs) add_activation_estimates();
    if (!s_.nothing_to_attenuate) s_.benefit = benefit_over_bare_arm(model_, s_.optimum.metrics);
    s_.wall_time_s = clock_.seconds();
    return std::move(s_);
  }

  EvaluationOptions exact_run() const { return {false, options_.objective, options_.constraints}; }
  EvaluationOptions search_run() const { return {options_.early_stopping, options_.objective, options_.constraints}; }
  const Model& model_;
  const OptimizeOptions& options_;
  const std::function<void(const OptimizeProgress&)>& progress_;
  const std::atomic<bool>* stop_;
  const Clock clock_;
  OptimizeSummary s_;
  BatchDesignEvaluator evaluator_;
  std::vector<Model> scenario_models_;             // a robust search's K scenarios
  std::unique_ptr<RobustBatchEvaluator> robust_;   // and their evaluator
  std::vector<double> best_x_;
  double best_f_ = 0.0;
};

}  // namespace

OptimizeSummary optimize(const Model& model, const OptimizeOptions& options,
                         const std::function<void(const OptimizeProgress&)>& progress, const std::atomic<bool>* stop) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError(error);
  return Optimization(model, options, progress, stop).run();
}

std::string OptimizeSummary::BriefReport() const {
  std::ostringstream os;
  os.precision(6);
  if (nothing_to_attenuate) {
    os << "Nothing to attenuate: the uncontrolled endpoint peak is already below the threshold, so no search was run.\n";
    os << "The absorber " << (optimum.metrics.max_abs_beta_rad > 10.0 * std::abs(beta0_rad_) ? "engages" : "does not engage")
       << " at this amplitude (max |beta| " << optimum.metrics.max_abs_beta_rad << " rad from beta0 " << beta0_rad_
       << " rad).\n";
  }
  const auto& d = optimum.design;
  if (d.is_rod()) {
    os << "optimum: m3 = " << d.m3_kg << " kg, c2 = " << d.c2_N_m_s_per_rad << " N m s/rad, rc3 = " << d.rc3_m
       << " m, r = " << d.r_m << " m\n";
  } else {
    const auto& names = variable_names(d.family);
    const std::vector<double> x = design_vector(d);
    os << "optimum (" << to_string(d.family) << "):";
    for (int k = 0; k < 4; ++k) os << (k ? ", " : " ") << names[k] << " = " << x[k];
    os << "\n";
  }
  os << "  t_a = " << optimum.metrics.attenuation.time_s << " s" << (optimum.metrics.attenuation.censored ? " (censored)" : "")
     << ", residual = " << optimum.metrics.residual_deflection_m << " m, peak = "
     << optimum.metrics.peak_endpoint_deflection_m << " m, "
     << (optimum.design.is_rod() ? "max |beta| = " : "max |stroke| = ") << optimum.metrics.max_abs_beta_rad
     << (optimum.design.is_rod() ? " rad\n" : " m\n");
  if (multi) {
    os << "  multi-objective (";
    for (std::size_t k = 0; k < multi->objectives.size(); ++k) os << (k ? ", " : "") << multi->objectives[k];
    os << "): " << multi->archive.size() << " designs on the front, hypervolume " << multi->hypervolume
       << "; the optimum above is its knee (pareto.csv has them all)\n";
  } else {
    os << "  PSO best " << pso_best.objective << " s, polish (" << to_string(options.polish.algorithm) << ", "
       << polish_result << ") gained " << polish_gain_s << " s\n";
  }
  if (benefit) os << "  " << benefit->message << "\n";
  if (modal_convergence) os << "  " << modal_convergence->message << "\n";
  os << "  paper's optimum in this model: t_a = " << paper_optimum.metrics.attenuation.time_s
     << " s, residual = " << paper_optimum.metrics.residual_deflection_m << " m (paper: 2.3 s, 0.005 m)\n";
  os << "  " << simulations << " simulations (" << stopped_early << " stopped early, " << failed << " failed, " << rejected
     << " rejected), " << wall_time_s << " s on " << options.threads << " thread(s), stop: " << stop_reason << "\n";
  return os.str();
}

// ---- bounds files ----

namespace {

// "objectives": one to three names (one: the single-objective search with that objective, as
// "objective" would); "hypervolume_reference": {name: value}; "mopso": {archive_size, mutation_fraction}.
void parse_objectives(detail::ObjectReader& r, OptimizeOptions& o) {
  using detail::ObjectReader;
  MultiObjectiveOptions& mo = o.multi;
  const auto* list = r.get("objectives");
  if (list) {
    if (!list->is_array() || list->empty() || list->size() > 3)
      throw InputError("/objectives", list->dump(), "an array of one, two or three objective names");
    const std::vector<std::string> allowed = design_objective_names(o.bounds.family);
    std::string names;
    for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
    for (std::size_t k = 0; k < list->size(); ++k) {
      const std::string at = "/objectives/" + std::to_string(k);
      const nlohmann::json& v = (*list)[k];
      if (!v.is_string() || std::find(allowed.begin(), allowed.end(), v.get<std::string>()) == allowed.end())
        throw InputError(at, v.dump(), "one of " + names + " (family " + to_string(o.bounds.family) + ")");
      if (std::find(mo.objectives.begin(), mo.objectives.end(), v.get<std::string>()) != mo.objectives.end())
        throw InputError(at, v.dump(), "named twice");
      mo.objectives.push_back(v.get<std::string>());
    }
    if (mo.objectives.size() == 1) {  // one objective: the single-objective search
      const auto kind = objective_kind(mo.objectives[0]);
      if (!kind) throw InputError("/objectives/0", list->at(0).dump(), "a single objective must be a time or the ratio to the bare arm: one of attenuation_time_s, envelope_attenuation_time_s, decay_integral_s, ratio_to_bare_arm");
      if (r.has("objective") && static_cast<int>(*kind) != static_cast<int>(o.objective))
        throw InputError("/objectives/0", list->at(0).dump(), "differs from /objective");
      o.objective = *kind;
      mo.objectives.clear();
    }
  }
  if (const auto* ref = r.get("hypervolume_reference")) {
    if (mo.objectives.empty()) throw InputError("/hypervolume_reference", ref->dump(), "needs two or three /objectives");
    ObjectReader rr(*ref, "/hypervolume_reference");
    mo.reference.assign(mo.objectives.size(), std::nullopt);
    for (std::size_t k = 0; k < mo.objectives.size(); ++k) {
      if (!rr.has(mo.objectives[k])) continue;
      double v = 0.0;
      rr.number(mo.objectives[k], v, [](double x) { return std::isfinite(x) && x > 0.0; }, "must be > 0");
      mo.reference[k] = v;
    }
    rr.finish();
  }
  if (const auto* m = r.get("mopso")) {
    if (mo.objectives.empty()) throw InputError("/mopso", m->dump(), "needs two or three /objectives");
    ObjectReader mr(*m, "/mopso");
    mr.integer("archive_size", mo.archive_size, 2, 100000);
    mr.number("mutation_fraction", mo.mutation_fraction, [](double x) { return x >= 0.0 && x <= 1.0; }, "must be in [0, 1]");
    mr.finish();
  }
  if (mo.active()) {
    if (r.has("objective")) throw InputError("/objective", r.get("objective")->dump(), "give the times in /objectives with two or more objectives");
    for (std::size_t k = 0; k < mo.objectives.size(); ++k) {
      const std::string& n = mo.objectives[k];
      if ((n == "max_abs_beta_rad" || n == "max_abs_stroke_m") && !o.constraints.max_abs_beta_rad &&
          !(k < mo.reference.size() && mo.reference[k]))
        throw InputError("/hypervolume_reference/" + n, "missing", "needed without /constraints/max_abs_beta_rad (the default reference)");
      if (n == "max_spring_torque_N_m" && !o.constraints.max_spring_torque_N_m && !(k < mo.reference.size() && mo.reference[k]))
        throw InputError("/hypervolume_reference/" + n, "missing", "needed without /constraints/max_spring_torque_N_m (the default reference)");
    }
  }
}

// "uncertainty": {samples, seed, sampling, validation_samples, validation_seed, and a
// {"lower", "upper"} range for any of kUncertainNames, or "scenarios": [{name: value, ...}]};
// "robust": {statistic, alpha}.
void parse_uncertainty(detail::ObjectReader& r, const Scenario& nominal, OptimizeOptions& o) {
  using detail::ObjectReader;
  const auto* robust = r.get("robust");
  const auto* u = r.get("uncertainty");
  if (robust && !u) throw InputError("/robust", robust->dump(), "needs /uncertainty (the scenarios the statistic is over)");
  if (!u) return;
  UncertaintyOptions& uo = o.uncertainty;
  ObjectReader ur(*u, "/uncertainty");
  int seed = 1, vseed = 1000003;
  ur.integer("seed", seed, 0, 2147483647);
  ur.integer("validation_seed", vseed, 0, 2147483647);
  uo.seed = static_cast<std::uint64_t>(seed);
  uo.validation_seed = static_cast<std::uint64_t>(vseed);
  ur.integer("validation_samples", uo.validation_samples, 0, 4096);
  const int sampling = ur.choice("sampling", {"sobol", "latin-hypercube", "random"});
  if (sampling >= 0) uo.sampling = static_cast<Sampling>(sampling);
  const double l2 = nominal.arm.l2_m;
  for (std::size_t k = 0; k < kUncertainNames.size(); ++k) {
    const std::string name = kUncertainNames[k];
    const auto* v = ur.get(name);
    if (!v) continue;
    const std::string at = "/uncertainty/" + name;
    ObjectReader rr(*v, at);
    UncertainRange range;
    if (!rr.has("lower") || !rr.has("upper")) throw InputError(at, v->dump(), "a range {\"lower\": ..., \"upper\": ...} is required");
    if (name == "link_damping_ratio") {  // a ratio: 0 (the paper's idealisation) allowed
      auto ratio = [](double x) { return x >= 0.0 && x < 1.0; };
      rr.number("lower", range.lower, ratio, "must be in [0, 1)");
      rr.number("upper", range.upper, ratio, "must be in [0, 1)");
    } else {
      auto positive = [](double x) { return x > 0.0 && std::isfinite(x); };
      rr.number("lower", range.lower, positive, "must be > 0");
      rr.number("upper", range.upper, positive, "must be > 0");
    }
    rr.finish();
    if (!(range.lower <= range.upper)) throw InputError(at, v->dump(), "lower must be <= upper");
    if (name == "impact_position_m" && range.upper > l2) throw InputError(at + "/upper", detail::show(range.upper), "must be <= l2_m = " + detail::show(l2));
    if (name == "impact_time_s" && range.upper >= nominal.simulation.t_end_s)
      throw InputError(at + "/upper", detail::show(range.upper), "must be < the horizon t_end_s = " + detail::show(nominal.simulation.t_end_s));
    if (name == "beta0_rad" && range.upper >= 3.14159) throw InputError(at + "/upper", detail::show(range.upper), "must be < pi");
    uo.ranges[k] = range;
  }
  if (const auto* list = ur.get("scenarios")) {
    if (!list->is_array() || list->empty()) throw InputError("/uncertainty/scenarios", list->dump(), "a non-empty array of scenarios");
    for (std::size_t i = 0; i < list->size(); ++i) {
      const std::string at = "/uncertainty/scenarios/" + std::to_string(i);
      ObjectReader sr((*list)[i], at);
      ScenarioSample smp = nominal_sample(nominal);
      auto positive = [](double x) { return x > 0.0 && std::isfinite(x); };
      sr.number("impact_speed_scale", smp.impact_speed_scale, positive, "must be > 0");
      sr.number("impact_position_m", smp.impact_position_m, [&](double x) { return x > 0.0 && x <= l2; }, "must be in (0, l2_m]");
      sr.number("impact_time_s", smp.impact_time_s, [&](double x) { return x >= 0.0 && x < nominal.simulation.t_end_s; },
                "must be in [0, t_end_s)");
      sr.number("beta0_rad", smp.beta0_rad, [](double x) { return std::abs(x) < 3.14159; }, "must be in (-pi, pi)");
      sr.number("tip_mass_kg", smp.tip_mass_kg, [](double x) { return x >= 0.0 && std::isfinite(x); }, "must be >= 0");
      sr.number("link_damping_ratio", smp.link_damping_ratio, [](double x) { return x >= 0.0 && x < 1.0; }, "must be in [0, 1)");
      sr.finish();
      uo.scenarios.push_back(smp);
    }
  }
  const bool ranged = std::any_of(uo.ranges.begin(), uo.ranges.end(), [](const auto& x) { return x.has_value(); });
  if (!uo.scenarios.empty() && ranged) throw InputError("/uncertainty/scenarios", "with ranges", "give ranges or an explicit list, not both");
  if (uo.scenarios.empty()) {
    if (!ranged) throw InputError("/uncertainty", u->dump(), "needs a range of at least one of impact_speed_scale, impact_position_m, impact_time_s, beta0_rad, tip_mass_kg, link_damping_ratio, or scenarios");
    if (!ur.has("samples")) throw InputError("/uncertainty/samples", "missing", "the number of scenarios K is required with ranges");
    ur.integer("samples", uo.samples, 1, 4096);
  } else {
    if (ur.has("samples")) ur.integer("samples", uo.samples, static_cast<int>(uo.scenarios.size()), static_cast<int>(uo.scenarios.size()),
                                      "the explicit list's size");
    uo.samples = static_cast<int>(uo.scenarios.size());
  }
  ur.finish();
  if (robust) {
    ObjectReader rr(*robust, "/robust");
    const int st = rr.choice("statistic", {"mean", "worst", "cvar"});
    if (st >= 0) o.robust.statistic = static_cast<RobustStatistic>(st);
    rr.number("alpha", o.robust.alpha, [](double x) { return x >= 0.0 && x < 1.0; }, "must be in [0, 1)");
    rr.finish();
  }
  if (o.multi.active()) throw InputError("/uncertainty", "with /objectives", "a robust multi-objective search is not built: give one objective");
}

}  // namespace

OptimizeProblem parse_bounds(const nlohmann::json& j) {
  using detail::ObjectReader;
  OptimizeProblem p;
  ObjectReader r(j, "");
  r.text("description", p.description);
  r.get("scenario");
  r.get("family");
  p.scenario = bounds_scenario(j);
  const AbsorberFamily family = p.scenario.absorber.design.family;
  DesignBounds& bounds = p.options.bounds;
  bounds.family = family;
  const auto& names = variable_names(family);
  const auto* vars = r.get("variables");
  if (!vars)
    throw InputError("/variables", "missing",
                     std::string("the bounds of ") + names[0] + ", " + names[1] + ", " + names[2] + " and " + names[3] +
                         " are required (family " + to_string(family) + ")");
  ObjectReader vr(*vars, "/variables");
  VariableRange* ranges[4] = {&bounds.m3_kg, &bounds.c2_N_m_s_per_rad, &bounds.rc3_m, &bounds.r_m};
  if (family != AbsorberFamily::Rod2to1)
    for (int k = 0; k < 4; ++k) ranges[k] = &bounds.point[static_cast<std::size_t>(k)];
  for (int k = 0; k < 4; ++k) {
    const std::string name = names[k];
    const auto* v = vr.get(name);
    if (!v) throw InputError("/variables/" + name, "missing", "a range {\"lower\": ..., \"upper\": ...} is required");
    ObjectReader rr(*v, "/variables/" + name);
    const bool can_be_zero = name == "c2_N_m_s_per_rad" || name == "damping_ratio" || name == "c_N_s_per_m";
    auto ok = [&](double x) { return can_be_zero ? x >= 0.0 : x > 0.0; };
    const std::string rule = can_be_zero ? "must be >= 0" : "must be > 0";
    if (!rr.has("lower")) throw InputError("/variables/" + name + "/lower", "missing", "a value is required");
    if (!rr.has("upper")) throw InputError("/variables/" + name + "/upper", "missing", "a value is required");
    rr.number("lower", ranges[k]->lower, ok, rule);
    rr.number("upper", ranges[k]->upper, ok, rule);
    rr.finish();
    if (!(ranges[k]->lower < ranges[k]->upper))
      throw InputError("/variables/" + name, v->dump(), "lower must be < upper");
  }
  vr.finish();
  if (family == AbsorberFamily::Rod2to1 && !(bounds.r_m.upper < p.scenario.arm.l2_m))
    throw InputError("/variables/r_m/upper", detail::show(bounds.r_m.upper),
                     "must be < l2_m = " + detail::show(p.scenario.arm.l2_m) + " (the joint must be on link 2)");
  if (family != AbsorberFamily::Rod2to1 && !(bounds.point[1].upper <= p.scenario.arm.l2_m))
    throw InputError("/variables/r_m/upper", detail::show(bounds.point[1].upper),
                     "must be <= l2_m = " + detail::show(p.scenario.arm.l2_m) + " (the mass must be on link 2)");
  if (const auto* pso = r.get("pso")) {
    ObjectReader pr(*pso, "/pso");
    PsoOptions& o = p.options.pso;
    pr.integer("swarm_size", o.swarm_size, 2, 100000);
    pr.integer("iterations", o.iterations, 1, 1000000);
    auto nonneg = [](double x) { return x >= 0.0; };
    pr.number("cognitive", o.cognitive, nonneg, "must be >= 0");
    pr.number("social", o.social, nonneg, "must be >= 0");
    auto unit = [](double x) { return x >= 0.0 && x <= 1.0; };
    pr.number("inertia_start", o.inertia_start, unit, "must be in [0, 1]");
    pr.number("inertia_end", o.inertia_end, unit, "must be in [0, 1]");
    pr.number("velocity_clamp_fraction", o.velocity_clamp_fraction, [](double x) { return x > 0.0 && x <= 1.0; },
              "must be in (0, 1]");
    pr.integer("stall_iterations", o.stall_iterations, 0, 1000000);
    int seed = static_cast<int>(o.seed);
    pr.integer("seed", seed, 0, 2147483647);
    o.seed = static_cast<std::uint64_t>(seed);
    pr.finish();
  }
  if (const auto* pol = r.get("polish")) {
    ObjectReader pr(*pol, "/polish");
    const int a = pr.choice("algorithm", {"none", "LN_SBPLX", "LN_BOBYQA", "LN_NELDERMEAD"});
    if (a >= 0) p.options.polish.algorithm = static_cast<PolishAlgorithm>(a);
    pr.integer("max_evaluations", p.options.polish.max_evaluations, 0, 100000);
    pr.number("initial_step_fraction", p.options.polish.initial_step_fraction, [](double x) { return x > 0.0 && x <= 0.5; },
              "must be in (0, 0.5]");
    pr.number("xtol_rel", p.options.polish.xtol_rel, [](double x) { return x > 0.0; }, "must be > 0");
    pr.finish();
  }
  r.boolean("early_stopping", p.options.early_stopping);
  if (const int k = r.choice("objective", objective_kind_names()); k >= 0) p.options.objective = static_cast<ObjectiveKind>(k);
  if (const auto* c = r.get("constraints")) {
    ObjectReader cr(*c, "/constraints");
    DesignConstraints& dc = p.options.constraints;
    auto limit = [&](const char* key, std::optional<double>& out) {
      if (!cr.has(key)) return;
      double v = 0.0;
      cr.number(key, v, [](double x) { return x > 0.0 && std::isfinite(x); }, "must be > 0");
      out = v;
    };
    limit("max_abs_beta_rad", dc.max_abs_beta_rad);
    limit("max_spring_torque_N_m", dc.max_spring_torque_N_m);
    limit("max_added_mass_kg", dc.max_added_mass_kg);
    cr.boolean("rod_fits_on_link", dc.rod_fits_on_link);
    if (cr.has("min_activation_margin"))
      throw InputError("/constraints/min_activation_margin", cr.get("min_activation_margin")->dump(),
                       "not built yet: the activation estimate is computed after the search, not for each candidate");
    cr.finish();
  }
  if (const auto* c = r.get("checks")) {
    // The hardware checks of the optimum (hardware_checks.hpp): more modes, link damping.
    ObjectReader cr(*c, "/checks");
    cr.integer("modal_extra_modes", p.options.modal_check_extra_modes, 0, kMaxModesAccepted - 1);
    cr.boolean("damping_table", p.options.damping_table);
    cr.finish();
  }
  parse_objectives(r, p.options);
  parse_uncertainty(r, p.scenario, p.options);
  r.finish();
  return p;
}

Scenario bounds_scenario(const nlohmann::json& b) {
  nlohmann::json sc = b.contains("scenario") ? b.at("scenario") : nlohmann::json::object();
  // The top-level "family" names the absorber family of the search (as "/scenario/absorber/family" would).
  if (b.is_object() && b.contains("family") && sc.is_object()) {
    const nlohmann::json& f = b.at("family");
    if (sc.contains("absorber") && sc.at("absorber").is_object() && sc.at("absorber").contains("family") &&
        sc.at("absorber").at("family") != f)
      throw InputError("/family", f.dump(), "differs from /scenario/absorber/family = " + sc.at("absorber").at("family").dump());
    if (!sc.contains("absorber")) sc["absorber"] = nlohmann::json::object();
    if (sc.at("absorber").is_object()) sc["absorber"]["family"] = f;
  }
  // Every family's default model is the exact one (the main job's).
  if (sc.is_object() && !sc.contains("model")) sc["model"] = "exact";
  try {
    return parse_scenario(sc, "/scenario");
  } catch (const InputError& e) {
    // A bad top-level family is reported at its own pointer.
    if (b.is_object() && b.contains("family") && e.where() == "/scenario/absorber/family")
      throw InputError("/family", b.at("family").dump(), e.rule());
    throw;
  }
}

OptimizeProblem read_bounds_file(const std::string& path) { return parse_bounds(read_json_file(path)); }

}  // namespace absorber
