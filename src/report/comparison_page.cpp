#include "report/comparison_page.hpp"

#include <cmath>
#include <sstream>

#include "report/comparison_axes.hpp"
#include "report/comparison_common.hpp"
#include "report/comparison_maps.hpp"
#include "report/html.hpp"
#include "report/opt_report.hpp"
#include "report/summary_card.hpp"
#include "report/web_page.hpp"
#include "model/families/family.hpp"

namespace absorber::detail {

using json = nlohmann::json;

namespace {

std::string family_name(const ComparisonResult& r, std::size_t f) { return to_string(r.families[f].family); }
std::string n3(double v) { return format_number(v, "%.3g"); }
using cmp::family_colour;
using cmp::Measure;

// One family's sweep: a line through the attenuated runs, censored runs as hollow triangles at
// their lower bound (never joined to the line), failed runs as dashed vertical lines.
void sweep_series(const ComparisonResult& r, std::vector<ComparisonPoint> FamilyComparison::*sweep, Measure m, json* series, json* vlines) {
  for (std::size_t f = 0; f < r.families.size(); ++f) {
    json line = json::array(), cens = json::array();
    for (const ComparisonPoint& p : r.families[f].*sweep) {
      if (!p.ok) {
        vlines->push_back({{"x", p.x}, {"label", family_name(r, f) + " failed"}, {"color", family_colour(f)}, {"dash", true}});
        continue;
      }
      (cmp::censored_of(p, m) ? cens : line).push_back({r6(p.x), r6(cmp::value_of(p, m))});
    }
    series->push_back({{"name", family_name(r, f)}, {"kind", "linepoints"}, {"data", line}, {"color", family_colour(f)}});
    series->push_back({{"name", family_name(r, f) + " censored (lower bound)"}, {"kind", "points"}, {"data", cens},
                       {"color", family_colour(f)}, {"hollow", true}, {"symbol", "triangle"}, {"size", 10}});
  }
}

std::string design_cell(const AbsorberDesign& d) {
  std::string s;
  const json j = design_json(d);
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.value().is_number()) s += (s.empty() ? "" : ", ") + it.key() + " " + format_number(it.value().get<double>(), "%.4g");
  return s;
}

// The damping axis and the budget sweep: their figures (into `figures`) and tables.
std::string axes_html(const ComparisonResult& r, json* figures) {
  std::ostringstream body;
  auto series_of = [](const std::string& name, const std::vector<ComparisonPoint>& ps, const char* col, bool dashed, json* series, double xscale) {
    json line = json::array(), cens = json::array(), over = json::array();
    for (const ComparisonPoint& p : ps) {
      if (!p.ok) continue;
      (!p.infeasible.empty() ? over : p.censored ? cens : line).push_back({r6(xscale * p.x), r6(p.attenuation_time_s)});
    }
    json l = {{"name", name}, {"kind", "linepoints"}, {"data", line}, {"color", col}};
    if (dashed) l["dash"] = true;
    series->push_back(l);
    if (!cens.empty())
      series->push_back({{"name", name + " censored (lower bound)"}, {"kind", "points"}, {"data", cens}, {"color", col}, {"hollow", true},
                         {"symbol", "triangle"}, {"size", 10}});
    if (!over.empty())
      series->push_back({{"name", name + " infeasible (over the budget)"}, {"kind", "points"}, {"data", over}, {"color", col},
                         {"hollow", true}, {"symbol", "diamond"}, {"size", 10}});
  };
  if (!r.bare_damping.empty()) {
    json series = json::array(), bare = json::array();
    for (const BareArmPoint& b : r.bare_damping)
      if (b.ok) bare.push_back({r6(100.0 * b.x), r6(b.bare_arm.attenuation_time_s)});
    series.push_back({{"name", "bare arm"}, {"kind", "linepoints"}, {"data", bare}, {"color", "#555555"}, {"dash", true}});
    for (std::size_t f = 0; f < r.families.size(); ++f) {
      series_of(family_name(r, f) + " re-optimised", r.families[f].damping, family_colour(f), false, &series, 100.0);
      series_of(family_name(r, f) + " design-point optimum re-run", r.families[f].damping_rerun, family_colour(f), true, &series, 100.0);
    }
    figures->push_back({{"id", "damping"}, {"kind", "xy"}, {"title", "Attenuation against the link's structural damping"},
                        {"x", {{"name", "link damping ratio [%]"}}}, {"y", {{"name", "t_a [s]"}, {"log", true}}}, {"series", series}});
    body << "<h2>Structural damping</h2>\n"
         << figure_html("damping", html_escape(damping_finding(r)) + " Solid: each family re-optimised at each ratio; dashed: its design-point "
                                   "optimum as built, re-run; grey: the bare arm (censored bare-arm times at their lower bound).");
    std::vector<std::vector<std::string>> t;
    for (std::size_t i = 0; i < r.bare_damping.size(); ++i) {
      const BareArmPoint& b = r.bare_damping[i];
      std::vector<std::string> row{n3(100.0 * b.x) + " %", !b.ok ? "failed" : (b.bare_arm.censored ? "> " : "") + n3(b.bare_arm.attenuation_time_s)};
      for (const FamilyComparison& fc : r.families)
        for (const ComparisonPoint* p : {&fc.damping[i], &fc.damping_rerun[i]})
          row.push_back(cmp::with_ratio(*p, false));
      t.push_back(row);
    }
    std::vector<std::string> header{"link damping ratio", "bare arm t_a [s]"};
    for (const FamilyComparison& fc : r.families) {
      header.push_back(to_string(fc.family) + " re-optimised");
      header.push_back(to_string(fc.family) + " re-run");
    }
    body << html_table(header, t, {}, std::vector<bool>(header.size(), true));
  }
  const std::vector<std::string> findings = budget_findings(r);
  std::size_t k = 0;
  for (const std::string unit : {"m", "rad"}) {
    const auto cols = cmp::columns(r, &FamilyComparison::budget_sweep, unit);
    if (cols.empty() || cols[0].points->empty()) continue;
    json series = json::array();
    std::vector<std::vector<std::string>> t(cols[0].points->size());
    for (std::size_t i = 0; i < t.size(); ++i) t[i].push_back(format_number((*cols[0].points)[i].x, "%.4g"));
    for (std::size_t c = 0; c < cols.size(); ++c) {
      std::size_t f = 0;
      while (f < r.families.size() && family_name(r, f) != cols[c].name) ++f;
      series_of(cols[c].name, *cols[c].points, family_colour(f), false, &series, 1.0);
      for (std::size_t i = 0; i < t.size(); ++i) {
        const ComparisonPoint& p = (*cols[c].points)[i];
        t[i].push_back(cmp::show(p, cmp::Measure::Attenuation) + (p.ok && p.infeasible.empty() ? ", " + n3(p.max_abs_coordinate) + " " + unit : ""));
      }
    }
    const std::string id = unit == "m" ? "budget_travel" : "budget_swing";
    const std::string what = unit == "m" ? "travel" : "swing";
    figures->push_back({{"id", id}, {"kind", "xy"}, {"title", "Attenuation against the " + what + " budget"},
                        {"x", {{"name", what + " budget [" + unit + "]"}, {"log", true}}}, {"y", {{"name", "t_a [s]"}, {"log", true}}},
                        {"series", series}});
    body << "<h2>The " << what << " budget</h2>\n"
         << figure_html(id, html_escape(findings[k++]) + " Each family re-optimised at the equal mass under each budget; hollow diamonds: "
                            "the search found no design within it (infeasible, not a result).");
    std::vector<std::string> header{what + " budget [" + unit + "]"};
    for (const auto& c : cols) header.push_back(c.name + ": t_a [s], " + what + " used");
    body << html_table(header, t, {}, std::vector<bool>(header.size(), true));
  }
  return body.str();
}

// Damping against amplitude: each optimum's curve and the bare arm's (log amplitude axis), one
// sentence per curve below it.
std::string amplitude_damping_html(const ComparisonResult& r, json* figures) {
  // At most ~500 windows a curve on the page (a link of ~35 Hz gives thousands over 90 s; every
  // window is in damping_vs_amplitude.csv).
  auto line = [](const EffectiveDampingCurve& c) {
    json pts = json::array();
    const std::size_t stride = c.points.size() / 500 + 1;
    for (std::size_t i = 0; i < c.points.size(); i += stride) pts.push_back({r6(c.points[i].amplitude_m), r6(100.0 * c.points[i].zeta_eff)});
    return pts;
  };
  json series = json::array();
  series.push_back({{"name", "bare arm"}, {"kind", "line"}, {"data", line(r.bare_arm_amplitude_damping)}, {"color", "#555555"}, {"dash", true}});
  for (std::size_t f = 0; f < r.families.size(); ++f)
    series.push_back({{"name", family_name(r, f)}, {"kind", "line"}, {"data", line(r.families[f].amplitude_damping)}, {"color", family_colour(f)}});
  figures->push_back({{"id", "amplitude_damping"}, {"kind", "xy"}, {"title", "Damping against amplitude"},
                      {"x", {{"name", "link mode amplitude at the tip [m]"}, {"log", true}}}, {"y", {{"name", "effective damping ratio [%]"}}},
                      {"series", series}});
  std::string caption =
      "The link mode's effective damping ratio against its amplitude, over the decay of each optimum's recorded run at the design impact "
      "and the bare arm's (the cycle-mean energy of the mode, a log decrement over " +
      std::to_string(r.bare_arm_amplitude_damping.window_cycles) +
      " cycles; the amplitude is the tip deflection that energy corresponds to). A linear absorber's curve is flat; a nonlinear one's "
      "shows where it engages.";
  std::ostringstream body;
  body << "<h2>Damping against amplitude</h2>\n" << figure_html("amplitude_damping", html_escape(caption)) << "<ul>\n";
  for (const std::string& s : amplitude_damping_sentences(r)) body << "<li>" << html_escape(s) << "</li>\n";
  body << "</ul>\n";
  // The linear frequency response of the absorbers with a linear spring, Den Hartog's fixed points marked.
  json lin = json::array(), marks = json::array();
  bool bare = false;
  for (std::size_t f = 0; f < r.families.size(); ++f) {
    const auto& l = r.families[f].linear_response;
    if (!l || !l->curve.ok) continue;
    json with = json::array(), without = json::array();
    for (std::size_t i = 0; i < l->curve.frequency_ratio.size(); ++i) {
      with.push_back({r6(l->curve.frequency_ratio[i]), r6(l->curve.with_absorber[i])});
      without.push_back({r6(l->curve.frequency_ratio[i]), r6(l->curve.bare_arm[i])});
    }
    if (!bare) lin.push_back({{"name", "bare arm"}, {"kind", "line"}, {"data", without}, {"color", "#555555"}, {"dash", true}});
    bare = true;
    lin.push_back({{"name", family_name(r, f)}, {"kind", "line"}, {"data", with}, {"color", family_colour(f)}});
    json fixed = json::array();
    for (const FixedPoint& p : l->den_hartog) fixed.push_back({r6(p.frequency_ratio), r6(p.amplitude)});
    lin.push_back({{"name", family_name(r, f) + ": Den Hartog's fixed points"}, {"kind", "points"}, {"data", fixed}, {"color", family_colour(f)},
                   {"hollow", true}, {"symbol", "circle"}, {"size", 10}});
  }
  if (bare) {
    figures->push_back({{"id", "linear_response"}, {"kind", "xy"}, {"title", "Linear frequency response of the tip"},
                        {"x", {{"name", "frequency / the bare arm's link frequency"}}}, {"y", {{"name", "|tip| / static tip"}, {"log", true}}},
                        {"series", lin}});
    body << figure_html("linear_response", html_escape(linear_response_finding(r)) +
                                                " Hollow circles: Den Hartog's fixed points for each absorber's mass ratio and tuning, which "
                                                "every damping's curve passes through.");
  }
  return body.str();
}

}  // namespace

