// The MOPSO's iteration (every random number drawn while moving and mutating, then the whole
// batch evaluated: the archive is the same on any number of threads) and its state as JSON.
#include "search/algorithms/mopso_algorithm.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace absorber::detail {

namespace {

const MopsoOptions& mopso_validated(const MopsoOptions& o, const Box& box, std::size_t objectives, const std::vector<double>& reference) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  check_box(box, "mopso_minimize");
  if (objectives != 2 && objectives != 3) throw std::invalid_argument("mopso_minimize: 2 or 3 objectives");
  if (reference.size() != objectives) throw std::invalid_argument("mopso_minimize: one reference value per objective");
  return o;
}

std::vector<std::size_t> archive_leader_pool(const std::vector<ArchiveMember>& archive, const std::vector<double>& reference) {
  std::vector<ObjectiveVector> v;
  for (const auto& a : archive) v.push_back(a.value);
  return leader_pool(v, reference);
}

nlohmann::json objective_vector_json(const ObjectiveVector& v) { return {{"f", v.f}, {"violation", v.violation}}; }

ObjectiveVector objective_vector(const nlohmann::json& j) { return {j.at("f").get<std::vector<double>>(), j.at("violation").get<double>()}; }

}  // namespace

MopsoAlgorithm::MopsoAlgorithm(const MopsoOptions& options, const Box& box, std::size_t objectives, std::vector<double> reference)
    : o_(mopso_validated(options, box, objectives, reference)), box_(box), objectives_(objectives), reference_(std::move(reference)),
      n_(static_cast<std::size_t>(options.pso.swarm_size)), rnd_(options.pso.seed), sw_(initial_swarm(o_.pso, box_, rnd_)), f_(n_) {}

void MopsoAlgorithm::run_batch(const ObjectiveBatchEvaluator& evaluate) {
  evaluate(sw_.x, std::vector<double>(n_, HUGE_VAL), f_);  // no cutoff: every objective exact
  for (std::size_t i = 0; i < n_; ++i) {
    if (f_[i].f.size() != objectives_) throw std::invalid_argument("mopso_minimize: the evaluator returned a wrong-sized vector");
    offer_to_archive(archive_, {sw_.x[i], f_[i], evaluations_ + static_cast<long>(i)}, static_cast<std::size_t>(o_.archive_size));
  }
  evaluations_ += static_cast<long>(n_);
}

void MopsoAlgorithm::record(int k, double w) {
  std::vector<std::vector<double>> feasible;
  for (const auto& a : archive_)
    if (a.value.feasible()) feasible.push_back(a.value.f);
  history_.push_back({k, archive_.size(), feasible.size(), hypervolume(feasible, reference_), w});
}

void MopsoAlgorithm::initialize(const ObjectiveBatchEvaluator& evaluate) {
  run_batch(evaluate);
  pbest_ = sw_.x;
  pbest_f_ = f_;
  record(0, 0.0);
}

void MopsoAlgorithm::evolve(const ObjectiveBatchEvaluator& evaluate) {
  const int k = iteration_ + 1;
  const std::size_t d = box_.dim();
  const double w = inertia_weight(o_.pso, k, o_.pso.iterations);
  const std::vector<std::size_t> pool = archive_leader_pool(archive_, reference_);
  // Coello's mutation: probability and range (1 - progress)^1.5, to zero at mutation_iterations.
  const double mutation_iterations = o_.mutation_fraction * o_.pso.iterations;
  const double progress = mutation_iterations > 0.0 ? (k - 1) / mutation_iterations : 1.0;
  const double strength = progress < 1.0 ? std::pow(1.0 - progress, 1.5) : 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const std::vector<double> leader = archive_[pool[rnd_.index(pool.size())]].x;
    move_particle(o_.pso, box_, w, pbest_[i], leader, sw_.vmax, sw_.x[i], sw_.v[i], rnd_);
    if (strength > 0.0 && rnd_() < strength) {
      const std::size_t j = rnd_.index(d);
      const double range = strength * (box_.upper[j] - box_.lower[j]);
      const double lo = std::max(box_.lower[j], sw_.x[i][j] - range), hi = std::min(box_.upper[j], sw_.x[i][j] + range);
      sw_.x[i][j] = lo + rnd_() * (hi - lo);
    }
  }
  run_batch(evaluate);
  // The own best moves to the new position unless it dominates it (MOPSO-CD's rule; Coello's
  // coin between two non-dominated ones converged more slowly on ZDT1/2: 0.96 of the true
  // hypervolume instead of 0.98 at the tests' budget).
  for (std::size_t i = 0; i < n_; ++i) {
    if (!constrained_dominates(pbest_f_[i], f_[i])) {
      pbest_[i] = sw_.x[i];
      pbest_f_[i] = f_[i];
    }
  }
  iteration_ = k;
  record(k, w);
}

