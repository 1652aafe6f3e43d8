// A search algorithm added without touching the library: a random search registered here runs
// through optimize() (the whole path of absorber-opt: the evaluator, the counters, the reruns,
// the summary). References: the algorithm's own budget (swarm x (iterations + 1) evaluations,
// exactly), the minimum over its evaluations (its best, recomputed here from the summary's
// evaluation list), and the count of simulations a run makes with no companion runs (2 reference
// designs + the search's + 2 exact re-runs of the bests), all closed forms of the run's plan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <sys/wait.h>
#include <cstdio>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/search/algorithm.hpp"
#include "absorber/search/optimize.hpp"

using namespace absorber;

namespace {

// Uniform points in the box, a fresh batch every iteration; the best so far is kept.
class RandomSearch : public SingleObjectiveAlgorithm {
 public:
  RandomSearch(const PsoOptions& o, const Box& box) : o_(o), box_(box), engine_(o.seed) {
    std::string error;
    if (!o.IsValid(&error)) throw std::invalid_argument(error);
  }
  const char* name() const override { return "random-search"; }
  void initialize(const ObjectiveBatchEvaluator& evaluate) override { batch(evaluate, 0); }
  void evolve(const ObjectiveBatchEvaluator& evaluate) override { batch(evaluate, done_ + 1); }
  int iterations_done() const override { return done_; }
  int iterations_planned() const override { return o_.iterations; }
  std::optional<StopReason> own_stop() const override { return std::nullopt; }
  const std::vector<PsoIteration>& history() const override { return history_; }
  long evaluations() const override { return evaluations_; }
  const std::vector<double>& best_x() const override { return best_x_; }
  double best_f() const override { return best_f_; }
  std::vector<std::vector<double>> population() const override { return x_; }
  nlohmann::json state() const override { return {{"iteration", done_}}; }
  void restore(const nlohmann::json&) override { throw std::invalid_argument("random-search: no resume"); }
  std::vector<double> seen;  // every value it was given, in order

 private:
  void batch(const ObjectiveBatchEvaluator& evaluate, int k) {
    x_.assign(static_cast<std::size_t>(o_.swarm_size), std::vector<double>(box_.dim()));
    for (auto& p : x_)
      for (std::size_t d = 0; d < p.size(); ++d)
        p[d] = box_.lower[d] + (box_.upper[d] - box_.lower[d]) * static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    std::vector<double> f(x_.size());
    evaluate_first(evaluate, x_, std::vector<double>(x_.size(), HUGE_VAL), f);  // no cutoff: every value exact
    evaluations_ += static_cast<long>(x_.size());
    double sum = 0.0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      sum += f[i];
      if (f[i] < best_f_) {
        best_f_ = f[i];
        best_x_ = x_[i];
      }
    }
    done_ = k;
    history_.push_back({k, best_f_, sum / static_cast<double>(f.size()), 0.0});
  }
  PsoOptions o_;
  Box box_;
  std::mt19937_64 engine_;
  std::vector<std::vector<double>> x_;
  std::vector<double> best_x_;
  double best_f_ = std::numeric_limits<double>::infinity();
  int done_ = 0;
  long evaluations_ = 0;
  std::vector<PsoIteration> history_;
};

const Model& short_calibrated_model() {
  static const Model m = [] {
    Scenario s;
    s.impact.target_peak_m = 0.0881;
    s.simulation.t_end_s = 30.0;
    return build_model(s);
  }();
  return m;
}

OptimizeOptions toy_options() {
  OptimizeOptions o;
  o.algorithm = "random-search";
  o.pso.swarm_size = 5;
  o.pso.iterations = 3;
  o.pso.seed = 7;
  o.polish.algorithm = PolishAlgorithm::None;
  o.companion_runs = false;
  o.threads = 2;
  return o;
}

}  // namespace

TEST(Algorithms, RandomSearchRegisteredInATestRunsThroughOptimize) {
  if (!algorithm_registered("random-search"))
    register_algorithm("random-search", [](const PsoOptions& o, const Box& b) { return std::make_unique<RandomSearch>(o, b); });
  const OptimizeOptions o = toy_options();
  const OptimizeSummary s = optimize(short_calibrated_model(), o);
  const long planned = static_cast<long>(o.pso.swarm_size) * (o.pso.iterations + 1);
  EXPECT_EQ(s.pso.evaluations, planned);
  EXPECT_EQ(static_cast<long>(s.evaluations.size()), planned);  // no polish: the search's alone
  EXPECT_EQ(s.pso.iterations_done, o.pso.iterations);
  EXPECT_EQ(s.pso.history.size(), static_cast<std::size_t>(o.pso.iterations + 1));
  EXPECT_EQ(s.stop_reason, "iterations");
  double least = std::numeric_limits<double>::infinity();
  for (const DesignEvaluation& e : s.evaluations) least = std::min(least, e.objective);
  EXPECT_EQ(s.pso.best_f, least);  // its best is the minimum over what it evaluated, exactly
  EXPECT_EQ(s.pso.history.back().best, least);
  // pso_best is the exact re-run of that best design (no early stop): the same t_a.
  EXPECT_EQ(design_vector(s.pso_best.design), s.pso.best_x);
  EXPECT_NEAR(s.pso_best.objective, least, 1e-9);  // the settled stop leaves t_a exact
  // Every run counted once: 2 reference designs, the search's, the 2 re-runs of the bests.
  EXPECT_EQ(s.simulations, 2 + planned + 2);
}

