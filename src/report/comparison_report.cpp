#include "report/comparison_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/atomic_file.hpp"
#include "report/figures.hpp"
#include "report/comparison_axes.hpp"
#include "report/comparison_common.hpp"
#include "report/comparison_maps.hpp"
#include "report/comparison_page.hpp"
#include "report/hardware_report.hpp"
#include "report/html.hpp"
#include "report/web_page.hpp"
#include "report/opt_report.hpp"
#include "model/families/family.hpp"

namespace absorber {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// The shared helpers this file uses, by name: a using-directive here would reach every later
// file of the library's unity unit.
using detail::cmp::columns;
using detail::cmp::exact;
using detail::cmp::horizon_s;
using detail::cmp::Measure;
using detail::cmp::num;
using detail::cmp::rank_key;
using detail::cmp::show;
using detail::cmp::sweep_json;

// The families compared, in the registry's order (compare_families() runs them so).
int count(const ComparisonResult& r) { return static_cast<int>(r.families.size()); }
std::string name(const ComparisonResult& r, int f) { return to_string(r.families[static_cast<std::size_t>(f)].family); }

// The winner sentence of one of the sweeps every family runs.
std::string winners(const ComparisonResult& r, std::vector<ComparisonPoint> FamilyComparison::*sweep, Measure m,
                    const std::function<std::string(double)>& label, std::vector<int>* wins) {
  return detail::cmp::winners(columns(r, sweep), m, horizon_s(r), label, wins);
}
std::string wins_text(const ComparisonResult& r, const std::vector<int>& wins, std::size_t n) {
  return detail::cmp::wins_text(columns(r, &FamilyComparison::impact), wins, n);
}

std::string impact_finding(const ComparisonResult& r) {
  std::vector<int> wins(r.families.size(), 0);
  const std::string w = winners(r, &FamilyComparison::impact, Measure::Reduction10, [](double x) { return num(x) + " m"; }, &wins);
  std::ostringstream os;
  os << "Impact level (time to 10 % of each level's uncontrolled peak, the absorbers as built): fastest is " << w
     << " (" << wins_text(r, wins, r.families[0].impact.size()) << " levels).";
  if (r.rod_activation && r.rod_activation->failure.empty()) {
    const double a = r.rod_activation->threshold_m;
    int below = 0, below_slow = 0, above = 0, above_slow = 0;
    for (const auto& p : r.families[0].impact) {
      const bool slow = !p.ok || p.reduction_10_censored;
      (p.x < a ? below : above) += 1;
      (p.x < a ? below_slow : above_slow) += slow ? 1 : 0;
    }
    os << " The rod's activation threshold (slow flow of eqs 25-26, at the design impact) is " << num(a)
       << " m of link amplitude: of the " << below << " level(s) below it the rod's 10 % time is censored or failed at "
       << below_slow << ", of the " << above << " above it at " << above_slow << ".";
  }
  return os.str();
}

std::string payload_finding(const ComparisonResult& r) {
  std::vector<int> wins(r.families.size(), 0);
  const std::string w = winners(r, &FamilyComparison::payload, Measure::Attenuation, [](double x) { return num(x) + "x"; }, &wins);
  std::ostringstream os;
  os << "Payload (tip mass from " << num(r.options.payload_factors.front()) << "x to " << num(r.options.payload_factors.back())
     << "x, the design impact's speed, springs as built): smallest t_a is " << w << " (" << wins_text(r, wins, r.families[0].payload.size())
     << " payloads). Worst t_a over the range:";
  for (int f = 0; f < count(r); ++f) {
    const auto& ps = r.families[static_cast<std::size_t>(f)].payload;
    const auto worst = std::max_element(ps.begin(), ps.end(), [&](const ComparisonPoint& a, const ComparisonPoint& b) {
      return rank_key(a, Measure::Attenuation, horizon_s(r)) < rank_key(b, Measure::Attenuation, horizon_s(r));
    });
    os << (f ? ", " : " ") << name(r, f) << " " << (worst == ps.end() ? "-" : show(*worst, Measure::Attenuation) + " s");
  }
  os << ".";
  return os.str();
}

std::string mass_finding(const ComparisonResult& r) {
  std::vector<int> wins(r.families.size(), 0);
  const std::string w = winners(r, &FamilyComparison::mass, Measure::Attenuation, [](double x) { return num(x) + " kg"; }, &wins);
  std::ostringstream os;
  os << "Added mass (each family re-optimised at each mass, the design impact): smallest t_a is " << w << " ("
     << wins_text(r, wins, r.families[0].mass.size()) << " masses).";
  return os.str();
}

std::string energy_finding(const ComparisonResult& r) {
  std::ostringstream os;
  os << "Energy (share of the impact's input energy the absorber's own damper has dissipated):";
  const double marks[3] = {0.5, 5.0, r.options.energy_horizon_s};
  for (double t : marks) {
    os << " by " << num(t) << " s";
    int best = -1;
    double best_share = -1.0;
    for (int f = 0; f < count(r); ++f) {
      const FamilyComparison& fc = r.families[static_cast<std::size_t>(f)];
      if (!fc.energy_ok) {
        os << (f ? ", " : " ") << name(r, f) << " failed";
        continue;
      }
      double share = 0.0;
      for (const auto& e : fc.energy)
        if (e.time_after_impact_s <= t * (1.0 + 1e-12)) share = e.absorber_share;
      os << (f ? ", " : " ") << name(r, f) << " " << num(100.0 * share, "%.1f") << " %";
      if (share > best_share) {
        best_share = share;
        best = f;
      }
    }
    os << " (most: " << (best < 0 ? "none" : name(r, best)) << ");";
  }
  std::string s = os.str();
  s.back() = '.';
  return s;
}

std::string design_text(const AbsorberDesign& d) {
  std::ostringstream os;
  const json j = design_json(d);
  bool first = true;
  for (const auto& [k, v] : j.items()) {
    if (k == "family") continue;
    os << (first ? "" : ", ") << k << " = " << num(v.get<double>(), "%.4g");
    first = false;
  }
  return os.str();
}

std::string built_text(const FamilyComparison& fc) {
  return families::get(fc.family).built_text(fc.k22_N_m_per_rad, fc.point_constants);
}

// One CSV per sweep: x, then per family its value, its status (attenuated, censored, failed)
// and the absorber's largest coordinate; a failed run leaves its value empty (never NaN).
void write_sweep_csv(const fs::path& p, const ComparisonResult& r, std::vector<ComparisonPoint> FamilyComparison::*sweep,
                     const char* x_name) {
  write_file_atomically(p.string(), [&](std::ostream& o) {
    o << x_name;
    for (int f = 0; f < count(r); ++f) {
      std::string c = name(r, f);
      std::replace(c.begin(), c.end(), '-', '_');
      o << "," << c << "_attenuation_time_s," << c << "_censored," << c << "_reduction_10_s," << c << "_reduction_10_censored," << c
        << "_max_abs_coordinate," << c << "_status";
    }
    o << "\n";
    const std::size_t n = (r.families[0].*sweep).size();
    for (std::size_t i = 0; i < n; ++i) {
      o << exact((r.families[0].*sweep)[i].x);
      for (const FamilyComparison& fc : r.families) {
        const ComparisonPoint& q = (fc.*sweep)[i];
        if (!q.ok) {
          o << ",,,,,,failed";
          continue;
        }
        o << "," << exact(q.attenuation_time_s) << "," << (q.censored ? 1 : 0) << "," << exact(q.reduction_10_s) << ","
          << (q.reduction_10_censored ? 1 : 0) << "," << exact(q.max_abs_coordinate) << ","
          << (!q.infeasible.empty() ? "infeasible" : q.censored ? "censored" : "attenuated");
      }
      o << "\n";
    }
  });
}

void write_energy_csv(const fs::path& p, const ComparisonResult& r) {
  write_file_atomically(p.string(), [&](std::ostream& o) {
    o << "time_after_impact_s";
    for (const char* what : {"_absorber_share", "_all_dampers_share"})
      for (const auto& fc : r.families) {
        std::string c = to_string(fc.family);
        std::replace(c.begin(), c.end(), '-', '_');
        o << "," << c << what;
      }
    o << "\n";
    std::size_t n = 0;
    for (const auto& fc : r.families) n = std::max(n, fc.energy.size());
    for (std::size_t i = 0; i < n; ++i) {
      double t = 0.0;
      for (const auto& fc : r.families)
        if (i < fc.energy.size()) t = fc.energy[i].time_after_impact_s;
      o << exact(t);
      for (int pass = 0; pass < 2; ++pass)
        for (const auto& fc : r.families) {
          o << ",";
          if (fc.energy_ok && i < fc.energy.size()) o << exact(pass == 0 ? fc.energy[i].absorber_share : fc.energy[i].all_dampers_share);
        }
      o << "\n";
    }
  });
}

std::vector<detail::Figure> comparison_figures(const ComparisonResult& r, const std::vector<std::string>& findings, const fs::path& dir) {
  using detail::gp;
  // One line style per family, in the colours of the interactive page.
  std::string style = "set datafile missing ''\nset autoscale xfix\nset offsets graph 0.03, graph 0.03, 0, 0\n";
  const int points[8] = {7, 5, 9, 11, 13, 4, 6, 8};
  for (int f = 0; f < count(r); ++f)
    style += "set style line " + std::to_string(f + 1) + " lw 2 pt " + std::to_string(points[f % 8]) + " lc rgb '" +
             detail::cmp::family_colour(static_cast<std::size_t>(f)) + "'\n";
  // Censored runs are drawn at their lower bound; every column's status is in the CSV.
  auto three = [&dir, &r](const std::string& file, int first_col) {
    std::ostringstream os;
    os << "plot ";
    for (int f = 0; f < count(r); ++f)
      os << (f ? ", " : "") << (f ? "''" : detail::gp_file(dir / file)) << " using 1:" << first_col + 6 * f << " with linespoints ls " << f + 1
         << " title '" << name(r, f) << "'";
    return os.str() + "\n";
  };
  std::vector<detail::Figure> out;
  std::string act;
  if (r.rod_activation && r.rod_activation->failure.empty())
    act = "set arrow from " + exact(r.rod_activation->threshold_m) + ", graph 0 to " + exact(r.rod_activation->threshold_m) +
          ", graph 1 nohead dt 2 lw 1.5 lc rgb '#555555'\nset label " + gp("rod activation threshold") + " at " +
          exact(r.rod_activation->threshold_m) + ", graph 0.95 left offset 0.5,0 tc rgb '#555555'\n";
  out.push_back({"impact",
                 "Time to 10 % of each level's uncontrolled peak against the impact level, each family's absorber as built "
                 "for the design impact. " + findings[0],
                 style + "set title " + gp("Attenuation against the impact level") +
                     "\nset logscale xy\nset xlabel 'uncontrolled endpoint peak [m]'\nset ylabel 'time to 10 % of the peak [s]'\n" + act +
                     three("impact_sweep.csv", 4),
                 {"impact_sweep.csv"}});
  out.push_back({"payload",
                 "t_a against the payload (tip mass over Table 1's), the design impact's speed, springs as built. " + findings[1],
                 style + "set title " + gp("Attenuation against a payload change") +
                     "\nset logscale y\nset xlabel 'tip mass / 0.3 kg'\nset ylabel 't_a [s]'\n" + three("payload_sweep.csv", 2),
                 {"payload_sweep.csv"}});
  out.push_back({"mass",
                 "t_a against the added mass, each family re-optimised at each mass. " + findings[2],
                 style + "set title " + gp("Attenuation against the added mass") +
                     "\nset logscale y\nset xlabel 'added mass [kg]'\nset ylabel 't_a [s]'\n" + three("mass_sweep.csv", 2),
                 {"mass_sweep.csv"}});
  std::ostringstream e;
  e << style << "set title " << gp("Share of the impact's energy dissipated by the absorber's damper")
    << "\nset logscale x\nset yrange [0:1.05]\nset xlabel 'time after the impact [s]'\nset ylabel 'share of the input energy'\nplot ";
  for (int f = 0; f < count(r); ++f)
    e << (f ? ", " : "") << (f ? "''" : detail::gp_file(dir / "energy_share.csv")) << " using 1:" << 2 + f << " with lines ls " << f + 1 << " title '"
      << name(r, f) << "'";
  e << "\n";
  out.push_back({"energy", "The absorber's own damper's share of the impact's input energy over time (link damping excluded). " + findings[3],
                 e.str(), {"energy_share.csv"}});
  for (detail::Figure& f : detail::axes_figures(r, dir)) out.push_back(std::move(f));
  for (detail::Figure& f : detail::winner_map_figures(r, dir)) out.push_back(std::move(f));
  return out;
}

}  // namespace

