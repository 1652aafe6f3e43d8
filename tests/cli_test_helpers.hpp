#pragma once
// What the command-line tests share: running a program as a user would (stdout + stderr, exit
// status), scratch directories and files, and the check of one bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

struct CliRun {
  int status;
  std::string output;  // stdout + stderr
};

inline CliRun run_program(const std::string& program, const std::string& args) {
  const std::string cmd = program + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}
inline CliRun run_cli(const std::string& args) { return run_program(ABSORBER_SIM, args); }

inline fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("absorber-cli-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline std::string write(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

inline void expect_bad(const std::string& args, const std::string& message) {
  const fs::path out = temp_dir("bad");
  const CliRun r = run_cli(args + " --out " + (out / "o").string());
  EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
  EXPECT_FALSE(fs::exists(out / "o" / "summary.json")) << args;
  EXPECT_FALSE(fs::exists(out / "o" / "response.csv")) << args;
  fs::remove_all(out);
}

// absorber-compare refusing a flag: exit 2, the message, no comparison.json. (Run from the source
// tree, where it finds its bounds files.)
inline void expect_compare_refuses(const std::string& args, const std::string& message) {
  const fs::path d = temp_dir("compare-bad");
  const CliRun r = run_program("cd " + std::string(ABSORBER_SOURCE_DIR) + " && " + ABSORBER_COMPARE, args + " --quiet --out " + (d / "o").string());
  EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
  EXPECT_FALSE(fs::exists(d / "o" / "comparison.json")) << args;
  fs::remove_all(d);
}
