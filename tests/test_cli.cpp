// absorber-sim as a user runs it: exit status 2 and one message for each class of bad input,
// no output file left behind; a good run writes summary.json (with the keys README.md lists)
// and response.csv.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int status;
  std::string output;  // stdout + stderr
};

CliRun run_cli(const std::string& args) {
  const std::string cmd = std::string(ABSORBER_SIM) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("absorber-cli-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string write(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

void expect_bad(const std::string& args, const std::string& message) {
  const fs::path out = temp_dir("bad");
  const CliRun r = run_cli(args + " --out " + (out / "o").string());
  EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
  EXPECT_FALSE(fs::exists(out / "o" / "summary.json")) << args;
  EXPECT_FALSE(fs::exists(out / "o" / "response.csv")) << args;
  fs::remove_all(out);
}

}  // namespace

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
  fs::remove_all(d);
}

TEST(Cli, GoodRunWritesSummaryAndResponse) {
  const fs::path d = temp_dir("good");
  const std::string scenario = write(d, "s.json", R"({"simulation": {"t_end_s": 12}, "metrics": {"residual_window_s": 1}})");
  const CliRun r = run_cli("--scenario " + scenario + " --set m3_kg=0.0507 --set c2=0.0009 --set rc3_m=0.1031 --set r_m=0.6013 --out " +
                    (d / "o").string());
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
