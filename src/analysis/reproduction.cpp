#include "analysis/reproduction.hpp"

#include <omp.h>

#include <cstdio>
#include <exception>
#include <sstream>
#include <vector>

#include "absorber/core/error.hpp"
#include "absorber/model/model.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/model/paper.hpp"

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

json run_case(const Case& k) {
  Scenario s = paper_scenario();  // the printed impact unless the case calibrates
  s.model = k.model;
  if (k.calibrated) s.impact.target_peak_m = PaperStatements::uncontrolled_peak_m;
  const Model m = build_model(s);
  Workspace ws(m);
  const SimulationResult sec8 = simulate(m, ws, paper_sec8_design());
  const SimulationResult opt = simulate(m, ws, paper_optimum_design());
  // "0.6 m/s": twice the impact speed of this case (0.6 m/s itself for the printed impact).
  Scenario fast = s;
  fast.impact.target_peak_m.reset();
  fast.impact.speed_m_s = 2.0 * m.impact_speed_m_s();
  const Model mf = build_model(fast);
  const SimulationResult fopt = simulate(mf, ws, paper_optimum_design());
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

}  // namespace

json run_reproduction(int threads) {
  std::vector<json> cases(4);
  std::exception_ptr error;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (int i = 0; i < 4; ++i) {
    try {
      cases[static_cast<std::size_t>(i)] = run_case(kCases[i]);
    } catch (...) {
#pragma omp critical
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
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
