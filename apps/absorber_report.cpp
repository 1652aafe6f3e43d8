// absorber-report DIR: rebuilds DIR/report.html from the files of an earlier absorber-sim or
// absorber-opt run, without simulating. --reproduce first computes the reproduction table (the
// paper's Sec 8 numbers beside ours, by simulation) into DIR/reproduction.json and .md.
#include <CLI/CLI.hpp>
#include <iostream>
#include <thread>

#include "core/atomic_file.hpp"
#include "absorber/core/error.hpp"
#include "report/report.hpp"
#include "analysis/reproduction.hpp"
#include "cli_common.hpp"

using namespace absorber;

int main(int argc, char** argv) {
  CLI::App app{"absorber-report: report.html from the files of an absorber-sim or absorber-opt run"};
  std::string dir, gnuplot = "gnuplot";
  bool reproduce = false;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  app.add_option("dir", dir, "the run's --out directory")->required();
  app.add_flag("--reproduce", reproduce, "compute DIR/reproduction.json (simulates the paper's cases, about 1 s of CPU) before the report");
  app.add_option("--threads", threads, "threads of --reproduce");
  app.add_option("--gnuplot", gnuplot, "the gnuplot program (default: gnuplot on PATH)");
  std::string export_format;
  app.add_option("--export-figures", export_format,
                 "also the page's figures at print quality (svg, pdf or png, drawn by gnuplot) in DIR/figures/");
  if (const int status = cli::parse_command_line(app, "absorber-report", argc, argv); status >= 0) return status;
  return cli::run_guarded("absorber-report", [&]() -> int {
    if (threads < 1) throw InputError("--threads", std::to_string(threads), "must be >= 1");
    cli::check_export_format(export_format);
    if (reproduce) cli::write_reproduction(dir, threads);
    const int status = cli::report(dir, gnuplot, export_format);
    write_run_manifest(dir, "");  // the run's program stays named; report.html is listed
    return status;
  });
}