json comparison_json(const ComparisonResult& r) {
  json j;
  j["scenario"] = to_json(r.scenario);
  j["design_impact"] = {{"speed_m_s", r.design_speed_m_s}, {"uncontrolled_peak_m", r.design_uncontrolled_peak_m}, {"threshold_m", r.threshold_m}};
  j["bare_arm"] = detail::bare_arm_json(r);
  j["bare_arm"]["damping_vs_amplitude"] = detail::amplitude_damping_json(r.bare_arm_amplitude_damping);
  j["added_mass_kg"] = r.options.added_mass_kg;
  j["options"] = {{"impact_peaks_m", r.options.impact_peaks_m},
                  {"payload_factors", r.options.payload_factors},
                  {"added_masses_kg", r.options.added_masses_kg},
                  {"energy_horizon_s", r.options.energy_horizon_s},
                  {"threads", r.options.threads}};
  if (r.options.pso_iterations) j["options"]["pso_iterations"] = *r.options.pso_iterations;
  if (!r.options.link_damping_ratios.empty()) j["options"]["link_damping_ratios"] = r.options.link_damping_ratios;
  if (!r.options.budget_strokes_m.empty()) j["options"]["budget_strokes_m"] = r.options.budget_strokes_m;
  if (!r.options.budget_swings_rad.empty()) j["options"]["budget_swings_rad"] = r.options.budget_swings_rad;
  if (!r.options.map_strokes_m.empty())
    j["options"]["winner_maps"] = {{"travel_budgets_m", r.options.map_strokes_m}, {"swing_budgets_rad", r.options.map_swings_rad},
                                   {"impact_factors", r.options.map_impact_factors}, {"payload_factors", r.options.map_payload_factors}};
  j["budget"] = detail::budget_json(r);
  j["winner_maps"] = detail::winner_maps_json(r);
  j["damping_axis"] = detail::damping_axis_json(r);
  j["families"] = json::array();
  for (const FamilyComparison& fc : r.families) {
    json f = {{"family", to_string(fc.family)}, {"optimum", evaluation_json(fc.optimum)}, {"built", design_json(fc.fixed_design)}};
    if (families::get(fc.family).kernel() == families::Kernel::Rod) f["k22_N_m_per_rad"] = fc.k22_N_m_per_rad;
    if (fc.point_constants)
      f["absorber_constants"] = {{"mu", fc.point_constants->mu},
                                 {"k_N_per_m", fc.point_constants->k_N_per_m},
                                 {"c_N_s_per_m", fc.point_constants->c_N_s_per_m},
                                 {"k3_N_per_m3", fc.point_constants->k3_N_per_m3}};
    f["impact_sweep"] = sweep_json(fc.impact);
    f["payload_sweep"] = sweep_json(fc.payload);
    f["mass_sweep"] = sweep_json(fc.mass);
    if (fc.energy_ok) {
      json e = json::array();
      for (const auto& p : fc.energy)
        e.push_back({{"time_after_impact_s", p.time_after_impact_s}, {"absorber_share", p.absorber_share}, {"all_dampers_share", p.all_dampers_share}});
      f["energy_share"] = e;
      f["absorber_share_at_end"] = fc.absorber_share_at_end;
    } else {
      f["energy_failure"] = fc.energy_failure;
    }
    f["damping_vs_amplitude"] = detail::amplitude_damping_json(fc.amplitude_damping);
    if (fc.linear_response) f["linear_response"] = detail::linear_response_json(*fc.linear_response);
    detail::add_family_axes_json(fc, &f);
    j["families"].push_back(f);
  }
  if (r.rod_activation) {
    const ActivationEstimate& a = *r.rod_activation;
    j["rod_activation"] = a.failure.empty() ? json{{"threshold_m", a.threshold_m}, {"link_amplitude_m", a.link_amplitude_m}, {"engages", a.engages}}
                                            : json{{"failure", a.failure}};
  }
  j["findings"] = comparison_findings(r);
  j["simulations"] = r.simulations;
  j["failed"] = r.failed;
  j["wall_time_s"] = r.wall_time_s;
  return j;
}

