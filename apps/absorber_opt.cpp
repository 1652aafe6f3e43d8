// absorber-opt: the user's main job. Reads a bounds file (scenario + variable bounds + search
// settings), runs PSO + NLopt polish on a thread-parallel simulation kernel, and writes the
// optimum and Pareto reports (docs/outputs.md, docs/search.md).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <future>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <thread>

#include "core/atomic_file.hpp"
#include "absorber/analysis/calibration.hpp"
#include "analysis/reproduction.hpp"
#include "absorber/core/error.hpp"
#include "absorber/model/model.hpp"
#include "model/families/family.hpp"
#include "report/opt_report.hpp"
#include "report/reproduction_tables.hpp"
#include "absorber/search/algorithm.hpp"
#include "absorber/search/checkpoint.hpp"
#include "absorber/search/optimize.hpp"
#include "absorber/search/search_rules.hpp"
#include "absorber/report/summary.hpp"
#include "report/report.hpp"
#include "report/run_page.hpp"
#include "cli_common.hpp"
#include "progress.hpp"
#ifdef ABSORBER_WITH_MPI
#include <optional>

#include "mpi_executor.hpp"
#endif

using namespace absorber;

namespace {

// Ctrl-C: the first asks the run to stop where it is and keep what it has; a second ends the
// process at once (files already written are complete: each is written atomically).
std::atomic<bool> g_stop{false};
extern "C" void on_sigint(int) {
  if (g_stop.exchange(true)) {
    const char msg[] = "\nabsorber-opt: second Ctrl-C: stopped at once\n";
    (void)!::write(2, msg, sizeof msg - 1);
    ::_exit(130);
  }
}

// The command line's overrides of the bounds file's search settings.
struct SearchFlags {
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::int64_t seed = -1;
  std::optional<long long> iterations;  // unset: the file's
  std::optional<long long> restarts;    // unset: the file's
  std::string polish;
  std::string cross_check;  // empty: the file's
  bool no_early = false;
};

void apply_search_flags(const SearchFlags& f, OptimizeOptions& o) {
  o.threads = f.threads;
  if (f.threads < 1) throw InputError("--threads", std::to_string(f.threads), "must be >= 1");
  if (f.seed >= 0) o.pso.seed = static_cast<std::uint64_t>(f.seed);
  if (f.seed < -1) throw InputError("--seed", std::to_string(f.seed), "must be >= 0");
  if (f.iterations) {  // the bounds file's rule (search_rules.hpp): -1 and 0 are refused, not defaults
    if (!kIterationsRule.accepts(*f.iterations)) throw InputError("--iterations", std::to_string(*f.iterations), kIterationsRule.text());
    o.pso.iterations = static_cast<int>(*f.iterations);
  }
  if (f.restarts) {
    if (!kRestartsRule.accepts(*f.restarts)) throw InputError("--restarts", std::to_string(*f.restarts), kRestartsRule.text());
    o.restarts = static_cast<int>(*f.restarts);
  }
  if (!f.cross_check.empty()) {  // OptimizeOptions::IsValid's check, under the flag's name
    if (const std::string why = cross_check_refusal(f.cross_check, o.algorithm, o.pso, o.bounds.box()); !why.empty())
      throw InputError("--cross-check", f.cross_check, why);
    o.cross_check = f.cross_check;
  }
  if (!f.polish.empty()) {
    const std::vector<std::string>& names = polish_algorithm_names();
    const auto at = std::find(names.begin(), names.end(), f.polish);
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    if (at == names.end()) throw InputError("--polish", f.polish, "must be one of " + list);
    o.polish.algorithm = static_cast<PolishAlgorithm>(at - names.begin());
  }
  if (f.no_early) o.early_stopping = false;
  std::string why;
  if (!o.IsValid(&why)) throw InputError(why);
}

// Every design rejected or failed: there is no optimum, whatever the files' numbers say.
bool no_design_evaluated(const OptimizeSummary& s, const std::string& out_dir) {
  if (s.optimum.status != EvaluationStatus::Rejected && s.optimum.status != EvaluationStatus::Failed) return false;
  std::string reason = s.optimum.reason;
  for (const DesignEvaluation& e : s.evaluations)
    if (reason.empty() && !e.reason.empty()) reason = e.reason;
  std::cerr << "absorber-opt: no design could be evaluated: " << s.rejected << " of " << s.evaluations.size()
            << " designs were rejected and " << s.failed << " failed (e.g. " << reason
            << "); the files in " << out_dir << "/ list each design's reason (evaluations.csv). Widen or move the bounds.\n";
  return true;
}

// The help's first line: each registered family's design variables, as the registry names them.
std::string program_description() {
  std::string listed;
  for (const families::Family* f : families::all()) {
    std::string names;
    for (const families::Variable& v : f->variables()) names += (names.empty() ? "" : ", ") + v.name;
    listed += (listed.empty() ? "" : "; ") + f->name() + ": " + names;
  }
  return "absorber-opt: PSO + NLopt polish of the absorber's design variables to minimise t_a (" + listed + ")";
}

}  // namespace

