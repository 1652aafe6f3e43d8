// absorber-compare: every registered absorber family (the 2:1 rod, a tuned mass damper, a
// nonlinear energy sink, ...) at equal added mass, each at its own optimum for the design impact,
// beside the bare arm; then swept over the impact level, the payload and the added mass with
// their springs as built, over the link's structural damping (re-optimised), and optionally over
// travel budgets. Writes comparison.json, comparison.md, the sweeps' CSV files and report.html.
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "absorber/core/error.hpp"
#include "absorber/search/compare.hpp"
#include "cli_common.hpp"
#include "progress.hpp"
#include "core/json_reader.hpp"
#include "model/families/family.hpp"
#include "report/comparison_report.hpp"

using namespace absorber;

int main(int argc, char** argv) {
  CLI::App app{"absorber-compare: every absorber family at equal added mass, each optimised, then swept"};
  std::string out_dir = "comparison", model;
  // One bounds file per registered family, flag --<noun> (--rod, --tmd, --nes), in the registry's order.
  const auto& registered = families::all();
  std::vector<std::string> files, flags;
  for (const families::Family* f : registered) {
    files.push_back(f->bounds_file());
    flags.push_back("--" + f->noun());
  }
  ComparisonOptions o;
  o.threads = std::max(1, omp_get_max_threads());
  int iterations = 0;
  bool quick = false, quiet = false;
  app.add_option("--out", out_dir, "output directory (default comparison/)");
  for (std::size_t f = 0; f < registered.size(); ++f)
    app.add_option(flags[f], files[f],
                   "the " + registered[f]->name() + " family's bounds file" + (f == 0 ? "; its scenario is every family's" : "") +
                       " (default " + registered[f]->bounds_file() + ")");
  app.add_option("--model", model, "paper or exact (default: the files', exact)");
  app.add_option("--mass", o.added_mass_kg, "the equal added mass [kg] (default 0.05)");
  app.add_option("--masses", o.added_masses_kg, "added masses of the mass sweep [kg] (default 0.05 0.1 0.2 0.3)");
  app.add_option("--peaks", o.impact_peaks_m, "impact levels, uncontrolled endpoint peaks [m] (default 9 from 1 mm to 0.2 m)");
  app.add_option("--payloads", o.payload_factors, "tip-mass factors (default 0.5 0.75 1 1.25 1.5 2)");
  app.add_option("--iterations", iterations, "PSO iterations of every search (default: the files')");
  app.add_option("--threads", o.threads, "simulation threads (default: all cores)");
  std::optional<double> link_damping;
  app.add_option("--link-damping-ratio", link_damping, "every family's link damping ratio, all modes (default: the files', 0)");
  std::optional<double> max_stroke, max_swing;
  app.add_option("--max-stroke-m", max_stroke, "travel budget of every point absorber [m] (every search limits it; default: none)");
  app.add_option("--max-swing-rad", max_swing, "swing budget of the rod [rad] (every search limits it; default: none)");
  std::vector<double> damping_ratios = default_link_damping_ratios();
  bool no_damping_axis = false, budget_sweep = false;
  app.add_option("--damping-ratios", damping_ratios,
                 "link damping ratios of the damping axis, each family re-optimised at each (default 0 0.002 0.005 0.01)");
  app.add_flag("--no-damping-axis", no_damping_axis, "no damping axis");
  app.add_flag("--budget-sweep", budget_sweep, "also each family re-optimised under each travel budget (--budget-strokes-m, --budget-swings-rad)");
  std::vector<double> budget_strokes = default_budget_strokes_m(), budget_swings = default_budget_swings_rad();
  app.add_option("--budget-strokes-m", budget_strokes, "the budget sweep's travel budgets [m] (default 0.01 0.02 0.05 0.1 0.25)");
  app.add_option("--budget-swings-rad", budget_swings, "the budget sweep's swing budgets [rad] (default pi/4 pi/2 pi 2pi)");
  app.add_flag("--quick", quick, "a first look: 5 PSO iterations, 4 impact levels, 3 payloads, 2 masses, damping 0 and 0.5 %");
  app.add_flag("--quiet", quiet, "no progress on stderr and no summary on stdout");
  std::string export_format;
  app.add_option("--export-figures", export_format, "also the figures at print quality (svg, pdf or png, by gnuplot) in OUT/figures/");
  if (const int status = cli::parse_command_line(app, "absorber-compare", argc, argv); status >= 0) return status;

  return cli::run_guarded("absorber-compare", [&]() -> int {
    namespace fs = std::filesystem;
    for (std::size_t f = 0; f < files.size(); ++f)
      if (!fs::is_regular_file(files[f]))
        throw InputError(flags[f], files[f], "no such file (run from the project's root, or name the bounds file)");
    cli::check_export_format(export_format);
    if (o.threads < 1) throw InputError("--threads", std::to_string(o.threads), "must be >= 1");
    if (iterations < 0) throw InputError("--iterations", std::to_string(iterations), "must be >= 1");
    auto positive = [](const char* flag, double v, const char* unit) {
      if (!(v > 0.0) || !std::isfinite(v)) throw InputError(flag, detail::show(v), std::string("must be > 0 ") + unit);
    };
    if (max_stroke) positive("--max-stroke-m", *max_stroke, "m (a travel)");
    if (max_swing) positive("--max-swing-rad", *max_swing, "rad (a swing)");
    for (double z : damping_ratios)
      if (!(z >= 0.0 && z < 1.0)) throw InputError("--damping-ratios", detail::show(z), "must be in [0, 1) (a damping ratio, 0.005 is 0.5 %)");
    for (double b : budget_strokes) positive("--budget-strokes-m", b, "m (a travel)");
    for (double b : budget_swings) positive("--budget-swings-rad", b, "rad (a swing)");
    if (no_damping_axis && app.count("--damping-ratios"))
      throw InputError("--no-damping-axis", "given", "conflicts with --damping-ratios");
    if (!budget_sweep && (app.count("--budget-strokes-m") || app.count("--budget-swings-rad")))
      throw InputError(app.count("--budget-strokes-m") ? "--budget-strokes-m" : "--budget-swings-rad", "given", "needs --budget-sweep");
    o.max_stroke_m = max_stroke;
    o.max_swing_rad = max_swing;
    if (!no_damping_axis) o.link_damping_ratios = damping_ratios;
    if (budget_sweep) {
      o.budget_strokes_m = budget_strokes;
      o.budget_swings_rad = budget_swings;
    }
    if (quick) {
      o.pso_iterations = 5;
      if (o.impact_peaks_m.empty()) o.impact_peaks_m = {0.001, 0.01, 0.0881, 0.2};
      o.payload_factors = {0.5, 1.0, 2.0};
      o.added_masses_kg = {o.added_mass_kg, 0.3};
      if (!no_damping_axis && !app.count("--damping-ratios")) o.link_damping_ratios = {0.0, 0.005};
    }
    if (iterations > 0) o.pso_iterations = iterations;
    std::string error;
    if (!o.IsValid(&error)) throw InputError("the command line", "", error);
    ComparisonProblem p = read_comparison_problem(files);
    if (link_damping && !(*link_damping >= 0.0 && *link_damping < 1.0))
      throw InputError("--link-damping-ratio", std::to_string(*link_damping), "must be in [0, 1)");
    for (OptimizeProblem& q : p.families) {
      Scenario* s = &q.scenario;
      cli::apply_model_flags(*s, model, 0);
      if (link_damping) {
        s->arm.link_damping_ratio = *link_damping;
        s->arm.modal_damping_ratios.clear();
      }
    }
    cli::check_output_directory(out_dir);
    cli::Progress bar(quiet);  // per step of the study: the searches, the recorded runs, the sweeps
    o.progress = [&bar](const OptimizeProgress& step) { bar(step); };
    const ComparisonResult r = compare_families(p, o);
    bar.finish();
    const ReportOutcome rep = write_comparison(out_dir, r, "gnuplot", export_format, quick);
    if (!rep.note.empty()) std::cerr << "absorber-compare: report: " << rep.note << "\n";
    if (!quiet) {
      std::cout << comparison_markdown(r);
      std::cout << "files in " << out_dir << "/: comparison.json, comparison.md, impact_sweep.csv, payload_sweep.csv, "
                   "mass_sweep.csv, energy_share.csv, damping_vs_amplitude.csv, linear_frequency_response.csv, "
                << (o.link_damping_ratios.empty() ? "" : "damping_sweep.csv, ") << (budget_sweep ? "budget_sweep.csv, " : "") << "report.html\n";
    }
    return 0;
  });
}
