// absorber-sim: one simulation of the flexible arm with (or without) the absorber.
// Entry point of the kernel: scenario -> Model -> simulate -> summary (README.md).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "absorber/atomic_file.hpp"
#include "absorber/error.hpp"
#include "absorber/model.hpp"
#include "absorber/simulate.hpp"
#include "absorber/summary.hpp"
#include "cli_common.hpp"

using namespace absorber;

int main(int argc, char** argv) {
  CLI::App app{"absorber-sim: the flexible two-link arm with a 2:1 internal-resonance absorber, hit at t = 10 s"};
  cli::ScenarioSource src;
  std::string out_dir;
  bool coefficients = false, print_default = false, quiet = false;
  app.add_option("--scenario", src.scenario_file, "scenario JSON file (default: the embedded default)");
  app.add_option("--bounds", src.bounds_file, "bounds JSON file: its \"scenario\" member is used");
  app.add_option("--set", src.overrides, "design override NAME=VALUE (m3_kg, c2, rc3_m, r_m, beta0_rad, speed_m_s)");
  app.add_flag("--no-absorber", src.no_absorber, "the arm without absorber");
  app.add_option("--model", src.model, "paper (eqs 25-26, the default here) or exact");
  app.add_option("--modes", src.modes, "assumed modes of the exact model (1-5)");
  app.add_option("--out", out_dir, "write DIR/summary.json and DIR/response.csv");
  app.add_flag("--coefficients", coefficients, "print the coefficients of eqs (25)-(29), (64) as JSON");
  app.add_flag("--print-default", print_default, "print the embedded default scenario and exit");
  app.add_flag("--quiet", quiet, "no summary on stdout");
  if (const int status = cli::parse_command_line(app, "absorber-sim", argc, argv); status >= 0) return status;

  return cli::run_guarded("absorber-sim", [&]() -> int {
    if (print_default) {
      std::cout << default_scenario_json().dump(2) << "\n";
      return 0;
    }
    const Scenario scenario = cli::load_scenario(src);
    const Model model = Model::build(scenario);
    const auto design = model.default_design();
    Workspace ws(model);
    SimulateOptions opts;
    opts.record = !out_dir.empty();
    const SimulationResult res = simulate(model, ws, design, opts);
    if (!res.ok) throw SimulationError(res.failure);
    const auto coeffs = coefficients_json(model, res.coefficients);
    if (coefficients) std::cout << coeffs.dump(2) << "\n";
    if (!out_dir.empty()) {
      ensure_directory(out_dir);
      const auto dir = std::filesystem::path(out_dir);
      nlohmann::json summary = summary_json(model, design, res);
      summary["coefficients"] = coeffs;
      summary["scenario_input"] = to_json(scenario);
      write_file_atomically((dir / "response.csv").string(), [&](std::ostream& o) { write_response_csv(o, res.response); });
      write_file_atomically((dir / "summary.json").string(), [&](std::ostream& o) { o << summary.dump(2) << "\n"; });
    }
    if (!quiet && !coefficients) std::cout << summary_text(model, design, res);
    return 0;
  });
}
