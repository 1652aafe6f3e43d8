// absorber-sim as a user runs it: exit status 2 and one message for each class of bad input,
// no output file left behind; a good run writes summary.json (with the keys docs/outputs.md lists)
// and response.csv.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_test_helpers.hpp"

TEST(Cli, BadInputExitsTwoWithTheRule) {
  const fs::path d = temp_dir("inputs");
  expect_bad("--scenario " + write(d, "a.json", "{\"arm\": {"), "not valid JSON");
  expect_bad("--scenario " + write(d, "b.json", R"({"arm": {"length": 1}})"), "/arm/length = 1: unknown key");
  expect_bad("--scenario " + write(d, "c.json", R"({"arm": {"l1_m": true}})"), "/arm/l1_m = true: must be a number");
  expect_bad("--scenario " + write(d, "d.json", R"({"absorber": {"rc3_m": null}})"), "/absorber/rc3_m = null: a value is required");
  expect_bad("--scenario " + write(d, "e.json", R"({"arm": {"tip_mass_kg": -0.3}})"), "/arm/tip_mass_kg = -0.3: must be >= 0");
  expect_bad("--scenario " + write(d, "f.json", R"({"arm": {"h2_m": 0}})"), "/arm/h2_m = 0: must be > 0");
  expect_bad("--scenario " + write(d, "g.json", R"({"absorber": {"r_m": 1.0}})"), "/absorber/r_m = 1: must be in (0, l2_m)");
  expect_bad("--scenario " + write(d, "h.json", R"({"arm": {"E2_Pa": NaN}})"), "not valid JSON");
  expect_bad("--set m3_kg=nan", "--set m3_kg = nan: must be a finite number");
  expect_bad("--set m3_kg=-1", "--set m3_kg = -1: must be > 0");
  expect_bad("--set mass=1", "--set = mass: unknown name");
  expect_bad("--set m3_kg", "--set = m3_kg: must be name=value");
  expect_bad("--scenario", "absorber-sim: error:");
  expect_bad("--scenario /nonexistent/file.json", "cannot open file");
  expect_bad("--bounds " + write(d, "i.json", R"({"scenario": {"arm": {"l1_m": -1}}})"), "/scenario/arm/l1_m = -1: must be > 0");
  expect_bad("--frobnicate", "frobnicate");
  expect_bad("--scenario " + write(d, "j.json", R"({"impact": {"impulse_N_s": 3, "initial_tip_deflection_m": 0.01}})"),
             "/impact/initial_tip_deflection_m = 0.01: give one impact size, not two (impulse_N_s is given too");
  expect_bad("--scenario " + write(d, "k.json", R"({"impact": {"peak_force_N": -5}})"), "/impact/peak_force_N = -5: must be >= 0");
  expect_bad("--set impact.impulse_N_s=-2", "--set impact.impulse_N_s = -2: must be >= 0");
  expect_bad("--record sparse", "--record = sparse: must be decimated or full");
  fs::remove_all(d);
}

TEST(Cli, GoodRunWritesSummaryAndResponse) {
  const fs::path d = temp_dir("good");
  const std::string scenario = write(d, "s.json", R"({"model": "paper", "impact": {"speed_m_s": 0.3},
      "simulation": {"t_end_s": 12}, "metrics": {"residual_window_s": 1}})");
  const CliRun r = run_cli("--scenario " + scenario + " --set m3_kg=0.0507 --set c2=0.0009 --set rc3_m=0.1031 --set r_m=0.6013 " +
                           "--record full --out " + (d / "o").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(d / "o" / "summary.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* key : {"model", "omega_phi_rad_s", "omega_beta_rad_s", "k22_N_m_per_rad", "impact_speed_m_s",
                          "peak_endpoint_deflection_m", "attenuation_time_s", "censored", "residual_deflection_m",
                          "reduction_times_s", "max_abs_beta_rad", "rhs_evaluations"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["model"], "paper");
  EXPECT_DOUBLE_EQ(j["design"]["m3_kg"].get<double>(), 0.0507);
  EXPECT_NEAR(j["omega_beta_rad_s"].get<double>(), j["omega_phi_rad_s"].get<double>() / 2, 1e-9);
  for (const char* key : {"50", "25", "10"}) EXPECT_TRUE(j["reduction_times_s"][key].is_number()) << key;
  EXPECT_TRUE(j["paper_says"].contains("attenuation_time_s"));  // the paper's optimum: 2.3 s beside ours
  std::ifstream csv(d / "o" / "response.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t_s,endpoint_deflection_m,phi1_m,beta_rad,phi1_rate_m_s,beta_rate_rad_s");
  long rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_GT(rows, 12 * 32 * 30);  // 32 samples per ~27.7 ms period over 12 s
  fs::remove_all(d);
}

