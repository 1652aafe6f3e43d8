// absorber-sim: one simulation of the flexible arm with (or without) the absorber.
// Entry point of the kernel: scenario -> Model -> simulate -> summary (docs/outputs.md).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <omp.h>

#include "core/atomic_file.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/impact.hpp"
#include "absorber/model/model.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/analysis/slow_flow.hpp"
#include "absorber/search/objective.hpp"
#include "report/hardware_report.hpp"
#include "report/report.hpp"
#include "absorber/report/summary.hpp"
#include "cli_common.hpp"

using namespace absorber;

namespace {

// The report's extra runs of a simulation: the run wrote its response and slow flow itself;
// the beta0 sweep only where asked.
absorber::ReportRunsRequest sim_report_request(bool beta0_sweep) {
  absorber::ReportRunsRequest r;
  r.design_response = false;
  r.damped_modal = false;
  r.beta0_sweep = beta0_sweep;
  return r;
}


// What both commands need: the run's inputs and the command line's choices.
struct SimCommand {
  const Scenario& scenario;
  const Model& model;
  const std::optional<AbsorberDesign>& design;
  const SlowFlowOptions& slow;
  const std::string& out_dir;
  bool coefficients, quiet, report;
  int modal_check_extra_modes;  // 0: no modal check
  bool record_full;             // response.csv: every step, or decimated (cli::decimate_response)
};

void write_modal_amplitudes(const std::filesystem::path& dir, const SlowFlowResult& sf) {
  write_file_atomically((dir / "modal_amplitudes.csv").string(), [&](std::ostream& o) { write_modal_amplitudes_csv(o, sf); });
}

// --model slowflow: the modulation equations instead of the full response.
int run_slow_flow_command(const SimCommand& c) {
  const Model& model = c.model;
  const auto& design = c.design;
  const auto& slow = c.slow;
  const std::string& out_dir = c.out_dir;
  const auto dir = std::filesystem::path(out_dir);
  if (c.coefficients) std::cout << coefficients_json(model, compute_coefficients(model, design)).dump(2) << "\n";
  const SlowFlowResult sf = run_slow_flow(model, design, slow);
  if (!sf.ok) throw SimulationError(sf.failure);
  if (!out_dir.empty()) {
    start_run_directory(out_dir);  // this run owns the directory's run files
    nlohmann::json summary = slow_flow_summary_json(model, *design, sf);
    summary["scenario_input"] = to_json(c.scenario);
    summary["impact"] = impact_equivalents_json(impact_equivalents(model));
    write_modal_amplitudes(dir, sf);
    write_file_atomically((dir / "summary.json").string(), [&](std::ostream& o) { o << summary.dump(2) << "\n"; });
    if (c.report) {
      for (const auto& f : write_report_data(out_dir, run_report_simulations(model, design, sim_report_request(false)))) std::cerr << "report: " << f << "\n";
      cli::report(out_dir);
    }
    write_run_manifest(out_dir, "absorber-sim");
  }
  if (!c.quiet && !c.coefficients) std::cout << slow_flow_summary_text(model, *design, sf);
  return 0;
}

// The full response of the paper or the exact model.
int run_simulation_command(const SimCommand& c) {
  const Model& model = c.model;
  const auto& design = c.design;
  const auto& slow = c.slow;
  const std::string& out_dir = c.out_dir;
  const auto dir = std::filesystem::path(out_dir);
  Workspace ws(model);
  SimulateOptions opts;
  opts.record = !out_dir.empty();
  const auto t0 = std::chrono::steady_clock::now();
  const SimulationResult res = simulate(model, ws, design, opts);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!res.ok) throw SimulationError(res.failure);
  // The slow flow's activation estimate of the design, for the summaries (~0.2 ms).
  const std::optional<ActivationEstimate> activation =
      design && has_rod_kernel(*design) ? std::optional<ActivationEstimate>(activation_at_impact(model, design)) : std::nullopt;
  // The same design with more beam modes, each calibrated like this run (the runs in parallel).
  std::optional<ModalConvergence> modal;
  if (c.modal_check_extra_modes > 0)
    modal = modal_convergence(model, *design, c.modal_check_extra_modes, std::max(1, omp_get_num_procs()));
  const auto coeffs = coefficients_json(model, res.coefficients);
  if (c.coefficients) std::cout << coeffs.dump(2) << "\n";
  if (!out_dir.empty()) {
    start_run_directory(out_dir);  // this run owns the directory's run files
    // The slow flow of the same design beside the full response (cheap; Figs 7-8 for any run).
    // A failed slow flow leaves the simulation's own results standing: said, and its file left out.
    if (design && has_rod_kernel(*design)) {  // the slow flow is the rod's (2:1 internal resonance)
      const SlowFlowResult sf = run_slow_flow(model, design, slow);
      if (sf.ok) {
        write_modal_amplitudes(dir, sf);
      } else {
        std::filesystem::remove(dir / "modal_amplitudes.csv");
        std::cerr << "absorber-sim: the slow flow failed, modal_amplitudes.csv not written: " << sf.failure << "\n";
      }
    }
    nlohmann::json summary = summary_json(model, design, res, activation);
    if (modal) summary["modal_convergence"] = modal_convergence_json(*modal);
    summary["coefficients"] = coeffs;
    summary["simulation_wall_time_s"] = wall_s;  // this one simulation (bench/scipy_peer.py reads it)
    summary["scenario_input"] = to_json(c.scenario);
    summary["impact"] = impact_equivalents_json(impact_equivalents(model));
    summary["response_csv"] = c.record_full ? "every sample (--record full)"
                                            : "decimated: per 20 ms the smallest and largest endpoint deflection and the "
                                              "largest |beta| (--record full: every sample)";
    const Response kept = c.record_full ? res.response : cli::decimate_response(res.response);
    write_file_atomically((dir / "response.csv").string(), [&](std::ostream& o) { write_response_csv(o, kept); });
    write_file_atomically((dir / "summary.json").string(), [&](std::ostream& o) { o << summary.dump(2) << "\n"; });
    if (c.report) {
      for (const auto& f : write_report_data(out_dir, run_report_simulations(model, design, sim_report_request(true)))) std::cerr << "report: " << f << "\n";
      cli::report(out_dir);
    }
    write_run_manifest(out_dir, "absorber-sim");
  }
  if (!c.quiet && !c.coefficients) {
    std::cout << summary_text(model, design, res, activation);
    std::cout << "  impact equivalents: " << impact_sentence(impact_equivalents(model)) << "\n";
    if (modal) std::cout << "  " << modal->message << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"absorber-sim: the flexible two-link arm with a 2:1 internal-resonance absorber, hit at t = 10 s"};
  cli::ScenarioSource src;
  std::string out_dir;
  bool coefficients = false, print_default = false, quiet = false;
  app.add_option("--scenario", src.scenario_file,
                 "scenario JSON file (default: the main job's scenario, as bounds/paper.json; --print-default shows it)");
  app.add_option("--bounds", src.bounds_file, "bounds JSON file: its \"scenario\" member is used");
  app.add_option("--set", src.overrides,
                 "override NAME=VALUE: a design value (m3_kg, c2, rc3_m, r_m, beta0_rad, speed_m_s) or any scenario key by its "
                 "dotted path (arm.link_damping_ratio=0.005)");
  app.add_flag("--no-absorber", src.no_absorber, "the arm without absorber");
  app.add_option("--model", src.model,
                 "exact (the default's), paper (eqs 25-26), or slowflow (the modulation equations 56-61 of eqs 25-26)");
  SlowFlowOptions slow;
  slow.sample_interpolant_degree = 5;  // modal_amplitudes.csv is for people: the finer output
  slow.sample_interval_s = 0.01;
  bool polar = false;
  app.add_option("--epsilon", slow.epsilon, "slowflow: the bookkeeping epsilon of eq (30) (results do not depend on it)");
  app.add_flag("--undamped", slow.undamped, "slowflow: zeta11 = zeta22 = 0 (the paper's Fig 7)");
  app.add_flag("--polar", polar, "slowflow: integrate the polar form (56)-(61) after the impact (default: Cartesian)");
  app.add_option("--modes", src.modes, "assumed modes of the exact model (1-5)");
  app.add_option("--out", out_dir,
                 "write DIR/summary.json, DIR/response.csv (not for slowflow) and DIR/modal_amplitudes.csv (with an absorber)");
  app.add_flag("--coefficients", coefficients, "print the coefficients of eqs (25)-(29), (64) as JSON");
  app.add_flag("--print-default", print_default, "print the default scenario and exit");
  std::string record = "decimated";
  app.add_option("--record", record,
                 "response.csv: decimated (default; per 20 ms the extremes of the endpoint deflection and |beta|) or full "
                 "(every sample)");
  app.add_flag("--quiet", quiet, "no summary on stdout");
  bool report = false;
  app.add_flag("--report", report,
               "also write DIR/report.html (figures by gnuplot; 3 more simulations: the arm alone, beta0 / 10, 10 beta0)");
  int modal_check = 0;
  app.add_flag("--modal-check{2}", modal_check,
               "also run the design with more beam modes (default 2 more; --modal-check=1 for one), each calibrated "
               "like this run, and say whether t_a has converged (summary.json modal_convergence)");
  if (const int status = cli::parse_command_line(app, "absorber-sim", argc, argv); status >= 0) return status;

