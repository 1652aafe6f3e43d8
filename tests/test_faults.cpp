// Checkpoints across the run's phases (restarts), an extended resume, and checkpoint files cut
// short or altered. The reference of every resume is the uninterrupted run (an invariant: a
// state holds everything the rest of the run depends on); the CLI's interruptions at random
// moments are tests/fault_injection.py's.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "absorber/core/error.hpp"
#include "absorber/search/checkpoint.hpp"
#include "absorber/search/optimize.hpp"
#include "optimize_test_helpers.hpp"

using namespace absorber;
using namespace absorber::test;

namespace {

// Bit for bit: the optimum, every evaluation's objective, the counters and each restart.
void expect_same_run(const OptimizeSummary& a, const OptimizeSummary& b) {
  expect_same_design(a.optimum.design, b.optimum.design);
  EXPECT_EQ(a.optimum.objective, b.optimum.objective);
  EXPECT_EQ(a.simulations, b.simulations);
  EXPECT_EQ(a.stopped_early, b.stopped_early);
  EXPECT_EQ(a.polish_result, b.polish_result);
  EXPECT_EQ(a.polish_evaluations, b.polish_evaluations);
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (std::size_t k = 0; k < a.evaluations.size(); ++k) EXPECT_EQ(a.evaluations[k].objective, b.evaluations[k].objective) << k;
  ASSERT_EQ(a.restarts.size(), b.restarts.size());
  for (std::size_t k = 0; k < a.restarts.size(); ++k) {
    EXPECT_EQ(a.restarts[k].objective, b.restarts[k].objective);
    EXPECT_EQ(a.restarts[k].first_evaluation, b.restarts[k].first_evaluation);
    EXPECT_EQ(a.restarts[k].evaluations, b.restarts[k].evaluations);
    EXPECT_EQ(a.restarts[k].search_evaluations, b.restarts[k].search_evaluations);
  }
  ASSERT_EQ(a.pso.history.size(), b.pso.history.size());
  for (std::size_t k = 0; k < a.pso.history.size(); ++k) EXPECT_EQ(a.pso.history[k].best, b.pso.history[k].best);
  ASSERT_EQ(a.convergence.has_value(), b.convergence.has_value());
  if (a.convergence) EXPECT_EQ(a.convergence->status, b.convergence->status);
}

}  // namespace

TEST(Faults, ResumingInAnyRestartGivesTheUninterruptedRun) {
  // Two restarts of 3 iterations: 8 states (4 a restart). Resuming from the first restart's
  // last (its polish redone), and the second's first and last, gives the uninterrupted run bit
  // for bit: the done restart comes back from the state (the first state of all:
  // Checkpoint.ResumingFromAnyIterationGivesTheUninterruptedResult).
  OptimizeOptions o = small_restart_options();
  std::vector<std::string> states;
  o.checkpoint = [&](const nlohmann::json& j) { states.push_back(checkpoint_file_text(j)); };
  const OptimizeSummary full = optimize(calibrated_model(), o);
  ASSERT_EQ(states.size(), 8u);
  ASSERT_EQ(full.restarts.size(), 2u);
  for (std::size_t k : {std::size_t{3}, std::size_t{4}, std::size_t{7}}) {
    SCOPED_TRACE(k);
    OptimizeOptions r = small_restart_options();
    r.resume = checkpoint_file_state(states[k]);
    EXPECT_EQ(r.resume.at("restart").get<int>(), k < 4 ? 0 : 1);
    expect_same_run(full, optimize(calibrated_model(), r));
  }
}