TEST(Cli, CoefficientsAreAvailable) {
  const CliRun r = run_cli("--coefficients");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_TRUE(j["physical"].contains("b11_kg_m2"));
  EXPECT_TRUE(j["nondimensional"].contains("d12"));
  EXPECT_TRUE(j["nondimensional"].contains("v"));
  EXPECT_NEAR(j["nondimensional"]["omega_phi_beta"].get<double>(), 2.0, 1e-12);
}

// ---- absorber-opt ----

namespace {

CliRun run_opt(const std::string& args) { return run_program(ABSORBER_OPT, args); }

// A small problem: 30 s horizon, swarm 4, 2 iterations.
std::string small_bounds(const std::string& pso_extra = "") {
  return R"({"scenario": {"impact": {"target_peak_m": 0.0881}, "simulation": {"t_end_s": 30}},
    "variables": {"m3_kg": {"lower": 0.05, "upper": 0.3}, "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001},
                  "rc3_m": {"lower": 0.1, "upper": 0.5}, "r_m": {"lower": 0.2, "upper": 0.8}},
    "pso": {"swarm_size": 4, "iterations": 2)" +
         pso_extra + R"(}, "polish": {"max_evaluations": 5}, "checks": {"modal_extra_modes": 1}})";
}

void expect_bad_bounds(const std::string& text, const std::string& message) {
  const fs::path d = temp_dir("badbounds");
  const std::string file = write(d, "b.json", text);
  const CliRun r = run_opt("--quiet --bounds " + file + " --out " + (d / "o").string());
  EXPECT_EQ(r.status, 2) << text << "\n" << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "o"));
  fs::remove_all(d);
}

}  // namespace

TEST(CliOpt, BadBoundsFilesExitTwo) {
  std::string s = small_bounds();
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = s;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  expect_bad_bounds(replaced(R"("lower": 0.05, "upper": 0.3)", R"("lower": 0.3, "upper": 0.05)"),
                    "/variables/m3_kg = {\"lower\":0.3,\"upper\":0.05}: lower must be <= upper (equal: a fixed variable)");
  expect_bad_bounds(replaced(R"("lower": 0.05, "upper": 0.3)", R"("lower": NaN, "upper": 0.3)"), "not valid JSON");
  expect_bad_bounds(replaced(R"("lower": 0.05, "upper": 0.3)", R"("lower": "NaN", "upper": 0.3)"),
                    "/variables/m3_kg/lower = \"NaN\": must be a number");
  expect_bad_bounds(replaced(R"("rc3_m": {"lower": 0.1, "upper": 0.5},)", ""), "/variables/rc3_m = missing");
  expect_bad_bounds(replaced(R"("swarm_size": 4)", R"("swarm_size": 4, "colour": 1)"), "/pso/colour = 1: unknown key");
  expect_bad_bounds(replaced(R"("swarm_size": 4)", R"("swarm_size": 1)"), "/pso/swarm_size = 1: must be in [2,");
  expect_bad_bounds(replaced(R"("iterations": 2)", R"("iterations": 0)"), "/pso/iterations = 0: must be in [1,");
  expect_bad_bounds(replaced(R"("swarm_size": 4)", R"("swarm_size": 4, "cross_check": "annealing")"),
                    "/pso/cross_check = \"annealing\": must be one of \"pso\", \"de\"");
  expect_bad_bounds(replaced(R"("upper": 0.8})", R"("upper": 1.5})"), "/variables/r_m/upper = 1.5: must be < l2_m");
  const fs::path d = temp_dir("flags");
  const std::string file = write(d, "b.json", s);
  EXPECT_EQ(run_opt("--quiet --bounds " + file + " --polish LN_FOO --out " + (d / "o").string()).status, 2);
  EXPECT_EQ(run_opt("--quiet --bounds " + file + " --threads 0 --out " + (d / "o").string()).status, 2);
  EXPECT_EQ(run_opt("--quiet --out " + (d / "o").string()).status, 2);  // --bounds is required
  EXPECT_FALSE(fs::exists(d / "o"));
  fs::remove_all(d);
}

