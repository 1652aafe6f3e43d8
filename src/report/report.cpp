#include "report/report.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <vector>

#include "core/atomic_file.hpp"
#include "absorber/core/error.hpp"
#include "absorber/search/optimize.hpp"
#include "report/reproduction_tables.hpp"
#include "absorber/report/summary.hpp"
#include "report/figures.hpp"
#include "report/hardware_report.hpp"
#include "report/html.hpp"
#include "report/run_facts.hpp"
#include "report/web_page.hpp"
#include "report/run_page.hpp"
#include "report/summary_card.hpp"

namespace absorber {

namespace fs = std::filesystem;
using json = nlohmann::json;
using detail::Figure;
using detail::gp;
using detail::gp_file;

namespace {

// The multi-objective search: the archive's hypervolume per iteration.
Figure hypervolume_figure(const json& mo, const std::string& history, const std::string& sub) {
  return {"hypervolume",
          "Multi-objective search: the hypervolume of the archive's feasible designs against the reference point, "
          "per iteration, and the archive's size (right axis).",
          "set title " + gp("Multi-objective PSO: hypervolume of the archive (final " + detail::format_number(mo.at("hypervolume").get<double>(), "%.6g") +
                            ")\n" + sub) +
              "\nset xlabel 'iteration (0: the initial swarm)'\nset ylabel 'hypervolume'\nset y2label 'designs in the archive'\n"
              "set y2tics\nset ytics nomirror\n"
              "plot " + history + " every ::1 using 1:4 with linespoints pt 7 lw 2 lc rgb '#1f77b4' title 'hypervolume', " +
              history + " every ::1 using 1:2 axes x1y2 with steps lw 1 lc rgb '#ff7f0e' title 'archive size'\n",
          {"history.csv"}};
}

// The archive's front: the plane for two objectives, the three pairwise projections for three.
Figure front_figure(const json& mo, const std::string& pareto, const std::string& sub) {
  const std::vector<std::string> names = mo.at("objectives").get<std::vector<std::string>>();
  const std::size_t m = names.size();
  const std::string feasible = std::to_string(9 + m), knee = std::to_string(10 + m);
  auto panel = [&](std::size_t a, std::size_t b) {
    const std::string x = std::to_string(6 + a), y = std::to_string(6 + b);
    auto is_time = [](const std::string& n) { return n.size() > 2 && n.substr(n.size() - 2) == "_s"; };
    return std::string(is_time(names[a]) ? "set logscale x\n" : "unset logscale x\n") +
           (is_time(names[b]) ? "set logscale y\n" : "unset logscale y\n") + "set xlabel " + gp(names[a]) + "\nset ylabel " +
           gp(names[b]) + "\nplot " + pareto + " every ::1 using " + x + ":($" + feasible + " == 1 ? $" + y +
           " : NaN) with points pt 7 ps 1 lc rgb '#1f77b4' title 'archive (feasible)', " + pareto + " every ::1 using " + x +
           ":($" + feasible + " == 0 ? $" + y + " : NaN) with points pt 6 ps 1 lc rgb '#999999' title 'infeasible', " + pareto +
           " every ::1 using " + x + ":($" + knee + " == 1 ? $" + y +
           " : NaN) with points pt 5 ps 2.5 lc rgb '#ff7f0e' title 'knee (the optimum)'\n";
  };
  std::string title = "Pareto front of the multi-objective search (" + std::to_string(mo.at("archive_size").get<std::size_t>()) +
                      " designs, exact values)\n" + sub;
  std::string script;
  if (m == 2) {
    script = "set title " + gp(title) + "\n" + panel(0, 1);
  } else {
    script = "set multiplot layout 1,3 title " + gp(title) + "\nset key off\n" + panel(0, 1) + panel(0, 2) + panel(1, 2) +
             "unset multiplot\n";
  }
  std::string caption = "The archive of non-dominated designs (minimise every objective: ";
  for (std::size_t k = 0; k < m; ++k) caption += (k ? ", " : "") + names[k];
  caption += std::string(m == 3 ? "; the three pairwise projections" : "") +
             "), its infeasible members in grey (only when nothing feasible was found) and the knee, which the "
             "other figures and tables call the optimum.";
  return {"front", caption, script, {"pareto.csv"}};
}

// ---------------------------------------------------------------- data files

void write_csv(const fs::path& p, const std::function<void(std::ostream&)>& body) { write_file_atomically(p.string(), body); }

}  // namespace

std::vector<std::string> write_report_data(const std::string& dir, const ReportRuns& runs) {
  ensure_directory(dir);
  const fs::path d(dir);
  std::vector<std::string> failed;
  // A failed simulation leaves its file out (and a stale one removed): the page then says why.
  auto failure = [&](const char* file, const std::string& why) {
    fs::remove(d / file);
    failed.push_back(std::string(file) + ": " + why);
  };
  auto response = [&](const char* file, const char* what, const SimulationResult& r) {
    if (r.ok) write_csv(d / file, [&](std::ostream& o) { write_response_csv(o, r.response); });
    else failure(file, std::string(what) + ": " + r.failure);
  };
  auto modal = [&](const char* file, const SlowFlowResult& sf) {
    if (sf.ok) write_csv(d / file, [&](std::ostream& o) { write_modal_amplitudes_csv(o, sf); });
    else failure(file, "slow flow: " + sf.failure);
  };
  response("response_uncontrolled.csv", "the arm alone", runs.uncontrolled);
  if (runs.design_response) response("response.csv", "the design", *runs.design_response);
  if (runs.modal_damped) modal("modal_amplitudes.csv", *runs.modal_damped);
  if (runs.modal_undamped) modal("modal_amplitudes_undamped.csv", *runs.modal_undamped);
  if (runs.beta0_sweep) {
    for (const std::string& why : runs.beta0_notes) failure("beta0_sensitivity.csv", why);
    write_csv(d / "beta0_sensitivity.csv", [&](std::ostream& o) {
      o << "beta0_rad,attenuation_time_s,censored,status\n";
      char buf[160];
      for (const auto& [b, r] : runs.beta0_rows) {
        if (r.ok)  // a failed run has no t_a: an empty field, which the plot skips
          std::snprintf(buf, sizeof buf, "%.10g,%.10g,%d,exact\n", b, r.metrics.attenuation.time_s,
                        r.metrics.attenuation.censored ? 1 : 0);
        else
          std::snprintf(buf, sizeof buf, "%.10g,,,failed\n", b);
        o << buf;
      }
    });
  }
  {
    // The impact's time (the page draws time after it) and the linked designs' responses, thinned
    // as the page draws them (report.html reads this file).
    json linked = json::object(), sheets = json::object();
    for (std::size_t k = 0; k < runs.linked.size(); ++k) {
      const auto& [id, r] = runs.linked[k];
      if (k < runs.linked_build_sheets.size() && runs.linked_build_sheets[k]) sheets[id] = build_sheet_json(*runs.linked_build_sheets[k]);
      if (!r.ok) {
        failed.push_back("linked_responses.json: design " + id + ": " + r.failure);
        continue;
      }
      linked[id] = detail::decimate(r.response.t_s, r.response.endpoint_deflection_m, 0.0, runs.impact_time_s - 1.0,
                                    runs.impact_time_s + 20.0, 1200, 400);
    }
    write_csv(d / "linked_responses.json", [&](std::ostream& o) { o << json{{"impact_time_s", runs.impact_time_s}, {"responses", linked}, {"build_sheets", sheets}, {"alternatives", runs.alternatives}}.dump() << "\n"; });
  }
  write_csv(d / "report_notes.json", [&](std::ostream& o) { o << json(failed).dump(2) << "\n"; });
  return failed;
}

namespace {

using detail::RunFacts;
using detail::run_facts;
using detail::page_num;
using detail::read_json;
using detail::design_variables;
std::string escape(const std::string& s) { return detail::html_escape(s); }


// The responses of any run: the arm alone, the slow flow (the rod's), the arm with the absorber, beta0.
void response_figures(const RunFacts& f, const fs::path& d, std::vector<Figure>& out) {
  const std::string sub = f.subtitle;
  auto file = [&](const char* n) { return gp_file(d / n); };
  out.push_back({"fig5",
                 "Endpoint deflection after the impact, arm alone (the paper's Fig 5).",
                 "set title " + gp("Endpoint deflection, arm alone (paper Fig 5)\n" + sub) +
                     "\nset xlabel 'time t [s]'\nset ylabel 'endpoint deflection delta(l2, t) [m]'\n"
                     "plot " + file("response_uncontrolled.csv") + " every ::1 using 1:2 with lines lw 1 lc rgb '#1f77b4' title 'no absorber'\n",
                 {"response_uncontrolled.csv"}});
  for (bool undamped : {true, false}) {
    if (f.point_absorber) break;  // the slow flow is the rod's
    const char* csv = undamped ? "modal_amplitudes_undamped.csv" : "modal_amplitudes.csv";
    const std::string what = undamped ? "undamped, zeta11 = zeta22 = 0 (paper Fig 7)" : "with the absorber's damping (paper Fig 8)";
    // The undamped exchange repeats for ever: show the first few (4 predicted first-exchange times).
    const std::string zoom =
        undamped && f.first_exchange_s
            ? "set xrange [" + page_num(f.impact_time_s - 1.0, "%.6g") + ":" + page_num(f.impact_time_s + std::max(5.0, 4.0 * *f.first_exchange_s), "%.6g") + "]\n"
            : "";
    out.push_back(
        {undamped ? "fig7" : "fig8",
         std::string("Modal amplitudes of the slow flow, ") + what +
             ": a1 (link, as endpoint amplitude) and a2 (absorber angle), and E = a1^2 + v a2^2 of eq (66).",
         "set multiplot layout 2,1 title " + gp("Modal amplitudes, " + what + "\nslow flow of eqs (25)-(26); " + sub) +
             "\n" + zoom + "set lmargin 12\nset rmargin 12\nset ylabel 'a1 [m]' tc rgb '#1f77b4'\nset y2label 'a2 [rad]' tc rgb '#d62728'\n"
             "set ytics nomirror tc rgb '#1f77b4'\nset y2tics tc rgb '#d62728'\nset xlabel 'time t [s]'\nset yrange [0:*]\nset y2range [0:*]\n"
             "plot " + file(csv) + " every ::1 using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'a1 (link)', " + file(csv) +
             " every ::1 using 1:3 axes x1y2 with lines lw 2 dt 2 lc rgb '#d62728' title 'a2 (absorber)'\n"
             "unset y2label\nunset y2tics\nset ytics mirror tc rgb '#444444'\nset ylabel 'E (eq 66)' tc rgb '#444444'\nset yrange [0:*]\n"
             "plot " + file(csv) + " every ::1 using 1:5 with lines lw 2 lc rgb '#2ca02c' title 'E = a1^2 + v a2^2'\nunset multiplot\n",
         {csv},
         true});
  }
  {
    std::string marks = "set arrow from graph 0, first " + page_num(f.threshold_m, "%.10g") + " to graph 1, first " +
                        page_num(f.threshold_m, "%.10g") + " nohead dt 2 lw 1.5 lc rgb '#d62728' front\nset arrow from graph 0, first " +
                        page_num(-f.threshold_m, "%.10g") + " to graph 1, first " + page_num(-f.threshold_m, "%.10g") +
                        " nohead dt 2 lw 1.5 lc rgb '#d62728' front\n";
    std::string label = "threshold " + page_num(f.threshold_m) + " m";
    // The slow flow's envelope over the full response: the map back from (a1, a2, phases) to the
    // endpoint, plotted against the equations it approximates.
    const std::string envelope =
        fs::exists(d / "modal_amplitudes.csv")
            ? file("modal_amplitudes.csv") + " every ::1 using 1:6 with lines lw 1.5 dt 3 lc rgb '#ff7f0e' title 'slow-flow envelope', " +
                  file("modal_amplitudes.csv") + " every ::1 using 1:(-$6) with lines lw 1.5 dt 3 lc rgb '#ff7f0e' notitle, "
            : "";
    if (f.t_a_s && *f.t_a_s > 0.0) {
      const double t = f.impact_time_s + *f.t_a_s;
      marks += "set arrow from first " + page_num(t, "%.10g") + ", graph 0 to first " + page_num(t, "%.10g") +
               ", graph 1 nohead lw 2 lc rgb '#2ca02c' front\nset label " +
               gp(" t_a = " + page_num(*f.t_a_s) + " s" + (f.censored ? " (censored)" : "")) + " at first " + page_num(t, "%.10g") +
               ", graph 0.92 left front tc rgb '#1a7a1a' boxed\nset style textbox opaque noborder\n";
    } else {
      label += " (never reached after the impact: t_a = 0)";
    }
    out.push_back({"fig9",
                   "Endpoint deflection with the absorber (blue) against without it (grey), with the threshold of t_a "
                   "(dashed red), t_a marked (green) and the envelope the slow flow of eqs (25)-(26) predicts (dotted "
                   "orange) (the paper's Figs 9-11).",
                   "set title " + gp("Endpoint deflection with and without the absorber (paper Figs 9-11)\n" + sub) +
                       "\nset xlabel 'time t [s]'\nset ylabel 'endpoint deflection delta(l2, t) [m]'\n" + marks +
                       "plot " + file("response_uncontrolled.csv") +
                       " every ::1 using 1:2 with lines lw 1 lc rgb '#bbbbbb' title 'without absorber', " + file("response.csv") +
                       " every ::1 using 1:2 with lines lw 1 lc rgb '#1f77b4' title 'with absorber', " + envelope +
                       "NaN with lines dt 2 lw 1.5 lc rgb '#d62728' title " + gp(label) + "\n",
                   {"response_uncontrolled.csv", "response.csv"}});
  }
  if (!f.point_absorber)
  out.push_back({"beta0",
                 "t_a against the initial absorber angle beta0 (beta = 0 is invariant, so t_a depends on beta0; "
                 "docs/model.md). The impact is the same for every point.",
                 "set title " + gp("t_a against the initial absorber angle beta0\n" + sub) +
                     "\nset logscale x\nset xlabel 'beta0 [rad]'\nset ylabel 't_a to the threshold [s]'\nset yrange [0:*]\nset offsets graph 0.1, graph 0.1, graph 0.1, 0\n"
                     "plot " + file("beta0_sensitivity.csv") + " every ::1 using 1:2 with linespoints pt 7 ps 1.5 lw 2 lc rgb '#1f77b4' title 't_a', " +
                     file("beta0_sensitivity.csv") + " every ::1 using 1:($3 > 0 ? $2 : NaN) with points pt 6 ps 3 lc rgb '#d62728' title 'censored (still above at the end)'\n",
                 {"beta0_sensitivity.csv"}});
}

// Around the optimum: the 1-D scans through it and, for a robust search, both optima on fresh impacts.
void optimum_figures(const RunFacts& f, const fs::path& d, std::vector<Figure>& out) {
  const std::string sub = f.subtitle;
  auto file = [&](const char* n) { return gp_file(d / n); };
  const json& o = f.optimum;
  if (o.contains("scans")) {  // the 1-D scans through the optimum
    std::vector<std::pair<std::string, double>> centres;
    std::string jumps;
    for (const json& sc : o.at("scans")) {
      centres.emplace_back(sc.at("variable").get<std::string>(), sc.at("center").get<double>());
      if (sc.at("nearest_jump").is_object())
        jumps += (jumps.empty() ? "" : "; ") + sc.at("variable").get<std::string>() + ": " +
                 page_num(sc.at("nearest_jump").at("t_a_change_s").get<double>()) + " s at " +
                 page_num(sc.at("nearest_jump").at("distance").get<double>()) + " from the optimum";
    }
    std::string robust;
    if (o.contains("local_robustness")) {
      const json& lr = o.at("local_robustness");
      robust = std::string(lr.at("on_cliff").get<bool>() ? " The optimum sits on a cliff: " : " No cliff within the tolerances: ") +
               "worst t_a of its 24 neighbours " + page_num(lr.at("worst_attenuation_time_s").get<double>()) + " s against " +
               page_num(lr.at("center_attenuation_time_s").get<double>()) + " s.";
    }
    out.push_back(detail::scans_figure(
        d, centres, "fine", "scans",
        "The objective's landscape through the optimum: each variable over +-5 local steps (1 mm for lengths, 1 % "
        "otherwise), the others at the optimum; t_a, the energy envelope's time and the decay integral (right axis). "
        "Nearest jumps of t_a: " + (jumps.empty() ? std::string("none in the windows") : jumps) + "." + robust,
        "Landscape through the optimum (exact runs)\n" + sub));
  }
  if (o.contains("robust") && o.at("robust").contains("validation")) {  // The two optima over fresh impacts
    const json& v = o.at("robust").at("validation");
    const std::string vc = file("validation.csv");
    // validation.csv: the scenario, its drawn values (kUncertainNames), then the two optima's objectives.
    const std::string robust_col = std::to_string(kUncertainNames.size() + 2), nominal_col = std::to_string(kUncertainNames.size() + 3);
    auto stat = [&](const char* who) { return page_num(v.at(who).at("statistic_s").get<double>()); };
    out.push_back({"robust_validation",
                   "The robust optimum and the nominal optimum on a fresh validation sample of " +
                       std::to_string(v.at("samples").get<int>()) +
                       " impacts (validation.csv, not used in the search): the distribution of each one's objective "
                       "(empirical CDF). Further right is slower; the robust design should trade a little at the "
                       "median for a shorter tail.",
                   "set title " + gp("Validation on fresh impacts: " + o.at("robust").at("statistic").get<std::string>() + " robust " +
                                     stat("robust_optimum") + " s, nominal " + stat("nominal_optimum") + " s\n" + sub) +
                       "\nset logscale x\nset xlabel 't_a objective in each impact [s]'\nset ylabel 'fraction of the impacts'\n"
                       "set yrange [0:1.02]\nset key bottom right\n"
                       "plot " + vc + " every ::1 using " + robust_col + ":(1) smooth cnormal with steps lw 2 lc rgb '#1f77b4' title 'robust optimum', " +
                       vc + " every ::1 using " + nominal_col + ":(1) smooth cnormal with steps lw 2 lc rgb '#d62728' title 'nominal optimum'\n",
                   {"validation.csv"}});
  }
}

// How the search converged: the PSO's history and its Pareto fronts, or the multi-objective front.
void search_figures(const RunFacts& f, const fs::path& d, std::vector<Figure>& out) {
  const std::string sub = f.subtitle;
  auto file = [&](const char* n) { return gp_file(d / n); };
  const json& o = f.optimum;
  const json& opt = o.at("optimum");
  const std::vector<std::string> vars = design_variables(o);
  const bool rod = vars.front() == "m3_kg";
  const double opt_m3 = opt.at("design").at(vars.front()).get<double>(), opt_f = opt.at("objective_s").get<double>();
  const double opt_res = opt.value("residual_deflection_m", std::nan(""));
  const double pso_best = o.at("pso").at("best_objective_s").get<double>(), gain = o.at("polish").at("gain_s").get<double>();
  if (o.contains("multi_objective")) {
    out.push_back(hypervolume_figure(o.at("multi_objective"), file("history.csv"), sub));
    out.push_back(front_figure(o.at("multi_objective"), file("pareto.csv"), sub));
  } else {
    out.push_back({"pso",
                   "PSO convergence: the best objective so far and the mean of each iteration's batch (log scale); the "
                   "polish's gain is in the title.",
                   "set title " + gp("PSO convergence; polish (" + o.at("polish").at("algorithm").get<std::string>() + "): " +
                                     page_num(pso_best) + " s -> " + page_num(opt_f) + " s (gain " + page_num(gain) + " s)\n" + sub) +
                       "\nset logscale y\nset xlabel 'PSO iteration (0: the initial swarm)'\nset ylabel 'objective [s]'\n"
                       "plot " + file("history.csv") + " every ::1 using 1:2 with linespoints pt 7 lw 2 lc rgb '#1f77b4' title 'best so far', " +
                       file("history.csv") + " every ::1 using 1:3 with linespoints pt 6 lw 1 lc rgb '#ff7f0e' title 'mean of the iteration'\n",
                   {"history.csv"}});
    auto pareto = [&](const char* id, const char* front, int eval_col, const std::string& xlabel, double opt_x, const char* what) {
      const std::string ev = file("evaluations.csv"), pc = file("pareto.csv");
      const std::string x_col = std::to_string(eval_col);
      return Figure{id,
                    std::string("Pareto front of t_a against ") + what +
                        " (minimise both): every exactly evaluated design (grey), the front (blue), its knee (orange) and the "
                        "optimum (red). A front of one point means that the optimum is also the best in the other quantity.",
                    "set title " + gp(std::string("Pareto front: t_a against ") + what + "\n" + sub) + "\nset xlabel " + gp(xlabel) +
                        "\nset ylabel 't_a objective [s]'\nset logscale y\n"
                        "plot " + ev + " every ::1 using " + x_col + ":(strcol(7) eq 'exact' ? $8 : NaN) with points pt 7 ps 0.5 lc rgb '#cccccc' title 'evaluated designs', " +
                        pc + " every ::1 using 8:(strcol(1) eq '" + front + "' ? $7 : NaN) with linespoints pt 7 lw 2 lc rgb '#1f77b4' title 'front', " +
                        pc + " every ::1 using 8:(strcol(1) eq '" + front + "' && $9 == 1 ? $7 : NaN) with points pt 5 ps 2.5 lc rgb '#ff7f0e' title 'knee', " +
                        "'-' using 1:2 with points pt 3 ps 3 lw 3 lc rgb '#d62728' title 'optimum'\n" + page_num(opt_x, "%.10g") + "," +
                        page_num(opt_f, "%.10g") + "\ne\n",
                    {"evaluations.csv", "pareto.csv"}};
    };
    out.push_back(pareto("pareto_m3", "ta_vs_m3", 3, rod ? "absorber mass m3 [kg]" : "absorber mass m [kg]", opt_m3, rod ? "m3" : "m"));
    out.push_back(pareto("pareto_residual", "ta_vs_residual", 11, "residual deflection (last 5 s) [m]", opt_res, "the residual"));
  }
}

// The final swarm in parallel coordinates, one axis per design variable.
void swarm_figure(const RunFacts& f, std::vector<Figure>& out) {
  const json& o = f.optimum;
  const json& od = o.at("optimum").at("design");
  const json& b = o.at("bounds");
  const std::vector<std::string> vars = design_variables(o);
  const int n = static_cast<int>(vars.size());
  static const char* const kCount[] = {"", "one", "two", "three", "four", "five", "six", "seven", "eight"};
  const std::string count = n < 9 ? kCount[n] : std::to_string(n);
  std::string tics, optimum;
  for (int k = 0; k < n; ++k) {
    const std::string& name = vars[static_cast<std::size_t>(k)];
    const double lo = b.at(name).at("lower").get<double>(), hi = b.at(name).at("upper").get<double>();
    tics += (k ? ", " : "") + gp(name + " [" + variable_unit(name) + "]\n" + page_num(lo) + " .. " + page_num(hi)) + " " + std::to_string(k + 1);
    optimum += std::to_string(k + 1) + " " + page_num((od.at(name).get<double>() - lo) / (hi - lo), "%.10g") + "\n";
  }
  // Parallel coordinates as plain lines: swarm_lines.dat (written by prepare from final_swarm.csv)
  // holds, per design, the points (axis, fraction of the range), designs apart by a blank line.
  out.push_back({"swarm",
                 "The final swarm in the " + count + " variables (parallel coordinates, each axis from its lower to its upper "
                 "bound), with the optimum in red.",
                 "set title " + gp("Final PSO swarm in the " + count + " variables (axes: lower to upper bound)\n" + f.subtitle) +
                     "\nset xtics (" + tics + ")\nset xrange [0.8:" + page_num(n + 0.2, "%.10g") +
                     "]\nset yrange [-0.05:1.05]\nset ylabel 'fraction of the range'\nset bmargin 6\n"
                     "set grid xtics lc rgb '#999999'\nset datafile separator whitespace\n"
                     "plot SWARM_LINES using 1:2 with linespoints pt 7 ps 0.8 lw 1.5 lc rgb '#1f77b4' title 'final swarm', "
                     "'-' using 1:2 with linespoints pt 7 ps 1.5 lw 4 lc rgb '#d62728' title 'optimum'\n" + optimum + "e\n",
                 {"final_swarm.csv"}});
  // final_swarm.csv: the n variables, the objective, the status, then the n fractions of the ranges.
  out.back().prepare = [n](const fs::path& run_dir, const fs::path& tmp, std::string* body) {
    if (const auto at = body->find("SWARM_LINES"); at != std::string::npos) {
      const fs::path lines = tmp / "swarm_lines.dat";
      std::ifstream in(run_dir / "final_swarm.csv");
      std::ofstream o(lines);
      std::string line;
      std::getline(in, line);  // header
      const std::size_t first_fraction = static_cast<std::size_t>(n) + 2;
      while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
        if (f.size() < first_fraction + static_cast<std::size_t>(n)) continue;
        for (int k = 0; k < n; ++k) o << k + 1 << " " << f[first_fraction + static_cast<std::size_t>(k)] << "\n";
        o << "\n";
      }
      body->replace(at, 11, gp_file(lines));
    }
  };
}

std::vector<Figure> figures(const RunFacts& f, const fs::path& d) {
  std::vector<Figure> out;
  response_figures(f, d, out);
  if (!f.optimizer) return out;
  optimum_figures(f, d, out);
  search_figures(f, d, out);
  swarm_figure(f, out);
  return out;
}

}  // namespace

