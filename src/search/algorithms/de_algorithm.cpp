// DE/rand/1/bin: every random number of a generation is drawn before its batch is evaluated (as
// the PSO does), so the result does not depend on how the batch is evaluated.
#include "search/algorithms/de_algorithm.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace absorber::detail {

namespace {
const PsoOptions& de_validated(const PsoOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  // Three distinct members besides the target make a mutant.
  if (o.swarm_size < 4)
    throw std::invalid_argument("swarm_size = " + std::to_string(o.swarm_size) + ": differential evolution needs at least 4");
  return o;
}
}  // namespace

DeAlgorithm::DeAlgorithm(const PsoOptions& options, const Box& box, DeSettings settings)
    : o_(de_validated(options)), box_(box), de_(settings), n_(static_cast<std::size_t>(options.swarm_size)), rnd_(options.seed) {
  check_box(box_, "de");
  if (!(de_.weight > 0.0 && de_.weight <= 2.0)) throw std::invalid_argument("de weight F must be in (0, 2]");
  if (!(de_.crossover >= 0.0 && de_.crossover <= 1.0)) throw std::invalid_argument("de crossover CR must be in [0, 1]");
  const std::size_t d = box_.dim();
  x_.assign(n_, std::vector<double>(d));
  for (auto& p : x_)
    for (std::size_t j = 0; j < d; ++j) p[j] = box_.lower[j] + rnd_() * (box_.upper[j] - box_.lower[j]);
  f_.assign(n_, HUGE_VAL);
}

void DeAlgorithm::record(int iteration, const std::vector<double>& batch_f) {
  double s = 0.0;
  for (double v : batch_f) s += v;
  history_.push_back({iteration, best_f_, s / static_cast<double>(batch_f.size()), 0.0});  // no inertia in DE
}

void DeAlgorithm::initialize(const ObjectiveBatchEvaluator& evaluate) {
  evaluate_first(evaluate, x_, std::vector<double>(n_, HUGE_VAL), f_);
  evaluations_ += static_cast<long>(n_);
  std::size_t g = 0;
  for (std::size_t i = 1; i < n_; ++i)
    if (f_[i] < f_[g]) g = i;
  best_x_ = x_[g];
  best_f_ = f_[g];
  record(0, f_);
}

void DeAlgorithm::evolve(const ObjectiveBatchEvaluator& evaluate) {
  const std::size_t d = box_.dim();
  std::vector<std::vector<double>> trial(n_, std::vector<double>(d));
  for (std::size_t i = 0; i < n_; ++i) {
    // Three distinct members, none the target.
    std::size_t a, b, c;
    do a = rnd_.index(n_); while (a == i);
    do b = rnd_.index(n_); while (b == i || b == a);
    do c = rnd_.index(n_); while (c == i || c == a || c == b);
    const std::size_t forced = rnd_.index(d);  // one variable always from the mutant
    for (std::size_t j = 0; j < d; ++j) {
      const double u = rnd_();
      double y = (u < de_.crossover || j == forced) ? x_[a][j] + de_.weight * (x_[b][j] - x_[c][j]) : x_[i][j];
      // Out of the box: a fresh uniform value in the variable's range (pagmo's rule); drawn
      // every time so that the sequence of draws does not depend on the values.
      const double fresh = box_.lower[j] + rnd_() * (box_.upper[j] - box_.lower[j]);
      if (y < box_.lower[j] || y > box_.upper[j]) y = fresh;
      trial[i][j] = y;
    }
  }
  std::vector<double> ft(n_);
  evaluate_first(evaluate, trial, f_, ft);  // a trial only has to beat its target
  evaluations_ += static_cast<long>(n_);
  const double before = best_f_;
  for (std::size_t i = 0; i < n_; ++i) {
    if (!(ft[i] <= f_[i])) continue;
    x_[i] = trial[i];
    f_[i] = ft[i];
    if (ft[i] < best_f_) {
      best_f_ = ft[i];
      best_x_ = trial[i];
    }
  }
  iteration_ += 1;
  record(iteration_, ft);
  stalled_ = best_f_ < before ? 0 : stalled_ + 1;
}

std::optional<StopReason> DeAlgorithm::own_stop() const {
  if (o_.stall_iterations > 0 && stalled_ >= o_.stall_iterations && iteration_ > 0) return StopReason::Stall;
  return std::nullopt;
}

nlohmann::json DeAlgorithm::state() const {
  nlohmann::json j = {{"iteration", iteration_}, {"x", x_}, {"f", f_}, {"best_x", best_x_}, {"best_f", best_f_},
                      {"stalled", stalled_}, {"rng", rnd_.state()}, {"evaluations", evaluations_}};
  j["history"] = history_json(history_);
  return j;
}

void DeAlgorithm::restore(const nlohmann::json& p) {
  const std::size_t d = box_.dim();
  auto x = p.at("x").get<std::vector<std::vector<double>>>();
  auto f = p.at("f").get<std::vector<double>>();
  auto bx = p.at("best_x").get<std::vector<double>>();
  const int it = p.at("iteration").get<int>();
  const int stalled = p.at("stalled").get<int>();
  std::vector<PsoIteration> history = history_from_json(p.at("history"));
  // As the PSO's: one history record per iteration done (0 first), a stall count >= 0.
  const bool fits = x.size() == n_ && f.size() == n_ && bx.size() == d && it >= 0 && it <= o_.iterations &&
                    history.size() == static_cast<std::size_t>(it) + 1 && stalled >= 0 &&
                    std::all_of(x.begin(), x.end(), [&](const auto& row) { return row.size() == d; });
  if (!fits) throw std::invalid_argument("de: the state to resume does not match the population and box, or its history and stall count its iteration");
  rnd_.set_state(p.at("rng").get<std::string>());
  x_ = std::move(x);
  f_ = std::move(f);
  best_x_ = std::move(bx);
  best_f_ = p.at("best_f").get<double>();
  stalled_ = stalled;
  evaluations_ = p.at("evaluations").get<long>();
  iteration_ = it;
  history_ = std::move(history);
}

}  // namespace absorber::detail