TEST(CliOpt, SmallRunWritesEveryReport) {
  const fs::path d = temp_dir("optrun");
  const std::string file = write(d, "b.json", small_bounds());
  // The report (figures, reproduction table) is tested by tests/check_report.py.
  const CliRun r = run_opt("--bounds " + file + " --threads 2 --seed 5 --no-report --out " + (d / "o").string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"optimum.json", "optimum.md", "history.csv", "evaluations.csv", "pareto.csv", "pareto.json"})
    EXPECT_TRUE(fs::exists(d / "o" / f)) << f;
  std::ifstream in(d / "o" / "optimum.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["seed"], 5);
  EXPECT_EQ(j["threads"], 2);
  EXPECT_TRUE(j["scenario"]["calibrated"].get<bool>());
  EXPECT_FALSE(j["interrupted"].get<bool>());
  EXPECT_NEAR(j["paper_optimum"]["design"]["m3_kg"].get<double>(), 0.0507, 1e-12);
  // t_a against beta0 (docs/model.md: every report shows it): beta0 / 10, beta0, beta0 * 10.
  ASSERT_EQ(j["beta0_sensitivity"].size(), 3u);
  EXPECT_NEAR(j["beta0_sensitivity"][0]["beta0_rad"].get<double>(), 1e-4, 1e-18);
  EXPECT_EQ(j["beta0_sensitivity"][1]["attenuation_time_s"], j["optimum"]["attenuation_time_s"]);
  for (const char* k : {"attenuation_time_s", "censored", "residual_deflection_m", "peak_endpoint_deflection_m"})
    EXPECT_TRUE(j["optimum"].contains(k)) << k;
  std::ifstream h(d / "o" / "history.csv");
  std::string line;
  std::getline(h, line);
  EXPECT_EQ(line, "iteration,best_objective_s,mean_objective_s,inertia_weight");
  long rows = 0;
  while (std::getline(h, line)) ++rows;
  EXPECT_EQ(rows, 3);  // initial swarm + 2 iterations
  EXPECT_NE(r.output.find("CALIBRATED"), std::string::npos);
  fs::remove_all(d);
}

// Ctrl-C, deterministically: SIGINT is sent when the first PSO iteration's progress line appears
// (not after a fixed time, which could not tell a handled signal from a kill): exit 130, and
// optimum.json has the best design so far, marked interrupted.
namespace {
// Runs absorber-opt with the arguments, sends SIGINT once `trigger` appears on its stderr;
// returns its wait status and what it wrote.
struct Interrupted {
  int status = 0;
  bool signalled = false;
  std::string text;
};
Interrupted run_and_interrupt(std::vector<std::string> args, const std::string& trigger) {
  Interrupted r;
  int err[2];
  if (::pipe(err) != 0) return r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(err[1], 2);
    ::close(err[0]);
    std::vector<char*> argv{const_cast<char*>(ABSORBER_OPT)};
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(ABSORBER_OPT, argv.data());
    ::_exit(127);
  }
  ::close(err[1]);
  char buf[512];
  for (ssize_t n; (n = ::read(err[0], buf, sizeof buf)) > 0;) {
    r.text.append(buf, static_cast<std::size_t>(n));
    if (!r.signalled && r.text.find(trigger) != std::string::npos) {
      ::kill(pid, SIGINT);
      r.signalled = true;
    }
  }
  ::close(err[0]);
  ::waitpid(pid, &r.status, 0);
  return r;
}
}  // namespace

TEST(CliOpt, InterruptStillWritesTheBestSoFar) {
  const fs::path d = temp_dir("sigint");
  const std::string file = write(d, "b.json", small_bounds().replace(small_bounds().find("\"iterations\": 2"), 15,
                                                                      "\"iterations\": 1000"));
  const std::string out = (d / "o").string();
  const Interrupted run = run_and_interrupt({"--bounds", file, "--threads", "1", "--out", out, "--no-report"}, "pso 1/1000");
  const bool signalled = run.signalled;
  const int st = run.status;
  const std::string& text = run.text;
  ASSERT_TRUE(signalled) << text;
  ASSERT_TRUE(WIFEXITED(st)) << "killed by the signal instead of handling it\n" << text;
  EXPECT_EQ(WEXITSTATUS(st), 130) << text;
  std::ifstream in(d / "o" / "optimum.json");
  ASSERT_TRUE(in.good());
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["interrupted"].get<bool>());
  EXPECT_GT(j["optimum"]["objective_s"].get<double>(), 0.0);
  EXPECT_LT(j["evaluations"]["simulations"].get<long>(), 4 * 1000);  // it did stop early
  fs::remove_all(d);
}

