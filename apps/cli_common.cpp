#include "cli_common.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "absorber/core/error.hpp"
#include "absorber/search/optimize.hpp"
#include "core/atomic_file.hpp"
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

std::string find_bounds_file(const std::string& given, std::string* looked_in) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p(given);
  if (given.empty() || fs::exists(p, ec) || p.is_absolute()) return given;
  // Only a name, or bounds/NAME as the repository's commands write it.
  const fs::path rel = p.has_parent_path() && p.parent_path() == "bounds" ? p.filename() : p;
  if (rel.has_parent_path()) {
    if (looked_in) *looked_in = fs::absolute(p, ec).string();
    return "";
  }
  std::vector<fs::path> dirs;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path().parent_path() / ABSORBER_DATADIR_RELATIVE / "absorber" / "bounds");
  dirs.emplace_back(ABSORBER_INSTALLED_BOUNDS_DIR);
  dirs.emplace_back(ABSORBER_SOURCE_BOUNDS_DIR);
  std::string tried = fs::absolute(p, ec).string();
  for (const fs::path& d : dirs) {
    const fs::path f = d.lexically_normal() / rel;
    if (fs::is_regular_file(f, ec)) return f.string();
    tried += ", " + f.string();
  }
  if (looked_in) *looked_in = tried;
  return "";
}

int parse_command_line(CLI::App& app, const std::string& program, int argc, char** argv) {
  for (const char* flag : {"--bounds", "--rod", "--tmd", "--nes"}) {
    if (CLI::Option* o = app.get_option_no_throw(flag)) {
      o->transform(CLI::Validator(
          [](std::string& value) {
            std::string looked_in;
            const std::string found = find_bounds_file(value, &looked_in);
            if (found.empty()) return value + ": no such file (looked in " + looked_in + ")";
            value = found;
            return std::string();
          },
          "FILE", "bounds file"));
    }
  }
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

void write_reproduction(const std::string& dir, int threads) { write_reproduction(dir, run_reproduction(threads)); }

void write_reproduction(const std::string& dir, const nlohmann::json& r) {
  ensure_directory(dir);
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

Response decimate_response(const Response& r, double window_s) {
  const std::size_t n = r.t_s.size();
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < n;) {
    const double end = r.t_s[i] + window_s;
    std::size_t lo = i, hi = i, beta = i, j = i;
    for (; j < n && (j == i || r.t_s[j] < end); ++j) {
      if (r.endpoint_deflection_m[j] < r.endpoint_deflection_m[lo]) lo = j;
      if (r.endpoint_deflection_m[j] > r.endpoint_deflection_m[hi]) hi = j;
      if (std::abs(r.beta_rad[j]) > std::abs(r.beta_rad[beta])) beta = j;
    }
    for (std::size_t k : {lo, hi, beta}) keep.push_back(k);
    i = j;
  }
  if (n > 0) keep.push_back(0), keep.push_back(n - 1);
  std::sort(keep.begin(), keep.end());
  keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
  auto pick = [&](const std::vector<double>& v) {
    std::vector<double> out;
    if (v.size() != n) return out;  // a series not recorded stays empty
    out.reserve(keep.size());
    for (std::size_t k : keep) out.push_back(v[k]);
    return out;
  };
  Response d;
  d.t_s = pick(r.t_s);
  d.endpoint_deflection_m = pick(r.endpoint_deflection_m);
  d.phi1_m = pick(r.phi1_m);
  d.beta_rad = pick(r.beta_rad);
  d.phi1_rate_m_s = pick(r.phi1_rate_m_s);
  d.beta_rate_rad_s = pick(r.beta_rate_rad_s);
  d.dissipated_energy_J = pick(r.dissipated_energy_J);
  d.absorber_dissipated_energy_J = pick(r.absorber_dissipated_energy_J);
  return d;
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
