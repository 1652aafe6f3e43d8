#include "report/run_facts.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "absorber/core/error.hpp"
#include "report/html.hpp"

#include "model/families/family.hpp"

namespace absorber::detail {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {
std::string escape(const std::string& s) { return html_escape(s); }
}  // namespace


std::string page_num(double v, const char* fmt) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw InputError(p.string(), "missing", "the report needs this file of the run");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(p.string(), "unreadable", std::string("not valid JSON: ") + e.what());
  }
}

// ---------------------------------------------------------------- the run's facts

std::vector<std::string> design_variables(const json& optimum) {
  if (optimum.contains("variables")) return optimum.at("variables").get<std::vector<std::string>>();
  return {"m3_kg", "c2_N_m_s_per_rad", "rc3_m", "r_m"};
}

RunFacts run_facts(const fs::path& d) {
  RunFacts f;
  if (fs::exists(d / "optimum.json")) {
    f.optimizer = true;
    f.optimum = read_json(d / "optimum.json");
    f.model = f.optimum.at("model").get<std::string>();
    f.scenario_statement = f.optimum.at("scenario").at("statement").get<std::string>();
    f.threshold_m = f.optimum.at("scenario").at("threshold_m").get<double>();
    const json& o = f.optimum.at("optimum");
    if (o.contains("attenuation_time_s")) f.t_a_s = o.at("attenuation_time_s").get<double>();
    if (o.contains("first_exchange_time_s") && o.at("first_exchange_time_s").is_number())
      f.first_exchange_s = o.at("first_exchange_time_s").get<double>();
    f.censored = o.value("censored", false);
    f.point_absorber = f.optimum.contains("family");
  } else if (fs::exists(d / "summary.json")) {
    f.summary = read_json(d / "summary.json");
    // A family this build does not know counts as a point absorber (no rod angle to report).
    const families::Family* fam =
        f.summary.contains("family") && f.summary.at("family").is_string() ? families::find(f.summary.at("family").get<std::string>()) : nullptr;
    f.point_absorber = f.summary.contains("family") && f.summary.at("family").is_string() && (!fam || fam->kernel() != families::Kernel::Rod);
    f.model = f.summary.at("model").get<std::string>();
    f.scenario_statement = f.summary.at("scenario").at("statement").get<std::string>();
    f.threshold_m = f.summary.at("threshold_m").get<double>();
    if (f.summary.value("ever_above_threshold", false)) f.t_a_s = f.summary.at("attenuation_time_s").get<double>();
    f.censored = f.summary.value("censored", false);
    if (f.summary.contains("first_exchange_time_s") && f.summary.at("first_exchange_time_s").is_number())
      f.first_exchange_s = f.summary.at("first_exchange_time_s").get<double>();
    if (f.summary.contains("scenario_input")) f.impact_time_s = f.summary.at("scenario_input").at("impact").value("time_s", 10.0);
  } else {
    throw InputError(d.string(), "no summary.json or optimum.json", "not the output directory of absorber-sim or absorber-opt");
  }
  // Short enough for a plot title: model and what the impact is.
  const bool calibrated = f.scenario_statement.rfind("CALIBRATED", 0) == 0;
  f.subtitle = "model " + f.model + "; " + (calibrated ? "impact calibrated to an uncontrolled peak (see the page)" : f.scenario_statement);
  return f;
}

// ---------------------------------------------------------------- figures

std::string kv_table(const std::vector<std::pair<std::string, std::string>>& rows) {
  std::ostringstream os;
  os << "<table>\n";
  for (const auto& [k, v] : rows) os << "<tr><th>" << escape(k) << "</th><td>" << escape(v) << "</td></tr>\n";
  os << "</table>\n";
  return os.str();
}

std::string design_text(const json& d) {
  if (!d.contains("m3_kg")) {  // a point absorber: its family and its own variables
    std::string s = d.value("family", std::string("?")) + ":";
    bool first = true;
    for (auto it = d.begin(); it != d.end(); ++it) {
      if (it.key() == "family" || !it.value().is_number()) continue;
      s += (first ? " " : ", ") + it.key() + " = " + page_num(it.value().get<double>());
      first = false;
    }
    return s;
  }
  return "m3 = " + page_num(d.at("m3_kg").get<double>()) + " kg, c2 = " + page_num(d.at("c2_N_m_s_per_rad").get<double>()) +
         " N m s/rad, rc3 = " + page_num(d.at("rc3_m").get<double>()) + " m, r = " + page_num(d.at("r_m").get<double>()) + " m";
}