std::vector<ArchiveMember> MopsoAlgorithm::archive_by_first_objective() const {
  std::vector<ArchiveMember> a = archive_;
  std::stable_sort(a.begin(), a.end(), [](const auto& p, const auto& q) { return p.value.f[0] < q.value.f[0]; });
  return a;
}

nlohmann::json MopsoAlgorithm::state() const {
  nlohmann::json m = {{"iteration", iteration_}, {"x", sw_.x}, {"v", sw_.v}, {"pbest", pbest_}, {"rng", rnd_.state()},
                      {"evaluations", evaluations_}};
  m["pbest_f"] = nlohmann::json::array();
  for (const auto& v : pbest_f_) m["pbest_f"].push_back(objective_vector_json(v));
  m["archive"] = nlohmann::json::array();
  for (const auto& a : archive_) m["archive"].push_back({{"x", a.x}, {"value", objective_vector_json(a.value)}, {"evaluation", a.evaluation}});
  m["history"] = nlohmann::json::array();
  for (const auto& h : history_) m["history"].push_back({h.iteration, h.archive_size, h.feasible, h.hypervolume, h.inertia});
  return m;
}

void MopsoAlgorithm::restore(const nlohmann::json& m) {
  const int it = m.at("iteration").get<int>();
  auto x = m.at("x").get<std::vector<std::vector<double>>>();
  auto v = m.at("v").get<std::vector<std::vector<double>>>();
  auto pbest = m.at("pbest").get<std::vector<std::vector<double>>>();
  const auto rng = m.at("rng").get<std::string>();
  const long evaluations = m.at("evaluations").get<long>();
  std::vector<ObjectiveVector> pbest_f;
  for (const auto& o : m.at("pbest_f")) pbest_f.push_back(objective_vector(o));
  std::vector<ArchiveMember> archive;
  for (const auto& a : m.at("archive"))
    archive.push_back({a.at("x").get<std::vector<double>>(), objective_vector(a.at("value")), a.at("evaluation").get<long>()});
  std::vector<MopsoIteration> history;
  for (const auto& h : m.at("history"))
    history.push_back({h.at(0).get<int>(), h.at(1).get<std::size_t>(), h.at(2).get<std::size_t>(), h.at(3).get<double>(), h.at(4).get<double>()});
  // What the iterations index: the swarm's sizes, each vector's objectives, one record per iteration.
  const std::size_t d = box_.dim();
  auto fits = [&](const std::vector<std::vector<double>>& rows) {
    return rows.size() == n_ && std::all_of(rows.begin(), rows.end(), [&](const auto& row) { return row.size() == d; });
  };
  if (!fits(x) || !fits(v) || !fits(pbest) || pbest_f.size() != n_ || it < 0 || it > o_.pso.iterations ||
      history.size() != static_cast<std::size_t>(it) + 1 || evaluations < 0)
    throw std::invalid_argument("mopso_minimize: the state to resume does not match the swarm and box");
  for (const auto& o : pbest_f)
    if (o.f.size() != objectives_)
      throw std::invalid_argument("mopso_minimize: an own best of " + std::to_string(o.f.size()) + " objectives, not this run's " +
                                  std::to_string(objectives_));
  for (const auto& a : archive)
    if (a.x.size() != d || a.value.f.size() != objectives_ || a.evaluation < 0 || a.evaluation >= evaluations)
      throw std::invalid_argument("mopso_minimize: an archive member does not fit the design space, objectives or evaluations");
  rnd_.set_state(rng);
  sw_.x = std::move(x);
  sw_.v = std::move(v);
  pbest_ = std::move(pbest);
  pbest_f_ = std::move(pbest_f);
  archive_ = std::move(archive);
  history_ = std::move(history);
  evaluations_ = evaluations;
  iteration_ = it;
}

}  // namespace absorber::detail
