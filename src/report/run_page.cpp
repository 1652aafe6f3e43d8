#include "report/run_page.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "absorber/search/convergence.hpp"
#include "report/html.hpp"
#include "report/summary_card.hpp"
#include "report/web_page.hpp"

namespace absorber::detail {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

const char* kGrey = "#9a9a9a";
const char* kBlue = "#1f77b4";
const char* kOrange = "#ff7f0e";
const char* kRed = "#d62728";
const char* kGreen = "#2ca02c";

json series(const std::string& name, const std::string& kind, json data, const std::string& color) {
  return {{"name", name}, {"kind", kind}, {"data", std::move(data)}, {"color", color}};
}
json axis(const std::string& name, bool log = false) { return {{"name", name}, {"log", log}}; }
bool finite(double v) { return std::isfinite(v); }
double round6(double v) { return std::stod(format_number(v, "%.6g")); }


json thinned(const CsvTable& c, double t_imp, const char* col = "endpoint_deflection_m") {
  return decimate(c.numbers("t_s"), c.numbers(col), t_imp, t_imp - 1.0, t_imp + 20.0, 2000, 600);
}

// The design id of evaluation i of evaluations.csv ("e" + index), as absorber-opt links them.
std::string eval_id(const std::string& index) { return "e" + index; }

struct Page {
  json figures = json::array();
  json designs = json::object();
  std::ostringstream body;
};

// A build sheet on the design panel: its parts as the summary card prints them, its warnings.
void attach_sheet(json& design, const json& sheet) {
  json rows = json::array();
  for (const auto& [part, v] : build_sheet_rows(sheet)) rows.push_back({part, v});
  design["sheet"] = rows;
  design["sheet_warnings"] = sheet.value("warnings", json::array());
}

// The results the design panel shows, by evaluations.csv's (and optimum.json's) names.
const char* const kResultColumns[] = {"objective_s", "attenuation_time_s", "residual_deflection_m", "peak_endpoint_deflection_m", "max_abs_beta_rad",
                                      "max_abs_stroke_m", "envelope_attenuation_time_s", "decay_integral_m2_s"};

// Every evaluation as a selectable design: its variables and results (the build-sheet panel).
void evaluation_designs(const CsvTable& ev, const std::vector<std::string>& vars, const json& linked, const json& sheets, Page* p) {
  const int status = ev.column("status");
  for (std::size_t r = 0; r < ev.rows.size() && r < 5000; ++r) {
    const auto& row = ev.rows[r];
    if (row.empty()) continue;
    json rows = json::array();
    std::string label = "evaluation " + row[0] + ":";
    for (const auto& v : vars) {
      const int c = ev.column(v);
      const std::string x = c >= 0 && static_cast<std::size_t>(c) < row.size() ? row[static_cast<std::size_t>(c)] : "";
      rows.push_back({v, x.empty() ? "-" : page_num(std::stod(x), "%.5g")});
      label += " " + v + " " + (x.empty() ? "-" : page_num(std::stod(x), "%.4g"));
    }
    if (status >= 0 && static_cast<std::size_t>(status) < row.size()) rows.push_back({"status", row[static_cast<std::size_t>(status)]});
    for (const char* c : kResultColumns) {
      const int k = ev.column(c);
      if (k < 0 || static_cast<std::size_t>(k) >= row.size() || row[static_cast<std::size_t>(k)].empty()) continue;
      std::string v = page_num(std::stod(row[static_cast<std::size_t>(k)]), "%.5g");
      if (std::string(c) == "attenuation_time_s" && ev.column("censored") >= 0 && row[static_cast<std::size_t>(ev.column("censored"))] == "1")
        v = "> " + v + " (censored)";
      if (std::string(c) == "residual_deflection_m" && ev.column("residual_exact") >= 0 && row[static_cast<std::size_t>(ev.column("residual_exact"))] == "0")
        v += " (not measured: the run stopped early)";
      rows.push_back({c, v});
    }
    const std::string id = eval_id(row[0]);
    json d = {{"label", label}, {"rows", rows}, {"response", nullptr}, {"points", json::object()}};
    if (linked.contains(id)) d["response"] = linked.at(id);
    if (sheets.contains(id)) attach_sheet(d, sheets.at(id));
    p->designs[id] = d;
  }
}

// The optimum itself (optimum.json), the reference the panel shows beside a selected design.
void optimum_design(const json& o, const std::vector<std::string>& vars, Page* p) {
  const json& opt = o.at("optimum");
  const json design = opt.value("design", json::object());
  json rows = json::array();
  for (const auto& v : vars) rows.push_back({v, design.contains(v) && design.at(v).is_number() ? page_num(design.at(v).get<double>(), "%.5g") : "-"});
  if (opt.contains("status") && opt.at("status").is_string()) rows.push_back({"status", opt.at("status")});
  for (const char* c : kResultColumns) {
    if (!opt.contains(c) || !opt.at(c).is_number()) continue;
    std::string v = page_num(opt.at(c).get<double>(), "%.5g");
    if (std::string(c) == "attenuation_time_s" && opt.value("censored", false)) v = "> " + v + " (censored)";
    rows.push_back({c, v});
  }
  json d = {{"label", "the optimum"}, {"rows", rows}, {"response", nullptr}, {"points", json::object()}};
  if (opt.contains("build_sheet") && opt.at("build_sheet").is_object()) attach_sheet(d, opt.at("build_sheet"));
  p->designs["opt"] = d;
}

// The designs to compare with the optimum (linked_responses.json's alternatives, chosen by
// analysis/report_runs.hpp), one row each: a click shows its response and build sheet.
void alternatives_table(const RunFacts& f, const CsvTable& ev, const json& alternatives, Page* p) {
  const json& o = f.optimum;
  if (!alternatives.is_array() || alternatives.empty() || !o.contains("bounds")) return;
  const std::vector<std::string> vars = design_variables(o);
  std::vector<double> lo, hi, xo;
  for (const auto& v : vars) {
    lo.push_back(o.at("bounds").at(v).at("lower").get<double>());
    hi.push_back(o.at("bounds").at(v).at("upper").get<double>());
    xo.push_back(o.at("optimum").at("design").at(v).get<double>());
  }
  std::vector<std::string> header{"evaluation", "distance from the optimum"};
  header.insert(header.end(), vars.begin(), vars.end());
  const std::vector<std::string> results{"attenuation_time_s", "residual_deflection_m", "peak_endpoint_deflection_m"};
  header.insert(header.end(), results.begin(), results.end());
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> ids;
  for (const auto& a : alternatives) {
    const std::string id = a.get<std::string>();
    const auto it = std::find_if(ev.rows.begin(), ev.rows.end(), [&](const std::vector<std::string>& r) { return !r.empty() && eval_id(r[0]) == id; });
    if (it == ev.rows.end()) continue;
    auto field = [&](const std::string& c) {
      const int k = ev.column(c);
      return k >= 0 && static_cast<std::size_t>(k) < it->size() ? (*it)[static_cast<std::size_t>(k)] : std::string();
    };
    std::vector<double> x;
    for (const auto& v : vars) x.push_back(field(v).empty() ? NAN : std::stod(field(v)));
    std::vector<std::string> row{(*it)[0], page_num(normalised_distance(x, xo, lo, hi), "%.3g")};
    for (const auto& v : vars) row.push_back(field(v).empty() ? "-" : page_num(std::stod(field(v)), "%.5g"));
    for (const auto& c : results) {
      const bool censored = c == results[0] && field("censored") == "1";  // a lower bound, as the panel prints it
      const bool stopped = c == "residual_deflection_m" && field("residual_exact") == "0";  // the run stopped once settled
      row.push_back(field(c).empty() ? "-" : (censored ? "> " : "") + page_num(std::stod(field(c)), "%.5g") + (censored ? " (censored)" : "") +
                                                 (stopped ? " (not measured)" : ""));
    }
    rows.push_back(row);
    ids.push_back(id);
  }
  if (rows.empty()) return;
  p->body << "<h3>Designs to compare with the optimum</h3>\n<p class=\"note\">The best exactly evaluated designs that differ from the "
             "optimum (and from each other) by at least " << page_num(kFlatSpread) << " in the normalised distance (each variable over its "
             "range, root mean square): other ways of building a good absorber. Click a row: its response is drawn beside the optimum's "
             "and its build sheet beside the optimum's.</p>\n"
          << "<div id=\"alternatives\">" << html_table(header, rows, ids, std::vector<bool>(header.size(), true)) << "</div>\n";
}

// The response with and without the absorber, opening on the impact's first seconds.
void response_figure(const RunFacts& f, const fs::path& d, double t_imp, const CsvTable& bare, Page* p) {
  json s = json::array();
  s.push_back(series("without absorber (bare arm)", "line", thinned(bare, t_imp), kGrey));
  s.back()["width"] = 1;
  if (fs::exists(d / "response.csv")) {
    const CsvTable with = read_csv((d / "response.csv").string());
    s.push_back(series(f.optimizer ? "with the optimum" : "with the absorber", "line", thinned(with, t_imp), kBlue));
  }
  if (fs::exists(d / "modal_amplitudes.csv")) {
    const CsvTable m = read_csv((d / "modal_amplitudes.csv").string());
    json up = decimate(m.numbers("t_s"), m.numbers("envelope_m"), t_imp, t_imp, t_imp, 0, 800), down = json::array();
    for (const auto& q : up) down.push_back({q[0], -q[1].get<double>()});
    s.push_back(series("slow-flow envelope", "line", up, kOrange));
    s.back()["dash"] = true;
    s.push_back(series("slow-flow envelope", "line", down, kOrange));
    s.back()["dash"] = true;
  }
  if (f.optimizer) {
    s.push_back(series("selected design", "line", json::array(), "#8c2d9c"));
    s.back()["role"] = "selected-response";
    s.back()["z"] = 3;
  }
  json marks = {{"hlines", {{{"y", f.threshold_m}, {"label", "threshold " + page_num(f.threshold_m) + " m"}},
                            {{"y", -f.threshold_m}, {"label", ""}}}}};
  double open_to = 5.0;
  if (f.t_a_s && *f.t_a_s > 0.0) {
    marks["vlines"] = {{{"x", *f.t_a_s}, {"label", "t_a = " + page_num(*f.t_a_s) + " s" + (f.censored ? " (censored)" : "")}, {"color", kGreen}}};
    open_to = std::max(open_to, 1.4 * *f.t_a_s + 1.0);
  }
  const auto t = bare.numbers("t_s");
  if (!t.empty()) open_to = std::min(open_to, t.back() - t_imp);
  p->figures.push_back({{"id", "response"}, {"kind", "xy"}, {"title", "Endpoint deflection with and without the absorber"},
                        {"x", axis("time after the impact [s]")}, {"y", axis("endpoint deflection [m]")}, {"series", s},
                        {"marks", marks}, {"zoom", {-0.5, round6(open_to)}}});
  p->body << figure_html("response",
                         "The endpoint's deflection after the impact without the absorber (grey) and with it (blue), the threshold "
                         "of t_a (dashed) and t_a (green)" + std::string(fs::exists(d / "modal_amplitudes.csv") ? "; dashed orange: the envelope the slow flow predicts" : "") +
                         ". It opens on the first seconds after the impact: scroll or drag the slider to zoom and pan over the whole run, hover to read values" +
                         (f.optimizer ? "; a design selected on the front or in a table is drawn in purple." : "."));
}

void modal_figures(const fs::path& d, double t_imp, Page* p) {
  for (bool undamped : {false, true}) {
    const std::string file = undamped ? "modal_amplitudes_undamped.csv" : "modal_amplitudes.csv";
    if (!fs::exists(d / file)) continue;
    const CsvTable m = read_csv((d / file).string());
    const auto t = m.numbers("t_s");
    // Smooth amplitudes: 500 slices draw them as finely as a screen shows.
    auto col = [&](const char* c) { return decimate(t, m.numbers(c), t_imp, t_imp, t_imp, 0, 500); };
    json s = json::array({series("a1: link amplitude [m]", "line", col("a1_m"), kBlue), series("a2: absorber amplitude [rad]", "line", col("a2_rad"), kRed)});
    s[1]["y2"] = true;
    const std::string id = undamped ? "modal_undamped" : "modal";
    p->figures.push_back({{"id", id}, {"kind", "xy"}, {"title", std::string("Modal amplitudes of the slow flow, ") + (undamped ? "without damping" : "with the absorber's damping")},
                          {"x", axis("time after the impact [s]")}, {"y", axis("a1 [m]")}, {"y2", axis("a2 [rad]")}, {"series", s}});
    p->body << figure_html(id, std::string("The slow flow's modal amplitudes: the link's (a1, left axis) and the absorber's (a2, right axis) ") +
                                   (undamped ? "with the dampers removed: the energy exchange repeats for ever." : "with the absorber's damping: energy moves to the rod and is dissipated there."));
  }
}

void beta0_figure(const fs::path& d, Page* p) {
  if (!fs::exists(d / "beta0_sensitivity.csv")) return;
  const CsvTable b = read_csv((d / "beta0_sensitivity.csv").string());
  const auto x = b.numbers("beta0_rad"), ta = b.numbers("attenuation_time_s"), cens = b.numbers("censored");
  json exact = json::array(), censored = json::array(), failed = json::array();
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!finite(ta[i])) failed.push_back({{"x", x[i]}, {"label", "failed"}, {"color", kGrey}, {"dash", true}});
    else (cens[i] > 0 ? censored : exact).push_back({x[i], ta[i]});
  }
  json s = json::array({series("t_a", "points", exact, kBlue), series("censored (lower bound)", "points", censored, kRed)});
  s[1]["hollow"] = true;
  s[1]["symbol"] = "triangle";
  p->figures.push_back({{"id", "beta0"}, {"kind", "xy"}, {"title", "t_a against the initial absorber angle beta0"},
                        {"x", axis("beta0 [rad]", true)}, {"y", axis("t_a [s]")}, {"series", s}, {"marks", {{"vlines", failed}}}});
  p->body << figure_html("beta0", "t_a against the rod's initial angle beta0 for the same impact (beta = 0 is an equilibrium the rod "
                                  "cannot leave, so t_a depends on beta0). Hollow triangles: censored, a lower bound; dashed lines: failed runs.");
}