TEST(Cli, ModelFlag) {
  const CliRun bad = run_cli("--model wrong");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("--model = wrong: must be paper, exact or slowflow"), std::string::npos) << bad.output;
  EXPECT_EQ(run_cli("--model exact --modes 9").status, 2);
  const fs::path d = temp_dir("model");
  const std::string scenario = write(d, "s.json", R"({"simulation": {"t_end_s": 12}, "metrics": {"residual_window_s": 1}})");
  const CliRun r = run_cli("--scenario " + scenario + " --model exact --out " + (d / "o").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(d / "o" / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["model"], "exact");
  // The exact model tunes to its own omega_phi, a little below the paper model's (rod inertia).
  EXPECT_LT(j["omega_phi_rad_s"].get<double>(), 226.64);
  EXPECT_GT(j["omega_phi_rad_s"].get<double>(), 226.0);
  // The default model is exact; --model paper asks for eqs (25)-(26).
  ASSERT_EQ(run_cli("--scenario " + scenario + " --model paper --quiet --out " + (d / "p").string()).status, 0);
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(d / "p" / "summary.json"))["model"], "paper");
  fs::remove_all(d);
}

// absorber-sim --model slowflow --out DIR: modal_amplitudes.csv (t, a1, a2, gamma, E) and the
// activation keys in summary.json; the undamped flow keeps E (eq 66). References: the invariant,
// and the activation estimate of the same design from the full run's summary.
TEST(Cli, SlowFlowWritesModalAmplitudes) {
  const fs::path d = temp_dir("slowflow");
  const CliRun r = run_cli("--model slowflow --undamped --set speed_m_s=30 --out " + (d / "o").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream csv(d / "o" / "modal_amplitudes.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "t_s,a1_m,a2_rad,gamma_rad,E,envelope_m");
  double e_first = -1, e_min = 1e300, e_max = 0, a1_min = 1e300;
  while (std::getline(csv, line)) {
    double t, a1, a2, g, e, env;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &t, &a1, &a2, &g, &e, &env), 6) << line;
    if (t <= 10.0) continue;
    if (e_first < 0) e_first = e;
    e_min = std::min(e_min, e);
    e_max = std::max(e_max, e);
    a1_min = std::min(a1_min, a1);
  }
  ASSERT_GT(e_first, 0.0);
  EXPECT_LT((e_max - e_min) / e_first, 1e-5);  // the output interpolant between steps (~2e-6)
  EXPECT_LT(a1_min, 0.5 * 0.00502);            // the energy really went to the absorber and back
  std::ifstream in(d / "o" / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["model"], "slowflow");
  EXPECT_LT(j["slow_flow"]["max_relative_energy_change"].get<double>(), 1e-7);  // at the step points
  EXPECT_TRUE(j["engages"].get<bool>());
  EXPECT_GT(j["first_exchange_time_s"].get<double>(), 1.0);
  EXPECT_FALSE(fs::exists(d / "o" / "response.csv"));

  // The full run of the printed impact reports the same threshold and that it does not engage.
  const CliRun full = run_cli("--model paper --set speed_m_s=0.3 --out " + (d / "f").string());
  ASSERT_EQ(full.status, 0) << full.output;
  std::ifstream fin(d / "f" / "summary.json");
  const auto jf = nlohmann::json::parse(fin);
  EXPECT_FALSE(jf["engages"].get<bool>());
  EXPECT_TRUE(jf["first_exchange_time_s"].is_null());
  EXPECT_LT(jf["activation"]["link_amplitude_m"].get<double>(), jf["activation_threshold_m"].get<double>());
  EXPECT_TRUE(fs::exists(d / "f" / "modal_amplitudes.csv"));
  EXPECT_EQ(run_cli("--model slowflow --epsilon 0").status, 2);
  EXPECT_EQ(run_cli("--model slowflow --no-absorber").status, 2);
  fs::remove_all(d);
}

// A box in which every design is impossible (rods shorter than half the beam height) is
// not a result: exit 3 with the reason, not exit 0 with t_a = 0.
TEST(CliOpt, EveryDesignRejectedExitsThree) {
  const fs::path d = temp_dir("rejected");
  const std::string bounds = write(d, "b.json", R"({"scenario": {"model": "paper", "simulation": {"t_end_s": 15}, "impact": {"speed_m_s": 60}},
    "variables": {"m3_kg": {"lower": 0.05, "upper": 0.3}, "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001},
                  "rc3_m": {"lower": 0.001, "upper": 0.01}, "r_m": {"lower": 0.2, "upper": 0.8}},
    "pso": {"swarm_size": 4, "iterations": 2}, "polish": {"max_evaluations": 2}})");
  const CliRun r = run_program(ABSORBER_OPT, "--bounds " + bounds + " --out " + (d / "o").string() + " --quiet");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("no design could be evaluated"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("longer than half the beam height"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "o" / "report.html"));
  fs::remove_all(d);
}

