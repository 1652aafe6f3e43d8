#pragma once
// What the command-line programs share: loading a scenario from the flags, and turning errors
// into exit statuses (2: bad input, 1: a run that failed).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <functional>
#include <string>
#include <vector>

#include "absorber/dynamics/simulate.hpp"
#include "absorber/model/scenario.hpp"

namespace absorber::cli {

inline constexpr int kExitBadInput = 2;
inline constexpr int kExitRunFailed = 1;

struct ScenarioSource {
  std::string scenario_file;  // --scenario
  std::string bounds_file;    // --bounds: its "scenario" member
  std::vector<std::string> overrides;  // --set
  bool no_absorber = false;
  std::string model;  // --model paper|exact (empty: the file's)
  int modes = 0;      // --modes N (0: the file's)
};

// --model / --modes on a scenario. Throws InputError naming the flag.
void apply_model_flags(Scenario& s, const std::string& model, int modes);

// The embedded default, a scenario file, or the scenario of a bounds file; then --set and
// --no-absorber. Throws InputError.
Scenario load_scenario(const ScenarioSource& src);

// A bounds file as a flag names it: the path itself when it exists or names a directory; a bare
// name (paper.json, or bounds/paper.json) that is not there is looked up in the installed bounds
// (<prefix>/share/absorber/bounds beside the program, then the configured prefix's), then in the
// source tree's bounds/ (the programs of a build tree). Returns the path to read, or "" with
// `looked_in` listing every place tried.
std::string find_bounds_file(const std::string& given, std::string* looked_in = nullptr);

// Parses the command line; returns the exit status to leave with (help: 0, a bad flag: 2), or
// -1 to go on. --bounds, --rod, --tmd and --nes go through find_bounds_file: a name found nowhere
// is a bad flag naming where it looked.
int parse_command_line(CLI::App& app, const std::string& program, int argc, char** argv);

// Computes the reproduction table into DIR/reproduction.json and DIR/reproduction.md.
void write_reproduction(const std::string& dir, int threads);
// The same files from a table already computed (run_reproduction()).
void write_reproduction(const std::string& dir, const nlohmann::json& table);

// Writes DIR/report.html and says on stderr what it could not draw; returns 0.
int report(const std::string& dir, const std::string& gnuplot = "gnuplot", const std::string& export_format = "");
// --export-figures: svg, pdf or png (print-quality gnuplot figures in DIR/figures/), or "".
void check_export_format(const std::string& format);

// The output directory, checked before any work: created if missing, and a file can be written in
// it. Throws InputError naming --out, so that a long run never ends unable to write its result.
void check_output_directory(const std::string& dir);

// response.csv by default: per window of window_s (20 ms, under the link's ~28 ms period, so
// each window holds about one crest and one trough), the samples of the smallest and the largest
// endpoint deflection and of the largest |beta|, in time order, plus the first and last samples.
// The extremes of delta and beta over the run are those of the full record, to the bit.
inline constexpr double kResponseWindow_s = 0.02;
Response decimate_response(const Response& r, double window_s = kResponseWindow_s);

// Runs body(); InputError -> message on stderr and exit 2; other errors -> exit 1.
int run_guarded(const std::string& program, const std::function<int()>& body);

}  // namespace absorber::cli