// The fronts, clickable: each member selects its design (its response is precomputed).
void front_figures(const RunFacts& f, const fs::path& d, const CsvTable& ev, Page* p) {
  if (!fs::exists(d / "pareto.csv")) return;
  const json& o = f.optimum;
  const CsvTable pc = read_csv((d / "pareto.csv").string());
  const std::vector<std::string> vars = design_variables(o);
  const std::string opt_id = "opt";
  struct Front {
    std::string id, title, xname, ycol, xcol, filter;
    bool xlog, ylog;
  };
  std::vector<Front> fronts;
  if (o.contains("multi_objective")) {
    const auto names = o.at("multi_objective").at("objectives").get<std::vector<std::string>>();
    auto is_time = [](const std::string& n) { return n.size() > 2 && n.substr(n.size() - 2) == "_s"; };
    for (std::size_t b = 1; b < names.size(); ++b)
      fronts.push_back({"front" + std::to_string(b), "Pareto front: " + names[0] + " against " + names[b], names[b], "objective_" + names[0],
                        "objective_" + names[b], "", is_time(names[b]), is_time(names[0])});
  } else {
    fronts.push_back({"pareto_m3", "Pareto front: t_a against the added mass", vars.front(), "objective_s", "", "ta_vs_m3", false, true});
    fronts.push_back({"pareto_residual", "Pareto front: t_a against the residual", "residual_deflection_m", "objective_s", "", "ta_vs_residual", false, true});
  }
  for (const Front& fr : fronts) {
    json members = json::array(), knee = json::array(), cloud = json::array();
    const int fcol = pc.column("front"), ecol = pc.column("evaluation"), kcol = pc.column("knee");
    const int ycol = pc.column(fr.ycol);
    const int xcol = fr.filter.empty() ? pc.column(fr.xcol) : pc.column(vars.front() == "m3_kg" ? "m3_or_residual" : "m_or_residual");
    for (const auto& r : pc.rows) {
      if (!fr.filter.empty() && (fcol < 0 || r[static_cast<std::size_t>(fcol)] != fr.filter)) continue;
      if (xcol < 0 || ycol < 0 || ecol < 0) break;
      const double x = std::stod(r[static_cast<std::size_t>(xcol)]), y = std::stod(r[static_cast<std::size_t>(ycol)]);
      const std::string id = eval_id(r[static_cast<std::size_t>(ecol)]);
      members.push_back({round6(x), round6(y), id});
      if (kcol >= 0 && r[static_cast<std::size_t>(kcol)] == "1") knee.push_back({round6(x), round6(y), id});
      if (p->designs.contains(id)) p->designs[id]["points"][fr.id] = {round6(x), round6(y), id};
    }
    std::sort(members.begin(), members.end(), [](const json& a, const json& b) { return a[0].get<double>() < b[0].get<double>(); });
    // The figure opens on the front (its members are often close together against the cloud):
    // the box of its members, 15 % wider on each side.
    json zoom = nullptr, yzoom = nullptr;
    if (!members.empty()) {
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      for (const auto& m : members) {
        x0 = std::min(x0, m[0].get<double>()), x1 = std::max(x1, m[0].get<double>());
        y0 = std::min(y0, m[1].get<double>()), y1 = std::max(y1, m[1].get<double>());
      }
      const double px = x1 > x0 ? 0.15 * (x1 - x0) : 0.05 * std::abs(x0) + 1e-12, py = y1 > y0 ? 0.15 * (y1 - y0) : 0.05 * std::abs(y0) + 1e-12;
      zoom = {round6(x0 - px), round6(x1 + px)};
      yzoom = {round6(y0 - py), round6(y1 + py)};
    }
    if (!fr.filter.empty()) {  // every exact evaluation behind the front (grey)
      const auto ex = ev.numbers(fr.xname), ey = ev.numbers("objective_s");
      const int sc = ev.column("status");
      for (std::size_t i = 0; i < ev.rows.size(); ++i)
        if (sc >= 0 && ev.rows[i][static_cast<std::size_t>(sc)] == "exact" && finite(ex[i]) && finite(ey[i]))
          cloud.push_back({round6(ex[i]), round6(ey[i]), eval_id(ev.rows[i][0])});
    }
    json s = json::array();
    if (!cloud.empty()) {
      s.push_back(series("evaluated designs", "points", cloud, "#c8c8c8"));
      s.back()["size"] = 5;
    }
    s.push_back(series("front", "linepoints", members, kBlue));
    s.back()["z"] = 3;  // over the grey cloud: a click on a member selects the member
    s.push_back(series("knee (the optimum)", "points", knee, kOrange));
    s.back()["z"] = 3;
    s.back()["size"] = 14;
    s.back()["symbol"] = "rect";
    s.push_back(series("selected design", "points", json::array(), "#8c2d9c"));
    s.back()["role"] = "selected-point";
    s.back()["size"] = 18;
    s.back()["symbol"] = "diamond";
    s.back()["z"] = 4;
    p->figures.push_back({{"id", fr.id}, {"kind", "xy"}, {"title", fr.title}, {"x", axis(fr.xname, fr.xlog)},
                          // A linear y axis: ECharts zooms a log axis only by its whole decades.
                          {"y", axis(fr.ycol, false)}, {"series", s}, {"zoom", zoom}, {"yzoom", yzoom}});
    p->body << figure_html(fr.id, "The front of non-dominated designs (minimise both; blue), its knee (orange, the optimum) and every "
                                  "exactly evaluated design (grey). It opens on the front; the toolbar's restore button shows every "
                                  "evaluation. Click a point: its response and numbers appear above.");
  }
  (void)opt_id;
}