TEST(Algorithms, AnUnknownNameIsRefusedWithTheNamesThereAre) {
  OptimizeOptions o = toy_options();
  o.algorithm = "simulated-annealing";
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("algorithm = simulated-annealing"), std::string::npos) << error;
  EXPECT_NE(error.find("pso"), std::string::npos) << error;
  EXPECT_THROW(make_algorithm("simulated-annealing", o.pso, o.bounds.box()), std::invalid_argument);
}

TEST(Algorithms, StopReasonsPrintAsTheReportsSayThem) {
  EXPECT_STREQ(to_string(StopReason::Iterations), "iterations");
  EXPECT_STREQ(to_string(StopReason::Stall), "stall");
  EXPECT_STREQ(to_string(StopReason::Interrupted), "interrupted");
  EXPECT_STREQ(to_string(StopReason::NotRun), "not run");
}

// A fixed variable (lower == upper, e.g. a given mounting point): the search runs over the other
// three and every design it evaluates holds the fixed one at its value, exactly. Reference: the
// bounds file's value itself (a copy, no arithmetic), and the run's plan for the counts.
TEST(Algorithms, AFixedVariableIsHeldAtItsValueAndTheOthersSearched) {
  nlohmann::json b = {{"scenario", {{"impact", {{"target_peak_m", 0.0881}}}, {"simulation", {{"t_end_s", 30.0}}}}},
                      {"variables",
                       {{"m3_kg", {{"lower", 0.05}, {"upper", 0.3}}},
                        {"c2_N_m_s_per_rad", {{"lower", 0.0001}, {"upper", 0.001}}},
                        {"rc3_m", {{"lower", 0.1}, {"upper", 0.5}}},
                        {"r_m", {{"lower", 0.6013}, {"upper", 0.6013}}}}},
                      {"pso", {{"swarm_size", 4}, {"iterations", 2}, {"seed", 5}}},
                      {"polish", {{"max_evaluations", 4}}}};
  OptimizeProblem p = parse_bounds(b);
  p.options.companion_runs = false;
  p.options.threads = 2;
  const OptimizeSummary s = optimize(short_calibrated_model(), p.options);
  ASSERT_EQ(s.evaluations.size(), static_cast<std::size_t>(4 * 3 + s.polish_evaluations));
  bool others_move = false;
  for (const DesignEvaluation& e : s.evaluations) {
    EXPECT_EQ(e.design.r_m, 0.6013);
    others_move = others_move || e.design.m3_kg != s.evaluations.front().design.m3_kg;
  }
  EXPECT_TRUE(others_move);  // the free variables are searched
  EXPECT_EQ(s.optimum.design.r_m, 0.6013);
  EXPECT_EQ(s.pso.best_x.size(), 4u);  // reported in the family's four variables
  EXPECT_EQ(s.pso.best_x[3], 0.6013);
  // Every variable fixed: nothing to search, refused with the rule.
  for (const char* v : {"m3_kg", "c2_N_m_s_per_rad", "rc3_m"}) b["variables"][v]["upper"] = b["variables"][v]["lower"];
  const OptimizeProblem all = parse_bounds(b);
  std::string error;
  EXPECT_FALSE(all.options.IsValid(&error));
  EXPECT_NE(error.find("nothing to search"), std::string::npos) << error;
  // lower > upper stays an error naming the pointer and the rule.
  b["variables"]["r_m"]["upper"] = 0.5;
  try {
    parse_bounds(b);
    ADD_FAILURE() << "lower > upper accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/variables/r_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lower must be <= upper"), std::string::npos) << e.what();
  }
}

namespace {
// The exit status and the output (stdout and stderr) of absorber-opt with these flags.
std::pair<int, std::string> run_opt(const std::string& flags) {
  const std::string cmd = std::string(ABSORBER_OPT) + " " + flags + " 2>&1";
  FILE* f = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (f && std::fgets(buf, sizeof buf, f)) out += buf;
  const int status = f ? ::pclose(f) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}
}  // namespace

// --iterations -1 and 0 are refused (exit 2) with the flag, the value and the bounds file's rule,
// never read as "the file's". Reference: the rule of search_rules.hpp, [1, 1000000].
TEST(Algorithms, IterationsFlagRefusesMinusOneAndZero) {
  const std::string bounds = std::string(ABSORBER_SOURCE_DIR) + "/bounds/paper.json";
  for (const char* v : {"-1", "0"}) {
    const auto [status, out] = run_opt("--quiet --bounds " + bounds + " --iterations " + v + " --out /nonexistent/never");
    EXPECT_EQ(status, 2) << out;
    EXPECT_NE(out.find(std::string("--iterations = ") + v + ": must be in [1, 1000000]"), std::string::npos) << out;
  }
}

// --cross-check takes a registered algorithm other than the search's; anything else is refused
// (exit 2) with the flag, the value and the rule, before any simulation. Reference: the registry's
// names ("pso", "de") and the rule that a second opinion is another algorithm's.
TEST(Algorithms, CrossCheckFlagRefusesUnknownAndSameAlgorithm) {
  const std::string bounds = std::string(ABSORBER_SOURCE_DIR) + "/bounds/paper.json";
  {
    const auto [status, out] = run_opt("--quiet --bounds " + bounds + " --cross-check annealing --out /nonexistent/never");
    EXPECT_EQ(status, 2) << out;
    EXPECT_NE(out.find("--cross-check = annealing: must be one of pso, de"), std::string::npos) << out;
  }
  {
    const auto [status, out] = run_opt("--quiet --bounds " + bounds + " --cross-check pso --out /nonexistent/never");
    EXPECT_EQ(status, 2) << out;
    EXPECT_NE(out.find("--cross-check = pso: must differ from the search's algorithm (pso)"), std::string::npos) << out;
  }
}
