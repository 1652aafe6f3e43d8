#include "core/atomic_file.hpp"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace absorber {

void ensure_directory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory " + dir + ": " + ec.message());
}

namespace {
// The text to the file descriptor, every byte or an error naming the system's reason (a full disk,
// a file size limit: ulimit -f, with SIGXFSZ ignored by the program).
void write_all(int fd, const std::string& text, const std::string& name) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("cannot write " + name + ": " + std::strerror(n < 0 ? errno : ENOSPC));
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}
// The directory holding `path` flushed to disk: a rename in it is on disk only then.
void sync_directory_of(const std::string& path) {
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open directory " + dir.string() + ": " + std::strerror(errno));
  const int rc = ::fsync(fd), e = errno;
  ::close(fd);
  // EINVAL: a file system that cannot flush a directory (its renames are as durable as it gets).
  if (rc != 0 && e != EINVAL) throw std::runtime_error("cannot flush directory " + dir.string() + ": " + std::strerror(e));
}
}  // namespace

void rename_durably(const std::string& from, const std::string& to) {
  std::error_code ec;
  std::filesystem::rename(from, to, ec);
  if (ec) throw std::runtime_error("cannot rename " + from + " to " + to + ": " + ec.message());
  sync_directory_of(to);
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write, bool durable) {
  std::ostringstream text;
  write(text);
  write_text_atomically(path, text.str(), durable);
}

void write_text_atomically(const std::string& path, const std::string& text, bool durable) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
  try {
    write_all(fd, text, tmp);
    // A checkpoint must be on disk before it replaces the last one (a crash of the machine too).
    if (durable && ::fsync(fd) != 0) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
    if (::close(fd) != 0) {
      const int e = errno;
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(e));
    }
  } catch (...) {
    ::close(fd);
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + ec.message());
  }
  if (durable) sync_directory_of(path);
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