void history_figure(const RunFacts& f, const fs::path& d, const CsvTable& ev, Page* p) {
  if (!fs::exists(d / "history.csv")) return;
  const CsvTable h = read_csv((d / "history.csv").string());
  const auto it = h.numbers("iteration");
  // Each best so far as the first evaluation with that objective (both files print it alike):
  // the rule by which analysis/report_runs.cpp linked its response, so that a click selects it.
  std::map<std::string, std::string> first;
  const int oc = ev.column("objective_s"), bc = h.column("best_objective_s");
  for (const auto& r : ev.rows)
    if (oc >= 0 && static_cast<std::size_t>(oc) < r.size()) first.emplace(r[static_cast<std::size_t>(oc)], eval_id(r[0]));
  auto col = [&](const char* c) {
    json a = json::array();
    const auto v = h.numbers(c);
    const bool best = std::string(c) == "best_objective_s";
    for (std::size_t i = 0; i < it.size(); ++i) {
      if (!finite(v[i])) continue;
      a.push_back({it[i], round6(v[i])});
      const auto e = best && bc >= 0 ? first.find(h.rows[i][static_cast<std::size_t>(bc)]) : first.end();
      if (e == first.end()) continue;
      a.back().push_back(e->second);
      if (p->designs.contains(e->second) && !p->designs[e->second]["points"].contains("pso")) p->designs[e->second]["points"]["pso"] = a.back();
    }
    return a;
  };
  json s;
  json y = axis("objective [s]", true), y2 = nullptr;
  if (f.optimum.contains("multi_objective")) {
    s = json::array({series("hypervolume", "linepoints", col("hypervolume"), kBlue), series("designs in the archive", "step", col("archive_size"), kOrange)});
    s[1]["y2"] = true;
    y = axis("hypervolume");
    y2 = axis("designs in the archive");
  } else {
    s = json::array({series("best so far", "linepoints", col("best_objective_s"), kBlue), series("mean of the iteration", "linepoints", col("mean_objective_s"), kOrange)});
    s[0]["z"] = 3;  // over the mean: a click on a best so far selects its design
    s.push_back(series("selected design", "points", json::array(), "#8c2d9c"));
    s.back()["role"] = "selected-point";
    s.back()["size"] = 16;
    s.back()["symbol"] = "diamond";
    s.back()["z"] = 4;
  }
  json fig = {{"id", "pso"}, {"kind", "xy"}, {"title", "Convergence of the swarm"}, {"x", axis("iteration (0: the initial swarm)")}, {"y", y}, {"series", s}};
  if (!y2.is_null()) fig["y2"] = y2;
  p->figures.push_back(fig);
  p->body << figure_html("pso", std::string("The search's progress per iteration; the polish after it is in the tables below.") +
                                    (f.optimum.contains("multi_objective") ? "" : " Click a best so far: its response and build sheet appear above."));
}

