#include "report/landscape_page.hpp"

#include <cmath>
#include <sstream>

#include "report/html.hpp"
#include "report/opt_report.hpp"
#include "report/run_page.hpp"
#include "report/summary_card.hpp"
#include "report/web_page.hpp"

namespace absorber::detail {

using json = nlohmann::json;

namespace {
std::string n4(double v) { return format_number(v, "%.4g"); }
std::string value_text(const json& v) { return v.is_number() ? n4(v.get<double>()) : v.is_null() ? "-" : v.dump(); }
}  // namespace

namespace {

// The two heat maps over the grid (t_a and the decay integral), and each cell's numbers for the
// page's click panel.
void heat_maps(const Model& model, const LandscapeRun& run, json* figures_out, json* designs_out) {
  const auto& names = variable_names(run.family);
  const std::string na = names[static_cast<std::size_t>(run.grid.a)], nb = names[static_cast<std::size_t>(run.grid.b)];
  const double thr = model.threshold_m();
  json& figures = *figures_out;
  json& designs = *designs_out;
  const std::vector<double> c = design_vector(run.center);
  const double ca = c[static_cast<std::size_t>(run.grid.a)], cb = c[static_cast<std::size_t>(run.grid.b)];
  // The centre's cell: the grid point nearest to it on each axis (the marker sits on a category).
  auto nearest = [](const std::vector<double>& axis, double v) {
    std::size_t k = 0;
    for (std::size_t i = 1; i < axis.size(); ++i)
      if (std::abs(axis[i] - v) < std::abs(axis[k] - v)) k = i;
    return k;
  };
  const json marker = {{"name", "centre"}, {"at", {nearest(run.grid.xa, ca), nearest(run.grid.xb, cb)}}};
  json xa = json::array(), xb = json::array();
  for (double v : run.grid.xa) xa.push_back(r6(v));
  for (double v : run.grid.xb) xb.push_back(r6(v));
  struct Map {
    const char* id;
    const char* title;
    const char* name;
    const char* unit;
  };
  for (const Map& m : {Map{"heat_ta", "t_a over the grid", "t_a", "s"}, Map{"heat_integral", "decay integral over the grid", "decay integral", "s"}}) {
    const bool ta = std::string(m.id) == "heat_ta";
    json cells = json::array(), censored = json::array(), failed = json::array();
    for (std::size_t i = 0; i < run.grid.xa.size(); ++i)
      for (std::size_t j = 0; j < run.grid.xb.size(); ++j) {
        const DesignEvaluation& e = run.grid.points[i * run.grid.xb.size() + j];
        // Appended piece by piece: "g" + std::to_string(i) trips GCC 12's false -Wrestrict.
        std::string id = "g";
        id += std::to_string(i);
        id += "_";
        id += std::to_string(j);
        if (e.status != EvaluationStatus::Exact) {
          failed.push_back({i, j});
        } else {
          const double v = ta ? e.metrics.attenuation.time_s : e.metrics.decay_integral_m2_s / (thr * thr);
          cells.push_back({i, j, r6(v), id});
          if (ta && e.metrics.attenuation.censored) censored.push_back({i, j});
        }
        if (!ta) continue;
        json rows = json::array();
        const json d = design_json(e.design);
        for (auto it = d.begin(); it != d.end(); ++it)
          if (it.value().is_number()) rows.push_back({it.key(), format_number(it.value().get<double>(), "%.5g")});
        rows.push_back({"status", to_string(e.status)});
        if (e.status == EvaluationStatus::Exact) {
          rows.push_back({"attenuation_time_s", (e.metrics.attenuation.censored ? "> " : "") + n4(e.metrics.attenuation.time_s)});
          rows.push_back({"envelope_attenuation_time_s", n4(e.metrics.envelope_attenuation.time_s)});
          rows.push_back({"decay_integral_s", n4(e.metrics.decay_integral_m2_s / (thr * thr))});
          rows.push_back({"peak_endpoint_deflection_m", n4(e.metrics.peak_endpoint_deflection_m)});
        } else {
          rows.push_back({"why", e.reason});
        }
        designs[id] = {{"label", na + " " + n4(run.grid.xa[i]) + ", " + nb + " " + n4(run.grid.xb[j])}, {"rows", rows}, {"response", nullptr}};
      }
    figures.push_back({{"id", m.id}, {"kind", "heatmap"}, {"title", m.title}, {"x", {{"name", na}, {"values", xa}}}, {"y", {{"name", nb}, {"values", xb}}},
                       {"value", {{"name", m.name}, {"unit", m.unit}, {"log", true}}}, {"cells", cells}, {"censored", censored},
                       {"failed", failed}, {"marker", marker}, {"cell_id", "g{i}_{j}"}});
  }
}

// landscape.json as tables: what was run, the best grid point of each measure, the nearest jumps.
std::string what_was_run_html(const LandscapeRun& run, const json& summary, const std::string& na, const std::string& nb) {
  std::ostringstream body;
  body << "<h2>What was run</h2>\n";
  std::vector<std::vector<std::string>> best;
  for (const json& b : summary.at("best")) {
    if (!b.is_object()) continue;
    std::string d;
    for (auto it = b.at("design").begin(); it != b.at("design").end(); ++it)
      d += (d.empty() ? "" : ", ") + it.key() + " " + value_text(it.value());
    best.push_back({b.at("measure").get<std::string>(), n4(b.at("value").get<double>()), d});
  }
  body << html_table({"objective, model, grid", "value"},
                     {{"objective", summary.at("objective").get<std::string>()},
                      {"model", summary.at("model").get<std::string>()},
                      {"grid", std::to_string(run.grid.xa.size()) + " x " + std::to_string(run.grid.xb.size()) + " points over " + na + " x " + nb},
                      {"failed or rejected", std::to_string(summary.at("grid").at("failed_or_rejected").get<int>())},
                      {"wall time", format_number(run.wall_time_s, "%.1f") + " s"}})
       << "<h3>The best grid point of each measure</h3>\n" << html_table({"measure", "value", "design"}, best, {}, {false, true, false});
  std::vector<std::vector<std::string>> jumps;
  for (const json& s : summary.at("scans")) {
    const json& j = s.at("nearest_jump");
    jumps.push_back({s.at("variable").get<std::string>(), value_text(s.at("window")[0]) + " .. " + value_text(s.at("window")[1]),
                     j.is_object() ? value_text(j.at("at")) : "none", j.is_object() ? value_text(j.at("distance")) : "-",
                     j.is_object() ? value_text(j.at("t_a_change_s")) : "-"});
  }
  body << "<h3>Nearest jumps of t_a in the local scans</h3>\n"
       << html_table({"variable", "window", "jump at", "distance from the centre", "t_a change [s]"}, jumps, {}, {false, true, true, true, true})
       << "<p class=\"note\">Every number is in landscape.json, landscape.csv and scans.csv.</p>\n";
  return body.str();
}

}  // namespace

std::string landscape_page(const Model& model, const LandscapeRun& run, const json& summary, const CsvTable& scans) {
  const auto& names = variable_names(run.family);
  const std::string na = names[static_cast<std::size_t>(run.grid.a)], nb = names[static_cast<std::size_t>(run.grid.b)];
  json figures = json::array(), designs = json::object();
  const std::vector<double> c = design_vector(run.center);
  heat_maps(model, run, &figures, &designs);
  std::ostringstream body;
  body << "<h1>Objective landscape: " << html_escape(na) << " x " << html_escape(nb) << "</h1>\n<p class=\"lead\">Bounds "
       << html_escape(run.bounds_file) << ", family " << to_string(run.family) << ", model " << html_escape(model.scenario().model)
       << "; centre: " << html_escape(run.center_source) << ".</p>\n";
  std::vector<std::pair<std::string, std::string>> numbers;
  std::vector<std::string> warnings;
  const LocalRobustness& lr = run.robustness;
  numbers.push_back({n4(lr.center_attenuation_time_s) + " s", "t_a at the centre"});
  numbers.push_back({n4(lr.worst_attenuation_time_s) + " s", "worst t_a of its 24 neighbours"});
  for (const json& b : summary.at("best"))
    if (b.is_object()) numbers.push_back({n4(b.at("value").get<double>()) + " s", "best " + b.at("measure").get<std::string>() + " on the grid"});
  if (lr.on_cliff) warnings.push_back("The centre sits on a cliff: " + local_robustness_sentence(lr, run.family));
  if (summary.at("grid").at("failed_or_rejected").get<int>() > 0)
    warnings.push_back(std::to_string(summary.at("grid").at("failed_or_rejected").get<int>()) + " grid points failed or were rejected (grey cells).");
  std::ostringstream card;
  card << "<h3>The centre</h3>\n<table>\n";
  for (auto it = summary.at("center").at("design").begin(); it != summary.at("center").at("design").end(); ++it)
    card << "<tr><th>" << html_escape(it.key()) << "</th><td class=\"num\">" << html_escape(value_text(it.value())) << "</td></tr>\n";
  card << "</table>\n<p>" << html_escape(local_robustness_sentence(lr, run.family)) << "</p>\n";
  body << plain_card("The landscape at a glance", numbers, card.str(), warnings);
  body << "<h2>The grid</h2>\n<div class=\"cols\"><div>" << figure_html("heat_ta", "t_a (log colour scale, viridis) over " + html_escape(na) + " and " + html_escape(nb) +
                                                                               ", the other variables at the centre (+). Triangles: censored (a lower bound); grey: failed or rejected. Click a cell: its numbers.", "square")
       << "</div><div>" << figure_html("heat_integral", "The decay integral (log colour scale) over the same grid.", "square") << "</div></div>\n"
       << "<div id=\"selected-design\"><p class=\"note\">Click a cell of a heat map to see its design and numbers.</p></div>\n";
  json centres = json::array();
  for (std::size_t k = 0; k < c.size() && k < names.size(); ++k) centres.push_back({{"variable", names[k]}, {"center", c[k]}});
  body << "<h2>Scans through the centre over the box</h2>\n" << scans_section(scans, "coarse", centres, &figures);
  body << "<h2>Scans around the centre (+-5 local steps)</h2>\n" << scans_section(scans, "fine", centres, &figures);
  body << what_was_run_html(run, summary, na, nb);
  return web_page("Objective landscape: " + na + " x " + nb, body.str(), {{"figures", figures}, {"designs", designs}});
}

}  // namespace absorber::detail