// What can be checked is checked before the search, and a finished search is never
// thrown away. An output directory that cannot be made fails at once (exit 2, nothing run); a
// valid free-joint bounds file, which the paper model cannot take for the cross-model check,
// still writes its optimum, with that check reported as not done and why.
TEST(CliOpt, ChecksBeforeTheSearchAndKeepsAFinishedOne) {
  const fs::path d = temp_dir("before");
  const std::string bounds = write(d, "b.json", R"({"scenario": {"model": "exact", "motion": "free",
      "simulation": {"t_end_s": 12}, "impact": {"speed_m_s": 60, "mode": "full"}},
    "variables": {"m3_kg": {"lower": 0.05, "upper": 0.3}, "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001},
                  "rc3_m": {"lower": 0.1, "upper": 0.5}, "r_m": {"lower": 0.2, "upper": 0.8}},
    "pso": {"swarm_size": 2, "iterations": 1}, "polish": {"algorithm": "none"}})");
  const std::string not_a_dir = write(d, "file", "x");
  const CliRun bad = run_program(ABSORBER_OPT, "--bounds " + bounds + " --out " + not_a_dir + "/o --quiet");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("--out = " + not_a_dir + "/o: cannot be created"), std::string::npos) << bad.output;
  const CliRun r = run_program(ABSORBER_OPT, "--bounds " + bounds + " --out " + (d / "o").string() + " --quiet --no-report");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json o = nlohmann::json::parse(std::ifstream(d / "o" / "optimum.json"));
  EXPECT_EQ(o.at("in_other_model").at("optimum").at("status"), "failed");
  EXPECT_NE(o.at("in_other_model").at("optimum").at("reason").get<std::string>().find("free joints need"), std::string::npos);
  EXPECT_GT(o.at("optimum").at("attenuation_time_s").get<double>(), 0.0);
  fs::remove_all(d);
}

// Accepted inputs have bounded cost. Each limit is stated in the error, exit 2, and
// nothing runs: 4+ exact-model modes, a horizon past 1e4 s, a rod the optimiser calls impossible
// (absorber-sim and absorber-opt share the rule), a search of more than 1e6 evaluations.
TEST(Cli, UnboundedWorkIsRefusedWithTheLimit) {
  const fs::path d = temp_dir("limits");
  expect_bad("--model exact --modes 5", "--modes = 5: must be in [1, 3]");
  expect_bad("--scenario " + write(d, "m.json", R"({"model": "exact", "modes": 4})"), "/modes = 4: must be in [1, 3]");
  expect_bad("--scenario " + write(d, "t.json", R"({"simulation": {"t_end_s": 1e9}})"), "/simulation/t_end_s = 1e+09: must be in (0, 10000] s");
  expect_bad("--set rc3_m=1e-6", "must be longer than half the beam height");
  const std::string bounds = write(d, "b.json", R"({"scenario": {"model": "paper"},
    "variables": {"m3_kg": {"lower": 0.05, "upper": 0.3}, "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001},
                  "rc3_m": {"lower": 0.1, "upper": 0.5}, "r_m": {"lower": 0.2, "upper": 0.8}}})");
  const CliRun r = run_program(ABSORBER_OPT, "--bounds " + bounds + " --iterations 1000000 --out " + (d / "o").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("must be <= 1e+06 (every evaluation is kept"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "o" / "optimum.json"));
  fs::remove_all(d);
}

// --set changes what it names and nothing else. The impact speed leaves a disabled
// absorber disabled; a design value beside --no-absorber is a conflict, not silently dropped.
TEST(Cli, SetChangesOnlyWhatItNames) {
  const fs::path d = temp_dir("set");
  const std::string off = write(d, "off.json", R"({"absorber": {"enabled": false}, "simulation": {"t_end_s": 12}})");
  const CliRun r = run_cli("--scenario " + off + " --set speed_m_s=60 --quiet --out " + (d / "o").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "o" / "summary.json"));
  EXPECT_TRUE(j.at("design").is_null()) << j.at("design").dump();
  expect_bad("--no-absorber --set m3_kg=0.1", "--no-absorber = given: conflicts with --set m3_kg=0.1");
  fs::remove_all(d);
}