void swarm_figure(const RunFacts& f, const fs::path& d, const CsvTable& ev, Page* p) {
  if (!fs::exists(d / "final_swarm.csv")) return;
  const CsvTable sw = read_csv((d / "final_swarm.csv").string());
  const std::vector<std::string> vars = design_variables(f.optimum);
  json axes = json::array(), lines = json::array(), opt = json::array();
  json od = json::array();
  for (const auto& v : vars) {
    const json& b = f.optimum.at("bounds").at(v);
    axes.push_back({{"name", v}, {"min", b.at("lower")}, {"max", b.at("upper")}});
    od.push_back(f.optimum.at("optimum").at("design").at(v));
  }
  std::vector<std::vector<double>> cols;
  for (const auto& v : vars) cols.push_back(sw.numbers(v));
  // The final swarm is the search phase's last batch (opt_report: final_swarm.csv): its members'
  // evaluation indices, so that a click on a line selects that design.
  std::vector<std::string> ids;
  const int phase = ev.column("phase");
  for (const auto& r : ev.rows)
    if (phase >= 0 && (r[static_cast<std::size_t>(phase)] == "pso" || r[static_cast<std::size_t>(phase)] == "mopso")) ids.push_back(eval_id(r[0]));
  const std::size_t first = ids.size() >= sw.rows.size() ? ids.size() - sw.rows.size() : 0;
  for (std::size_t i = 0; i < sw.rows.size(); ++i) {
    json l = json::array();
    for (const auto& c : cols) l.push_back(round6(c[i]));
    if (first + i < ids.size()) lines.push_back({{"value", l}, {"name", ids[first + i]}});
    else lines.push_back(l);
  }
  opt.push_back(od);
  p->figures.push_back({{"id", "swarm"}, {"kind", "parallel"}, {"title", "The final swarm in the design variables (axes: the bounds)"},
                        {"axes", axes}, {"groups", {{{"name", "final swarm"}, {"lines", lines}, {"color", kBlue}}, {{"name", "optimum"}, {"lines", opt}, {"color", kRed}, {"width", 4}, {"opacity", 1}}}}});
  p->body << figure_html("swarm", "The last iteration's swarm in the four variables, each axis from its lower to its upper bound; the optimum in red. "
                                  "Drag along an axis to brush; click a line to see that design's numbers.");
}

