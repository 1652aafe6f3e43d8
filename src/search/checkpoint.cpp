// Checkpoint and resume: the search's whole state as JSON (PSO or MOPSO), and back.
#include "optimization.hpp"

#include <string>
#include <type_traits>

#include "absorber/core/error.hpp"

namespace absorber::detail {

// What a checkpoint must match to be resumed: the problem and the search's settings.
nlohmann::json Optimization::fingerprint() const {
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

// The algorithm's state under its name ("pso"), beside the run's evaluations and counters.
nlohmann::json Optimization::checkpoint_json(const SearchAlgorithm& a) const {
  nlohmann::json j = common_checkpoint_json();
  j[a.name()] = a.state();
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
void Optimization::restore_common(const nlohmann::json& j, const char* search) {
  if (j.value("format", "") != "absorber-opt checkpoint 1") throw InputError("--resume", j.value("format", "?"), "not an absorber-opt checkpoint");
  if (!j.contains(search)) throw InputError("--resume", "the checkpoint", std::string("holds no ") + search + " state (another kind of search)");
  const nlohmann::json mine = fingerprint(), theirs = j.at("fingerprint");
  for (auto it = mine.begin(); it != mine.end(); ++it)
    if (!theirs.contains(it.key()) || theirs.at(it.key()) != it.value())
      throw InputError("--resume", it.key() + " = " + (theirs.contains(it.key()) ? theirs.at(it.key()).dump() : "missing"),
                       "differs from this run's " + it.value().dump() + ": the checkpoint is of another problem, flags or build");
  const auto& c = j.at("counters");
  eval_->counts = {c[0].get<long>(), c[1].get<long>(), c[2].get<long>(), c[3].get<long>()};
  s_.evaluations.clear();
  for (const auto& ej : j.at("evaluations")) s_.evaluations.push_back(restored_evaluation(ej));
}

nlohmann::json Optimization::common_checkpoint_json() const {
  nlohmann::json j;
  j["format"] = "absorber-opt checkpoint 1";
  j["fingerprint"] = fingerprint();
  const RunCounts& n = eval_->counts;
  j["counters"] = {n.simulations, n.failed, n.rejected, n.stopped_early};
  j["evaluations"] = nlohmann::json::array();
  for (const DesignEvaluation& e : s_.evaluations) j["evaluations"].push_back(checkpoint_evaluation(e));
  return j;
}

static nlohmann::json objective_vector_json(const ObjectiveVector& v) { return {{"f", v.f}, {"violation", v.violation}}; }

static ObjectiveVector objective_vector(const nlohmann::json& j) { return {j.at("f").get<std::vector<double>>(), j.at("violation").get<double>()}; }

nlohmann::json Optimization::mopso_checkpoint_json(const MopsoState& st) const {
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

MopsoState Optimization::restore_mopso_checkpoint(const nlohmann::json& j) {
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

void Optimization::restore_checkpoint(const nlohmann::json& j, SearchAlgorithm& a) {
  try {
    restore_common(j, a.name());
    a.restore(j.at(a.name()));
  } catch (const nlohmann::json::exception& e) {
    throw InputError("--resume", "the checkpoint", std::string("is not a complete checkpoint: ") + e.what());
  }
}

DesignEvaluation Optimization::restored_evaluation(const nlohmann::json& ej) const {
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

}  // namespace absorber::detail
