// libFuzzer target: absorber-report's readers. The first byte picks the file the rest
// becomes (O: optimum.json, S: summary.json, R: reproduction.json beside a small summary.json) in
// a run directory of its own; write_report builds the page from it without gnuplot. Any bytes: a
// page or an exception, never a crash, a leak or undefined behaviour.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "report/report.hpp"

namespace fs = std::filesystem;

namespace {
// The run directory, removed when the fuzzer exits (libFuzzer ends with exit(), which runs static
// destructors): a fuzz run leaves nothing behind in the temporary directory.
struct RunDirectory {
  fs::path path = fs::temp_directory_path() / ("absorber-fuzz-report-" + std::to_string(::getpid()));
  ~RunDirectory() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const RunDirectory run;
  const fs::path& dir = run.path;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const char which = static_cast<char>(data[0]);
  const std::string body(reinterpret_cast<const char*>(data + 1), size - 1);
  const char* name = which == 'O' ? "optimum.json" : which == 'R' ? "reproduction.json" : "summary.json";
  std::ofstream(dir / name, std::ios::binary) << body;
  if (which == 'R') std::ofstream(dir / "summary.json") << R"({"model": "paper"})";
  try {
    (void)absorber::write_report(dir.string(), "/nonexistent/gnuplot");
  } catch (const std::exception&) {
  }
  return 0;
}