// --report with a large beta0 (10 beta0 outside (-pi, pi)) succeeds and says which
// point it left out, instead of failing after writing half the files with a beta0 never given.
TEST(Cli, ReportWithALargeBeta0LeavesThatPointOut) {
  const fs::path d = temp_dir("beta0");
  const std::string s = write(d, "s.json", R"({"simulation": {"t_end_s": 14}, "impact": {"speed_m_s": 60}})");
  const CliRun r = run_cli("--scenario " + s + " --set beta0_rad=0.5 --report --quiet --out " + (d / "o").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("beta0 = 5 rad (10 x the scenario's) is outside (-pi, pi): not simulated"), std::string::npos) << r.output;
  std::ifstream csv(d / "o" / "beta0_sensitivity.csv");
  std::string header, a, b, c;
  std::getline(csv, header);
  std::getline(csv, a);
  std::getline(csv, b);
  EXPECT_EQ(a.substr(0, 5), "0.05,");
  EXPECT_EQ(b.substr(0, 4), "0.5,");
  EXPECT_FALSE(std::getline(csv, c)) << c;
  EXPECT_TRUE(fs::exists(d / "o" / "report.html"));
  fs::remove_all(d);
}

// Messages say what is wrong in the user's terms. A number beyond double is bad input
// (exit 2), beta0 = 0 does not "engage", and a malformed optimum.json gives exit 2 naming the run
// and leaves no temporary directory behind.
TEST(Cli, MessagesForNumbersRestAndMalformedRuns) {
  const fs::path d = temp_dir("messages");
  expect_bad("--scenario " + write(d, "big.json", R"({"impact": {"speed_m_s": 1e400}})"), "a number is out of range");
  const CliRun rest = run_cli("--set beta0_rad=0 --set speed_m_s=60");
  EXPECT_EQ(rest.status, 0) << rest.output;
  EXPECT_NE(rest.output.find("exactly at rest (beta0 = 0; beta = 0 is invariant): it does NOT engage"), std::string::npos) << rest.output;
  EXPECT_EQ(rest.output.find("first exchange predicted 0 s"), std::string::npos) << rest.output;
  const fs::path run = d / "run";
  fs::create_directories(run);
  write(run, "optimum.json", R"({"model": "exact", "optimum": {"design": "not a design"}})");
  // A private TMPDIR: the report's temporary directory must be gone from it afterwards.
  const fs::path tmp = d / "tmp";
  fs::create_directories(tmp);
  const CliRun r = run_program("TMPDIR=" + tmp.string() + " " + ABSORBER_REPORT, run.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(run.string() + ": a file of the run does not have the expected form"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_empty(tmp));
  fs::remove_all(d);
}

// Each run owns what it writes. A simulation into an optimiser's directory removes the
// optimiser's files (its page would otherwise show the old optimum beside the new response); a run
// without an absorber removes the modal and beta0 files of the run before; manifest.json lists
// exactly the run files that are there.
TEST(CliOpt, OutputsOfTwoRunsNeverMix) {
  const fs::path d = temp_dir("mix");
  const std::string out = (d / "o").string();
  const CliRun opt = run_program(ABSORBER_OPT, "--bounds " + write(d, "b.json", small_bounds()) + " --quiet --no-report --out " + out);
  ASSERT_EQ(opt.status, 0) << opt.output;
  ASSERT_TRUE(fs::exists(d / "o" / "optimum.json"));
  const std::string s = write(d, "s.json", R"({"simulation": {"t_end_s": 12}, "impact": {"speed_m_s": 60}})");
  const CliRun sim = run_cli("--scenario " + s + " --quiet --out " + out);
  ASSERT_EQ(sim.status, 0) << sim.output;
  for (const char* f : {"optimum.json", "optimum.md", "evaluations.csv", "history.csv", "pareto.json"})
    EXPECT_FALSE(fs::exists(d / "o" / f)) << f;
  EXPECT_TRUE(fs::exists(d / "o" / "modal_amplitudes.csv"));
  const CliRun alone = run_cli("--scenario " + s + " --no-absorber --quiet --out " + out);
  ASSERT_EQ(alone.status, 0) << alone.output;
  EXPECT_FALSE(fs::exists(d / "o" / "modal_amplitudes.csv"));
  const nlohmann::json m = nlohmann::json::parse(std::ifstream(d / "o" / "manifest.json"));
  EXPECT_EQ(m.at("program"), "absorber-sim");
  std::vector<std::string> listed = m.at("files").get<std::vector<std::string>>(), present;
  for (const auto& e : fs::directory_iterator(d / "o"))
    if (e.path().filename() != "manifest.json") present.push_back(e.path().filename().string());
  std::sort(listed.begin(), listed.end());
  std::sort(present.begin(), present.end());
  EXPECT_EQ(listed, present);
  EXPECT_EQ(present, (std::vector<std::string>{"response.csv", "summary.json"}));
  fs::remove_all(d);
}

// ---- absorber-compare ----

TEST(CompareCli, BadInputExitsTwoWithTheFlagAndNothingWritten) {
  const fs::path d = temp_dir("compare");
  const std::string src = std::string(ABSORBER_SOURCE_DIR) + "/bounds/";
  const std::string files = " --rod " + src + "paper.json --tmd " + src + "tmd.json --nes " + src + "nes.json --tmd-end-stops " + src +
                            "tmd-end-stops.json";
  CliRun r = run_program(ABSORBER_COMPARE, "--rod " + (d / "missing.json").string() + " --out " + (d / "o").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--rod"), std::string::npos) << r.output;
  r = run_program(ABSORBER_COMPARE, files + " --mass -1 --out " + (d / "o").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("added_mass_kg must be > 0"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "o" / "comparison.json"));
  fs::remove_all(d);
}

// ---- absorber-landscape ----

TEST(LandscapeCli, BadFlagsExitTwoAndASmallGridWritesItsFiles) {
  const fs::path d = temp_dir("landscape");
  const std::string b = write(d, "b.json", small_bounds());
  const std::string out = " --out " + (d / "o").string();
  CliRun r = run_program(ABSORBER_LANDSCAPE, "--bounds " + b + " --vars m3_kg,k3_N_per_m3" + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--vars"), std::string::npos) << r.output;
  r = run_program(ABSORBER_LANDSCAPE, "--bounds " + b + " --vars m3_kg,r_m --grid 1" + out);
  EXPECT_EQ(r.status, 2) << r.output;
  r = run_program(ABSORBER_LANDSCAPE, "--bounds " + b + " --vars m3_kg,r_m --center " + b + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("/optimum/design"), std::string::npos) << r.output;
  {  // a variable the file fixes (lower == upper) is not an axis of a map
    std::string fixed = small_bounds();
    const std::string from = R"("lower": 0.05, "upper": 0.3)";
    fixed.replace(fixed.find(from), from.size(), R"("lower": 0.1, "upper": 0.1)");
    const std::string f = write(d, "fixed.json", fixed);
    r = run_program(ABSORBER_LANDSCAPE, "--bounds " + f + " --vars m3_kg,r_m" + out);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--vars = m3_kg,r_m: m3_kg is fixed by the bounds file"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(d / "o" / "landscape.csv"));
  r = run_program(ABSORBER_LANDSCAPE, "--bounds " + b + " --vars r_m,m3_kg --grid 2 --threads 2" + out);
  ASSERT_EQ(r.status, 0) << r.output;
  // 2 x 2 grid: a header, two rows of two, a blank line between them; every cell ran.
  std::ifstream in(d / "o" / "landscape.csv");
  std::string line;
  int rows = 0, blank = 0;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("m3_kg,r_m,status,attenuation_time_s", 0), 0u) << line;
  while (std::getline(in, line)) {
    if (line.empty()) ++blank;
    else {
      ++rows;
      EXPECT_NE(line.find(",exact,"), std::string::npos) << line;
      EXPECT_EQ(line.find("nan"), std::string::npos) << line;
    }
  }
  EXPECT_EQ(rows, 4);
  EXPECT_EQ(blank, 1);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "o" / "landscape.json"));
  EXPECT_EQ(j.at("grid").at("failed_or_rejected"), 0);
  EXPECT_EQ(j.at("local_robustness").at("neighbours"), 24);
  EXPECT_TRUE(fs::exists(d / "o" / "report.html"));
  // Progress off a terminal: each phase's last line counts its runs, the runs added up across
  // phases (the grid's 2 x 2; the scans' points, scans.csv's rows; the centre and its 24
  // neighbours), and no objective is claimed for runs that have none.
  long scan_points = 0;
  {
    std::ifstream sc(d / "o" / "scans.csv");
    for (std::string row; std::getline(sc, row);) scan_points += row.empty() ? 0 : 1;
    --scan_points;  // the header
  }
  ASSERT_GT(scan_points, 0);
  EXPECT_NE(r.output.find("map 4/4: 4 evaluations"), std::string::npos) << r.output;
  const std::string scans = "scans " + std::to_string(scan_points) + "/" + std::to_string(scan_points) + ": " +
                            std::to_string(4 + scan_points) + " evaluations";
  EXPECT_NE(r.output.find(scans), std::string::npos) << scans << "\n" << r.output;
  EXPECT_NE(r.output.find("neighbours 25/25: " + std::to_string(4 + scan_points + 25) + " evaluations"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("best t_a"), std::string::npos) << r.output;
  fs::remove_all(d);
}

TEST(CliOpt, NothingFeasibleExitsThreeWithTheReason) {
  // Constraints no design in the box can meet (an added-mass limit below m3's lower
  // bound) end with status 3 and the message, the files written for inspection.
  const fs::path d = temp_dir("infeasible");
  std::string b = small_bounds();
  b.insert(b.rfind('}'), R"(, "constraints": {"max_added_mass_kg": 0.01})");
  const CliRun r = run_opt("--bounds " + write(d, "b.json", b) + " --quiet --no-report --out " + (d / "o").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("nothing feasible was found"), std::string::npos) << r.output;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "o" / "optimum.json"));
  EXPECT_FALSE(j.at("constraints").at("optimum_feasible").get<bool>());
  EXPECT_GT(j.at("constraints").at("optimum_violations").at("max_added_mass_kg").get<double>(), 0.0);
  const CliRun bad = run_opt("--bounds " + write(d, "c.json", small_bounds().insert(small_bounds().rfind('}'), R"(, "constraints": {"max_abs_beta_rad": -1})")) +
                             " --quiet --out " + (d / "p").string());
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("/constraints/max_abs_beta_rad"), std::string::npos) << bad.output;
  fs::remove_all(d);
}

