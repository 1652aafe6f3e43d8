#include "cli_common.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "absorber/core/error.hpp"
#include "absorber/search/optimize.hpp"
#include "report/atomic_file.hpp"
#include "report/report.hpp"
#include "analysis/reproduction.hpp"
#include "report/reproduction_tables.hpp"


namespace absorber::cli {

Scenario load_scenario(const ScenarioSource& src) {
  if (!src.scenario_file.empty() && !src.bounds_file.empty())
    throw InputError("--bounds", src.bounds_file, "give either --scenario or --bounds, not both");
  Scenario s;
  if (!src.scenario_file.empty()) {
    s = parse_scenario(read_json_file(src.scenario_file));
  } else if (!src.bounds_file.empty()) {
    const nlohmann::json b = read_json_file(src.bounds_file);
    if (!b.is_object()) throw InputError("/", b.dump(), "a bounds file must be a JSON object");
    s = bounds_scenario(b);  // as absorber-opt reads it (its default model is "exact")
  } else {
    s = parse_scenario(default_scenario_json());
  }
  for (const auto& o : src.overrides) apply_override(s, o);
  apply_model_flags(s, src.model, src.modes);
  if (src.no_absorber) {
    for (const auto& o : src.overrides) {
      const std::string name = o.substr(0, o.find('='));
      const bool scenario_key = name.find('.') != std::string::npos && name.rfind("absorber.", 0) != 0;
      if (name != "speed_m_s" && name != "beta0_rad" && !scenario_key)
        throw InputError("--no-absorber", "given", "conflicts with --set " + o + " (a design for an absorber that is not there)");
    }
    s.absorber.enabled = false;
  }
  return s;
}

void apply_model_flags(Scenario& s, const std::string& model, int modes) {
  if (!model.empty()) {
    if (model != "paper" && model != "exact") throw InputError("--model", model, "must be paper or exact");
    s.model = model;
  }
  if (modes != 0) {
    if (modes < 1 || modes > kMaxModesAccepted)
      throw InputError("--modes", std::to_string(modes),
                       "must be in [1, " + std::to_string(kMaxModesAccepted) + "] (" + kModesLimitWhy + ")");
    s.modes = modes;
  }
}

int parse_command_line(CLI::App& app, const std::string& program, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return kExitBadInput;
  }
  return -1;
}

void write_reproduction(const std::string& dir, int threads) {
  ensure_directory(dir);
  const nlohmann::json r = run_reproduction(threads);
  const std::filesystem::path d(dir);
  write_file_atomically((d / "reproduction.md").string(), [&](std::ostream& o) { o << reproduction_markdown(r); });
  write_file_atomically((d / "reproduction.json").string(), [&](std::ostream& o) { o << r.dump(2) << "\n"; });
}

int report(const std::string& dir, const std::string& gnuplot, const std::string& export_format) {
  ReportOptions options;
  options.gnuplot = gnuplot;
  options.export_format = export_format;
  const ReportOutcome r = write_report(dir, options);
  if (!r.note.empty()) std::cerr << "report: " << r.note << "\n";
  return 0;
}

void check_export_format(const std::string& format) {
  if (!format.empty() && format != "svg" && format != "pdf" && format != "png")
    throw InputError("--export-figures", format, "must be svg, pdf or png");
}

int run_guarded(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const SimulationError& e) {
    std::cerr << program << ": simulation failed: " << e.what() << "\n";
    return kExitRunFailed;
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return kExitRunFailed;
  }
}

void check_output_directory(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("--out", dir, "cannot be created: " + ec.message());
  const fs::path probe = fs::path(dir) / (".absorber-write-probe." + std::to_string(::getpid()));
  {
    std::ofstream f(probe);
    if (!(f << "probe")) throw InputError("--out", dir, "is not writable");
  }
  fs::remove(probe, ec);
}

}  // namespace absorber::cli