namespace {
ReportOutcome write_report_impl(const std::string& dir, const ReportOptions& options);
}

// A run's file that parses but lacks a field or has one of the wrong type is bad input (exit 2)
// named by its directory, not a library's raw message.
ReportOutcome write_report(const std::string& dir, const ReportOptions& options) {
  try {
    return write_report_impl(dir, options);
  } catch (const json::exception& e) {
    throw InputError(dir + ": a file of the run does not have the expected form (" + e.what() + ")");
  }
}

ReportOutcome write_report(const std::string& dir, const std::string& gnuplot) {
  ReportOptions o;
  o.gnuplot = gnuplot;
  return write_report(dir, o);
}

namespace {

// The tables after the figures: inputs and results, the fronts' members and every evaluation
// (rows select their design), the reproduction table.
std::string tables(const RunFacts& f, const fs::path& d, const std::string& dir) {
  std::ostringstream html;
  html << detail::inputs_and_results(f);
  if (f.optimizer && fs::exists(d / "evaluations.csv")) {
    const detail::CsvTable ev = detail::read_csv((d / "evaluations.csv").string());
    std::vector<std::string> header{"evaluation", "phase"};
    const std::vector<std::string> vars = design_variables(f.optimum);
    header.insert(header.end(), vars.begin(), vars.end());
    for (const char* c : {"status", "objective_s", "attenuation_time_s", "censored", "residual_deflection_m", "peak_endpoint_deflection_m"})
      header.push_back(c);
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> ids;
    std::vector<bool> numeric(header.size(), true);
    numeric[1] = false;
    numeric[2 + vars.size()] = false;
    for (const auto& r : ev.rows) {
      std::vector<std::string> row;
      for (const auto& h : header) {
        const int c = ev.column(h == "evaluation" ? "index" : h);
        row.push_back(c >= 0 && static_cast<std::size_t>(c) < r.size() ? r[static_cast<std::size_t>(c)] : "");
      }
      rows.push_back(row);
      ids.push_back("e" + r[0]);
    }
    html << "<h2>Every evaluation</h2>\n<p class=\"note\">" << rows.size()
         << " simulations of the search, in order (evaluations.csv has every column). Click a row to see its numbers (and its "
            "response and build sheet, for a front's member, a design to compare and a best so far).</p>\n<div class=\"scroll\">" << detail::html_table(header, rows, ids, numeric) << "</div>\n";
  }
  html << "<h2>The paper's Sec 8 numbers beside ours</h2>\n";
  if (fs::exists(d / "reproduction.json")) {
    const json r = read_json(d / "reproduction.json");
    html << "<p>" << escape(r.at("statement").get<std::string>()) << "</p>\n" << reproduction_html(r);
    if (f.optimizer && f.optimum.at("optimum").at("design").contains("m3_kg")) {  // the rod's optimum beside the paper's
      const json& od = f.optimum.at("optimum").at("design");
      html << "<table>\n<tr><th>the optimum</th><th>paper</th><th>this run (model " << escape(f.model) << ")</th></tr>\n";
      const char* names[4] = {"m3_kg", "c2_N_m_s_per_rad", "rc3_m", "r_m"};
      const double paper[4] = {0.0507, 0.0009, 0.1031, 0.6013};
      for (int k = 0; k < 4; ++k)
        html << "<tr><td>" << names[k] << "</td><td class=\"num\">" << page_num(paper[k]) << "</td><td class=\"num\">"
             << page_num(od.at(names[k]).get<double>()) << "</td></tr>\n";
      html << "</table>\n<p class=\"note\">The search agrees on the light, short, well-damped absorber (at or next to "
              "the bounds) and places it further out along the link (docs/findings.md).</p>\n";
    }
  } else {
    html << "<p class=\"note\">Not in this run's directory: <code>absorber-report --reproduce " << escape(dir)
         << "</code> computes the table (about 20 s) and rebuilds this page.</p>\n";
  }
  html << "<p class=\"note\">Model <code>paper</code>: eqs (25)-(26) as printed; <code>exact</code>: exact absorber kinematics "
          "(docs/model.md); <code>slowflow</code>: the modulation equations (56)-(61). Written by absorber-report from the files in "
          "this directory; every number above is read from them.</p>\n";
  return html.str();
}

ReportOutcome write_report_impl(const std::string& dir, const ReportOptions& options) {
  const fs::path d(dir);
  if (!fs::is_directory(d)) throw InputError(dir, "not a directory", "give the --out directory of a run");
  const RunFacts f = run_facts(d);
  ReportOutcome out;
  std::vector<std::string> notes;
  if (fs::exists(d / "report_notes.json"))
    for (const auto& n : read_json(d / "report_notes.json")) notes.push_back("left out of the data (failed or not simulated): " + n.get<std::string>());
  if (!options.export_format.empty()) {  // print quality, for papers: the same figures by gnuplot
    const fs::path to = d / "figures";
    for (const auto& n : detail::export_figures(figures(f, d), d, options.gnuplot, options.export_format, to))
      notes.push_back("print figure not drawn: " + n);
  }
  std::string page;
  if (detail::chart_library_available()) {
    page = detail::run_page(f, d, notes, tables(f, d, dir));
    out.gnuplot_found = true;  // not needed
    for (std::size_t at = page.find("<figure id="); at != std::string::npos; at = page.find("<figure id=", at + 1)) ++out.figures;
  } else {
    // Built without the chart library: the gnuplot images, as before the interactive pages.
    const detail::DrawnFigures drawn = detail::draw_figures(figures(f, d), d, options.gnuplot, " Model <code>" + escape(f.model) + "</code>.");
    out.gnuplot_found = drawn.gnuplot_found;
    out.figures = drawn.drawn;
    notes.insert(notes.begin(), "this program was built without the chart library (npm ci, then cmake again; ./setup.sh does): "
                                "static figures instead of interactive ones");
    notes.insert(notes.end(), drawn.notes.begin(), drawn.notes.end());
    if (!out.gnuplot_found)
      notes.insert(notes.begin(), "gnuplot not found on PATH: figures not drawn (install it with `sudo apt-get install gnuplot-nox`; "
                                  "./setup.sh does); the data are in the CSV files; rerun `absorber-report " + dir + "` afterwards");
    std::ostringstream body;
    body << "<h1>" << (f.optimizer ? "Absorber optimisation" : "Absorber simulation") << ": model <code>" << escape(f.model)
         << "</code></h1>\n<p class=\"lead\">" << escape(f.scenario_statement) << ".</p>\n"
         << (f.optimizer ? detail::optimum_card(f.optimum, notes) : detail::simulation_card(f.summary, notes)) << "<h2>Figures</h2>\n"
         << drawn.html << tables(f, d, dir);
    page = detail::web_page(std::string("absorber-opt report: ") + (f.optimizer ? "optimisation" : "simulation") + ", model " + f.model,
                            body.str(), json::object());
  }
  write_file_atomically((d / "report.html").string(), [&](std::ostream& o) { o << page; });
  for (const auto& n : notes) out.note += (out.note.empty() ? "" : "; ") + n;
  return out;
}

}  // namespace

}  // namespace absorber
