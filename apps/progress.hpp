#pragma once
// The command-line programs' progress on stderr (absorber-opt, absorber-landscape, absorber-compare).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "absorber/search/optimize.hpp"

namespace absorber::cli {

// Progress on stderr, per phase (absorber-opt: pso, polish, mopso, companion; absorber-landscape
// and absorber-compare: their runs): a bar redrawn in place on a terminal, its ETA from this
// phase's own pace; otherwise a line per search iteration or companion step, and for a phase of
// single runs (the polish, a map's runs) a line when it starts, at most one every kLineSeconds,
// and its last. "best" is the best so far; a phase of runs with no objective (best_objective_s
// NaN) shows none.
class Progress {
 public:
  static constexpr double kLineSeconds = 2.0;
  Progress(bool quiet) : quiet_(quiet), tty_(::isatty(2) != 0) {}
  void operator()(const OptimizeProgress& p) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    const std::string key = p.phase + "#" + std::to_string(p.restart);  // each restart's phases are new phases
    const bool new_phase = key != last_phase_;
    if (new_phase) {
      phase_start_ = now;
      phase_first_ = p.iteration;
      last_line_ = {};
    }
    const double t = std::chrono::duration<double>(now - phase_start_).count();
    const double all = std::chrono::duration<double>(now - start_).count();
    const double rate = all > 0 ? p.evaluations / all : 0.0;
    const double done = p.iterations > 0 ? std::min(1.0, static_cast<double>(p.iteration) / p.iterations) : 1.0;
    // The pace of this phase's steps so far (its first step is where it started timing).
    const int steps = p.iteration - phase_first_;
    const double eta = steps > 0 ? t / steps * std::max(0, p.iterations - p.iteration) : -1.0;
    char line[256];
    // The multi-objective search reports the archive's hypervolume, the others the best objective.
    const bool multi = p.phase == "mopso";
    const char* measure = multi ? "hypervolume" : p.phase == "companion" ? "optimum t_a" : "best t_a";
    const bool has_best = !std::isnan(p.best_objective_s);
    // A restarted search's phases carry the restart (its best is that restart's own).
    const std::string phase = p.restarts > 1 ? p.phase + " " + std::to_string(p.restart + 1) + "/" + std::to_string(p.restarts) : p.phase;
    const char* unit = multi ? "" : " s";
    if (tty_) {
      if (new_phase && !last_phase_.empty()) std::cerr << "\n";
      const int width = 24, filled = static_cast<int>(done * width + 0.5);
      std::string bar(static_cast<std::size_t>(filled), '#');
      bar.resize(width, '.');
      char eta_text[32] = "?";
      if (eta >= 0 && (eta >= 0.5 || p.iteration >= p.iterations)) std::snprintf(eta_text, sizeof eta_text, "%.0f s", eta);
      char best[64] = "";
      if (has_best) std::snprintf(best, sizeof best, "  %s %.4g%s", measure, p.best_objective_s, unit);
      std::snprintf(line, sizeof line, "\r%-9s [%s] %d/%d%s  %.1f eval/s  ETA %s   ", phase.c_str(), bar.c_str(), p.iteration,
                    p.iterations, best, rate, eta_text);
      std::cerr << line << std::flush;
    } else {
      // A search iteration is a batch: a line each. A polish step is one evaluation: a line when
      // the phase starts, at most one every kLineSeconds, and its last.
      const bool per_evaluation = !has_best || (p.phase.size() >= 6 && p.phase.compare(p.phase.size() - 6, 6, "polish") == 0);
      const bool last = p.iteration >= p.iterations;
      if (!per_evaluation || new_phase || last || std::chrono::duration<double>(now - last_line_).count() >= kLineSeconds) {
        char best[64] = "";
        if (has_best) std::snprintf(best, sizeof best, " %s %.6g%s,", measure, p.best_objective_s, unit);
        std::snprintf(line, sizeof line, "%s %d/%d:%s %ld evaluations, %.1f eval/s\n", phase.c_str(), p.iteration, p.iterations, best,
                      p.evaluations, rate);
        std::cerr << line;
        last_line_ = now;
      }
    }
    last_phase_ = key;
  }
  void finish() {
    if (!quiet_ && tty_) std::cerr << "\n";
  }

 private:
  bool quiet_, tty_;
  std::string last_phase_;
  int phase_first_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), phase_start_ = start_, last_line_{};
};

}  // namespace absorber::cli
