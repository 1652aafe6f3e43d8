// The multi-objective PSO as a search algorithm in the one loop (run_iterations), against
// invariants of the loop and of the method: a state through JSON text continues the run bit for
// bit (the uninterrupted run is the reference); a state restored into a longer budget is extended,
// its iterations done kept as they were and the budget swarm x (iterations + 1) evaluations (closed
// form); a state that does not fit is refused; the observer and the stop flag end the run where
// they say. The problem is ZDT1 (test_problems.hpp), its front checked in test_mopso.cpp.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>

#include "absorber/search/algorithm.hpp"
#include "absorber/search/mopso.hpp"
#include "absorber/search/test_problems.hpp"
#include "search/algorithms/mopso_algorithm.hpp"

using namespace absorber;
using detail::MopsoAlgorithm;

namespace {

const Box kBox{std::vector<double>(6, 0.0), std::vector<double>(6, 1.0)};
const std::vector<double> kReference{1.0, 10.0};

MopsoOptions options(int iterations) {
  MopsoOptions o;
  o.pso.swarm_size = 10;
  o.pso.iterations = iterations;
  o.pso.seed = 5;
  o.archive_size = 20;
  return o;
}

ObjectiveBatchEvaluator zdt1() {
  const MultiBatchEvaluator f = batch_evaluator(zdt_problem(1));
  return [f](const std::vector<std::vector<double>>& xs, const std::vector<double>&, std::vector<ObjectiveVector>& out) { f(xs, out); };
}

void expect_same_run(const MopsoAlgorithm& a, const MopsoAlgorithm& b) {
  ASSERT_EQ(a.archive().size(), b.archive().size());
  for (std::size_t i = 0; i < a.archive().size(); ++i) {
    EXPECT_EQ(a.archive()[i].x, b.archive()[i].x);
    EXPECT_EQ(a.archive()[i].value.f, b.archive()[i].value.f);
    EXPECT_EQ(a.archive()[i].evaluation, b.archive()[i].evaluation);
  }
  ASSERT_EQ(a.history().size(), b.history().size());
  for (std::size_t k = 0; k < a.history().size(); ++k) EXPECT_EQ(a.history()[k].hypervolume, b.history()[k].hypervolume);
  EXPECT_EQ(a.evaluations(), b.evaluations());
}

// The state after iteration `at` of a run of `iterations`, through text as a checkpoint file.
nlohmann::json state_at(int iterations, int at) {
  MopsoAlgorithm a(options(iterations), kBox, 2, kReference);
  nlohmann::json saved;
  const auto observer = [&](const SearchAlgorithm& s) { return at == iterations || s.iterations_done() < at; };
  EXPECT_EQ(run_iterations(a, zdt1(), observer, nullptr, [&](const SearchAlgorithm& s) { saved = nlohmann::json::parse(s.state().dump()); }),
            at < iterations ? StopReason::Interrupted : StopReason::Iterations);
  return saved;
}

}  // namespace

