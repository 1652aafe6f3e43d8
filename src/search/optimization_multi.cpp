// The multi-objective search of optimize() and the polish of its front's ends.
#include "optimization.hpp"

#include <algorithm>
#include <cmath>

#include "absorber/core/error.hpp"
#include "search/algorithms/mopso_algorithm.hpp"

namespace absorber::detail {

MopsoOptions Optimization::mopso_options() const {
  MopsoOptions o;
  o.pso = options_.pso;
  o.archive_size = options_.multi.archive_size;
  o.mutation_fraction = options_.multi.mutation_fraction;
  return o;
}

// The multi-objective PSO over the box: exact values (no cutoff; the settled stop
// only where it leaves every objective exact), the archive's knee re-run in full as the optimum.
void Optimization::search_multi() {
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
  const std::size_t first = s_.evaluations.size();
  // The run's evaluator, as every phase (under mpirun: every rank); RunMode::MultiObjective runs
  // with m.early_stopping and no cutoff.
  // Over the free variables (a fixed one is held at its value by expand_all).
  const MultiBatchEvaluator batch = [&](const std::vector<std::vector<double>>& ys, std::vector<ObjectiveVector>& out) {
    const auto results = eval_->search->evaluate(expand_all(ys), RunMode::MultiObjective);
    for (std::size_t i = 0; i < results.size(); ++i) {
      const DesignEvaluation& e = results[i];
      out[i].f.clear();
      for (const std::string& name : mo.objectives) out[i].f.push_back(design_objective_value(model_, e, name));
      out[i].violation = usable(e) ? e.violations.total() : kFailedViolation;
      s_.evaluations.push_back(e);
    }
  };
  // The MOPSO in the one search loop (algorithm.hpp), as the single-objective search runs.
  MopsoAlgorithm mopso(mopso_options(), free_box(), mo.objectives.size(), m.reference);
  const bool resumed = !options_.resume.is_null();
  if (resumed) {
    restore_multi_checkpoint(options_.resume, mopso);
    last_search_state_ = options_.resume;
    last_search_state_.erase("companion");
  }
  const std::function<bool(const SearchAlgorithm&)> observer = [&](const SearchAlgorithm&) {
    const MopsoIteration& it = mopso.history().back();
    if (progress_) progress_({"mopso", it.iteration, options_.pso.iterations, it.hypervolume, mopso.evaluations()});
    return !(stop_ && stop_->load());
  };
  std::function<void(const SearchAlgorithm&)> checkpoint;
  if (options_.checkpoint)
    checkpoint = [&](const SearchAlgorithm& searched) {
      last_search_state_ = multi_checkpoint_json(searched);
      options_.checkpoint(last_search_state_);
    };
  // The evaluator needs no cutoff: the MOPSO hands +inf.
  const ObjectiveBatchEvaluator searched_batch = [&](const std::vector<std::vector<double>>& ys, const std::vector<double>&,
                                                     std::vector<ObjectiveVector>& out) { batch(ys, out); };
  const std::string stop_reason = to_string(run_iterations(mopso, searched_batch, observer, stop_, checkpoint, resumed));
  s_.pso.evaluations = mopso.evaluations();
  s_.pso.iterations_done = mopso.iterations_done();
  s_.pso.stop_reason = stop_reason;
  s_.interrupted = stop_reason == "interrupted";
  s_.stop_reason = stop_reason;
  std::vector<ArchiveMember> front = mopso.archive_by_first_objective();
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
  m.history = mopso.history();
  m.hypervolume = hypervolume(feasible, m.reference);
  // The optimum the other reports describe: the knee (or, with nothing feasible, the archive's
  // least violating member), re-run in full.
  const std::size_t pick = m.archive[m.knee.value_or(0)];
  const auto full = rerun(*eval_->search, {s_.evaluations[pick].design});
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
void Optimization::polish_front_ends(MultiObjectiveSummary& m, std::vector<ArchiveMember>& front, const MultiBatchEvaluator& batch,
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
      if (progress_) progress_({"polish", ++done, options_.polish.max_evaluations, best, eval_->counts.simulations});
      return value;
    };
    const PolishResult p = polish_minimize(options_.polish, free_box(), scalar, x0, s0.f[k], stop_);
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

}  // namespace absorber::detail
