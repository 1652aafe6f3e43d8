// absorber-compare: every registered absorber family (the 2:1 rod, a tuned mass damper, a
// nonlinear energy sink, ...) at equal added mass, each at its own optimum for the design impact,
// beside the bare arm; then swept over the impact level, the payload and the added mass with
// their springs as built, over the link's structural damping (re-optimised), and optionally over
// travel budgets and as winner maps. Writes comparison.json, comparison.md, the sweeps' CSV files and
// report.html.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <vector>

#include "absorber/core/error.hpp"
#include "absorber/search/compare.hpp"
#include "cli_common.hpp"
#include "progress.hpp"
#include "core/json_reader.hpp"
#include "model/families/family.hpp"
#include "report/comparison_report.hpp"
#ifdef ABSORBER_WITH_MPI
#include "mpi_executor.hpp"
#endif

using namespace absorber;

namespace {

// The command line's values before they become the study's options.
struct Flags {
  std::string out_dir = "comparison", model, export_format;
  std::vector<std::string> files, names;  // one bounds file per registered family, its flag --<noun>
  ComparisonOptions o;
  int iterations = 0;
  bool quick = false, quiet = false, no_damping_axis = false, budget_sweep = false, winner_maps = false;
  std::optional<double> link_damping, max_stroke, max_swing;
  std::vector<double> damping_ratios = default_link_damping_ratios();
  std::vector<double> budget_strokes = default_budget_strokes_m(), budget_swings = default_budget_swings_rad();
  std::vector<double> map_strokes = default_map_strokes_m(), map_swings = default_map_swings_rad();
  std::vector<double> map_levels{0.5, 1.0, 2.0}, map_payloads{0.5, 1.0, 2.0};
};

void add_flags(CLI::App& app, Flags& a) {
  const auto& registered = families::all();
  for (const families::Family* f : registered) {
    a.files.push_back(f->bounds_file());
    a.names.push_back("--" + f->noun());
  }
  app.add_option("--out", a.out_dir, "output directory (default comparison/)");
  for (std::size_t f = 0; f < registered.size(); ++f)
    app.add_option(a.names[f], a.files[f],
                   "the " + registered[f]->name() + " family's bounds file" + (f == 0 ? "; its scenario is every family's" : "") +
                       " (default " + registered[f]->bounds_file() + ")");
  app.add_option("--model", a.model, "paper or exact (default: the files', exact)");
  app.add_option("--mass", a.o.added_mass_kg, "the equal added mass [kg] (default 0.05)");
  app.add_option("--masses", a.o.added_masses_kg, "added masses of the mass sweep [kg] (default 0.05 0.1 0.2 0.3)");
  app.add_option("--peaks", a.o.impact_peaks_m, "impact levels, uncontrolled endpoint peaks [m] (default 9 from 1 mm to 0.2 m)");
  app.add_option("--payloads", a.o.payload_factors, "tip-mass factors (default 0.5 0.75 1 1.25 1.5 2)");
  app.add_option("--iterations", a.iterations, "PSO iterations of every search (default: the files')");
  app.add_option("--threads", a.o.threads, "simulation threads (default: all cores)");
  app.add_option("--link-damping-ratio", a.link_damping, "every family's link damping ratio, all modes (default: the files', 0)");
  app.add_option("--max-stroke-m", a.max_stroke, "travel budget of every point absorber [m] (every search limits it; default: none)");
  app.add_option("--max-swing-rad", a.max_swing, "swing budget of the rod [rad] (every search limits it; default: none)");
  app.add_option("--damping-ratios", a.damping_ratios,
                 "link damping ratios of the damping axis, each family re-optimised at each (default 0 0.002 0.005 0.01)");
  app.add_flag("--no-damping-axis", a.no_damping_axis, "no damping axis");
  app.add_flag("--budget-sweep", a.budget_sweep, "also each family re-optimised under each travel budget (--budget-strokes-m, --budget-swings-rad)");
  app.add_option("--budget-strokes-m", a.budget_strokes, "the budget sweep's travel budgets [m] (default 0.01 0.02 0.05 0.1 0.25)");
  app.add_option("--budget-swings-rad", a.budget_swings, "the budget sweep's swing budgets [rad] (default pi/4 pi/2 pi 2pi)");
  app.add_flag("--winner-maps,!--no-winner-maps", a.winner_maps,
               "also the winner maps: each family re-optimised in every cell of (travel budget x impact level) and (travel budget x payload); "
               "default off (3 x 3 cells each, 60 searches with four families; --quick: 2 x 2)");
  app.add_option("--map-strokes-m", a.map_strokes, "the maps' rows: point absorbers' travel budgets [m] (default 0.02 0.05 0.1)");
  app.add_option("--map-swings-rad", a.map_swings, "the rod's swing budget of each row [rad], as many (default pi/2 pi 2pi)");
  app.add_option("--map-impact-levels", a.map_levels, "the impact map's columns: times the design impulse (default 0.5 1 2)");
  app.add_option("--map-payloads", a.map_payloads, "the payload map's columns: times the tip mass (default 0.5 1 2)");
  app.add_flag("--quick", a.quick, "a first look: 5 PSO iterations, 4 impact levels, 3 payloads, 2 masses, damping 0 and 0.5 %, maps of 2 x 2");
  app.add_flag("--quiet", a.quiet, "no progress on stderr and no summary on stdout");
  app.add_option("--export-figures", a.export_format, "also the figures at print quality (svg, pdf or png, by gnuplot) in OUT/figures/");
}

void positive(const char* flag, double v, const char* unit) {
  if (!(v > 0.0) || !std::isfinite(v)) throw InputError(flag, detail::show(v), std::string("must be > 0 ") + unit);
}
void distinct(const char* flag, const std::vector<double>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (std::find(v.begin(), v.begin() + static_cast<long>(i), v[i]) != v.begin() + static_cast<long>(i))
      throw InputError(flag, detail::show(v[i]), "given twice (each value is one row or column of a map)");
}
// A flag that only means something with another.
void needs(const CLI::App& app, bool on, const std::vector<const char*>& flags, const char* what) {
  for (const char* f : flags)
    if (!on && app.count(f)) throw InputError(f, "given", std::string("needs ") + what);
}

// The flags checked (flag, value, rule) and made into the study's options.
ComparisonOptions options_from(const CLI::App& app, Flags& a) {
  namespace fs = std::filesystem;
  for (std::size_t f = 0; f < a.files.size(); ++f)
    if (!fs::is_regular_file(a.files[f]))
      throw InputError(a.names[f], a.files[f], "no such file (run from the project's root, or name the bounds file)");
  cli::check_export_format(a.export_format);
  ComparisonOptions o = a.o;
  if (o.threads < 1) throw InputError("--threads", std::to_string(o.threads), "must be >= 1");
  if (a.iterations < 0) throw InputError("--iterations", std::to_string(a.iterations), "must be >= 1");
  if (a.max_stroke) positive("--max-stroke-m", *a.max_stroke, "m (a travel)");
  if (a.max_swing) positive("--max-swing-rad", *a.max_swing, "rad (a swing)");
  for (double z : a.damping_ratios)
    if (!(z >= 0.0 && z < 1.0)) throw InputError("--damping-ratios", detail::show(z), "must be in [0, 1) (a damping ratio, 0.005 is 0.5 %)");
  for (double b : a.budget_strokes) positive("--budget-strokes-m", b, "m (a travel)");
  for (double b : a.budget_swings) positive("--budget-swings-rad", b, "rad (a swing)");
  for (double b : a.map_strokes) positive("--map-strokes-m", b, "m (a travel)");
  for (double b : a.map_swings) positive("--map-swings-rad", b, "rad (a swing)");
  for (double f : a.map_levels) positive("--map-impact-levels", f, "(times the design impulse)");
  for (double f : a.map_payloads) positive("--map-payloads", f, "(times the tip mass)");
  distinct("--map-strokes-m", a.map_strokes);
  distinct("--map-swings-rad", a.map_swings);
  distinct("--map-impact-levels", a.map_levels);
  distinct("--map-payloads", a.map_payloads);
  if (a.no_damping_axis && app.count("--damping-ratios")) throw InputError("--no-damping-axis", "given", "conflicts with --damping-ratios");
  needs(app, a.budget_sweep, {"--budget-strokes-m", "--budget-swings-rad"}, "--budget-sweep");
  needs(app, a.winner_maps, {"--map-strokes-m", "--map-swings-rad", "--map-impact-levels", "--map-payloads"}, "--winner-maps");
  if (a.link_damping && !(*a.link_damping >= 0.0 && *a.link_damping < 1.0))
    throw InputError("--link-damping-ratio", std::to_string(*a.link_damping), "must be in [0, 1)");
  o.max_stroke_m = a.max_stroke;
  o.max_swing_rad = a.max_swing;
  if (!a.no_damping_axis) o.link_damping_ratios = a.damping_ratios;
  if (a.budget_sweep) {
    o.budget_strokes_m = a.budget_strokes;
    o.budget_swings_rad = a.budget_swings;
  }
  if (a.quick) {
    o.pso_iterations = 5;
    if (o.impact_peaks_m.empty()) o.impact_peaks_m = {0.001, 0.01, 0.0881, 0.2};
    o.payload_factors = {0.5, 1.0, 2.0};
    o.added_masses_kg = {o.added_mass_kg, 0.3};
    if (!a.no_damping_axis && !app.count("--damping-ratios")) o.link_damping_ratios = {0.0, 0.005};
    // The maps' small grid: the outer rows, the nominal column and 2x (unless given).
    if (!app.count("--map-strokes-m") && !app.count("--map-swings-rad")) {
      a.map_strokes = {0.02, 0.10};
      a.map_swings = {M_PI / 2.0, 2.0 * M_PI};
    }
    if (!app.count("--map-impact-levels")) a.map_levels = {1.0, 2.0};
    if (!app.count("--map-payloads")) a.map_payloads = {1.0, 2.0};
  }
  if (a.winner_maps) {
    if (a.map_swings.size() != a.map_strokes.size())
      throw InputError("--map-swings-rad", std::to_string(a.map_swings.size()) + " values",
                       "a row pairs a travel with a swing: give as many as --map-strokes-m (" + std::to_string(a.map_strokes.size()) + ")");
    o.map_strokes_m = a.map_strokes;
    o.map_swings_rad = a.map_swings;
    o.map_impact_factors = a.map_levels;
    o.map_payload_factors = a.map_payloads;
  }
  if (a.iterations > 0) o.pso_iterations = a.iterations;
  std::string error;
  if (!o.IsValid(&error)) throw InputError("the command line", "", error);
  return o;
}

// The study's problem: one bounds file per family, the model and link damping flags applied.
ComparisonProblem problem_from(const Flags& a) {
  ComparisonProblem p = read_comparison_problem(a.files);
  for (OptimizeProblem& q : p.families) {
    cli::apply_model_flags(q.scenario, a.model, 0);
    if (a.link_damping) {
      q.scenario.arm.link_damping_ratio = *a.link_damping;
      q.scenario.arm.modal_damping_ratios.clear();
    }
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef ABSORBER_WITH_MPI
  // Under mpirun: every rank parses the same command line and bounds files; rank 0 runs the study
  // and writes every file, the others build each search's and sweep's runs from its description
  // and run their share of its batches (one executor for the whole study).
  std::optional<mpi::Session> session;
  mpi::start(&session, &argc, &argv);  // one voice: rank 0 reports
  const int rank = session ? session->rank() : 0, ranks = session ? session->size() : 1;
#endif
  CLI::App app{"absorber-compare: every absorber family at equal added mass, each optimised, then swept"};
  Flags a;
  a.o.threads = std::max(1, omp_get_max_threads());
  add_flags(app, a);
  if (const int status = cli::parse_command_line(app, "absorber-compare", argc, argv); status >= 0) return status;

  return cli::run_guarded("absorber-compare", [&]() -> int {
    ComparisonOptions o = options_from(app, a);
    const ComparisonProblem p = problem_from(a);
#ifdef ABSORBER_WITH_MPI
    std::shared_ptr<mpi::RunWideExecutor> executor;
    if (ranks > 1) {
      if (rank != 0) {
        mpi::serve([&](const std::string& context) { return comparison_runs(p, o, context); }, rank);
        return 0;
      }
      executor = std::make_shared<mpi::RunWideExecutor>(ranks);
      o.executor = executor;
    }
    // Whatever ends rank 0's study (an error too), the workers are released.
    struct Release {
      std::shared_ptr<mpi::RunWideExecutor>& e;
      ~Release() {
        if (e) e->stop();
      }
    } release{executor};
#endif
    cli::check_output_directory(a.out_dir);
    cli::Progress bar(a.quiet);  // per step of the study: the searches, the recorded runs, the sweeps
    o.progress = [&bar](const OptimizeProgress& step) { bar(step); };
    const ComparisonResult r = compare_families(p, o);
    bar.finish();
#ifdef ABSORBER_WITH_MPI
    if (executor) {
      executor->stop();
      if (!a.quiet) {  // where the runs happened: every search's and sweep's batches went through the executor
        std::cout << "MPI: runs per rank:";
        for (long n : executor->runs_per_rank()) std::cout << " " << n;
        std::cout << "\n";
      }
    }
#endif
    const ReportOutcome rep = write_comparison(a.out_dir, r, "gnuplot", a.export_format, a.quick);
    if (!rep.note.empty()) std::cerr << "absorber-compare: report: " << rep.note << "\n";
    if (a.quiet) return 0;
    std::cout << comparison_markdown(r) << "files in " << a.out_dir << "/: comparison.json, comparison.md, impact_sweep.csv, payload_sweep.csv, "
              << "mass_sweep.csv, energy_share.csv, damping_vs_amplitude.csv, linear_frequency_response.csv, "
              << (o.link_damping_ratios.empty() ? "" : "damping_sweep.csv, ") << (o.budget_strokes_m.empty() && o.budget_swings_rad.empty() ? "" : "budget_sweep.csv, ")
              << (r.winner_maps.maps.empty() ? "" : "winner_maps.csv, ") << "report.html\n";
    if (!r.winner_maps.maps.empty())
      std::cout << "the winner maps: " << r.winner_maps.searches << " searches, " << r.winner_maps.simulations << " of the " << r.simulations
                << " simulations\n";
    return 0;
  });
}
