// Checkpoint and resume: the whole run's state as JSON (the restarts done, the PSO or MOPSO
// under way, a robust run's nominal companion search), and back. Its files: checkpoint_file.cpp.
#include "optimization.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "absorber/core/error.hpp"
#include "absorber/search/checkpoint.hpp"
#include "search/algorithms/mopso_algorithm.hpp"

namespace absorber::detail {

constexpr const char* kFormat = "absorber-opt checkpoint 3";

// What a checkpoint must match to be resumed: the problem and the search's settings.
nlohmann::json Optimization::fingerprint() const {
  const Scenario& sc = model_.scenario();
  const Box b = options_.bounds.box();
  const PsoOptions& p = options_.pso;
  const DesignConstraints& c = options_.constraints;
  const UncertaintyOptions& u = options_.uncertainty;
  const PolishOptions& pol = options_.polish;
  nlohmann::json ranges = nlohmann::json::array();
  // The mode count's range only when given: a checkpoint written before it was uncertain still matches.
  for (std::size_t k = 0; k < u.ranges.size(); ++k)
    if (u.ranges[k] || k != kUncertainModes) ranges.push_back(u.ranges[k] ? nlohmann::json{u.ranges[k]->lower, u.ranges[k]->upper} : nlohmann::json(nullptr));
  if (u.exclude_absorber_footprint) ranges.push_back("exclude_absorber_footprint");  // only when on: older fingerprints stand
  return {{"model", sc.model}, {"modes", sc.modes}, {"impact_speed_m_s", model_.impact_speed_m_s()},
          {"threshold_m", model_.threshold_m()}, {"t_end_s", sc.simulation.t_end_s},
          {"integrator", to_string(sc.simulation.integrator)}, {"rtol", sc.simulation.rtol}, {"family", to_string(options_.bounds.family)},
          {"lower", b.lower}, {"upper", b.upper}, {"swarm_size", p.swarm_size}, {"iterations", p.iterations},
          {"weights", {p.cognitive, p.social, p.inertia_start, p.inertia_end, p.velocity_clamp_fraction}},
          {"stall_iterations", p.stall_iterations}, {"seed", p.seed}, {"objective", to_string(options_.objective)},
          {"early_stopping", options_.early_stopping}, {"restarts", options_.restarts}, {"algorithm", options_.algorithm},
          {"polish", {static_cast<int>(pol.algorithm), pol.max_evaluations, pol.initial_step_fraction, pol.xtol_rel}},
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

static nlohmann::json pso_result_json(const PsoResult& r) {
  return {{"best_x", r.best_x}, {"best_f", r.best_f}, {"history", history_json(r.history)}, {"final_positions", r.final_positions},
          {"evaluations", r.evaluations}, {"iterations_done", r.iterations_done}, {"stop_reason", r.stop_reason}};
}

static PsoResult pso_result(const nlohmann::json& j) {
  PsoResult r;
  r.best_x = j.at("best_x").get<std::vector<double>>();
  r.best_f = j.at("best_f").get<double>();
  r.history = history_from_json(j.at("history"));
  r.final_positions = j.at("final_positions").get<std::vector<std::vector<double>>>();
  r.evaluations = j.at("evaluations").get<long>();
  r.iterations_done = j.at("iterations_done").get<int>();
  r.stop_reason = j.at("stop_reason").get<std::string>();
  return r;
}

static nlohmann::json outcome_json(const RestartOutcome& o) {
  return {{"seed", o.seed}, {"objective", o.objective}, {"x", o.x}, {"evaluations", o.evaluations},
          {"first_evaluation", o.first_evaluation}, {"search_evaluations", o.search_evaluations}, {"interrupted", o.interrupted},
          {"last_improvement_fraction", o.last_improvement_fraction}};
}

static RestartOutcome outcome(const nlohmann::json& j) {
  RestartOutcome o;
  o.seed = j.at("seed").get<std::uint64_t>();
  o.objective = j.at("objective").get<double>();
  o.x = j.at("x").get<std::vector<double>>();
  o.evaluations = j.at("evaluations").get<long>();
  o.first_evaluation = j.at("first_evaluation").get<long>();
  o.search_evaluations = j.at("search_evaluations").get<long>();
  o.interrupted = j.at("interrupted").get<bool>();
  o.last_improvement_fraction = j.at("last_improvement_fraction").get<double>();
  return o;
}

// The algorithm's state under its name ("pso"), beside the run's evaluations and counters and
// the restarts done so far (their outcomes and the best one's result).
nlohmann::json Optimization::checkpoint_json(const SearchAlgorithm& a) const {
  nlohmann::json j = common_checkpoint_json();
  j["restart"] = restart_;
  j["restart_first"] = restart_first_;
  j["restarts_done"] = nlohmann::json::array();
  for (const RestartOutcome& o : s_.restarts) j["restarts_done"].push_back(outcome_json(o));
  j["best_restart"] = best_restart_ ? nlohmann::json{{"pso", pso_result_json(best_restart_->pso)},
                                                     {"x", best_restart_->x},
                                                     {"f", best_restart_->f},
                                                     {"polish_result", best_restart_->polish_result},
                                                     {"polish_evaluations", best_restart_->polish_evaluations}}
                                    : nlohmann::json(nullptr);
  j[a.name()] = a.state();
  return j;
}

// The restarts done before the checkpoint's, and where the one under way started.
void Optimization::restore_restarts(const nlohmann::json& j) {
  const int k = j.at("restart").get<int>();
  const auto first = j.at("restart_first").get<std::size_t>();
  const nlohmann::json& done = j.at("restarts_done");
  if (k < 0 || k >= options_.restarts || done.size() != static_cast<std::size_t>(k) || first > s_.evaluations.size() ||
      j.at("best_restart").is_null() != (k == 0))
    throw InputError("--resume", "restart " + std::to_string(k) + " of " + std::to_string(done.size()) + " done",
                     "does not fit this run's " + std::to_string(options_.restarts) + " restarts and its evaluations");
  s_.restarts.clear();
  for (const auto& o : done) s_.restarts.push_back(outcome(o));
  best_restart_.reset();
  if (k > 0) {
    const nlohmann::json& b = j.at("best_restart");
    best_restart_ = KeptRestart{pso_result(b.at("pso")), b.at("x").get<std::vector<double>>(), b.at("f").get<double>(),
                                b.at("polish_result").get<std::string>(), b.at("polish_evaluations").get<int>()};
  }
  resume_restart_ = k;
  restart_first_ = first;
}

// The checkpoint's planned iterations below this run's: it is extended (one search only: with
// restarts each would run another inertia schedule than the others).
bool Optimization::extends(const nlohmann::json& j) const {
  const nlohmann::json& f = j.at("fingerprint");
  return f.contains("iterations") && f.at("iterations").is_number_integer() && f.at("iterations").get<long>() < options_.pso.iterations;
}

// Metrics field by field, in declaration order (a hex dump of the struct would carry its padding
// bytes after each bool, uninitialised: two runs of one problem would write different files). A
// double travels as its 64-bit pattern in 16 hex digits (exact, NaN and infinities included), a
// bool as one digit 0 or 1.
template <class M, class OnDouble, class OnBool>
static void visit_metrics(M& m, OnDouble&& on_double, OnBool&& on_bool) {
  static_assert(sizeof(LevelCrossing) == 4 * sizeof(double) && sizeof(Metrics) == 5 * sizeof(double) + 5 * sizeof(LevelCrossing),
                "a field added to Metrics or LevelCrossing: add it here too (the checkpoint would lose it)");
  const auto crossing = [&](auto& c) {
    on_double(c.level_m);
    on_bool(c.ever_reached);
    on_double(c.time_s);
    on_bool(c.censored);
  };
  on_double(m.peak_endpoint_deflection_m);
  on_double(m.peak_time_s);
  crossing(m.attenuation);
  on_double(m.residual_deflection_m);
  for (auto& r : m.reductions) crossing(r);
  on_double(m.max_abs_beta_rad);
  crossing(m.envelope_attenuation);
  on_double(m.decay_integral_m2_s);
}

static std::string metrics_text(const Metrics& m) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  visit_metrics(
      m,
      [&](double v) {
        const auto bits = std::bit_cast<std::uint64_t>(v);
        for (int shift = 60; shift >= 0; shift -= 4) out += digits[(bits >> shift) & 15];
      },
      [&](bool b) { out += b ? '1' : '0'; });
  return out;
}

static Metrics metrics_of(const std::string& h) {
  Metrics m;
  std::size_t at = 0;
  const auto digit = [&]() -> std::uint64_t {
    if (at >= h.size()) throw InputError("--resume", "a metrics record of " + std::to_string(h.size()) + " characters", "is short (not this build's fields)");
    const char c = h[at++];
    if (c >= '0' && c <= '9') return static_cast<std::uint64_t>(c - '0');
    if (c >= 'a' && c <= 'f') return static_cast<std::uint64_t>(c - 'a' + 10);
    throw InputError("--resume", "a metrics record", "is not hexadecimal");
  };
  visit_metrics(
      m,
      [&](double& v) {
        std::uint64_t bits = 0;
        for (int k = 0; k < 16; ++k) bits = bits << 4 | digit();
        v = std::bit_cast<double>(bits);
      },
      [&](bool& b) {
        const std::uint64_t d = digit();
        if (d > 1) throw InputError("--resume", "a metrics record's flag " + std::to_string(d), "is not 0 or 1");
        b = d == 1;
      });
  if (at != h.size()) throw InputError("--resume", "a metrics record of " + std::to_string(h.size()) + " characters", "is long (not this build's fields)");
  return m;
}

static nlohmann::json checkpoint_evaluation(const DesignEvaluation& e) {
  nlohmann::json j = {{"x", design_vector(e.design)}, {"status", static_cast<int>(e.status)}, {"reason", e.reason},
                      {"objective", e.objective}, {"metrics", metrics_text(e.metrics)},
                      {"residual_exact", e.residual_exact}, {"rhs", e.rhs_evaluations}, {"k22", e.k22_N_m_per_rad},
                      {"violations", {e.violations.beta, e.violations.torque, e.violations.mass, e.violations.fit}},
                      {"feasible", e.feasible}};
  if (e.robust) {
    const RobustStats& r = *e.robust;
    j["robust"] = {r.statistic, r.mean, r.median, r.worst, r.best, r.spread, r.censored, r.failed(), r.values, r.not_modelled};
  }
  return j;
}

// The checkpoint's fingerprint against this run's, then its evaluations and counters into the
// summary. A larger iteration count than the checkpoint's extends its search (extends()).
void Optimization::restore_common(const nlohmann::json& j, const char* search) {
  if (!j.is_object() || !j.contains("format") || !j.at("format").is_string() || j.at("format").get<std::string>() != kFormat)
    throw InputError("--resume", j.is_object() && j.contains("format") ? j.at("format").dump() : "no format",
                     std::string("not an absorber-opt checkpoint of this version (\"") + kFormat + "\")");
  if (j.contains("journal"))  // read_checkpoint_file() puts the journal's evaluations back and drops the key
    throw InputError("--resume", "the checkpoint", "is a snapshot without the evaluations of its journal");
  if (!j.contains(search)) throw InputError("--resume", "the checkpoint", std::string("holds no ") + search + " state (another kind of search)");
  const nlohmann::json mine = fingerprint(), &theirs = j.at("fingerprint");
  for (auto it = mine.begin(); it != mine.end(); ++it) {
    if (it.key() == "iterations" && extends(j)) {
      if (options_.restarts > 1)
        throw InputError("--iterations", it.value().dump(), "extends a checkpoint of " + theirs.at("iterations").dump() +
                                                                " iterations only with one restart (each restart would run another schedule)");
      continue;
    }
    if (!theirs.contains(it.key()) || theirs.at(it.key()) != it.value())
      throw InputError("--resume", it.key() + " = " + (theirs.contains(it.key()) ? theirs.at(it.key()).dump() : "missing"),
                       "differs from this run's " + it.value().dump() + ": the checkpoint is of another problem, flags or build" +
                           (it.key() == "iterations" ? " (a resume may add iterations, not remove them)" : ""));
  }
  const auto& c = j.at("counters");
  const auto count = [&](std::size_t i) {
    const long n = c.at(i).get<long>();
    if (n < 0) throw InputError("--resume", "counter " + std::to_string(n), "must be >= 0");
    return n;
  };
  eval_->counts = {count(0), count(1), count(2), count(3)};
  s_.evaluations.clear();
  for (const auto& ej : j.at("evaluations")) s_.evaluations.push_back(restored_evaluation(ej));
}

nlohmann::json Optimization::common_checkpoint_json() const {
  nlohmann::json j;
  j["format"] = kFormat;
  j["fingerprint"] = fingerprint();
  const RunCounts& n = eval_->counts;
  j["counters"] = {n.simulations, n.failed, n.rejected, n.stopped_early};
  j["evaluations"] = nlohmann::json::array();
  for (const DesignEvaluation& e : s_.evaluations) j["evaluations"].push_back(checkpoint_evaluation(e));
  return j;
}

nlohmann::json Optimization::multi_checkpoint_json(const SearchAlgorithm& a) const {
  nlohmann::json j = common_checkpoint_json();
  j[a.name()] = a.state();
  return j;
}

// The run's evaluations and counters, the MOPSO's state (which checks its own sizes); its archive
// members must be evaluations of this run.
void Optimization::restore_multi_checkpoint(const nlohmann::json& j, SearchAlgorithm& a) {
  try {
    restore_common(j, a.name());
    a.restore(j.at(a.name()));
    for (const auto& m : j.at(a.name()).at("archive"))
      if (m.at("evaluation").get<long>() >= static_cast<long>(s_.evaluations.size()))
        throw InputError("--resume", "an archive member", "does not fit this run's design space, objectives or evaluations");
  } catch (const nlohmann::json::exception& e) {
    throw InputError("--resume", "the checkpoint", std::string("is not a complete checkpoint: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError("--resume", "the multi-objective swarm", e.what());
  }
}

// The run's evaluations, counters and restarts; the restart under way's algorithm state.
void Optimization::restore_checkpoint(const nlohmann::json& j, SearchAlgorithm& a) {
  try {
    restore_common(j, a.name());
    restore_restarts(j);
    a.restore(j.at(a.name()));
  } catch (const nlohmann::json::exception& e) {
    throw InputError("--resume", "the checkpoint", std::string("is not a complete checkpoint: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError("--resume", "the search state", e.what());
  }
}

// As a resume: the state into this run, nothing searched. A robust run's nominal companion
// search's state (inside its own) is checked against that search's problem.
void Optimization::check_resume() {
  const nlohmann::json& j = options_.resume;
  if (options_.multi.active()) {
    // The reference point only scores the archive: any of the right size checks the state.
    const std::size_t k = options_.multi.objectives.size();
    MopsoAlgorithm mopso(mopso_options(), free_box(), k, std::vector<double>(k, 1.0));
    restore_multi_checkpoint(j, mopso);
    return;
  }
  const std::unique_ptr<SearchAlgorithm> algorithm = make_algorithm(options_.algorithm, options_.pso, free_box());
  restore_checkpoint(j, *algorithm);
  if (j.contains("companion") && robust_ && !extends(j)) {
    OptimizeOptions nominal = nominal_companion_options();
    nominal.resume = j.at("companion");
    check_checkpoint(model_, nominal);
  }
}

DesignEvaluation Optimization::restored_evaluation(const nlohmann::json& ej) const {
  DesignEvaluation e;
  const auto x = ej.at("x").get<std::vector<double>>();
  if (x.size() != options_.bounds.box().dim())
    throw InputError("--resume", "a design of " + std::to_string(x.size()) + " variables", "not this run's " + std::to_string(options_.bounds.box().dim()));
  e.design = design_at(x);
  const int status = ej.at("status").get<int>();
  if (status < 0 || status > static_cast<int>(EvaluationStatus::Failed))
    throw InputError("--resume", "an evaluation's status " + std::to_string(status), "is not one of 0-3");
  e.status = static_cast<EvaluationStatus>(status);
  e.reason = ej.at("reason").get<std::string>();
  e.objective = ej.at("objective").get<double>();
  e.metrics = metrics_of(ej.at("metrics").get<std::string>());
  e.residual_exact = ej.at("residual_exact").get<bool>();
  e.rhs_evaluations = ej.at("rhs").get<long>();
  e.k22_N_m_per_rad = ej.at("k22").get<double>();
  const auto& v = ej.at("violations");
  e.violations = {v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>(), v.at(3).get<double>()};
  e.feasible = ej.at("feasible").get<bool>();
  if (ej.contains("robust")) {
    const auto& r = ej.at("robust");
    // Entry 7, the failed count, is not_modelled's size (RobustStats::failed): written, not read back.
    e.robust = RobustStats{r.at(0).get<double>(), r.at(1).get<double>(), r.at(2).get<double>(),
                           r.at(3).get<double>(), r.at(4).get<double>(), r.at(5).get<double>(),
                           r.at(6).get<int>(),    r.at(8).get<std::vector<double>>(), r.at(9).get<std::vector<int>>()};
  }
  return e;
}

}  // namespace absorber::detail

namespace absorber {

void check_checkpoint(const Model& model, const OptimizeOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError(error);
  try {
    detail::Optimization(model, options, {}, nullptr).check_resume();
  } catch (const nlohmann::json::exception& e) {
    throw InputError("--resume", "the checkpoint", std::string("is not a complete checkpoint: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError("--resume", "the checkpoint", e.what());
  }
}

}  // namespace absorber