namespace {

// The heading and the answer card: each family's t_a at the design impact beside the bare arm's,
// and what the reader must know first.
std::string answer_html(const ComparisonResult& r, const std::vector<std::string>& findings, bool quick) {
  std::ostringstream body;
  std::vector<std::string> warnings;
  if (quick)
    warnings.push_back("A QUICK STUDY (--quick): " + (r.options.pso_iterations ? std::to_string(*r.options.pso_iterations) : std::string("few")) +
                       " PSO iterations per optimum and a few sweep points: a first look, not a result to build from.");
  else if (r.options.pso_iterations)
    warnings.push_back("Every search ran " + std::to_string(*r.options.pso_iterations) + " PSO iterations (--iterations), not the bounds files' number.");
  if (r.failed > 0) warnings.push_back(std::to_string(r.failed) + " of " + std::to_string(r.simulations) + " simulations failed (listed below).");
  for (const FamilyComparison& fc : r.families)
    if (fc.optimum.status == EvaluationStatus::Failed || fc.optimum.status == EvaluationStatus::Rejected)
      warnings.push_back(to_string(fc.family) + ": its optimum failed: " + fc.optimum.reason);
  // The answer: each family's t_a at the design impact beside the bare arm's.
  std::vector<std::pair<std::string, std::string>> numbers;
  const std::string bare_ta = (r.bare_arm.censored ? "> " : "") + n3(r.bare_arm.attenuation_time_s) + " s";
  for (const FamilyComparison& fc : r.families) {
    const DesignEvaluation& e = fc.optimum;
    const bool ok = e.status != EvaluationStatus::Failed && e.status != EvaluationStatus::Rejected;
    const std::string ta = (e.metrics.attenuation.censored ? "> " : "") + n3(e.metrics.attenuation.time_s) + " s";
    numbers.push_back({!fc.infeasible.empty() ? "infeasible" : ok ? ta : "failed",
                       "t_a of the " + to_string(fc.family) + " optimum at " + n3(r.options.added_mass_kg) + " kg" +
                           (!fc.infeasible.empty() ? " (its best design, " + ta + ", breaks the travel budget)" : "")});
  }
  for (const std::string& w : headline_warnings(r)) warnings.push_back(w);
  numbers.push_back({bare_ta, "t_a of the bare arm (no absorber; link damping ratio " + n3(r.scenario.arm.link_damping_ratio) + ")"});
  std::ostringstream card_body;
  card_body << "<ul>\n";
  for (const auto& f : findings) card_body << "<li>" << html_escape(f) << "</li>\n";
  card_body << "</ul>\n";
  body << "<h1>Is the 2:1 rod worth it? " << r.families.size() << " absorber families at " << html_escape(n3(r.options.added_mass_kg)) << " kg"
       << (quick ? " (quick study)" : "") << "</h1>\n<p class=\"lead\">Model <code>" << html_escape(r.scenario.model)
       << "</code>, impact at t = " << html_escape(n3(r.scenario.impact.time_s)) << " s with speed " << html_escape(format_number(r.design_speed_m_s, "%.6g"))
       << " m/s (bare-arm endpoint peak " << html_escape(format_number(r.design_uncontrolled_peak_m, "%.4g")) << " m), t_a to "
       << html_escape(n3(r.threshold_m)) << " m.</p>\n"
       << plain_card("The answer", numbers, card_body.str(), warnings);
  return body.str();
}

// The optima at the design impact, one row per family and the bare arm's.
std::string optima_table_html(const ComparisonResult& r) {
  std::ostringstream body;
  std::vector<std::vector<std::string>> rows;
  for (const FamilyComparison& fc : r.families) {
    const DesignEvaluation& e = fc.optimum;
    const bool ok = e.status != EvaluationStatus::Failed && e.status != EvaluationStatus::Rejected;
    rows.push_back({to_string(fc.family), design_cell(e.design), design_cell(fc.fixed_design),
                    !fc.infeasible.empty() ? "infeasible: " + fc.infeasible
                    : ok ? (e.metrics.attenuation.censored ? "> " : "") + format_number(e.metrics.attenuation.time_s, "%.4g") : "failed: " + e.reason,
                    benefit_cell(fc), ok ? format_number(e.metrics.peak_endpoint_deflection_m, "%.4g") : "-",
                    ok ? n3(e.metrics.residual_deflection_m) : "-",
                    ok ? n3(e.metrics.max_abs_beta_rad) + families::get(fc.family).coordinate_unit_text() : "-",
                    fc.energy_ok ? format_number(100.0 * fc.absorber_share_at_end, "%.1f") + " %" : "failed: " + fc.energy_failure});
  }
  rows.push_back({"bare arm (no absorber, the same scenario)", "-", "-", (r.bare_arm.censored ? "> " : "") + format_number(r.bare_arm.attenuation_time_s, "%.4g"),
                  "1", format_number(r.bare_arm.peak_endpoint_deflection_m, "%.4g"), n3(r.bare_arm.residual_deflection_m), "-", "-"});
  body << html_table({"family", "optimum design", "as built", "t_a [s]", "t_a / bare arm's", "peak [m]", "residual [m]", "max absorber coordinate",
                      "absorber's share of the energy by the end"},
                     rows, {}, {false, false, false, true, true, true, true, true, true});
  return body.str();
}

// Every failed simulation of the study's sweeps and maps, with its reason.
std::string failures_html(const ComparisonResult& r) {
  std::vector<std::vector<std::string>> failures;
  for (const auto& fc : r.families)
    for (const auto* sweep : {&fc.impact, &fc.payload, &fc.mass, &fc.damping, &fc.damping_rerun, &fc.budget_sweep})
      for (const auto& p : *sweep)
        if (!p.ok) failures.push_back({to_string(fc.family), format_number(p.x, "%.4g"), p.failure});
  for (const WinnerMap& m : r.winner_maps.maps)
    for (const WinnerCell& c : m.cells)
      for (std::size_t f = 0; f < c.families.size(); ++f)
        if (!c.families[f].ok)
          failures.push_back({to_string(r.families[f].family), m.axis + " map, row " + std::to_string(c.row + 1) + ", " + format_number(c.factor, "%.4g") + "x",
                              c.families[f].failure});
  return failures.empty() ? std::string() : "<h3>Failed simulations</h3>\n" + html_table({"family", "x", "why"}, failures);
}

}  // namespace

