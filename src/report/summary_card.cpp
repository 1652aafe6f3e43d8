#include "report/summary_card.hpp"

#include <sstream>

#include "report/html.hpp"
#include "report/run_facts.hpp"

namespace absorber::detail {

using json = nlohmann::json;

namespace {

std::string esc(const std::string& s) { return html_escape(s); }

// A value of an optional block: "-" when the key is absent or not a number.
std::string number_at(const json& j, const char* key, const char* unit, const char* fmt = "%.4g") {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_number()) return "-";
  return page_num(j.at(key).get<double>(), fmt) + (unit[0] ? std::string(" ") + unit : "");
}
std::string seconds(const json& j, const char* key = "attenuation_time_s", const char* censored = "censored") {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_number()) return "-";
  return (j.value(censored, false) ? "> " : "") + page_num(j.at(key).get<double>()) + " s";
}
bool flag(const json& j, const char* key) { return j.is_object() && j.contains(key) && j.at(key).is_boolean() && j.at(key).get<bool>(); }
std::string text_at(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j.at(key).is_string() ? j.at(key).get<std::string>() : "";
}

std::string big(const std::string& value, const std::string& what, const std::string& id = "") {
  return "<div" + (id.empty() ? "" : " id=\"" + id + "\"") + "><b>" + esc(value) + "</b><span>" + esc(what) + "</span></div>";
}

// A design's variables as rows "name [unit]: value" (the names carry their units).
std::string design_rows(const json& d) {
  std::ostringstream os;
  os << "<table class=\"design\">\n";
  for (auto it = d.begin(); it != d.end(); ++it)
    if (it.value().is_number()) os << "<tr><th>" << esc(it.key()) << "</th><td class=\"num\">" << page_num(it.value().get<double>(), "%.5g") << "</td></tr>\n";
  os << "</table>\n";
  return os.str();
}

std::string warnings_html(const std::vector<std::string>& w) {
  if (w.empty()) return "<p class=\"note\">No warnings: no active bound, no cliff, nothing left out.</p>\n";
  std::ostringstream os;
  os << "<ul class=\"warnings\">\n";
  for (const auto& s : w) os << "<li>" << esc(s) << "</li>\n";
  os << "</ul>\n";
  return os.str();
}

// The blocks the optimiser may write beside the optimum; each shown only when present.
std::string extra_blocks(const json& o, std::vector<std::string>* warnings) {
  std::ostringstream os;
  if (o.contains("/optimum/build_sheet"_json_pointer) && o.at("/optimum/build_sheet"_json_pointer).is_object()) {
    const json& b = o.at("/optimum/build_sheet"_json_pointer);
    os << "<h3>Build sheet</h3>\n<table>\n";
    for (const auto& [part, v] : build_sheet_rows(b)) os << "<tr><th>" << esc(part) << "</th><td class=\"num\">" << esc(v) << "</td></tr>\n";
    os << "</table>\n";
    if (b.contains("warnings") && b.at("warnings").is_array())
      for (const json& w : b.at("warnings"))
        if (w.is_string()) warnings->push_back("Build sheet: " + w.get<std::string>());
  }
  if (o.contains("modal_convergence") && o.at("modal_convergence").is_object()) {
    const json& m = o.at("modal_convergence");
    // The tolerance as a fraction of t_a (tolerance_relative) or in seconds (tolerance_s).
    const std::string tol = m.contains("tolerance_relative") && m.at("tolerance_relative").is_number()
                                ? page_num(100.0 * m.at("tolerance_relative").get<double>(), "%.3g") + " %"
                                : number_at(m, "tolerance_s", "s");
    os << "<h3>Modal convergence</h3>\n<p>" << (flag(m, "converged") ? "Converged" : "NOT converged") << " (tolerance " << esc(tol)
       << "). " << esc(text_at(m, "message")) << "</p>\n";
    if (m.contains("runs") && m.at("runs").is_array()) {
      os << "<table>\n<tr><th>modes</th><th>t_a [s]</th><th>peak endpoint deflection [m]</th><th>residual deflection [m]</th></tr>\n";
      for (const json& r : m.at("runs"))
        os << "<tr><td class=\"num\">" << esc(r.contains("modes") ? r.at("modes").dump() : "-") << "</td><td class=\"num\">"
           << esc(seconds(r)) << "</td><td class=\"num\">" << esc(number_at(r, "peak_endpoint_deflection_m", "")) << "</td><td class=\"num\">"
           << esc(number_at(r, "residual_deflection_m", "")) << "</td></tr>\n";
      os << "</table>\n";
    }
    if (!flag(m, "converged")) warnings->push_back("Modal convergence: " + (text_at(m, "message").empty() ? std::string("t_a changes with the number of modes") : text_at(m, "message")));
  }
  if (o.contains("damping_sensitivity") && o.at("damping_sensitivity").is_array() && !o.at("damping_sensitivity").empty()) {
    os << "<h3>Structural damping of the link</h3>\n<table>\n<tr><th>link damping ratio</th><th>t_a with the absorber</th><th>t_a of the "
          "bare arm</th><th>ratio to the bare arm</th></tr>\n";
    for (const json& r : o.at("damping_sensitivity")) {
      // The design's run under "design" (or "optimum"), the bare arm's under "bare_arm".
      const json with = r.contains("design") ? r.at("design") : r.value("optimum", json::object());
      os << "<tr><td class=\"num\">" << esc(number_at(r, "link_damping_ratio", "")) << "</td><td class=\"num\">" << esc(seconds(with))
         << "</td><td class=\"num\">" << esc(seconds(r.value("bare_arm", json::object()))) << "</td><td class=\"num\">"
         << esc(number_at(r.value("benefit", json::object()), "ratio_to_bare_arm", "", "%.3g")) << "</td></tr>\n";
    }
    os << "</table>\n";
    std::string worse;
    for (const json& r : o.at("damping_sensitivity"))
      if (flag(r.value("benefit", json::object()), "worse_than_bare_arm")) worse += (worse.empty() ? "" : ", ") + number_at(r, "link_damping_ratio", "");
    if (!worse.empty())
      warnings->push_back("With the link's own damping ratio at " + worse + " the optimum is slower than the bare arm: the absorber only pays off on a lightly damped link.");
  }
  return os.str();
}

}  // namespace

