// The checkpoint's cost over a real run: every state a search hands its checkpoint is written
// twice, the whole file every time (one file rewritten, as before the journal) and through
// CheckpointWriter (the new evaluations appended to the journal, the snapshot replaced), both
// durably (fsync) in the same directory; bytes written and seconds for each, per write and in all.
// The journal's state read back is checked against the last state (a wrong benchmark stops).
// usage: bench_checkpoint_run --bounds FILE [--iterations N] [--threads T] [--dir DIR]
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

namespace {
struct Cost {
  std::vector<double> bytes, seconds;
  void add(double b, double s) {
    bytes.push_back(b);
    seconds.push_back(s);
  }
  double total(const std::vector<double>& v) const {
    double t = 0;
    for (double x : v) t += x;
    return t;
  }
};

void print(const char* name, const Cost& c) {
  const double n = static_cast<double>(c.bytes.size());
  std::printf("%-28s %6zu %14.0f %12.0f %12.0f %10.3f %10.2f\n", name, c.bytes.size(), c.total(c.bytes), c.total(c.bytes) / n,
              *std::max_element(c.bytes.begin(), c.bytes.end()), c.total(c.seconds), 1e3 * *std::max_element(c.seconds.begin(), c.seconds.end()));
}
}  // namespace

int main(int argc, char** argv) {
  std::string bounds, dir = std::filesystem::temp_directory_path().string();
  int iterations = 0, threads = 2;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--bounds")) bounds = argv[i + 1];
    if (!std::strcmp(argv[i], "--iterations")) iterations = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--dir")) dir = argv[i + 1];
  }
  if (bounds.empty()) {
    std::fprintf(stderr, "usage: bench_checkpoint_run --bounds FILE [--iterations N] [--threads T] [--dir DIR]\n");
    return 2;
  }
  OptimizeProblem p = read_bounds_file(bounds);
  OptimizeOptions& o = p.options;
  if (iterations > 0) o.pso.iterations = iterations;
  o.threads = threads;
  o.companion_runs = false;  // the search's checkpoints only
  const Model model = build_model(p.scenario);
  const std::string stem = dir + "/bench-checkpoint-run-" + std::to_string(::getpid());
  const std::string whole = stem + "-whole.json", journaled = stem + "-journal.json";
  CheckpointWriter writer(journaled);
  Cost before, after;
  nlohmann::json last;
  o.checkpoint = [&](const nlohmann::json& state) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string text = checkpoint_file_text(state);
    write_text_atomically(whole, text, true);
    const auto t1 = std::chrono::steady_clock::now();
    const std::size_t b0 = writer.bytes_written();
    writer.write(state);
    const auto t2 = std::chrono::steady_clock::now();
    before.add(static_cast<double>(text.size()), std::chrono::duration<double>(t1 - t0).count());
    after.add(static_cast<double>(writer.bytes_written() - b0), std::chrono::duration<double>(t2 - t1).count());
    last = state;
  };
  const OptimizeSummary s = optimize(model, o);
  const bool same = read_checkpoint_file(journaled) == nlohmann::json::parse(checkpoint_file_text(last)).at("state");
  std::printf("%s: %d iterations of %d designs, %zu evaluations, %zu checkpoints; files at the end: whole %ju bytes, "
              "snapshot %ju + journal %ju bytes; journal read back = last state: %s; compactions %d\n",
              bounds.c_str(), o.pso.iterations, o.pso.swarm_size, s.evaluations.size(), before.bytes.size(),
              static_cast<std::uintmax_t>(std::filesystem::file_size(whole)), static_cast<std::uintmax_t>(std::filesystem::file_size(journaled)),
              static_cast<std::uintmax_t>(std::filesystem::file_size(checkpoint_journal_path(journaled))), same ? "yes" : "NO",
              writer.compactions());
  std::printf("%-28s %6s %14s %12s %12s %10s %10s\n", "writer", "writes", "bytes_total", "bytes/write", "max_bytes", "seconds", "max_ms");
  print("whole file each iteration", before);
  print("snapshot + journal", after);
  for (const std::string& f : {whole, journaled, checkpoint_journal_path(journaled)}) std::filesystem::remove(f);
  return same ? 0 : 1;
}
