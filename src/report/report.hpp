#pragma once
// report.html: one self-contained page per run (figures embedded as PNG data, no network) with
// the inputs, the results, the figures of the paper's Sec 8 and the reproduction table.
// Figures are drawn by gnuplot (Debian gnuplot-nox), called as a program; where it is missing the
// page says so and how to install it, and the data stay in the run's CSV files.
#include <optional>
#include <string>
#include <vector>

#include "analysis/report_runs.hpp"

namespace absorber {

// Writes the files a report draws beyond the run's own (analysis/report_runs.hpp computes them):
// response_uncontrolled.csv, response.csv, modal_amplitudes.csv, modal_amplitudes_undamped.csv,
// beta0_sensitivity.csv. A failed run leaves its file out; the failures are returned and kept in
// DIR/report_notes.json, which the page lists.
std::vector<std::string> write_report_data(const std::string& dir, const ReportRuns& runs);

struct ReportOutcome {
  int figures = 0;             // images in the page
  bool gnuplot_found = false;  // false: the page lists the figures it could not draw
  std::string note;            // what a person should know (missing tool, missing files)
};

// Builds DIR/report.html from the files of an earlier absorber-sim or absorber-opt run in DIR
// (summary.json or optimum.json, and the CSV files), without simulating; includes
// DIR/reproduction.json when present. `gnuplot` names the program (found on PATH). Throws
// InputError when DIR holds no run.
ReportOutcome write_report(const std::string& dir, const std::string& gnuplot = "gnuplot");

}  // namespace absorber
