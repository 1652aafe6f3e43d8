// Differential evolution (the built-in second algorithm) and the cross-check that runs it.
// References: the known minima of two standard functions (a shifted sphere, minimum 0 at c;
// Rosenbrock in 2-D, minimum 0 at (1, 1)); invariants of the method (its budget, swarm x
// (iterations + 1); a state restored from JSON continues bit for bit; a trial's value above its
// cutoff changes nothing, so an evaluator that returns any larger value gives the same run); and,
// for the cross-check, its own definitions recomputed from its outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "absorber/search/algorithm.hpp"
#include "absorber/search/optimize.hpp"
#include "optimize_test_helpers.hpp"
#include "report/opt_report.hpp"

#include <filesystem>
#include <fstream>
#include <map>

using namespace absorber;

namespace {

BatchEvaluator of(double (*fn)(const std::vector<double>&)) {
  return [fn](const std::vector<std::vector<double>>& xs, const std::vector<double>&, std::vector<double>& f) {
    for (std::size_t i = 0; i < xs.size(); ++i) f[i] = fn(xs[i]);
  };
}

double shifted_sphere(const std::vector<double>& x) {
  double s = 0.0;
  for (std::size_t j = 0; j < x.size(); ++j) s += (x[j] - 0.3 * static_cast<double>(j + 1)) * (x[j] - 0.3 * static_cast<double>(j + 1));
  return s;
}

double rosenbrock(const std::vector<double>& x) { return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2); }

PsoOptions settings(int population, int generations, std::uint64_t seed) {
  PsoOptions o;
  o.swarm_size = population;
  o.iterations = generations;
  o.seed = seed;
  return o;
}

}  // namespace

TEST(DifferentialEvolution, FindsTheKnownMinimaOfStandardFunctions) {
  const Box box4{{-2, -2, -2, -2}, {2, 2, 2, 2}};
  auto de = make_algorithm("de", settings(20, 150, 3), box4);
  const PsoResult r = run_search(*de, of(shifted_sphere));
  EXPECT_LT(r.best_f, 1e-8);  // the minimum is 0 at (0.3, 0.6, 0.9, 1.2)
  for (std::size_t j = 0; j < 4; ++j) EXPECT_NEAR(r.best_x[j], 0.3 * static_cast<double>(j + 1), 1e-4);
  EXPECT_EQ(r.evaluations, 20L * 151);  // the PSO's budget at the same settings
  EXPECT_EQ(r.history.size(), 151u);

  const Box box2{{-2, -1}, {2, 3}};
  auto de2 = make_algorithm("de", settings(20, 300, 5), box2);
  const PsoResult q = run_search(*de2, of(rosenbrock));
  EXPECT_LT(q.best_f, 1e-6);  // the minimum is 0 at (1, 1)
  EXPECT_NEAR(q.best_x[0], 1.0, 1e-3);
  EXPECT_NEAR(q.best_x[1], 1.0, 2e-3);
  // The best never gets worse from one generation to the next (selection keeps the better).
  for (std::size_t k = 1; k < q.history.size(); ++k) EXPECT_LE(q.history[k].best, q.history[k - 1].best);
}

TEST(DifferentialEvolution, AStateRestoredFromJsonContinuesBitForBit) {
  const Box box{{-2, -1}, {2, 3}};
  auto whole = make_algorithm("de", settings(8, 20, 11), box);
  const PsoResult a = run_search(*whole, of(rosenbrock));

  auto first = make_algorithm("de", settings(8, 20, 11), box);
  int calls = 0;
  nlohmann::json saved;
  const PsoObserver stop_at_9 = [&](const PsoIteration& it, long) { return it.iteration < 9; };
  (void)run_search(*first, of(rosenbrock), stop_at_9, nullptr, [&](const SearchAlgorithm& s) {
    saved = nlohmann::json::parse(s.state().dump());  // through text, as a checkpoint file
    ++calls;
  });
  EXPECT_EQ(calls, 10);  // iterations 0..9
  auto second = make_algorithm("de", settings(8, 20, 11), box);
  second->restore(saved);
  const PsoResult b = run_search(*second, of(rosenbrock), {}, nullptr, {}, true);
  EXPECT_EQ(b.best_x, a.best_x);
  EXPECT_EQ(b.best_f, a.best_f);
  EXPECT_EQ(b.evaluations, a.evaluations);
  ASSERT_EQ(b.history.size(), a.history.size());
  for (std::size_t k = 0; k < a.history.size(); ++k) EXPECT_EQ(b.history[k].best, a.history[k].best);
  // A state of another population size does not fit.
  auto other = make_algorithm("de", settings(9, 20, 11), box);
  EXPECT_THROW(other->restore(saved), std::invalid_argument);
}

// A state whose history does not hold one record per iteration done, or whose stall count is
// negative, is refused (the invariants the state's own iteration count fixes: iteration + 1
// records, stalled >= 0), as the PSO's restore refuses them; the good state itself is accepted.
TEST(DifferentialEvolution, AStateWithABadHistoryOrStallCountIsRefused) {
  const Box box{{-2, -1}, {2, 3}};
  auto first = make_algorithm("de", settings(6, 10, 4), box);
  nlohmann::json saved;
  const PsoObserver stop_at_3 = [&](const PsoIteration& it, long) { return it.iteration < 3; };
  (void)run_search(*first, of(rosenbrock), stop_at_3, nullptr, [&](const SearchAlgorithm& s) { saved = s.state(); });
  ASSERT_EQ(saved.at("iteration").get<int>(), 3);
  ASSERT_EQ(saved.at("history").size(), 4u);
  EXPECT_NO_THROW(make_algorithm("de", settings(6, 10, 4), box)->restore(saved));
  nlohmann::json short_history = saved;
  short_history["history"].erase(short_history["history"].size() - 1);
  EXPECT_THROW(make_algorithm("de", settings(6, 10, 4), box)->restore(short_history), std::invalid_argument);
  nlohmann::json long_history = saved;
  long_history["history"].push_back(saved["history"].back());
  EXPECT_THROW(make_algorithm("de", settings(6, 10, 4), box)->restore(long_history), std::invalid_argument);
  nlohmann::json negative_stall = saved;
  negative_stall["stalled"] = -1;
  EXPECT_THROW(make_algorithm("de", settings(6, 10, 4), box)->restore(negative_stall), std::invalid_argument);
}