std::vector<std::pair<std::string, std::string>> build_sheet_rows(const json& b) {
  std::vector<std::pair<std::string, std::string>> rows;
  if (!b.is_object()) return rows;
  for (auto it = b.begin(); it != b.end(); ++it) {
    if (it.key() == "warnings") continue;
    rows.emplace_back(it.key(), it.value().is_number() ? page_num(it.value().get<double>(), "%.5g")
                                : it.value().is_string() ? it.value().get<std::string>() : it.value().dump());
  }
  return rows;
}

std::string optimum_card(const json& o, const std::vector<std::string>& notes) {
  const json& opt = o.at("optimum");
  // Today's files name the arm without an absorber "uncontrolled"; newer ones "bare_arm".
  const json bare = o.contains("bare_arm") ? o.at("bare_arm") : o.value("uncontrolled", json::object());
  std::vector<std::string> warnings;
  std::ostringstream os;
  os << "<section class=\"card\" id=\"summary\">\n<h2 style=\"margin-top:0\">The answer</h2>\n<div class=\"big\">"
     << big(seconds(opt), "t_a of the optimum (time after the impact until the endpoint stays within " +
                              page_num(o.at("scenario").at("threshold_m").get<double>()) + " m)", "card-ta")
     << big(seconds(bare), "t_a of the bare arm (no absorber)", "card-bare");
  const json benefit = o.value("benefit", json::object());
  if (benefit.contains("ratio_to_bare_arm")) os << big(number_at(benefit, "ratio_to_bare_arm", "", "%.3g") + " x", "t_a against the bare arm's");
  if (benefit.contains("time_saved_s")) os << big(number_at(benefit, "time_saved_s", "s"), "time saved");
  os << big(number_at(opt, "peak_endpoint_deflection_m", "m"), "peak endpoint deflection (bare arm " + number_at(bare, "peak_endpoint_deflection_m", "m") + ")")
     << big(number_at(opt, "residual_deflection_m", "m"), "residual deflection (last 5 s)") << "</div>\n";
  os << "<div class=\"cols\"><div><h3>The optimum</h3>\n" << design_rows(opt.at("design"));
  if (!text_at(benefit, "message").empty()) os << "<p>" << esc(text_at(benefit, "message")) << "</p>\n";
  // Would another seed find it (the restarts' verdict; a single search says it cannot judge).
  if (o.contains("convergence") && o.at("convergence").is_object())
    os << "<p id=\"card-convergence\">" << esc(text_at(o.at("convergence"), "sentence")) << "</p>\n";
  if (o.contains("cross_check") && o.at("cross_check").is_object())
    os << "<p id=\"card-cross-check\">Second opinion: " << esc(text_at(o.at("cross_check"), "sentence")) << "</p>\n";
  os << "</div><div>" << extra_blocks(o, &warnings) << "</div></div>\n";

  if (flag(benefit, "worse_than_bare_arm")) warnings.insert(warnings.begin(), "The optimum is WORSE than the bare arm: " + text_at(benefit, "message"));
  if (o.contains("cross_check") && o.at("cross_check").is_object() && flag(o.at("cross_check"), "found_better"))
    warnings.push_back("Second opinion: " + text_at(o.at("cross_check"), "sentence"));
  if (o.contains("convergence") && o.at("convergence").is_object() && text_at(o.at("convergence"), "status") == "not_converged")
    warnings.push_back(text_at(o.at("convergence"), "sentence") + " " + text_at(o.at("convergence"), "advice"));
  if (flag(opt, "censored")) warnings.push_back("The optimum's t_a is censored: the endpoint is still above the threshold at the end of the run.");
  if (o.contains("absorber_engages") && o.at("absorber_engages").is_boolean() && !o.at("absorber_engages").get<bool>())
    warnings.push_back("The absorber does not swing out of its initial angle: it does not engage.");
  if (o.contains("active_bounds"))
    for (const json& a : o.at("active_bounds")) {
      std::string w = "Active bound: " + a.at("variable").get<std::string>() + " at its " + a.at("bound").get<std::string>() + " bound " +
                      number_at(a, "value", "");
      if (a.contains("attenuation_time_change_s") && a.at("attenuation_time_change_s").is_number())
        w += " (a step inward changes t_a by " + page_num(a.at("attenuation_time_change_s").get<double>()) + " s)";
      warnings.push_back(w + ": the box, not the physics, may fix it.");
    }
  if (o.contains("local_robustness") && flag(o.at("local_robustness"), "on_cliff")) {
    const json& lr = o.at("local_robustness");
    warnings.push_back("On a cliff: a neighbour within the manufacturing tolerances reaches t_a " + seconds(lr, "worst_attenuation_time_s", "") +
                       " against the optimum's " + seconds(lr, "center_attenuation_time_s", "") + ".");
  }
  if (o.contains("constraints") && o.at("constraints").is_object() && o.at("constraints").contains("optimum_feasible") &&
      !flag(o.at("constraints"), "optimum_feasible"))
    warnings.push_back("Mechanical demands: the optimum violates a design constraint (see the constraints in optimum.json).");
  // Past pi the rod goes over the top: it spins, which its bearing and stops must allow.
  if (opt.contains("max_abs_beta_rad") && opt.at("max_abs_beta_rad").is_number() && opt.at("max_abs_beta_rad").get<double>() > 3.14159265358979)
    warnings.push_back("Mechanical demands: the rod turns over (max |beta| " + page_num(opt.at("max_abs_beta_rad").get<double>()) +
                       " rad, beyond pi): its bearing must allow full turns.");
  if (flag(o, "interrupted")) warnings.push_back("The search was interrupted: " + text_at(o, "stop_reason"));
  if (flag(o, "nothing_to_attenuate")) warnings.push_back("Nothing to attenuate: the bare arm never reaches the threshold.");
  warnings.insert(warnings.end(), notes.begin(), notes.end());
  os << "<h3>Warnings</h3>\n" << warnings_html(warnings) << "</section>\n";
  return os.str();
}

