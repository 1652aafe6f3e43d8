#include "report/landscape_report.hpp"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/atomic_file.hpp"
#include "report/figures.hpp"
#include "report/html.hpp"
#include "report/landscape_page.hpp"
#include "report/web_page.hpp"
#include "report/opt_report.hpp"

namespace absorber {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string landscape_num(double v, const char* fmt = "%.10g") { return detail::format_number(v, fmt); }

bool landscape_usable(const DesignEvaluation& e) { return e.status == EvaluationStatus::Exact; }

// The grid point with the smallest value of a measure, if any ran.
json best_of(const Landscape2D& g, const char* name, const std::function<double(const DesignEvaluation&)>& value) {
  const DesignEvaluation* best = nullptr;
  for (const auto& e : g.points)
    if (landscape_usable(e) && (!best || value(e) < value(*best))) best = &e;
  if (!best) return nullptr;
  return {{"measure", name}, {"value", value(*best)}, {"design", design_json(best->design)}};
}

}  // namespace

ReportOutcome write_landscape(const std::string& dir, const Model& model, const LandscapeRun& run, const std::string& gnuplot,
                              const std::string& export_format) {
  const fs::path d(dir);
  fs::create_directories(d);
  const auto& names = variable_names(run.family);
  const std::string na = names[static_cast<std::size_t>(run.grid.a)], nb = names[static_cast<std::size_t>(run.grid.b)];
  const double thr = model.threshold_m();
  write_file_atomically((d / "landscape.csv").string(), [&](std::ostream& o) {
    o << na << "," << nb << ",status,attenuation_time_s,censored,envelope_attenuation_time_s,decay_integral_s,objective\n";
    for (std::size_t i = 0; i < run.grid.xa.size(); ++i) {
      if (i) o << "\n";  // gnuplot's grid layout
      for (std::size_t j = 0; j < run.grid.xb.size(); ++j) {
        const DesignEvaluation& e = run.grid.points[i * run.grid.xb.size() + j];
        o << landscape_num(run.grid.xa[i]) << "," << landscape_num(run.grid.xb[j]) << "," << to_string(e.status) << ",";
        if (landscape_usable(e))
          o << landscape_num(e.metrics.attenuation.time_s) << "," << (e.metrics.attenuation.censored ? 1 : 0) << ","
            << landscape_num(e.metrics.envelope_attenuation.time_s) << "," << landscape_num(e.metrics.decay_integral_m2_s / (thr * thr)) << ","
            << landscape_num(e.objective) << "\n";
        else
          o << ",,,,\n";
      }
    }
  });
  write_scans_csv((d / "scans.csv").string(), run.scans, model);
  int failed = 0;
  for (const auto& e : run.grid.points) failed += landscape_usable(e) ? 0 : 1;
  json j;
  j["bounds_file"] = run.bounds_file;
  j["family"] = to_string(run.family);
  j["model"] = model.scenario().model;
  j["objective"] = to_string(run.objective);
  j["center"] = {{"design", design_json(run.center)}, {"source", run.center_source}};
  j["grid"] = {{"variables", {na, nb}}, {"points_per_axis", run.grid.xa.size()}, {"failed_or_rejected", failed}};
  j["best"] = json::array({best_of(run.grid, "attenuation_time_s", [](const DesignEvaluation& e) { return e.metrics.attenuation.time_s; }),
                           best_of(run.grid, "envelope_attenuation_time_s", [](const DesignEvaluation& e) { return e.metrics.envelope_attenuation.time_s; }),
                           best_of(run.grid, "decay_integral_s", [&](const DesignEvaluation& e) { return e.metrics.decay_integral_m2_s / (thr * thr); })});
  j["local_robustness"] = local_robustness_json(run.robustness, run.family);
  j["scans"] = scans_json(run.scans);
  j["wall_time_s"] = run.wall_time_s;
  write_file_atomically((d / "landscape.json").string(), [&](std::ostream& o) { o << j.dump(2) << "\n"; });

  // Figures: the two heat maps (t_a and the integral, log colour scales), then the scans.
  const std::vector<double> c = design_vector(run.center);
  const std::string ca = landscape_num(c[static_cast<std::size_t>(run.grid.a)]), cb = landscape_num(c[static_cast<std::size_t>(run.grid.b)]);
  std::ostringstream hm;
  const std::string file = detail::gp_file(d / "landscape.csv");
  hm << "set datafile missing ''\nset multiplot layout 1,2 title " << detail::gp("t_a and the decay integral over (" + na + ", " + nb + ")")
     << "\nset xlabel " << detail::gp(na) << "\nset ylabel " << detail::gp(nb) << "\nset logscale cb\nset format x '%.3g'\nset format y '%.3g'\n"
     << "set palette rgbformulae 33,13,10\nunset key\nset size ratio 1\nset autoscale xfix\nset autoscale yfix\nset format cb '%.3g'\n";
  for (const auto& [col, label] : {std::pair{4, "t_a [s]"}, std::pair{7, "decay integral [s]"}}) {
    hm << "set title " << detail::gp(label) << "\nset cblabel " << detail::gp(label) << "\nset label 1 '+' at " << ca << ", " << cb
       << " center front font ',18' tc rgb 'black'\nplot " << file << " skip 1 using 1:2:" << col << " with image\n";
  }
  hm << "unset multiplot\n";
  detail::Figure heat;
  heat.id = "heatmap";
  heat.caption = "The grid over " + na + " and " + nb + " (the other variables at the centre, +), exact runs; blank cells failed or were rejected.";
  heat.script = hm.str();
  heat.needs = {"landscape.csv"};
  std::vector<std::pair<std::string, double>> centres;
  for (std::size_t k = 0; k < c.size() && k < names.size(); ++k) centres.emplace_back(names[k], c[k]);
  ReportOutcome out;
  if (detail::chart_library_available()) {  // the interactive page; gnuplot only for print export
    const std::string page = detail::landscape_page(model, run, j, detail::read_csv((d / "scans.csv").string()));
    write_file_atomically((d / "report.html").string(), [&](std::ostream& o) { o << page; });
    out.figures = 2 + 8;
    out.gnuplot_found = true;
  }
  std::vector<detail::Figure> figs{heat,
                                   detail::scans_figure(d, centres, "coarse", "scans_box", "Each variable over its whole range through the centre.",
                                                        "Scans through the centre over the box"),
                                   detail::scans_figure(d, centres, "fine", "scans_local",
                                                        "Each variable over +-5 local steps (1 mm for lengths, 1 % otherwise) around the centre.",
                                                        "Scans around the centre")};
  if (detail::chart_library_available()) {
    if (!export_format.empty())
      for (const auto& n : detail::export_figures(figs, d, gnuplot, export_format, d / "figures")) out.note += (out.note.empty() ? "" : "; ") + n;
    return out;
  }
  const detail::DrawnFigures drawn = detail::draw_figures(figs, d, gnuplot, "");
  std::ostringstream body;
  if (!drawn.gnuplot_found) body << "<p class=\"warn\">gnuplot not found on PATH: figures not drawn; the data are in the CSV files.</p>\n";
  for (const auto& n : drawn.notes) body << "<p class=\"warn\">" << detail::html_escape(n) << "</p>\n";
  body << "<p>Bounds " << detail::html_escape(run.bounds_file) << ", family " << to_string(run.family) << ", model "
       << detail::html_escape(model.scenario().model) << "; centre " << detail::html_escape(run.center_source) << ": "
       << detail::html_escape(design_json(run.center).dump()) << ".</p>\n<p>" << detail::html_escape(local_robustness_sentence(run.robustness, run.family))
       << "</p>\n" << drawn.html << "<pre>" << detail::html_escape(j.dump(2)) << "</pre>\n";
  const std::string page = detail::page_html("Objective landscape: " + na + " x " + nb, body.str());
  write_file_atomically((d / "report.html").string(), [&](std::ostream& o) { o << page; });
  out.figures = drawn.drawn;
  out.gnuplot_found = drawn.gnuplot_found;
  for (const auto& n : drawn.notes) out.note += (out.note.empty() ? "" : "; ") + n;
  return out;
}

}  // namespace absorber