namespace {

// absorber-opt's command line.
struct CommandLine {
  std::string bounds_file, out_dir = "out";
  SearchFlags flags;
  bool quiet = false;
  std::string model;
  int modes = 0;
  std::vector<std::string> scenario_sets;
  std::string checkpoint_file, resume_file;
  bool no_report = false, no_reproduction = false;
};

void add_options(CLI::App& app, CommandLine& c) {
  app.add_option("--model", c.model, "paper or exact (default: the file's, else exact)");
  app.add_option("--modes", c.modes, "assumed modes of the exact model (1-5)");
  app.add_option("--bounds", c.bounds_file, "bounds JSON file (scenario, variables, pso, polish)")->required();
  app.add_option("--out", c.out_dir, "output directory (default out/)");
  app.add_option("--threads", c.flags.threads, "simulation threads (default: all cores)");
  app.add_option("--seed", c.flags.seed, "PSO seed (default: the file's, else 1)");
  app.add_option("--iterations", c.flags.iterations, "PSO iterations (default: the file's)");
  app.add_option("--restarts", c.flags.restarts,
                 "independent searches from derived seeds; the best is the answer and they tell whether it converged "
                 "(default: the file's pso.restarts, else 1)");
  app.add_option("--cross-check", c.flags.cross_check,
                 "a second opinion: after the run, the search again with this algorithm (de) at the same budget; "
                 "the reports say whether it found a better design (default: the file's pso.cross_check)");
  app.add_option("--polish", c.flags.polish, "LN_SBPLX, LN_BOBYQA, LN_NELDERMEAD or none (default: the file's)");
  app.add_flag("--no-early-stopping", c.flags.no_early, "simulate every candidate to the horizon");
  app.add_flag("--quiet", c.quiet, "no progress output");
  app.add_option("--set", c.scenario_sets,
                 "scenario key by its dotted path, KEY=VALUE (e.g. arm.link_damping_ratio=0.005, modes=2 is --modes): "
                 "changes the bounds file's scenario; the design variables are the search's");
  app.add_option("--checkpoint", c.checkpoint_file, "write the whole run's state after every search iteration: FILE, a snapshot replaced atomically, and FILE.journal, "
                 "the evaluations appended (both checksummed)");
  app.add_option("--resume", c.resume_file, "continue the run from a --checkpoint FILE and its FILE.journal (same bounds file and flags; a larger --iterations extends it)");
  app.add_flag("--no-report", c.no_report, "no report.html (by default written, with its figures and their data)");
  app.add_flag("--no-reproduction", c.no_reproduction,
               "the report without the reproduction table (which simulates the paper's cases, about 1 s of CPU)");
}

// --checkpoint: the state after every iteration, a snapshot and its journal (its directory tried
// now); --resume: the run continued from them.
void set_up_checkpoint(OptimizeOptions& o, const std::string& checkpoint_file, const std::string& resume_file) {
  if (!checkpoint_file.empty()) {
    // Its directory is tried now, not after the first iteration's runs.
    try {
      const std::string probe = checkpoint_file + ".probe." + std::to_string(::getpid());
      write_text_atomically(probe, "probe\n");
      std::filesystem::remove(probe);
    } catch (const std::exception& e) {
      throw InputError("--checkpoint", checkpoint_file, std::string("cannot be written: ") + e.what());
    }
    // After each iteration the new evaluations are appended to FILE.journal and the snapshot
    // FILE is replaced atomically, both durably: a Ctrl-C, a kill or a crash leaves the last
    // complete iteration's state to --resume from. A write that fails (a full disk, a size
    // limit) ends the run and leaves the last state in place.
    auto writer = std::make_shared<CheckpointWriter>(checkpoint_file);
    o.checkpoint = [writer, checkpoint_file](const nlohmann::json& state) {
      try {
        writer->write(state);
      } catch (const std::runtime_error& e) {
        throw std::runtime_error("the checkpoint could not be written (" + std::string(e.what()) + "); " +
                                 (std::filesystem::exists(checkpoint_file)
                                      ? "the previous one in " + checkpoint_file + " is intact: --resume " + checkpoint_file + " continues from it"
                                      : "no earlier one was kept"));
      }
    };
  }
  if (!resume_file.empty()) o.resume = read_checkpoint_file(resume_file);  // the snapshot and its journal
}

// The report page's runs: the optimum's response and slow flow, and the linked views' designs
// (every front member's response, evaluation index as its id, at most 40 evenly along each front
// so that the page stays small; the alternatives and the swarm's best so far).
void write_report_runs(const std::string& out_dir, const Model& model, const OptimizeSummary& s, int threads) {
  ReportRunsRequest request;  // the design's response and slow flow, no beta0 sweep
  request.threads = threads;  // the same runs on any number of threads
  auto link = [&](std::vector<std::size_t> members) {
    const std::size_t n = members.size(), keep = std::min<std::size_t>(n, 40);
    for (std::size_t k = 0; k < keep; ++k) {
      const std::size_t e = members[keep < 2 ? 0 : k * (n - 1) / (keep - 1)];
      const std::string id = "e" + std::to_string(e);
      bool seen = false;
      for (const auto& l : request.linked) seen = seen || l.first == id;
      if (!seen && e < s.evaluations.size()) request.linked.emplace_back(id, s.evaluations[e].design);
    }
  };
  if (s.multi) link(s.multi->archive);
  for (const auto* front : {&s.pareto_mass, &s.pareto_residual}) {
    std::vector<std::size_t> members;
    for (const ParetoPoint& p : *front) members.push_back(p.evaluation);
    link(members);
  }
  link_comparison_designs(s, &request);  // the alternatives and the swarm's best so far
  for (const auto& f : write_report_data(out_dir, run_report_simulations(model, s.optimum.design, request)))
    std::cerr << "absorber-opt: report: " << f << "\n";
}

// The report's reproduction table. Its runs do not depend on the search: with two threads or more
// they start once the search's own checks are done (its last "companion" step), while the run
// still waits for the modal check's calibrations on their thread, which leave a core mostly idle;
// the table is written where it always was. On one thread it is computed there.
class Reproduction {
 public:
  Reproduction(bool wanted, int threads) : wanted_(wanted), threads_(threads) {}
  void start() {
    if (wanted_ && threads_ > 1 && !table_.valid())
      table_ = std::async(std::launch::async, [threads = threads_] { return run_reproduction(threads); });
  }
  void write(const std::string& dir) {
    if (!table_.valid()) return cli::write_reproduction(dir, threads_);
    cli::write_reproduction(dir, table_.get());
  }