void scan_figures(const RunFacts& f, const fs::path& d, Page* p) {
  if (!fs::exists(d / "scans.csv") || !f.optimum.contains("scans")) return;
  const CsvTable sc = read_csv((d / "scans.csv").string());
  p->body << scans_section(sc, "fine", f.optimum.at("scans"), &p->figures);
}

}  // namespace

std::string scans_section(const CsvTable& sc, const std::string& which, const json& centres, json* figures) {
  std::ostringstream body;
  body << "<div class=\"cols\">\n";
  const auto x = sc.numbers("x"), ta = sc.numbers("attenuation_time_s"), cens = sc.numbers("censored"), env = sc.numbers("envelope_attenuation_time_s"),
             integral = sc.numbers("decay_integral_s");
  const int vcol = sc.column("variable"), scol = sc.column("scan");
  for (const json& c : centres) {
    const std::string var = c.at("variable").get<std::string>();
    json exact = json::array(), censored = json::array(), envelope = json::array(), integ = json::array(), failed = json::array();
    for (std::size_t i = 0; i < sc.rows.size(); ++i) {
      if (vcol < 0 || scol < 0 || sc.rows[i][static_cast<std::size_t>(vcol)] != var || sc.rows[i][static_cast<std::size_t>(scol)] != which) continue;
      if (!finite(ta[i])) {
        failed.push_back({{"x", x[i]}, {"label", "failed"}, {"color", kGrey}, {"dash", true}});
        continue;
      }
      (cens[i] > 0 ? censored : exact).push_back({x[i], ta[i]});
      envelope.push_back({x[i], env[i]});
      integ.push_back({x[i], integral[i]});
    }
    json s = json::array({series("t_a", "linepoints", exact, kRed), series("t_a censored (lower bound)", "points", censored, kRed),
                          series("envelope t_a", "linepoints", envelope, kBlue), series("decay integral (right axis)", "line", integ, kGreen)});
    s[1]["hollow"] = true;
    s[1]["symbol"] = "triangle";
    s[3]["y2"] = true;
    failed.push_back({{"x", c.at("center")}, {"label", "centre"}, {"color", "#555555"}, {"dash", true}});
    const std::string id = "scan_" + which + "_" + var;
    figures->push_back({{"id", id}, {"kind", "xy"}, {"title", var}, {"x", axis(var)}, {"y", axis("time after the impact [s]")},
                        {"y2", axis("decay integral [s]")}, {"series", s}, {"marks", {{"vlines", failed}}}});
    body << "<div>" << figure_html(id, "t_a (red; hollow: censored), the envelope's time (blue) and the decay integral (green, right axis) along " +
                                           html_escape(var) + ", the others at the centre (dashed).") << "</div>\n";
  }
  body << "</div>\n";
  return body.str();
}

