// The PSO's iteration (pagmo's pso_gen order: every random number drawn while moving, then the
// whole batch evaluated) and its state as JSON.
#include "search/algorithms/pso_algorithm.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace absorber::detail {

namespace {
const PsoOptions& pso_validated(const PsoOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  return o;
}
}  // namespace

PsoAlgorithm::PsoAlgorithm(const PsoOptions& options, const Box& box)
    : o_(pso_validated(options)), box_(box), n_(static_cast<std::size_t>(options.swarm_size)), rnd_(options.seed),
      sw_((check_box(box, "pso_minimize"), initial_swarm(o_, box_, rnd_))), f_(n_), cutoff_(n_, HUGE_VAL) {}

double PsoAlgorithm::mean_of() const {
  double s = 0;
  for (double fi : f_) s += fi;
  return s / static_cast<double>(n_);
}

void PsoAlgorithm::initialize(const ObjectiveBatchEvaluator& evaluate) {
  evaluate_first(evaluate, sw_.x, cutoff_, f_);
  evaluations_ += static_cast<long>(n_);
  pbest_ = sw_.x;
  pbest_f_ = f_;
  std::size_t g = 0;
  for (std::size_t i = 1; i < n_; ++i)
    if (f_[i] < f_[g]) g = i;
  gbest_ = sw_.x[g];
  gbest_f_ = f_[g];
  history_.push_back({0, gbest_f_, mean_of(), 0.0});
}

void PsoAlgorithm::evolve(const ObjectiveBatchEvaluator& evaluate) {
  const int k = iteration_ + 1;
  const double w = inertia_weight(o_, k, o_.iterations);
  for (std::size_t i = 0; i < n_; ++i) {
    move_particle(o_, box_, w, pbest_[i], gbest_, sw_.vmax, sw_.x[i], sw_.v[i], rnd_);
    cutoff_[i] = pbest_f_[i];  // above its own best, a particle's value changes nothing
  }
  evaluate_first(evaluate, sw_.x, cutoff_, f_);
  evaluations_ += static_cast<long>(n_);
  const double before = gbest_f_;
  for (std::size_t i = 0; i < n_; ++i) {
    if (f_[i] < pbest_f_[i]) {
      pbest_f_[i] = f_[i];
      pbest_[i] = sw_.x[i];
    }
    if (f_[i] < gbest_f_) {
      gbest_f_ = f_[i];
      gbest_ = sw_.x[i];
    }
  }
  iteration_ = k;
  history_.push_back({k, gbest_f_, mean_of(), w});
  stalled_ = gbest_f_ < before ? 0 : stalled_ + 1;
}

std::optional<StopReason> PsoAlgorithm::own_stop() const {
  if (o_.stall_iterations > 0 && stalled_ >= o_.stall_iterations && iteration_ > 0) return StopReason::Stall;
  return std::nullopt;
}

PsoState PsoAlgorithm::swarm_state() const {
  return PsoState{iteration_, sw_.x, sw_.v, pbest_, pbest_f_, gbest_, gbest_f_, stalled_, rnd_.state(), history_, evaluations_};
}

void PsoAlgorithm::restore(const PsoState& r) {
  const std::size_t d = box_.dim();
  auto fits = [&](const std::vector<std::vector<double>>& m) {
    return m.size() == n_ && std::all_of(m.begin(), m.end(), [&](const auto& row) { return row.size() == d; });
  };
  if (!fits(r.x) || !fits(r.v) || !fits(r.pbest) || r.pbest_f.size() != n_ || r.gbest.size() != d || r.iteration < 0 ||
      r.iteration > o_.iterations || r.history.size() != static_cast<std::size_t>(r.iteration) + 1 || r.stalled < 0)
    throw std::invalid_argument("pso_minimize: the state to resume does not match the swarm and box");
  sw_.x = r.x;
  sw_.v = r.v;
  pbest_ = r.pbest;
  pbest_f_ = r.pbest_f;
  gbest_ = r.gbest;
  gbest_f_ = r.gbest_f;
  stalled_ = r.stalled;
  rnd_.set_state(r.rng);
  history_ = r.history;
  evaluations_ = r.evaluations;
  iteration_ = r.iteration;
}

nlohmann::json PsoAlgorithm::state() const {
  nlohmann::json j = {{"iteration", iteration_}, {"x", sw_.x}, {"v", sw_.v}, {"pbest", pbest_}, {"pbest_f", pbest_f_},
                      {"gbest", gbest_}, {"gbest_f", gbest_f_}, {"stalled", stalled_}, {"rng", rnd_.state()},
                      {"evaluations", evaluations_}};
  j["history"] = history_json(history_);
  return j;
}

void PsoAlgorithm::restore(const nlohmann::json& p) {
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
  st.history = history_from_json(p.at("history"));
  restore(st);
}

}  // namespace absorber::detail
