#include "analysis/reproduction.hpp"

#include <cstdio>
#include <algorithm>
#include <exception>
#include <sstream>
#include <vector>

#include "absorber/core/error.hpp"
#include "absorber/model/model.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/model/paper.hpp"
#include "analysis/model_batch.hpp"
#include "dynamics/run_batch.hpp"

namespace absorber {

using json = nlohmann::json;

namespace {

struct Case {
  const char* id;
  const char* title;
  const char* model;
  bool calibrated;
};
constexpr Case kCases[4] = {{"printed-paper", "printed impact (0.3 m/s), paper model", "paper", false},
                            {"printed-exact", "printed impact (0.3 m/s), exact model", "exact", false},
                            {"calibrated-paper", "calibrated (peak 0.0881 m), paper model", "paper", true},
                            {"calibrated-exact", "calibrated (peak 0.0881 m), exact model", "exact", true}};

// A time that may be censored: {"value": t, "censored": bool}; a failed run: {"failed": why}.
json timed(const SimulationResult& r, const LevelCrossing& c) {
  if (!r.ok) return {{"failed", r.failure}};
  return {{"value", c.time_s}, {"censored", c.censored}};
}
json value(const SimulationResult& r, double v) {
  if (!r.ok) return {{"failed", r.failure}};
  return v;
}

// A case's scenario: the printed impact unless the case calibrates.
Scenario case_scenario(const Case& k) {
  Scenario s = paper_scenario();
  s.model = k.model;
  if (k.calibrated) s.impact.target_peak_m = PaperStatements::uncontrolled_peak_m;
  return s;
}

// "0.6 m/s": twice the impact speed of the case's model (0.6 m/s itself for the printed impact).
Scenario fast_scenario(const Case& k, const Model& m) {
  Scenario fast = case_scenario(k);
  fast.impact.target_peak_m.reset();
  fast.impact.speed_m_s = 2.0 * m.impact_speed_m_s();
  return fast;
}

json case_json(const Case& k, const Model& m, const Model& mf, const SimulationResult& sec8, const SimulationResult& opt,
               const SimulationResult& fopt) {
  const Metrics &a = sec8.metrics, &b = opt.metrics, &f = fopt.metrics;
  json c;
  c["id"] = k.id;
  c["title"] = k.title;
  c["model"] = k.model;
  c["impact_speed_m_s"] = m.impact_speed_m_s();
  c["uncontrolled_peak_m"] = m.uncontrolled().peak_endpoint_deflection_m;
  c["sec8"] = {{"reduction_50", timed(sec8, a.reductions[0])},
               {"reduction_25", timed(sec8, a.reductions[1])},
               {"reduction_10", timed(sec8, a.reductions[2])},
               {"attenuation", timed(sec8, a.attenuation)},
               {"max_abs_beta_rad", value(sec8, a.max_abs_beta_rad)}};
  c["paper_optimum"] = {{"attenuation", timed(opt, b.attenuation)},
                        {"residual_deflection_m", value(opt, b.residual_deflection_m)},
                        {"max_abs_beta_rad", value(opt, b.max_abs_beta_rad)}};
  c["double_speed"] = {{"impact_speed_m_s", mf.impact_speed_m_s()},
                       {"uncontrolled_peak_m", mf.uncontrolled().peak_endpoint_deflection_m},
                       {"attenuation", timed(fopt, f.attenuation)},
                       {"residual_deflection_m", value(fopt, f.residual_deflection_m)}};
  return c;
}

// Rows: what the paper states, where each case holds our number (a JSON pointer into a case),
// and why they differ.
struct Row {
  const char* quantity;
  const char* paper;
  const char* pointer;
  const char* why;
};
const Row kRows[] = {
    {"endpoint peak, arm alone (Fig 5)", "0.0881 m", "/uncontrolled_peak_m",
     "Table 1 with M0 v0 = 0.015 N s gives h/(m11 w) = 5e-5 m; the calibrated cases solve for the speed that gives 0.0881 m"},
    {"Sec 8 absorber: 50 % reduction (Fig 9)", "within 7 s", "/sec8/reduction_50",
     "printed impact: below the activation threshold, nothing is reduced; calibrated: the exchange is slower than the paper shows"},
    {"Sec 8 absorber: 75 % reduction", "within 10 s", "/sec8/reduction_25", "as above"},
    {"Sec 8 absorber: 90 % reduction", "within 15 s", "/sec8/reduction_10", "as above"},
    {"Sec 8 absorber: t_a to 0.01 m", "15 s", "/sec8/attenuation",
     "printed impact: the peak never reaches 0.01 m (t_a = 0); calibrated: the rod swings through radians, outside eqs (25)-(26)"},
    {"Sec 8 absorber: max abs(beta)", "not given", "/sec8/max_abs_beta_rad", "an angle of radians is outside the small-angle truncation"},
    {"paper's optimum: t_a to 0.01 m (Fig 10)", "2.3 s", "/paper_optimum/attenuation",
     "the rod tumbles (several rad); the paper model's t_a is erratic there, the exact model's smooth"},
    {"paper's optimum: residual (last 5 s)", "0.005 m", "/paper_optimum/residual_deflection_m",
     "without link damping the residual is what the absorber leaves; the paper gives no link damping"},
    {"twice the speed ('0.6 m/s', Fig 11): peak, arm alone", "not given", "/double_speed/uncontrolled_peak_m",
     "linear in the speed (Table 1: 1e-4 m at 0.6 m/s)"},
    {"twice the speed: t_a of the paper's optimum", "'quelled effectively and quickly'", "/double_speed/attenuation",
     "the paper gives no number; a failed run is the printed mass matrix turning singular (the rod beyond 12 rad)"},
};

// The cases' runs in order of dependence, each step one batch over the cases (dynamics/run_batch.hpp):
// the models, the Sec 8 absorber and the paper's optimum in them, the models at twice the speed,
// the paper's optimum there. A case that throws ends the table with its error (the first one of
// the earliest step, in the cases' order).
std::vector<json> run_cases(int threads) {
  std::vector<Scenario> scenarios;
  for (const Case& k : kCases) scenarios.push_back(case_scenario(k));
  const std::vector<detail::ModelOutcome> models = detail::build_models(scenarios, threads);
  for (const detail::ModelOutcome& m : models)
    if (m.error) std::rethrow_exception(m.error);
  std::vector<detail::RunSpec> runs;
  for (const detail::ModelOutcome& m : models) {
    runs.push_back({&*m.model, paper_sec8_design(), {}});
    runs.push_back({&*m.model, paper_optimum_design(), {}});
  }
  const std::vector<SimulationResult> designed = detail::simulate_runs(runs, threads);
  std::vector<Scenario> fast;
  for (std::size_t i = 0; i < models.size(); ++i) fast.push_back(fast_scenario(kCases[i], *models[i].model));
  const std::vector<detail::ModelOutcome> fast_models = detail::build_models(fast, threads);
  for (const detail::ModelOutcome& m : fast_models)
    if (m.error) std::rethrow_exception(m.error);
  std::vector<detail::RunSpec> fast_runs;
  for (const detail::ModelOutcome& m : fast_models) fast_runs.push_back({&*m.model, paper_optimum_design(), {}});
  const std::vector<SimulationResult> at_speed = detail::simulate_runs(fast_runs, threads);
  std::vector<json> cases;
  for (std::size_t i = 0; i < models.size(); ++i)
    cases.push_back(case_json(kCases[i], *models[i].model, *fast_models[i].model, designed[2 * i], designed[2 * i + 1], at_speed[i]));
  return cases;
}

}  // namespace

json run_reproduction(int threads) {
  const std::vector<json> cases = run_cases(std::max(1, threads));
  json j;
  j["statement"] =
      "Each number the paper states in Sec 8 beside what this project computes for the same inputs (Table 1, Sec 8 "
      "motion and impact, beta0 = 1e-3 rad, no link damping), per model and impact. Nothing is tuned to the paper.";
  j["cases"] = cases;
  j["rows"] = json::array();
  for (const Row& r : kRows) {
    json row = {{"quantity", r.quantity}, {"paper", r.paper}, {"why", r.why}, {"values", json::object()}};
    for (const json& c : cases) row["values"][c["id"].get<std::string>()] = c.at(json::json_pointer(r.pointer));
    j["rows"].push_back(row);
  }
  return j;
}

}  // namespace absorber