std::string comparison_page(const ComparisonResult& r, const std::vector<std::string>& findings, bool quick) {
  json figures = json::array();
  std::ostringstream body;
  body << answer_html(r, findings, quick);

  struct Sweep {
    const char* id;
    const char* title;
    std::vector<ComparisonPoint> FamilyComparison::*sweep;
    Measure m;
    const char* x;
    bool xlog;
    const char* y;
    std::string caption;
  };
  const Sweep sweeps[3] = {
      {"impact", "Attenuation against the impact level", &FamilyComparison::impact, Measure::Reduction10, "bare-arm endpoint peak [m]", true,
       "time to 10 % of the peak [s]", "Each family's absorber as built for the design impact, hit harder and softer. " + findings[0]},
      {"payload", "Attenuation against a payload change", &FamilyComparison::payload, Measure::Attenuation, "tip mass / Table 1's", false, "t_a [s]",
       "The design impact's speed, springs as built. " + findings[1]},
      {"mass", "Attenuation against the added mass", &FamilyComparison::mass, Measure::Attenuation, "added mass [kg]", false, "t_a [s]",
       "Each family re-optimised at each mass. " + findings[2]}};
  body << "<h2>The families across impacts, payloads and masses</h2>\n";
  for (const Sweep& s : sweeps) {
    json series = json::array(), vlines = json::array();
    sweep_series(r, s.sweep, s.m, &series, &vlines);
    if (std::string(s.id) == "impact" && r.rod_activation && r.rod_activation->failure.empty())
      vlines.push_back({{"x", r.rod_activation->threshold_m}, {"label", "rod activation threshold"}, {"color", "#555555"}, {"dash", true}});
    figures.push_back({{"id", s.id}, {"kind", "xy"}, {"title", s.title}, {"x", {{"name", s.x}, {"log", s.xlog}}}, {"y", {{"name", s.y}, {"log", true}}},
                       {"series", series}, {"marks", {{"vlines", vlines}}}});
    body << figure_html(s.id, html_escape(s.caption) + " Hollow triangles: censored runs (still above at the end; the value is a lower bound); dashed lines: failed runs.");
  }
  json energy = json::array();
  for (std::size_t f = 0; f < r.families.size(); ++f) {
    json pts = json::array();
    if (r.families[f].energy_ok)
      for (const auto& e : r.families[f].energy)
        if (e.time_after_impact_s > 0) pts.push_back({r6(e.time_after_impact_s), r6(e.absorber_share)});
    energy.push_back({{"name", family_name(r, f)}, {"kind", "line"}, {"data", pts}, {"color", family_colour(f)}});
  }
  figures.push_back({{"id", "energy"}, {"kind", "xy"}, {"title", "Share of the impact's energy dissipated by the absorber's damper"},
                     {"x", {{"name", "time after the impact [s]"}, {"log", true}}}, {"y", {{"name", "share of the input energy"}, {"min", 0}, {"max", 1}}},
                     {"series", energy}});
  body << figure_html("energy", "The absorber's own damper's share of the impact's input energy over time (link damping excluded). " + html_escape(findings[3]));
  body << amplitude_damping_html(r, &figures);

  // Tables, as HTML.
  body << "<h2>Tables</h2>\n<h3>The optima at the design impact</h3>\n";
  body << optima_table_html(r);
  for (const Sweep& s : sweeps) {
    body << "<h3>" << html_escape(s.title) << ": " << html_escape(s.y) << "</h3>\n";
    std::vector<std::vector<std::string>> t;
    for (std::size_t i = 0; i < (r.families[0].*s.sweep).size(); ++i) {
      std::vector<std::string> row{format_number((r.families[0].*s.sweep)[i].x, "%.4g")};
      for (const auto& fc : r.families) row.push_back(cmp::show((fc.*s.sweep)[i], s.m));
      t.push_back(row);
    }
    std::vector<std::string> header{s.x};
    for (const auto& fc : r.families) header.push_back(to_string(fc.family));
    body << html_table(header, t, {}, std::vector<bool>(header.size(), true));
  }
  body << axes_html(r, &figures) << winner_maps_html(r);
  body << failures_html(r);
  body << "<p class=\"note\">" << r.simulations << " simulations (" << r.failed << " failed), " << format_number(r.wall_time_s, "%.1f")
       << " s wall time. Every number is in comparison.json; comparison.md has the same tables as text.</p>\n";
  return web_page(std::to_string(r.families.size()) + " absorber families at " + n3(r.options.added_mass_kg) + " kg" + (quick ? " (quick study)" : ""), body.str(),
                  {{"figures", figures}, {"designs", json::object()}});
}

}  // namespace absorber::detail