std::string time_text(const json& j, const char* key, const char* censored_key) {
  if (!j.contains(key) || j.at(key).is_null()) return "-";
  return page_num(j.at(key).get<double>()) + " s" + (j.value(censored_key, false) ? " (censored: still above at the end)" : "");
}

std::string activation_text(const json& j) {
  if (!j.contains("activation_threshold_m")) return "-";
  if (j.at("activation_threshold_m").is_null()) return "the slow flow failed: " + j.at("activation").value("failed", std::string("?"));
  std::string s = "threshold " + page_num(j.at("activation_threshold_m").get<double>()) + " m against a link amplitude of " +
                  page_num(j.at("activation").at("link_amplitude_m").get<double>()) + " m after the impact: " +
                  (j.at("engages").get<bool>() ? "engages" : "does NOT engage");
  if (!j.at("first_exchange_time_s").is_null())
    s += ", first exchange predicted " + page_num(j.at("first_exchange_time_s").get<double>()) + " s after the impact";
  return s;
}

std::string inputs_and_results(const RunFacts& f) {
  std::ostringstream os;
  if (f.optimizer) {
    const json& o = f.optimum;
    const json& opt = o.at("optimum");
    std::vector<std::pair<std::string, std::string>> in{
        {"program", "absorber-opt"},
        {"model", f.model},
        {"scenario", f.scenario_statement},
        {"threshold of t_a", page_num(f.threshold_m) + " m"},
        {"beta0", page_num(o.at("scenario").at("beta0_rad").get<double>()) + " rad"}};
    for (const std::string& k : design_variables(o))
      in.push_back({std::string("bounds ") + k, page_num(o.at("bounds").at(k).at("lower").get<double>()) + " .. " +
                                                    page_num(o.at("bounds").at(k).at("upper").get<double>())});
    const json& p = o.at("pso");
    in.push_back({"PSO", "swarm " + std::to_string(p.at("swarm_size").get<int>()) + ", " +
                             std::to_string(p.at("iterations_done").get<int>()) + " iterations, c1 " + page_num(p.at("cognitive").get<double>()) +
                             ", c2 " + page_num(p.at("social").get<double>()) + ", inertia " + page_num(p.at("inertia_start").get<double>()) +
                             " -> " + page_num(p.at("inertia_end").get<double>()) + ", seed " + std::to_string(o.at("seed").get<long>())});
    in.push_back({"polish", o.at("polish").at("algorithm").get<std::string>() + ", " +
                                std::to_string(o.at("polish").at("evaluations").get<int>()) + " evaluations (" +
                                o.at("polish").at("result").get<std::string>() + ")"});
    if (o.contains("objective")) in.push_back({"objective", o.at("objective").get<std::string>()});
    os << "<h2>Inputs</h2>\n" << kv_table(in);
    std::vector<std::pair<std::string, std::string>> res{
        {"optimum", design_text(opt.at("design"))},
        {"t_a of the optimum", time_text(opt, "attenuation_time_s", "censored")},
        {"residual (last 5 s)", opt.contains("residual_deflection_m") ? page_num(opt.at("residual_deflection_m").get<double>()) + " m" : "-"},
        opt.contains("max_abs_stroke_m")
            ? std::pair<std::string, std::string>{"max |stroke|", page_num(opt.at("max_abs_stroke_m").get<double>()) + " m"}
            : std::pair<std::string, std::string>{"max |beta|", opt.contains("max_abs_beta_rad") ? page_num(opt.at("max_abs_beta_rad").get<double>()) + " rad" : "-"},
        {"activation (slow flow)", activation_text(opt)},
        {"the paper's optimum, this model", time_text(o.at("paper_optimum"), "attenuation_time_s", "censored") +
                                                " (the paper: 2.3 s, residual 0.005 m)"},
        {"uncontrolled", "peak " + page_num(o.at("uncontrolled").at("peak_endpoint_deflection_m").get<double>()) + " m, t_a " +
                             time_text(o.at("uncontrolled"), "attenuation_time_s", "censored")},
        {"simulations", std::to_string(o.at("evaluations").at("simulations").get<long>()) + " (" +
                            std::to_string(o.at("evaluations").at("failed").get<long>()) + " failed), wall time " +
                            page_num(o.at("wall_time_s").get<double>()) + " s on " + std::to_string(o.at("threads").get<int>()) + " threads"}};
    if (opt.contains("envelope_attenuation_time_s"))  // the three measures whatever was minimised
      res.push_back({"the optimum's smooth measures", "envelope t_a " + page_num(opt.at("envelope_attenuation_time_s").get<double>()) +
                                                          " s, decay integral " + page_num(opt.at("decay_integral_m2_s").get<double>()) + " m^2 s"});
    if (o.contains("active_bounds") && !o.at("active_bounds").empty()) {
      std::string t;
      for (const json& a : o.at("active_bounds")) {
        t += (t.empty() ? "" : "; ") + a.at("variable").get<std::string>() + " at its " + a.at("bound").get<std::string>() + " bound";
        if (a.contains("attenuation_time_change_s"))
          t += " (a step inward: t_a " + page_num(a.at("attenuation_time_change_s").get<double>()) + " s)";
      }
      res.push_back({"active bounds", t + ". Where a step inward makes t_a worse, the box, not the physics, fixes the variable."});
    }
    if (o.contains("local_robustness")) {
      const json& lr = o.at("local_robustness");
      res.push_back({"local robustness (24 neighbours, 1 mm / 1 %)",
                     std::string(lr.at("on_cliff").get<bool>() ? "ON A CLIFF: " : "no cliff: ") + "t_a mean " +
                         page_num(lr.at("mean_attenuation_time_s").get<double>()) + " s, worst " +
                         page_num(lr.at("worst_attenuation_time_s").get<double>()) + " s"});
    }
    if (o.contains("in_other_model"))
      res.push_back({"the optimum in model " + o.at("in_other_model").at("model").get<std::string>(),
                     time_text(o.at("in_other_model").at("optimum"), "attenuation_time_s", "censored")});
    os << "<h2>Results</h2>\n" << kv_table(res);
  } else {
    const json& s = f.summary;
    std::vector<std::pair<std::string, std::string>> in{{"program", "absorber-sim"},
                                                        {"model", f.model},
                                                        {"scenario", f.scenario_statement},
                                                        {"threshold of t_a", page_num(f.threshold_m) + " m"}};
    if (!s.at("design").is_null()) {
      in.push_back({"design", design_text(s.at("design"))});
      if (s.at("design").contains("beta0_rad")) in.push_back({"beta0", page_num(s.at("design").at("beta0_rad").get<double>()) + " rad"});
    } else {
      in.push_back({"design", "no absorber"});
    }
    os << "<h2>Inputs</h2>\n" << kv_table(in);
    std::vector<std::pair<std::string, std::string>> res{
        {"peak endpoint deflection", page_num(s.at("peak_endpoint_deflection_m").get<double>()) + " m (uncontrolled " +
                                         page_num(s.at("uncontrolled").at("peak_endpoint_deflection_m").get<double>()) + " m; the paper: 0.0881 m)"},
        {"t_a", s.value("ever_above_threshold", false) ? time_text(s, "attenuation_time_s", "censored")
                                                       : "0 s: the deflection never reaches the threshold after the impact"},
        {"residual (last 5 s)", page_num(s.at("residual_deflection_m").get<double>()) + " m"},
        s.contains("max_abs_stroke_m") ? std::pair<std::string, std::string>{"max |stroke|", page_num(s.at("max_abs_stroke_m").get<double>()) + " m"}
                                       : std::pair<std::string, std::string>{"max |beta|", page_num(s.at("max_abs_beta_rad").get<double>()) + " rad"},
        {"activation (slow flow)", activation_text(s)}};
    os << "<h2>Results</h2>\n" << kv_table(res);
  }
  return os.str();
}


}  // namespace absorber::detail