std::string simulation_card(const json& s, const std::vector<std::string>& notes) {
  const json bare = s.contains("bare_arm") ? s.at("bare_arm") : s.value("uncontrolled", json::object());
  std::vector<std::string> warnings;
  std::ostringstream os;
  const bool above = s.value("ever_above_threshold", true);
  os << "<section class=\"card\" id=\"summary\">\n<h2 style=\"margin-top:0\">The answer</h2>\n<div class=\"big\">"
     << big(above ? seconds(s) : "0 s", "t_a (time after the impact until the endpoint stays within " + number_at(s, "threshold_m", "m") + ")", "card-ta")
     << big(seconds(bare), "t_a of the bare arm (no absorber)", "card-bare")
     << big(number_at(s, "peak_endpoint_deflection_m", "m"), "peak endpoint deflection (bare arm " + number_at(bare, "peak_endpoint_deflection_m", "m") + ")")
     << big(number_at(s, "residual_deflection_m", "m"), "residual deflection (last 5 s)") << "</div>\n";
  const json benefit = s.value("benefit", json::object());
  if (!text_at(benefit, "message").empty()) os << "<p>" << esc(text_at(benefit, "message")) << "</p>\n";
  if (flag(benefit, "worse_than_bare_arm")) warnings.push_back("The design is WORSE than the bare arm.");
  if (s.contains("design") && s.at("design").is_object()) os << "<h3>The design</h3>\n" << design_rows(s.at("design"));
  if (flag(s, "censored")) warnings.push_back("t_a is censored: the endpoint is still above the threshold at the end of the run.");
  if (s.contains("engages") && s.at("engages").is_boolean() && !s.at("engages").get<bool>())
    warnings.push_back("By the slow flow's estimate the absorber does not engage at this impact.");
  warnings.insert(warnings.end(), notes.begin(), notes.end());
  os << "<h3>Warnings</h3>\n" << warnings_html(warnings) << "</section>\n";
  return os.str();
}

std::string plain_card(const std::string& heading, const std::vector<std::pair<std::string, std::string>>& numbers,
                       const std::string& body_html, const std::vector<std::string>& warnings) {
  std::ostringstream os;
  os << "<section class=\"card\" id=\"summary\">\n<h2 style=\"margin-top:0\">" << esc(heading) << "</h2>\n<div class=\"big\">";
  for (const auto& [v, what] : numbers) os << big(v, what);
  os << "</div>\n" << body_html << "<h3>Warnings</h3>\n" << warnings_html(warnings) << "</section>\n";
  return os.str();
}

}  // namespace absorber::detail
