// absorber-sim's default, its decimated response.csv and bounds files found by name, as a user
// runs them. References in each test.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_test_helpers.hpp"

// The one default: plain absorber-sim runs the main job's scenario (exact model, impact calibrated to
// 0.0881 m; test_scenario checks it is bounds/paper.json's to the bit) with the Sec 8 absorber,
// which engages: the rod swings by more than 1 rad (from beta0 = 1e-3 rad). The impact is stated as
// an impulse; that impulse, given back as impulse_N_s, reproduces the run (to 1e-9: the speed
// I / m is the calibrated one to rounding).
TEST(Cli, DefaultRunIsTheMainJobsScenarioAndItsImpulseReproducesIt) {
  const fs::path d = temp_dir("default");
  const CliRun r = run_cli("--out " + (d / "o").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("impact equivalents: an impulse of"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(d / "o" / "summary.json"));
  EXPECT_EQ(j["model"], "exact");
  EXPECT_EQ(j["scenario_input"]["impact"]["target_peak_m"].get<double>(), 0.0881);
  EXPECT_GT(j["max_abs_beta_rad"].get<double>(), 1.0);
  const double impulse = j["impact"]["impulse_N_s"].get<double>();
  EXPECT_LE(std::abs(impulse - 0.05 * j["impact_speed_m_s"].get<double>()), 1e-15 * impulse);
  EXPECT_LE(std::abs(j["impact"]["tool_speed_m_s"].get<double>() - impulse / 2.0), 1e-15 * impulse);
  const CliRun again = run_cli("--set impact.impulse_N_s=" + j["impact"]["impulse_N_s"].dump() + " --out " + (d / "i").string());
  ASSERT_EQ(again.status, 0) << again.output;
  const auto k = nlohmann::json::parse(std::ifstream(d / "i" / "summary.json"));
  EXPECT_EQ(k["impact"]["given_as"], "impulse_N_s");
  for (const char* key : {"peak_endpoint_deflection_m", "attenuation_time_s", "residual_deflection_m", "max_abs_beta_rad"})
    EXPECT_NEAR(k[key].get<double>(), j[key].get<double>(), 1e-9 * std::abs(j[key].get<double>())) << key;
  fs::remove_all(d);
}

// response.csv is decimated by default: per 20 ms window the samples of the smallest and largest
// endpoint deflection and of the largest |beta| (and the first and last sample), so at most 3 rows
// a window, and the extremes of delta and beta are the full record's exactly (tolerance 0, by the
// rule); --record full keeps every sample (32 a link period).
TEST(Cli, ResponseIsDecimatedKeepingThePeaks) {
  const fs::path d = temp_dir("decimate");
  const std::string scenario = write(d, "s.json", R"({"simulation": {"t_end_s": 12}, "impact": {"speed_m_s": 300}})");
  ASSERT_EQ(run_cli("--scenario " + scenario + " --quiet --out " + (d / "dec").string()).status, 0);
  ASSERT_EQ(run_cli("--scenario " + scenario + " --quiet --record full --out " + (d / "full").string()).status, 0);
  struct Csv {
    long rows = 0;
    double max_delta = 0, min_delta = 0, max_abs_beta = 0;
  };
  auto read = [](const fs::path& f) {
    std::ifstream in(f);
    std::string line;
    std::getline(in, line);
    Csv c;
    while (std::getline(in, line)) {
      double v[6];
      std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]);
      c.max_delta = c.rows ? std::max(c.max_delta, v[1]) : v[1];
      c.min_delta = c.rows ? std::min(c.min_delta, v[1]) : v[1];
      c.max_abs_beta = std::max(c.max_abs_beta, std::abs(v[3]));
      ++c.rows;
    }
    return c;
  };
  const Csv dec = read(d / "dec" / "response.csv"), full = read(d / "full" / "response.csv");
  EXPECT_GT(full.rows, 12 * 32 * 30);  // 32 samples a ~27.7 ms period
  EXPECT_LE(dec.rows, 3 * static_cast<long>(std::ceil(12.0 / 0.02)) + 2);
  EXPECT_GT(dec.rows, static_cast<long>(12.0 / 0.02));  // at least one a window
  EXPECT_EQ(dec.max_delta, full.max_delta);
  EXPECT_EQ(dec.min_delta, full.min_delta);
  EXPECT_EQ(dec.max_abs_beta, full.max_abs_beta);
  EXPECT_GT(full.max_abs_beta, 0.0);
  fs::remove_all(d);
}

// Bounds files by name from any directory: a bare name not in the working directory is the
// installed (or, for a build tree, the source tree's) bounds file; a name found nowhere is exit 2
// naming where it looked.
TEST(Cli, BoundsFileByNameFromAnyDirectory) {
  const fs::path d = temp_dir("anywhere");
  const std::string cd = "cd " + d.string() + " && ";
  const CliRun r = run_program(cd + ABSORBER_OPT, "--bounds paper.json --iterations 1000000 --out o");
  EXPECT_EQ(r.status, 2) << r.output;  // read and checked: the bound on the work is paper.json's swarm times this
  EXPECT_NE(r.output.find("must be <= 1e+06"), std::string::npos) << r.output;
  const CliRun missing = run_program(cd + ABSORBER_OPT, "--bounds no-such-bounds.json --out o");
  EXPECT_EQ(missing.status, 2) << missing.output;
  EXPECT_NE(missing.output.find("no-such-bounds.json: no such file (looked in " + (d / "no-such-bounds.json").string()),
            std::string::npos) << missing.output;
  EXPECT_NE(missing.output.find("share/absorber/bounds/no-such-bounds.json"), std::string::npos) << missing.output;
  const CliRun sim = run_program(cd + ABSORBER_SIM, "--bounds bounds/tmd.json --no-absorber --set simulation.t_end_s=12 --quiet --out o");
  EXPECT_EQ(sim.status, 0) << sim.output;
  EXPECT_TRUE(fs::exists(d / "o" / "summary.json"));
  fs::remove_all(d);
}