std::string run_page(const RunFacts& f, const fs::path& d, const std::vector<std::string>& notes, const std::string& tables_html) {
  Page p;
  const CsvTable bare = read_csv((d / "response_uncontrolled.csv").string());
  // The impact's time as the report's runs recorded it (summary.json's scenario for older runs).
  double t_imp = f.impact_time_s;
  json linked = json::object(), sheets = json::object(), alternatives = json::array();
  if (fs::exists(d / "linked_responses.json")) {
    const json l = read_json(d / "linked_responses.json");
    linked = l.value("responses", json::object());
    sheets = l.value("build_sheets", json::object());  // older files have none
    alternatives = l.value("alternatives", json::array());
    if (l.contains("impact_time_s") && l.at("impact_time_s").is_number()) t_imp = l.at("impact_time_s").get<double>();
  }
  // Linked responses are stored on absolute time: shift them to time after the impact.
  for (auto& [id, pts] : linked.items())
    for (auto& q : pts) q[0] = round6(q[0].get<double>() - t_imp);
  CsvTable ev;
  if (f.optimizer && fs::exists(d / "evaluations.csv")) {
    ev = read_csv((d / "evaluations.csv").string());
    evaluation_designs(ev, design_variables(f.optimum), linked, sheets, &p);
  }
  if (f.optimizer) optimum_design(f.optimum, design_variables(f.optimum), &p);
  p.body << "<h1>" << (f.optimizer ? "Absorber optimisation" : "Absorber simulation") << ": model <code>" << html_escape(f.model)
         << "</code></h1>\n<p class=\"lead\">" << html_escape(f.scenario_statement) << ".</p>\n";
  p.body << (f.optimizer ? optimum_card(f.optimum, notes) : simulation_card(f.summary, notes));
  p.body << "<h2>The response with and without the absorber</h2>\n";
  if (fs::exists(d / "response_uncontrolled.csv")) response_figure(f, d, t_imp, bare, &p);
  if (f.optimizer) {
    p.body << "<h2>Choose a design</h2>\n<div class=\"cols\"><div id=\"selected-design\"><p class=\"note\">Click a design on a front, "
              "a best so far of the search, or a row of the tables.</p></div></div>\n";
    alternatives_table(f, ev, alternatives, &p);
    front_figures(f, d, ev, &p);
    p.body << "<h2>The search</h2>\n";
    history_figure(f, d, ev, &p);
    swarm_figure(f, d, ev, &p);
    if (f.optimum.contains("scans")) p.body << "<h2>The landscape through the optimum</h2>\n";
    scan_figures(f, d, &p);
  }
  if (!f.point_absorber) {
    p.body << "<h2>The slow flow and the initial angle</h2>\n";
    modal_figures(d, t_imp, &p);
    beta0_figure(d, &p);
  }
  p.body << tables_html;
  json data = {{"figures", p.figures}, {"designs", p.designs}};
  if (p.designs.contains("opt")) data["reference"] = "opt";  // the panel shows it beside the selected design
  // The knee (the optimum) selected first: its numbers in the panel, its point marked.
  for (const auto& fig : p.figures)
    for (const auto& s : fig.value("series", json::array()))
      if (!data.contains("initial") && s.value("name", "") == "knee (the optimum)" && !s.at("data").empty()) data["initial"] = s.at("data")[0][2];
  if (!data.contains("initial") && p.designs.contains("opt")) data["initial"] = "opt";
  return web_page(std::string("absorber-opt report: ") + (f.optimizer ? "optimisation" : "simulation") + ", model " + f.model, p.body.str(), data);
}

}  // namespace absorber::detail

