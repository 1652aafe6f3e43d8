#include "report/atomic_file.hpp"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace absorber {

void ensure_directory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory " + dir + ": " + ec.message());
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    write(out);
    out.flush();
    if (!out) throw std::runtime_error("write to " + tmp + " failed");
    out.close();
    std::filesystem::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

const std::vector<std::string>& run_file_names() {
  static const std::vector<std::string> names{
      "summary.json",      "response.csv",    "response_uncontrolled.csv", "modal_amplitudes.csv",
      "modal_amplitudes_undamped.csv",         "beta0_sensitivity.csv",     "report.html",
      "report_notes.json", "optimum.json",    "optimum.md",                "history.csv",
      "evaluations.csv",   "pareto.csv",      "pareto.json",               "final_swarm.csv",
      "reproduction.json", "reproduction.md", "manifest.json",             "scans.csv",
      "linked_responses.json", "restarts.csv"};
  return names;
}

void start_run_directory(const std::string& dir) {
  ensure_directory(dir);
  for (const std::string& n : run_file_names()) {
    std::error_code ec;
    std::filesystem::remove(std::filesystem::path(dir) / n, ec);
    if (ec) throw std::runtime_error("cannot remove the earlier run's " + n + " in " + dir + ": " + ec.message());
  }
}

void write_run_manifest(const std::string& dir, const std::string& program) {
  const std::filesystem::path d(dir), m = d / "manifest.json";
  std::string who = program;
  if (who.empty() && std::filesystem::exists(m)) {
    try {
      std::ifstream in(m);
      who = nlohmann::json::parse(in).at("program").get<std::string>();
    } catch (const std::exception&) {
      who.clear();
    }
  }
  nlohmann::json j;
  j["program"] = who.empty() ? "unknown" : who;
  j["files"] = nlohmann::json::array();
  for (const std::string& n : run_file_names())
    if (n != "manifest.json" && std::filesystem::exists(d / n)) j["files"].push_back(n);
  write_file_atomically(m.string(), [&](std::ostream& o) { o << j.dump(2) << "\n"; });
}

}  // namespace absorber