 private:
  bool wanted_;
  int threads_;
  std::future<nlohmann::json> table_;
};

// After the search: the files, the checks of the answer, the report page, the brief report; the
// program's exit status (0, 3: nothing usable or feasible, 130: interrupted).
int write_results(const CommandLine& cl, const Model& model, const OptimizeOptions& o, const OptimizeSummary& s,
                  Reproduction& reproduction) {
  const std::string& out_dir = cl.out_dir;
  const bool quiet = cl.quiet, no_report = cl.no_report, no_reproduction = cl.no_reproduction;
  const SearchFlags& flags = cl.flags;
  start_run_directory(out_dir);  // this run owns the directory's run files
  write_optimizer_reports(out_dir, model, s);
  struct Manifest {  // on every way out from here: the files this run left
    const std::string& dir;
    ~Manifest() {
      try {
        write_run_manifest(dir, "absorber-opt");
      } catch (const std::exception&) {
      }
    }
  } manifest{out_dir};
  if (no_design_evaluated(s, out_dir)) return 3;
  if (o.constraints.any() && !s.optimum.feasible) {
    std::cerr << "absorber-opt: nothing feasible was found: the best design violates the constraints by "
              << s.optimum.violations.total() << " (normalised; optimum.json /constraints says which); the files in "
              << out_dir << "/ list each design's violations (evaluations.csv). Relax the constraints or move the bounds.\n";
    return 3;
  }
  // Ctrl-C after the search (its exact re-runs, or the report below): the results written above
  // are complete; the report is left for `absorber-report DIR`.
  auto stopped_in_report = [&] {
    if (!g_stop || s.interrupted) return false;
    std::cerr << "absorber-opt: interrupted after the search: the results in " << out_dir
              << "/ are complete; the report was not finished (absorber-report " << out_dir << " makes it)\n";
    return true;
  };
  if (stopped_in_report()) return 130;
  if (!no_report && !s.interrupted) {
    if (!quiet) std::cout << "absorber-opt: report: the optimum's response and slow flow"
                          << (no_reproduction ? "" : ", the reproduction table") << "\n";
    write_report_runs(out_dir, model, s, flags.threads);
    if (stopped_in_report()) return 130;
    if (!no_reproduction) reproduction.write(out_dir);
    if (stopped_in_report()) return 130;
    cli::report(out_dir);
  }
  if (!quiet) {
    std::cout << "absorber-opt: model " << model.scenario().model << "; " << scenario_statement(model) << "\n";
    std::cout << s.BriefReport();
    std::cout << "reports in " << out_dir << "/ (optimum.json, optimum.md, history.csv, evaluations.csv, pareto.csv, pareto.json"
              << (no_report || s.interrupted ? "" : ", report.html") << ")\n";
  }
  if (s.interrupted) {
    std::cerr << "absorber-opt: interrupted; the best design found so far is in " << out_dir << "/optimum.json\n";
    return 130;
  }
  return 0;
}

}  // namespace

