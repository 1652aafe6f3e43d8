#pragma once
// report.html: one self-contained page per run (no network; docs/report.md): the answer first
// (a summary card), the response with and without the absorber, the fronts linked to their
// designs' responses, the search, the tables. Its interactive figures are drawn in the browser by
// the inlined chart library; gnuplot (Debian gnuplot-nox, called as a program) draws the print
// versions of the figures on request, and the page's images when the program was built without
// the chart library (where gnuplot is missing too the page says so; the data stay in the CSVs).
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

struct ReportOptions {
  std::string gnuplot = "gnuplot";
  // "svg", "pdf" or "png": also the page's figures at print quality, by gnuplot, in DIR/figures/.
  std::string export_format;
};
ReportOutcome write_report(const std::string& dir, const ReportOptions& options);

}  // namespace absorber