TEST(DifferentialEvolution, AValueAboveItsCutoffChangesNothing) {
  // An evaluator allowed to return any value above a trial's cutoff (its target's value), as the
  // simulation's early stop does: here cutoff + 1, so the run must be the exact one.
  const Box box{{-2, -1}, {2, 3}};
  const BatchEvaluator bounded = [](const std::vector<std::vector<double>>& xs, const std::vector<double>& cutoff, std::vector<double>& f) {
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const double v = rosenbrock(xs[i]);
      f[i] = v > cutoff[i] ? cutoff[i] + 1.0 : v;
    }
  };
  auto exact = make_algorithm("de", settings(10, 40, 2), box);
  auto cut = make_algorithm("de", settings(10, 40, 2), box);
  const PsoResult a = run_search(*exact, of(rosenbrock)), b = run_search(*cut, bounded);
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_EQ(a.best_f, b.best_f);
}

TEST(DifferentialEvolution, APopulationUnderFourIsRefusedByName) {
  try {
    (void)make_algorithm("de", settings(3, 5, 1), Box{{0, 0}, {1, 1}});
    FAIL() << "accepted a population of 3";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("swarm_size = 3"), std::string::npos) << e.what();
  }
  OptimizeOptions o = test::small_options(1, true);
  o.pso.swarm_size = 3;
  o.cross_check = "de";
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("cross_check = de"), std::string::npos) << error;
}

TEST(CrossCheck, ReportsWhatTheSecondAlgorithmFoundAtTheSameBudget) {
  OptimizeOptions o = test::small_options(2, true);
  o.companion_runs = false;  // the answer alone: seconds, not a minute
  o.cross_check = "de";
  const OptimizeSummary s = optimize(test::calibrated_model(), o);
  ASSERT_TRUE(s.cross_check.has_value());
  const auto& c = *s.cross_check;
  EXPECT_EQ(c.algorithm, "de");
  // The same budget: swarm x (iterations + 1) search evaluations, then at most the polish's.
  const long search = static_cast<long>(o.pso.swarm_size) * (o.pso.iterations + 1);
  EXPECT_GE(c.evaluations, search);
  EXPECT_LE(c.evaluations, search + o.polish.max_evaluations);
  // Its own definitions, recomputed from what it reports.
  const double ours = s.optimum.objective, theirs = c.optimum.objective;
  EXPECT_DOUBLE_EQ(c.relative_difference, (theirs - ours) / std::abs(ours));
  EXPECT_EQ(c.found_better, theirs < 0.99 * ours);
  EXPECT_TRUE(c.optimum.residual_exact);  // re-run in full, as the answer is
  // The run without the cross-check gives the same answer: the second opinion changes nothing of it.
  OptimizeOptions plain = o;
  plain.cross_check.clear();
  const OptimizeSummary p = optimize(test::calibrated_model(), plain);
  EXPECT_EQ(design_vector(p.optimum.design), design_vector(s.optimum.design));
  EXPECT_EQ(s.simulations, p.simulations + c.simulations);
  // And it is refused where it cannot be one.
  OptimizeOptions same = plain;
  same.cross_check = "pso";
  std::string error;
  EXPECT_FALSE(same.IsValid(&error));
  EXPECT_NE(error.find("must differ"), std::string::npos) << error;
}

// evaluations.csv names each search evaluation's phase by the algorithm that made it: a DE search's
// are "de", its polish's "polish", none "pso". Reference: the run's plan, swarm x (iterations + 1)
// search evaluations (closed form) and the polish's count from the summary.
TEST(DifferentialEvolution, EvaluationsCsvNamesTheSearchPhaseByItsAlgorithm) {
  OptimizeOptions o = test::small_options(2, true);
  o.companion_runs = false;
  o.algorithm = "de";
  const OptimizeSummary s = optimize(test::calibrated_model(), o);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "absorber-test-de-phase";
  std::filesystem::remove_all(dir);
  write_optimizer_reports(dir.string(), test::calibrated_model(), s);
  std::ifstream in(dir / "evaluations.csv");
  std::string line;
  std::getline(in, line);  // the header
  ASSERT_EQ(line.substr(0, line.find(',', line.find(',') + 1)), "index,phase") << line;
  std::map<std::string, long> phases;
  while (std::getline(in, line)) {
    const auto a = line.find(','), b = line.find(',', a + 1);
    ++phases[line.substr(a + 1, b - a - 1)];
  }
  EXPECT_EQ(phases["de"], static_cast<long>(o.pso.swarm_size) * (o.pso.iterations + 1));
  EXPECT_EQ(phases["polish"], s.polish_evaluations);
  EXPECT_EQ(phases.count("pso"), 0u);
  std::filesystem::remove_all(dir);
}