std::vector<std::string> comparison_findings(const ComparisonResult& r) {
  std::vector<std::string> f{impact_finding(r), payload_finding(r), mass_finding(r), energy_finding(r)};
  if (!r.bare_damping.empty()) f.push_back(detail::damping_finding(r));
  for (const std::string& b : detail::budget_findings(r)) f.push_back(b);
  for (const std::string& m : detail::winner_map_findings(r)) f.push_back(m);
  std::string amplitude = "Damping against amplitude (the link mode's effective damping ratio over the decay after the design impact):";
  for (const std::string& s : detail::amplitude_damping_sentences(r)) amplitude += " " + s;
  f.push_back(amplitude);
  if (const std::string l = detail::linear_response_finding(r); !l.empty()) f.push_back(l);
  return f;
}

std::string comparison_markdown(const ComparisonResult& r) {
  std::ostringstream os;
  const double t_imp = r.scenario.impact.time_s;
  os << "# Absorber families at equal added mass (absorber-compare)\n\n"
     << "Model `" << r.scenario.model << "`, impact at t = " << num(t_imp) << " s with speed " << num(r.design_speed_m_s, "%.6g")
     << " m/s (uncontrolled endpoint peak " << num(r.design_uncontrolled_peak_m, "%.4g") << " m), t_a to " << num(r.threshold_m)
     << " m, horizon " << num(horizon_s(r)) << " s after the impact. Each family at its own optimum for the design impact with "
     << num(r.options.added_mass_kg) << " kg added; in the sweeps its spring and damper stay as built.\n\n";
  os << "| family | optimum design | as built | t_a [s] | t_a / bare arm's | peak [m] | residual [m] | max absorber coordinate | "
        "absorber's share of the energy by the end |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const FamilyComparison& fc : r.families) {
    const DesignEvaluation& e = fc.optimum;
    const bool ok = e.status != EvaluationStatus::Failed && e.status != EvaluationStatus::Rejected;
    const std::string ta = !fc.infeasible.empty() ? "INFEASIBLE: " + fc.infeasible
                           : ok ? (e.metrics.attenuation.censored ? "> " : "") + num(e.metrics.attenuation.time_s, "%.4g")
                                : "failed: " + e.reason;
    os << "| " << to_string(fc.family) << " | " << design_text(e.design) << " | " << built_text(fc) << " | " << ta << " | "
       << detail::benefit_cell(fc) << " | " << (ok ? num(e.metrics.peak_endpoint_deflection_m, "%.4g") : "-") << " | "
       << (ok ? num(e.metrics.residual_deflection_m, "%.3g") : "-") << " | "
       << (ok ? num(e.metrics.max_abs_beta_rad, "%.3g") + families::get(fc.family).coordinate_unit_text() : "-") << " | "
       << (fc.energy_ok ? num(100.0 * fc.absorber_share_at_end, "%.1f") + " %" : "failed: " + fc.energy_failure) << " |\n";
  }
  const int modes = link_modes(r.scenario);
  os << "| bare arm (no absorber; the same model, " << modes << (modes == 1 ? " mode" : " modes") << ", damping and impact) | - | - | "
     << (r.bare_arm.censored ? "> " : "") << num(r.bare_arm.attenuation_time_s, "%.4g") << " | 1 | "
     << num(r.bare_arm.peak_endpoint_deflection_m, "%.4g") << " | " << num(r.bare_arm.residual_deflection_m, "%.3g") << " | - | - |\n";
  os << "\nLink damping ratio " << num(100.0 * r.scenario.arm.link_damping_ratio, "%.3g")
     << " % (the paper's idealisation is 0; absorber-compare --link-damping-ratio sets it). A family slower than the bare arm "
        "makes the arm settle later than no absorber at all; a censored time is a lower bound, so its ratio is a bound.\n\n";
  if (r.options.max_stroke_m || r.options.max_swing_rad) {
    os << "Travel budget:" << (r.options.max_stroke_m ? " a point absorber's travel <= " + num(*r.options.max_stroke_m, "%.4g") + " m" : "")
       << (r.options.max_stroke_m && r.options.max_swing_rad ? "," : "")
       << (r.options.max_swing_rad ? " the rod's swing <= " + num(*r.options.max_swing_rad, "%.4g") + " rad" : "")
       << " (every search limits it; a design over it is infeasible, not a result).\n\n";
  }
  for (const std::string& w : detail::headline_warnings(r)) os << "- **" << w << "**\n";
  if (!detail::headline_warnings(r).empty()) os << "\n";
  const std::vector<std::string> findings = comparison_findings(r);
  struct Table {
    const char* title;
    std::vector<ComparisonPoint> FamilyComparison::*sweep;
    Measure m;
    const char* x;
  };
  const Table tables[3] = {{"Impact level: time to 10 % of the level's uncontrolled peak [s]", &FamilyComparison::impact, Measure::Reduction10, "uncontrolled peak [m]"},
                           {"Payload: t_a [s]", &FamilyComparison::payload, Measure::Attenuation, "tip mass / Table 1's"},
                           {"Added mass (re-optimised at each): t_a [s]", &FamilyComparison::mass, Measure::Attenuation, "added mass [kg]"}};
  for (int k = 0; k < 3; ++k) {
    const Table& t = tables[k];
    os << "\n## " << t.title << "\n\n" << findings[static_cast<std::size_t>(k)] << "\n\n| " << t.x;
    for (const auto& fc : r.families) os << " | " << to_string(fc.family);
    os << " |\n|---";
    for (std::size_t f = 0; f < r.families.size(); ++f) os << "|---";
    os << "|\n";
    for (std::size_t i = 0; i < (r.families[0].*t.sweep).size(); ++i) {
      os << "| " << num((r.families[0].*t.sweep)[i].x, "%.4g");
      for (const auto& fc : r.families) os << " | " << show((fc.*t.sweep)[i], t.m);
      os << " |\n";
    }
  }
  os << "\n## Energy\n\n" << findings[3] << "\n" << detail::amplitude_damping_markdown(r);
  if (const std::string l = detail::linear_response_finding(r); !l.empty()) os << "\n## Linear frequency response\n\n" << l << "\n";
  os << detail::damping_markdown(r) << detail::budget_sweep_markdown(r) << detail::winner_maps_markdown(r) << "\n";
  std::vector<std::string> failures;
  for (const auto& fc : r.families)
    for (const auto* sweep : {&fc.impact, &fc.payload, &fc.mass, &fc.damping, &fc.damping_rerun, &fc.budget_sweep})
      for (const auto& p : *sweep)
        if (!p.ok) failures.push_back(to_string(fc.family) + " at x = " + num(p.x, "%.4g") + ": " + p.failure);
  for (const WinnerMap& m : r.winner_maps.maps)
    for (const WinnerCell& c : m.cells)
      for (std::size_t f = 0; f < c.families.size(); ++f)
        if (!c.families[f].ok)
          failures.push_back(to_string(r.families[f].family) + " in the " + m.axis + " map, row " + std::to_string(c.row + 1) + ", " +
                             num(c.factor, "%.4g") + "x: " + c.families[f].failure);
  if (!failures.empty()) {
    os << "## Failed simulations\n\n";
    for (const auto& f : failures) os << "- " << f << "\n";
    os << "\n";
  }
  os << r.simulations << " simulations (" << r.failed << " failed), " << num(r.wall_time_s, "%.1f") << " s wall time.\n";
  return os.str();
}