TEST(Faults, ALargerIterationCountExtendsTheSearch) {
  // A finished 3-iteration run's last state resumed with 5: iterations 0-3 and their evaluations
  // are the 3-iteration run's (the same run, continued); iterations 4 and 5 use the inertia of a
  // schedule re-planned over 5 (closed form: w(k) = 0.95 + (0.4 - 0.95)(k - 1)/(5 - 1)).
  OptimizeOptions o = small_options(2, true);
  o.companion_runs = false;
  o.pso.iterations = 3;
  std::vector<nlohmann::json> states;
  o.checkpoint = [&](const nlohmann::json& j) { states.push_back(j); };
  const OptimizeSummary short_run = optimize(calibrated_model(), o);
  OptimizeOptions e = small_options(2, true);
  e.companion_runs = false;
  e.pso.iterations = 5;
  e.resume = states.back();
  const OptimizeSummary extended = optimize(calibrated_model(), e);
  EXPECT_EQ(extended.pso.iterations_done, 5);
  ASSERT_EQ(extended.pso.history.size(), 6u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(extended.pso.history[k].best, short_run.pso.history[k].best);
    EXPECT_EQ(extended.pso.history[k].inertia, short_run.pso.history[k].inertia);
  }
  for (int k : {4, 5}) EXPECT_NEAR(extended.pso.history[static_cast<std::size_t>(k)].inertia, 0.95 - 0.55 * (k - 1) / 4.0, 1e-15);
  const std::size_t swarm = static_cast<std::size_t>(o.pso.swarm_size);
  ASSERT_GE(extended.evaluations.size(), 6 * swarm);
  for (std::size_t k = 0; k < 4 * swarm; ++k) EXPECT_EQ(extended.evaluations[k].objective, short_run.evaluations[k].objective);
  EXPECT_LE(extended.pso.best_f, short_run.pso.best_f);  // more iterations never lose the best
  // Fewer iterations than the state's are refused, naming the rule.
  OptimizeOptions fewer = e;
  fewer.pso.iterations = 2;
  try {
    optimize(calibrated_model(), fewer);
    ADD_FAILURE() << "a state of 3 iterations was resumed with 2";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("iterations"), std::string::npos) << err.what();
  }
  // With restarts, each would run another schedule: refused.
  OptimizeOptions restarts = small_restart_options();
  restarts.pso.iterations = 5;
  std::vector<nlohmann::json> restart_states;
  OptimizeOptions ro = small_restart_options();
  ro.checkpoint = [&](const nlohmann::json& j) { restart_states.push_back(j); };
  optimize(calibrated_model(), ro);
  restarts.resume = restart_states.back();
  EXPECT_THROW(optimize(calibrated_model(), restarts), InputError);
}

TEST(Faults, ACheckpointFileCutShortOrAlteredIsRefused) {
  // Seeded: 200 single-byte changes and 200 cut lengths of a real state's file. Each is refused
  // with an InputError naming --resume, or (a change the JSON reads the same, e.g. 'e' for 'E' in
  // an exponent; the trailing newline cut) gives back the very state: never a different one.
  OptimizeOptions o = small_options(2, true);
  o.companion_runs = false;
  o.pso.iterations = 2;
  std::string text;
  o.checkpoint = [&](const nlohmann::json& j) { text = checkpoint_file_text(j); };
  optimize(calibrated_model(), o);
  const nlohmann::json state = checkpoint_file_state(text);
  std::mt19937_64 rng(7);
  int refused = 0, same = 0;
  auto check = [&](const std::string& t) {
    try {
      const nlohmann::json got = checkpoint_file_state(t);
      EXPECT_EQ(got, state);
      ++same;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "--resume");
      ++refused;
    }
  };
  for (int k = 0; k < 200; ++k) {
    std::string t = text;
    const std::size_t at = rng() % t.size();
    t[at] = static_cast<char>(t[at] ^ static_cast<char>(1 + rng() % 255));
    check(t);
  }
  for (int k = 0; k < 200; ++k) check(text.substr(0, rng() % text.size()));
  EXPECT_GE(refused, 390);  // a change that reads the same is rare: at most a few of 400
  EXPECT_EQ(refused + same, 400);
}

TEST(Faults, AStateThatDoesNotFitIsRefusedWithoutASearch) {
  // check_checkpoint() restores as a resume would: a state of this problem passes; one with a
  // design of the wrong size, a bad status or a short history is an InputError, not a crash.
  OptimizeOptions o = small_options(2, true);
  o.companion_runs = false;
  o.pso.iterations = 2;
  nlohmann::json last;
  o.checkpoint = [&](const nlohmann::json& j) { last = j; };
  optimize(calibrated_model(), o);
  OptimizeOptions c = small_options(2, true);
  c.companion_runs = false;
  c.pso.iterations = 2;
  c.resume = last;
  EXPECT_NO_THROW(check_checkpoint(calibrated_model(), c));
  auto refused = [&](const std::function<void(nlohmann::json&)>& change) {
    c.resume = last;
    change(c.resume);
    EXPECT_THROW(check_checkpoint(calibrated_model(), c), InputError) << c.resume.dump().substr(0, 200);
  };
  refused([](nlohmann::json& j) { j["evaluations"][0]["x"].push_back(1.0); });
  refused([](nlohmann::json& j) { j["evaluations"][0]["status"] = 9; });
  refused([](nlohmann::json& j) { j["evaluations"][0]["metrics"] = "zz"; });
  refused([](nlohmann::json& j) { j["pso"]["history"].erase(0); });
  refused([](nlohmann::json& j) { j["pso"]["history"][0] = nlohmann::json::array({1}); });
  refused([](nlohmann::json& j) { j["pso"]["rng"] = "not an engine"; });
  refused([](nlohmann::json& j) { j["restart"] = 3; });
  refused([](nlohmann::json& j) { j["counters"] = 5; });
  refused([](nlohmann::json& j) { j = nlohmann::json::array(); });
}