// The program's steps in order (flags, MPI ranks, the bounds file, the search, then the results),
// each a call; its exits and their statuses read top down.
int main(int argc, char** argv) {
#ifdef ABSORBER_WITH_MPI
  // Under mpirun: every rank parses the same command line and bounds file and builds
  // the same models; rank 0 searches and writes, the others run their share of each batch.
  std::optional<mpi::Session> session;
  mpi::start(&session, &argc, &argv);  // one voice: rank 0 reports
  const int rank = session ? session->rank() : 0, ranks = session ? session->size() : 1;
#endif
  CLI::App app{program_description()};
  CommandLine cl;
  add_options(app, cl);
  const std::string &bounds_file = cl.bounds_file, &out_dir = cl.out_dir, &model = cl.model;
  const std::string &checkpoint_file = cl.checkpoint_file, &resume_file = cl.resume_file;
  SearchFlags& flags = cl.flags;
  const bool& quiet = cl.quiet;
  const int& modes = cl.modes;
  const std::vector<std::string>& scenario_sets = cl.scenario_sets;
  if (const int status = cli::parse_command_line(app, "absorber-opt", argc, argv); status >= 0) return status;

  std::signal(SIGINT, on_sigint);  // before anything slow: the model's calibration simulates too
  // A file size limit (ulimit -f) fails the write with EFBIG, reported, instead of killing the run.
  std::signal(SIGXFSZ, SIG_IGN);
  return cli::run_guarded("absorber-opt", [&]() -> int {
    OptimizeProblem problem = read_bounds_file(bounds_file);
    for (const std::string& a : scenario_sets) {
      if (a.substr(0, a.find('=')).find('.') == std::string::npos)
        throw InputError("--set " + a.substr(0, a.find('=')), a.substr(a.find('=') == std::string::npos ? a.size() : a.find('=') + 1),
                         "absorber-opt sets scenario keys by their dotted path (arm.tip_mass_kg=0.5); the design is searched");
      apply_override(problem.scenario, a);
    }
    cli::apply_model_flags(problem.scenario, model, modes);
    OptimizeOptions& o = problem.options;
    apply_search_flags(flags, o);
    set_up_checkpoint(o, checkpoint_file, resume_file);
    cli::check_output_directory(out_dir);  // before the search, not after it
    const Model model = build_model(problem.scenario);
    if (g_stop) {
      std::cerr << "absorber-opt: interrupted before the search started; nothing written\n";
      return 130;
    }
#ifdef ABSORBER_WITH_MPI
    std::optional<SearchModels> shared_models;
    std::shared_ptr<mpi::Executor> executor;
    if (ranks > 1) {
      shared_models = search_models(model, o);
      if (rank != 0) {
        mpi::serve(*shared_models, o, rank, ranks);
        return 0;
      }
      executor = std::make_shared<mpi::Executor>(*shared_models, o, ranks);
      o.executor = executor;
    }
    // Whatever ends rank 0's search (an error too), the workers are released before the reports.
    struct Release {
      std::shared_ptr<mpi::Executor>& e;
      ~Release() {
        if (e) e->stop();
      }
    } release{executor};
#endif
    cli::Progress bar(quiet);
    Reproduction reproduction(!cl.no_report && !cl.no_reproduction, flags.threads);
    const OptimizeSummary s = optimize(model, o, [&](const OptimizeProgress& p) {
      bar(p);
      // Not once interrupted: the table would not be written (a stop after this waits for it, ~1 s).
      if (p.phase == "companion" && p.iteration == p.iterations && !g_stop) reproduction.start();
    }, &g_stop);
    bar.finish();
#ifdef ABSORBER_WITH_MPI
    if (executor) {
      executor->stop();
      if (!quiet) {  // where the runs happened: every phase's batches go through the executor
        std::cout << "MPI: runs per rank:";
        for (long n : executor->runs_per_rank()) std::cout << " " << n;
        std::cout << "\n";
      }
    }
#endif
    return write_results(cl, model, o, s, reproduction);
  });
}