ReportOutcome write_comparison(const std::string& dir, const ComparisonResult& r, const std::string& gnuplot,
                               const std::string& export_format, bool quick) {
  const fs::path d(dir);
  fs::create_directories(d);
  write_file_atomically((d / "comparison.json").string(), [&](std::ostream& o) { o << comparison_json(r).dump(2) << "\n"; });
  const std::string md = comparison_markdown(r);
  write_file_atomically((d / "comparison.md").string(), [&](std::ostream& o) { o << md; });
  write_sweep_csv(d / "impact_sweep.csv", r, &FamilyComparison::impact, "uncontrolled_peak_m");
  write_sweep_csv(d / "payload_sweep.csv", r, &FamilyComparison::payload, "tip_mass_factor");
  write_sweep_csv(d / "mass_sweep.csv", r, &FamilyComparison::mass, "added_mass_kg");
  write_energy_csv(d / "energy_share.csv", r);
  detail::write_axes_csv(d, r);
  detail::write_winner_maps_csv(d, r);

  const std::vector<std::string> findings = comparison_findings(r);
  ReportOutcome out;
  if (detail::chart_library_available()) {  // the interactive page; gnuplot only for print export
    const std::string page = detail::comparison_page(r, findings, quick);
    write_file_atomically((d / "report.html").string(), [&](std::ostream& o) { o << page; });
    out.figures = static_cast<int>(comparison_figures(r, findings, d).size());
    out.gnuplot_found = true;
    if (!export_format.empty())
      for (const auto& n : detail::export_figures(comparison_figures(r, findings, d), d, gnuplot, export_format, d / "figures")) out.note += (out.note.empty() ? "" : "; ") + n;
    return out;
  }
  const detail::DrawnFigures drawn = detail::draw_figures(comparison_figures(r, findings, d), d, gnuplot, "");
  std::ostringstream html;
  if (!drawn.gnuplot_found) html << "<p class=\"warn\">gnuplot not found on PATH: figures not drawn; the data are in the CSV files.</p>\n";
  for (const auto& n : drawn.notes) html << "<p class=\"warn\">" << detail::html_escape(n) << "</p>\n";
  html << "<h2>Findings</h2>\n<ul>\n";
  for (const auto& f : findings) html << "<li>" << detail::html_escape(f) << "</li>\n";
  html << "</ul>\n<h2>Figures</h2>\n" << drawn.html << "<h2>Tables</h2>\n<pre>" << detail::html_escape(md) << "</pre>\n";
  const std::string page = detail::page_html("Is the 2:1 rod worth it? " + std::to_string(r.families.size()) + " absorber families at " + num(r.options.added_mass_kg) + " kg", html.str());
  write_file_atomically((d / "report.html").string(), [&](std::ostream& o) { o << page; });
  out.figures = drawn.drawn;
  out.gnuplot_found = drawn.gnuplot_found;
  for (const auto& n : drawn.notes) out.note += (out.note.empty() ? "" : "; ") + n;
  return out;
}

}  // namespace absorber
