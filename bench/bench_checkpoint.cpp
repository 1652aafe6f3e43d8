// The checkpoint's cost as the run grows: its size and the time to serialise and write it (to a
// temporary file, flushed to disk, renamed) for N evaluations. Every search iteration rewrites the
// whole file, so a run of I iterations of S designs writes sum_i S i evaluations: quadratic in the
// run. The states are a real small search's, its evaluations repeated to N (their size per
// evaluation is the real one). usage: bench_checkpoint [--dir DIR] [--repeat R]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "absorber/analysis/calibration.hpp"
#include "absorber/search/checkpoint.hpp"
#include "absorber/search/optimize.hpp"
#include "core/atomic_file.hpp"

using namespace absorber;

int main(int argc, char** argv) {
  std::string dir = std::filesystem::temp_directory_path().string();
  int repeat = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--dir")) dir = argv[i + 1];
    if (!std::strcmp(argv[i], "--repeat")) repeat = std::max(1, std::atoi(argv[i + 1]));
  }
  Scenario s;
  s.impact.target_peak_m = 0.0881;
  s.simulation.t_end_s = 30.0;
  const Model model = build_model(s);
  OptimizeOptions o;
  o.pso.swarm_size = 8;
  o.pso.iterations = 1;
  o.polish.max_evaluations = 1;
  o.companion_runs = false;
  o.threads = 2;
  nlohmann::json state;
  o.checkpoint = [&](const nlohmann::json& j) { state = j; };
  optimize(model, o);
  const nlohmann::json evaluations = state.at("evaluations");
  const std::string path = dir + "/bench-checkpoint-" + std::to_string(::getpid()) + ".json";
  std::printf("%8s %12s %10s %14s %12s\n", "evals", "bytes", "bytes/eval", "serialise_ms", "write_ms");
  for (std::size_t n : {100u, 200u, 400u, 800u, 1600u, 3200u}) {
    nlohmann::json j = state;
    j["evaluations"] = nlohmann::json::array();
    for (std::size_t k = 0; k < n; ++k) j["evaluations"].push_back(evaluations[k % evaluations.size()]);
    std::vector<double> ser, wr;
    std::size_t bytes = 0;
    for (int r = 0; r < repeat; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::string text = checkpoint_file_text(j);
      const auto t1 = std::chrono::steady_clock::now();
      write_text_atomically(path, text, true);
      const auto t2 = std::chrono::steady_clock::now();
      bytes = text.size();
      ser.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      wr.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    }
    std::sort(ser.begin(), ser.end());
    std::sort(wr.begin(), wr.end());
    std::printf("%8zu %12zu %10.0f %14.2f %12.2f\n", n, bytes, static_cast<double>(bytes) / n, ser[ser.size() / 2], wr[wr.size() / 2]);
  }
  std::filesystem::remove(path);
  return 0;
}
