// absorber-landscape: the objective's landscape over two design variables of a bounds
// file, the others at a centre (an optimum.json's optimum, or the box's midpoint), with 1-D scans
// along every variable through the centre and the centre's local robustness. Exact runs only.
//   absorber-landscape --bounds bounds/paper.json --vars m3_kg,r_m --grid 21 --center out/optimum.json
#include <omp.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/search/landscape.hpp"
#include "absorber/search/optimize.hpp"
#include "cli_common.hpp"
#include "progress.hpp"
#include "report/landscape_report.hpp"

using namespace absorber;

namespace {

int variable_index(AbsorberFamily family, const std::string& name) {
  const auto& names = variable_names(family);
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<int>(k);
  std::string list;
  for (const char* n : names) list += (list.empty() ? "" : ", ") + std::string(n);
  throw InputError("--vars", name, "not a variable of the " + to_string(family) + " family (" + list + ")");
}

// The optimum of an absorber-opt run, checked against the bounds file's family.
AbsorberDesign center_from(const std::string& path, const DesignBounds& bounds, const AbsorberDesign& base) {
  std::ifstream in(path);
  if (!in) throw InputError("--center", path, "cannot be read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("--center", path, std::string("not valid JSON: ") + e.what());
  }
  const auto& names = variable_names(bounds.family);
  if (!j.contains("optimum") || !j.at("optimum").is_object() || !j.at("optimum").contains("design") ||
      !j.at("optimum").at("design").is_object())
    throw InputError("--center", path, "has no /optimum/design (give an optimum.json of absorber-opt)");
  const nlohmann::json& d = j.at("optimum").at("design");
  std::vector<double> x;
  for (const char* n : names) {
    if (!d.contains(n) || !d.at(n).is_number())
      throw InputError("--center", path, std::string("/optimum/design/") + n + " missing: not a " + to_string(bounds.family) + " optimum");
    x.push_back(d.at(n).get<double>());
  }
  return bounds.to_design(x, base);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"absorber-landscape: the objective over two design variables, with 1-D scans and local robustness"};
  std::string bounds_file, vars, center_file, out_dir = "landscape", model;
  int grid = 21, threads = std::max(1, omp_get_max_threads());
  app.add_option("--bounds", bounds_file, "bounds JSON file (scenario, variables, objective)")->required();
  app.add_option("--vars", vars, "two of the family's variables, A,B (e.g. m3_kg,r_m)")->required();
  app.add_option("--grid", grid, "points per axis (default 21, 2-101)");
  app.add_option("--center", center_file, "an optimum.json whose optimum is the centre (default: the box's midpoint)");
  app.add_option("--out", out_dir, "output directory (default landscape/)");
  app.add_option("--model", model, "paper or exact (default: the file's, else exact)");
  app.add_option("--threads", threads, "simulation threads (default: all cores)");
  bool quiet = false;
  app.add_flag("--quiet", quiet, "no progress output");
  std::string export_format;
  app.add_option("--export-figures", export_format, "also the figures at print quality (svg, pdf or png, by gnuplot) in OUT/figures/");
  if (const int status = cli::parse_command_line(app, "absorber-landscape", argc, argv); status >= 0) return status;

  return cli::run_guarded("absorber-landscape", [&]() -> int {
    cli::check_export_format(export_format);
    const auto t0 = std::chrono::steady_clock::now();
    if (grid < 2 || grid > 101) throw InputError("--grid", std::to_string(grid), "must be in [2, 101]");
    if (threads < 1) throw InputError("--threads", std::to_string(threads), "must be >= 1");
    OptimizeProblem p = read_bounds_file(bounds_file);
    cli::apply_model_flags(p.scenario, model, 0);
    const DesignBounds& b = p.options.bounds;
    const auto comma = vars.find(',');
    if (comma == std::string::npos) throw InputError("--vars", vars, "must be two variable names, A,B");
    const int ia = variable_index(b.family, vars.substr(0, comma)), ib = variable_index(b.family, vars.substr(comma + 1));
    if (ia == ib) throw InputError("--vars", vars, "must name two different variables");
    {
      // A map over a fixed variable (lower == upper in the file) would be one line drawn as a plane.
      const Box fixed = b.box();
      for (const int k : {ia, ib})
        if (fixed.lower[static_cast<std::size_t>(k)] == fixed.upper[static_cast<std::size_t>(k)])
          throw InputError("--vars", vars,
                           std::string(variable_names(b.family)[static_cast<std::size_t>(k)]) +
                               " is fixed by the bounds file (lower == upper): a map needs two free variables");
    }
    LandscapeRun run;
    run.bounds_file = bounds_file;
    run.family = b.family;
    run.objective = p.options.objective;
    const Box box = b.box();
    if (center_file.empty()) {
      std::vector<double> mid;
      for (int k = 0; k < 4; ++k) mid.push_back(0.5 * (box.lower[static_cast<std::size_t>(k)] + box.upper[static_cast<std::size_t>(k)]));
      run.center = b.to_design(mid, p.scenario.absorber.design);
      run.center_source = "the box's midpoint";
    } else {
      run.center = center_from(center_file, b, p.scenario.absorber.design);
      run.center_source = "the optimum of " + center_file;
    }
    cli::check_output_directory(out_dir);
    const Model m = build_model(p.scenario);
    LandscapeOptions lo;
    lo.threads = threads;
    lo.objective = p.options.objective;
    // Progress per phase of runs (the map, the scans, the neighbours), the runs counted across them.
    cli::Progress bar(quiet);
    long runs_before = 0;
    const auto phase = [&](const char* name) {
      return [&bar, &runs_before, name](long done, long total) {
        bar({name, static_cast<int>(done), static_cast<int>(total), std::nan(""), runs_before + done});
        if (done == total) runs_before += total;
      };
    };
    lo.progress = phase("map");
    run.grid = landscape_grid(m, b, run.center, std::min(ia, ib), std::max(ia, ib), grid, lo);
    lo.progress = phase("scans");
    run.scans = scans_through(m, b, run.center, lo);
    lo.progress = phase("neighbours");
    run.robustness = local_robustness(m, b, run.center, lo);
    bar.finish();
    run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const ReportOutcome rep = write_landscape(out_dir, m, run, "gnuplot", export_format);
    if (!rep.note.empty()) std::cerr << "absorber-landscape: report: " << rep.note << "\n";
    std::cout << "absorber-landscape: " << run.grid.points.size() << " grid points, " << run.scans.size() << " scans, 24 neighbours in "
              << run.wall_time_s << " s; files in " << out_dir << "/ (landscape.csv, scans.csv, landscape.json, report.html)\n";
    return 0;
  });
}