TEST(MopsoAlgorithm, AStateThroughJsonContinuesBitForBit) {
  MopsoAlgorithm whole(options(12), kBox, 2, kReference);
  EXPECT_EQ(run_iterations(whole, zdt1()), StopReason::Iterations);
  EXPECT_EQ(whole.evaluations(), 10L * 13);  // swarm x (iterations + 1)
  MopsoAlgorithm resumed(options(12), kBox, 2, kReference);
  resumed.restore(state_at(12, 5));
  EXPECT_EQ(resumed.iterations_done(), 5);
  EXPECT_EQ(run_iterations(resumed, zdt1(), {}, nullptr, {}, true), StopReason::Iterations);
  expect_same_run(whole, resumed);
  // mopso_minimize is this algorithm in this loop: the same archive, sorted by objective 1.
  const MopsoResult r = mopso_minimize(options(12), kBox, 2, kReference, batch_evaluator(zdt_problem(1)));
  const std::vector<ArchiveMember> sorted = whole.archive_by_first_objective();
  ASSERT_EQ(r.archive.size(), sorted.size());
  for (std::size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(r.archive[i].x, sorted[i].x);
  for (std::size_t i = 1; i < sorted.size(); ++i) EXPECT_LE(sorted[i - 1].value.f[0], sorted[i].value.f[0]);
  EXPECT_EQ(r.stop_reason, "iterations");
}

TEST(MopsoAlgorithm, AStateOfAShorterBudgetIsExtended) {
  const nlohmann::json done = state_at(4, 4);  // a whole run of 4 iterations
  MopsoAlgorithm longer(options(9), kBox, 2, kReference);
  longer.restore(done);
  EXPECT_EQ(run_iterations(longer, zdt1(), {}, nullptr, {}, true), StopReason::Iterations);
  EXPECT_EQ(longer.iterations_done(), 9);
  EXPECT_EQ(longer.evaluations(), 10L * 10);  // swarm x (9 + 1): the 5 batches done and 5 more
  ASSERT_EQ(longer.history().size(), 10u);
  for (std::size_t k = 0; k <= 4; ++k)  // the iterations done are kept as they were
    EXPECT_EQ(longer.history()[k].hypervolume, done.at("history").at(k).at(3).get<double>());
  // The archive stays what the method defines: members of the run's evaluations, none dominating another.
  for (const ArchiveMember& m : longer.archive()) {
    EXPECT_LT(m.evaluation, longer.evaluations());
    for (const ArchiveMember& other : longer.archive()) EXPECT_FALSE(constrained_dominates(other.value, m.value));
  }
}

TEST(MopsoAlgorithm, AStateThatDoesNotFitIsRefused) {
  const nlohmann::json good = state_at(8, 3);
  EXPECT_NO_THROW(MopsoAlgorithm(options(8), kBox, 2, kReference).restore(good));
  nlohmann::json short_history = good;
  short_history["history"].erase(short_history["history"].size() - 1);
  EXPECT_THROW(MopsoAlgorithm(options(8), kBox, 2, kReference).restore(short_history), std::invalid_argument);
  nlohmann::json three_objectives = good;
  three_objectives["pbest_f"][0]["f"].push_back(0.5);
  EXPECT_THROW(MopsoAlgorithm(options(8), kBox, 2, kReference).restore(three_objectives), std::invalid_argument);
  nlohmann::json later_member = good;
  later_member["archive"][0]["evaluation"] = good.at("evaluations");  // not yet evaluated
  EXPECT_THROW(MopsoAlgorithm(options(8), kBox, 2, kReference).restore(later_member), std::invalid_argument);
  MopsoOptions bigger = options(8);
  bigger.pso.swarm_size = 11;
  EXPECT_THROW(MopsoAlgorithm(bigger, kBox, 2, kReference).restore(good), std::invalid_argument);
  EXPECT_THROW(MopsoAlgorithm(options(2), kBox, 2, kReference).restore(good), std::invalid_argument);  // 3 done of 2
}

TEST(MopsoAlgorithm, TheObserverAndTheStopFlagEndTheRun) {
  MopsoAlgorithm a(options(8), kBox, 2, kReference);
  const auto until_3 = [](const SearchAlgorithm& s) { return s.iterations_done() < 3; };
  EXPECT_EQ(run_iterations(a, zdt1(), until_3), StopReason::Interrupted);
  EXPECT_EQ(a.iterations_done(), 3);
  EXPECT_EQ(a.evaluations(), 10L * 4);
  // The flag is read before each iteration: set from the start, only the initial swarm runs.
  const std::atomic<bool> stop{true};
  MopsoAlgorithm b(options(8), kBox, 2, kReference);
  EXPECT_EQ(run_iterations(b, zdt1(), {}, &stop), StopReason::Interrupted);
  EXPECT_EQ(b.iterations_done(), 0);
  EXPECT_EQ(b.evaluations(), 10L);
  EXPECT_EQ(b.history().size(), 1u);
}
