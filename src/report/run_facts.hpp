#pragma once
// What a run's directory says (summary.json of absorber-sim, optimum.json of absorber-opt), read
// once for both the interactive page and the print figures, and the page's input/result tables.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace absorber::detail {

struct RunFacts {
  bool optimizer = false;
  std::string model, scenario_statement, subtitle;
  double impact_time_s = 10.0, threshold_m = 0.01;
  std::optional<double> t_a_s, first_exchange_s;
  bool censored = false;
  bool point_absorber = false;  // a tmd or nes run: no slow flow, no beta0 (their figures left out)
  nlohmann::json summary, optimum;
};

// Throws InputError when the directory holds no run.
RunFacts run_facts(const std::filesystem::path& d);
nlohmann::json read_json(const std::filesystem::path& p);
// The design variables of an optimum.json, in order (older runs and the rod: the Sec 8 four).
std::vector<std::string> design_variables(const nlohmann::json& optimum);
std::string page_num(double v, const char* fmt = "%.4g");
std::string design_text(const nlohmann::json& d);
std::string time_text(const nlohmann::json& j, const char* key, const char* censored_key);
std::string activation_text(const nlohmann::json& j);
std::string kv_table(const std::vector<std::pair<std::string, std::string>>& rows);
// The Inputs and Results sections (HTML tables).
std::string inputs_and_results(const RunFacts& f);

}  // namespace absorber::detail