namespace absorber {

namespace {

// "e" + the index, as the page names evaluations (appended: GCC 12 warns, wrongly, on "e" + string).
std::string evaluation_id(std::size_t e) {
  std::string id = "e";
  id += std::to_string(e);
  return id;
}

void link(const OptimizeSummary& s, std::size_t e, ReportRunsRequest* what) {
  if (e >= s.evaluations.size()) return;
  const std::string id = evaluation_id(e);
  for (const auto& l : what->linked)
    if (l.first == id) return;
  what->linked.emplace_back(id, s.evaluations[e].design);
}

}  // namespace

void link_comparison_designs(const OptimizeSummary& s, ReportRunsRequest* what) {
  what->torque_limit_N_m = s.options.constraints.max_spring_torque_N_m;
  if (s.multi) return;
  const Box box = s.options.bounds.box();
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < s.evaluations.size(); ++i)
    if (s.evaluations[i].status == EvaluationStatus::Exact && s.evaluations[i].feasible) order.push_back(i);
  // Stable: equal objectives keep the evaluations' order (deterministic).
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.evaluations[a].objective < s.evaluations[b].objective; });
  std::vector<std::vector<double>> kept{design_vector(s.optimum.design)};
  for (std::size_t i : order) {
    if (what->alternatives.size() >= kAlternatives) break;
    const std::vector<double> x = design_vector(s.evaluations[i].design);
    bool apart = true;
    for (const auto& k : kept) apart = apart && normalised_distance(x, k, box.lower, box.upper) >= kFlatSpread;
    if (!apart) continue;
    kept.push_back(x);
    what->alternatives.push_back(evaluation_id(i));
    link(s, i, what);
  }
  // The best so far of each iteration, the distinct ones, then thinned evenly.
  std::vector<std::size_t> best;
  for (const PsoIteration& h : s.pso.history)
    for (std::size_t i = 0; i < s.evaluations.size(); ++i)
      if (s.evaluations[i].objective == h.best) {
        if (best.empty() || best.back() != i) best.push_back(i);
        break;
      }
  const std::size_t n = best.size(), keep = std::min(n, kHistoryLinks);
  for (std::size_t k = 0; k < keep; ++k) link(s, best[keep < 2 ? n - 1 : k * (n - 1) / (keep - 1)], what);
}

}  // namespace absorber
