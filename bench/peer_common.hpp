#pragma once
// What the peer benchmarks (bench_pagmo, bench_mopso_pagmo, bench_mopso_suite) share: their
// command line, wall time and the median over seeds.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace absorber::bench {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The command line: "--name value" pairs from `valued` and bare `switches`. An unknown flag or a
// missing value leaves ok() false after a message on stderr (the program then exits 2).
class Flags {
 public:
  Flags(int argc, char** argv, const char* program, const std::vector<std::string>& valued, const std::vector<std::string>& switches) {
    auto listed = [](const std::vector<std::string>& v, const std::string& a) { return std::find(v.begin(), v.end(), a) != v.end(); };
    for (int i = 1; i < argc && ok_; ++i) {
      const std::string a = argv[i];
      if (listed(switches, a)) values_[a] = "";
      else if (!listed(valued, a)) ok_ = fail(program, ("unknown flag " + a).c_str());
      else if (i + 1 >= argc) ok_ = fail(program, (a + " needs a value").c_str());
      else values_[a] = argv[++i];
    }
  }
  bool ok() const { return ok_; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string text(const std::string& name, const std::string& fallback) const { return has(name) ? values_.at(name) : fallback; }
  double number(const std::string& name, double fallback) const { return has(name) ? std::atof(values_.at(name).c_str()) : fallback; }
  int integer(const std::string& name, int fallback) const { return has(name) ? std::atoi(values_.at(name).c_str()) : fallback; }

 private:
  static bool fail(const char* program, const char* why) {
    std::fprintf(stderr, "%s: %s\n", program, why);
    return false;
  }
  bool ok_ = true;
  std::map<std::string, std::string> values_;
};

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace absorber::bench