  return cli::run_guarded("absorber-sim", [&]() -> int {
    if (print_default) {
      std::cout << default_scenario_json().dump(2) << "\n";
      return 0;
    }
    const bool slow_flow = src.model == "slowflow";
    if (slow_flow) src.model = "paper";  // the slow flow is derived from eqs (25)-(26)
    else if (!src.model.empty() && src.model != "paper" && src.model != "exact")
      throw InputError("--model", src.model, "must be paper, exact or slowflow");
    if (!(slow.epsilon > 0.0 && slow.epsilon <= 1.0))
      throw InputError("--epsilon", std::to_string(slow.epsilon), "must be in (0, 1]");
    if (polar) slow.form = SlowFlowForm::Polar;
    if (report && out_dir.empty()) throw InputError("--report", "set", "needs --out DIR");
    if (record != "decimated" && record != "full") throw InputError("--record", record, "must be decimated or full");
    const Scenario scenario = cli::load_scenario(src);
    // Every check on the inputs before the calibration, which simulates.
    const auto design = Model::uncalibrated(scenario).default_design();
    // The optimiser's rules for a buildable design hold here too (one validation for both).
    if (design)
      if (const auto why = design_rejection(Model::uncalibrated(scenario), *design)) throw InputError("/absorber/design: " + *why);
    if (modal_check < 0 || modal_check > kMaxModesAccepted - 1)
      throw InputError("--modal-check", std::to_string(modal_check), "must be in [1, " + std::to_string(kMaxModesAccepted - 1) + "]");
    if (modal_check > 0 && !design) throw InputError("--modal-check", "set", "checks a design: not with --no-absorber");
    if (!out_dir.empty()) cli::check_output_directory(out_dir);  // before the simulation
    const Model model = build_model(scenario);
    const SimCommand command{scenario, model, design, slow, out_dir, coefficients, quiet, report, modal_check, record == "full"};
    if (slow_flow) {
      if (!design) throw InputError("--no-absorber", "set", "the slow flow needs an absorber (a2 is its mode)");
      if (!has_rod_kernel(*design))
        throw InputError("/absorber/family", "\"" + to_string(design->family) + "\"", "the slow flow (Secs 5-7) is the 2:1 rod's; tmd and nes have none");
      return run_slow_flow_command(command);
    }
    return run_simulation_command(command);
  });
}