TEST(CliOpt, CheckpointThenResumeGivesTheSameOptimum) {
  // --checkpoint writes the state after every iteration; --resume from the file the
  // run left gives the uninterrupted run's optimum.json (timings aside). Bad uses exit 2.
  const fs::path d = temp_dir("checkpoint");
  const std::string b = write(d, "b.json", small_bounds());
  const std::string cp = (d / "state.json").string();
  const CliRun a = run_opt("--bounds " + b + " --quiet --no-report --checkpoint " + cp + " --out " + (d / "a").string());
  ASSERT_EQ(a.status, 0) << a.output;
  ASSERT_TRUE(fs::exists(cp));
  const CliRun r = run_opt("--bounds " + b + " --quiet --no-report --resume " + cp + " --out " + (d / "r").string());
  ASSERT_EQ(r.status, 0) << r.output;
  auto optimum = [&](const char* dir) {
    nlohmann::json j = nlohmann::json::parse(std::ifstream(d / dir / "optimum.json"));
    j.erase("wall_time_s");
    return j;
  };
  EXPECT_EQ(optimum("a"), optimum("r"));
  const CliRun other = run_opt("--bounds " + b + " --quiet --no-report --seed 9 --resume " + cp + " --out " + (d / "s").string());
  EXPECT_EQ(other.status, 2) << other.output;
  EXPECT_NE(other.output.find("--resume"), std::string::npos) << other.output;
  const CliRun missing = run_opt("--bounds " + b + " --quiet --resume " + (d / "none.json").string() + " --out " + (d / "t").string());
  EXPECT_EQ(missing.status, 2) << missing.output;
  fs::remove_all(d);
}

TEST(CliOpt, CtrlCLeavesACheckpointThatResumesToTheUninterruptedResult) {
  // Interrupted after iteration 2 of 5, the checkpoint holds the last complete
  // iteration; --resume from it ends with the uninterrupted run's optimum.json (timings aside).
  const fs::path d = temp_dir("sigint-resume");
  const std::string file = write(d, "b.json", small_bounds().replace(small_bounds().find("\"iterations\": 2"), 15,
                                                                      "\"iterations\": 5"));
  const std::string cp = (d / "state.json").string();
  const Interrupted run = run_and_interrupt(
      {"--bounds", file, "--threads", "1", "--out", (d / "i").string(), "--no-report", "--checkpoint", cp}, "pso 2/5");
  ASSERT_TRUE(run.signalled) << run.text;
  ASSERT_TRUE(WIFEXITED(run.status)) << run.text;
  ASSERT_EQ(WEXITSTATUS(run.status), 130) << run.text;
  const nlohmann::json state = nlohmann::json::parse(std::ifstream(cp)).at("state");  // beside its checksum
  EXPECT_GE(state.at("pso").at("iteration").get<int>(), 2);
  EXPECT_LT(state.at("pso").at("iteration").get<int>(), 5);
  const CliRun resumed = run_opt("--bounds " + file + " --threads 1 --quiet --no-report --resume " + cp + " --out " + (d / "r").string());
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  const CliRun whole = run_opt("--bounds " + file + " --threads 1 --quiet --no-report --out " + (d / "w").string());
  ASSERT_EQ(whole.status, 0) << whole.output;
  auto optimum = [&](const char* dir) {
    nlohmann::json j = nlohmann::json::parse(std::ifstream(d / dir / "optimum.json"));
    j.erase("wall_time_s");
    return j;
  };
  EXPECT_EQ(optimum("r"), optimum("w"));
  fs::remove_all(d);
}
