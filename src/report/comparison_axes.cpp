#include "report/comparison_axes.hpp"

#include <algorithm>
#include <sstream>

#include "model/families/family.hpp"
#include "core/atomic_file.hpp"
#include "report/comparison_common.hpp"
#include "report/hardware_report.hpp"

namespace absorber::detail {

using json = nlohmann::json;
using namespace cmp;
namespace fs = std::filesystem;

namespace {

bool has_benefit(const FamilyComparison& fc) { return !fc.benefit.message.empty(); }

std::string percent(double zeta) { return num(100.0 * zeta) + " %"; }
std::string budget_label(double b, const std::string& unit) { return num(b) + " " + unit; }

std::string bare_cell(const BareArmPoint& b) {
  if (!b.ok) return "failed";
  return b.bare_arm.censored ? "> " + num(b.bare_arm.attenuation_time_s) + " (censored)" : num(b.bare_arm.attenuation_time_s);
}

// "rod-2to1 at 0.5 %, 1 %; nes at 1 %": where a column is worse than the bare arm.
std::string worse_list(const std::vector<Column>& cols) {
  std::string out;
  for (const Column& c : cols) {
    std::string at;
    for (const ComparisonPoint& p : *c.points)
      if (p.ok && p.benefit && p.benefit->worse_than_bare_arm) at += (at.empty() ? "" : ", ") + percent(p.x);
    if (!at.empty()) out += (out.empty() ? "" : "; ") + c.name + " at " + at;
  }
  return out;
}

std::string infeasible_list(const std::vector<Column>& cols, const std::string& unit) {
  std::string out;
  for (const Column& c : cols) {
    std::string at;
    for (const ComparisonPoint& p : *c.points)
      if (p.ok && !p.infeasible.empty()) at += (at.empty() ? "" : ", ") + budget_label(p.x, unit);
    if (!at.empty()) out += (out.empty() ? "" : "; ") + c.name + " at " + at;
  }
  return out;
}

const char* kind_text(const std::string& unit) { return unit == "m" ? "travel" : "swing"; }

}  // namespace

std::string damping_finding(const ComparisonResult& r) {
  if (r.bare_damping.empty()) return "";
  const auto cols = columns(r, &FamilyComparison::damping);
  std::vector<int> wins(cols.size(), 0);
  const std::string w = cmp::winners(cols, Measure::Attenuation, horizon_s(r), percent, &wins);
  std::ostringstream os;
  os << "Link damping (every mode's ratio, the impact calibrated to the same bare-arm peak, each family re-optimised at "
     << num(r.options.added_mass_kg) << " kg): smallest t_a is " << w << " (" << cmp::wins_text(cols, wins, r.bare_damping.size())
     << " ratios). The bare arm settles in";
  for (std::size_t i = 0; i < r.bare_damping.size(); ++i)
    os << (i ? "," : "") << " " << bare_cell(r.bare_damping[i]) << " s at " << percent(r.bare_damping[i].x);
  const std::string worse = worse_list(cols), worse_rerun = worse_list(columns(r, &FamilyComparison::damping_rerun));
  os << ". Worse than the bare arm, re-optimised: " << (worse.empty() ? "none" : worse)
     << "; the design-point optimum as built, re-run: " << (worse_rerun.empty() ? "none" : worse_rerun) << ".";
  return os.str();
}

std::vector<std::string> budget_findings(const ComparisonResult& r) {
  std::vector<std::string> out;
  for (const std::string unit : {"m", "rad"}) {
    const auto cols = columns(r, &FamilyComparison::budget_sweep, unit);
    if (cols.empty() || cols[0].points->empty()) continue;
    std::ostringstream os;
    os << (unit == "m" ? "Travel budget" : "Swing budget") << " (each family re-optimised at " << num(r.options.added_mass_kg)
       << " kg with its " << kind_text(unit) << " limited): ";
    const auto label = [&unit](double x) { return budget_label(x, unit); };
    if (cols.size() > 1) {
      std::vector<int> wins(cols.size(), 0);
      os << "smallest t_a is " << cmp::winners(cols, Measure::Attenuation, horizon_s(r), label, &wins) << " ("
         << cmp::wins_text(cols, wins, cols[0].points->size()) << " budgets).";
    } else {
      os << cols[0].name << " t_a";
      for (std::size_t i = 0; i < cols[0].points->size(); ++i) {
        const ComparisonPoint& p = (*cols[0].points)[i];
        os << (i ? "," : "") << " " << show(p, Measure::Attenuation) << (p.ok && p.infeasible.empty() ? " s" : "") << " at " << label(p.x);
      }
      os << ".";
    }
    const std::string inf = infeasible_list(cols, unit);
    os << " Infeasible (no design found within the budget): " << (inf.empty() ? "none" : inf) << ".";
    out.push_back(os.str());
  }
  return out;
}

json bare_arm_json(const ComparisonResult& r) {
  json j = absorber::bare_arm_json(r.scenario, r.bare_arm, r.design_speed_m_s);
  j["link_damping_ratio"] = r.scenario.arm.link_damping_ratio;
  return j;
}

void add_family_axes_json(const FamilyComparison& fc, json* f) {
  if (has_benefit(fc)) (*f)["benefit"] = benefit_json(fc.benefit);
  if (fc.budget)
    (*f)["budget"] = {{"limit", *fc.budget}, {"unit", fc.budget_unit}, {"meets_budget", fc.infeasible.empty()},
                      {"infeasible", fc.infeasible}, {"recorded_run_max_abs_coordinate", fc.recorded_coordinate},
                      {"note", fc.budget_note}};
  if (!fc.damping.empty()) {
    (*f)["damping_axis"] = sweep_json(fc.damping);
    (*f)["damping_axis_rerun"] = sweep_json(fc.damping_rerun);
  }
  if (!fc.budget_sweep.empty()) (*f)["budget_sweep"] = {{"unit", fc.budget_unit}, {"points", sweep_json(fc.budget_sweep)}};
}

json budget_json(const ComparisonResult& r) {
  if (!r.options.max_stroke_m && !r.options.max_swing_rad) return nullptr;
  json j = json::object();
  if (r.options.max_stroke_m) j["max_stroke_m"] = *r.options.max_stroke_m;
  if (r.options.max_swing_rad) j["max_swing_rad"] = *r.options.max_swing_rad;
  j["rule"] = "every search limits the absorber's largest coordinate (the tighter of the budget and its bounds file's own "
              "limit); a design whose measured coordinate exceeds it is reported infeasible";
  return j;
}

json damping_axis_json(const ComparisonResult& r) {
  if (r.bare_damping.empty()) return nullptr;
  json bare = json::array();
  for (const BareArmPoint& b : r.bare_damping) {
    json p = {{"link_damping_ratio", b.x}, {"ok", b.ok}};
    if (b.ok) {
      Scenario s = r.scenario;
      s.arm.link_damping_ratio = b.x;
      s.arm.modal_damping_ratios.clear();
      p["bare_arm"] = absorber::bare_arm_json(s, b.bare_arm, b.impact_speed_m_s);
    } else {
      p["failure"] = b.failure;
    }
    bare.push_back(p);
  }
  return {{"link_damping_ratios", r.options.link_damping_ratios},
          {"how", "each family re-optimised at the equal mass per ratio (families[].damping_axis), and its design-point "
                  "optimum as built re-run (families[].damping_axis_rerun); the impact calibrated to the same bare-arm peak"},
          {"bare_arm", bare}};
}

std::string benefit_cell(const FamilyComparison& fc) {
  if (!has_benefit(fc) || !fc.infeasible.empty()) return "-";
  const Benefit& b = fc.benefit;
  return num(b.ratio_to_bare_arm) + (b.bound == "exact" ? "" : " (" + b.bound + ")") + (b.worse_than_bare_arm ? " **worse**" : "");
}

std::vector<std::string> headline_warnings(const ComparisonResult& r) {
  std::vector<std::string> w;
  for (const FamilyComparison& fc : r.families) {
    if (has_benefit(fc) && fc.benefit.worse_than_bare_arm) w.push_back(to_string(fc.family) + ": " + fc.benefit.message);
    if (!fc.infeasible.empty())
      w.push_back(to_string(fc.family) + " is INFEASIBLE under its " + kind_text(fc.budget_unit) + " budget of " +
                  budget_label(*fc.budget, fc.budget_unit) + ": " + fc.infeasible + "; its t_a is not a result.");
    if (!fc.budget_note.empty()) w.push_back(to_string(fc.family) + " is " + fc.budget_note + ".");
  }
  return w;
}

std::string damping_markdown(const ComparisonResult& r) {
  if (r.bare_damping.empty()) return "";
  std::ostringstream os;
  os << "\n## Link damping: t_a [s] and its ratio to the bare arm's\n\n" << damping_finding(r) << "\n\n| link damping ratio | bare arm";
  for (const FamilyComparison& fc : r.families) os << " | " << to_string(fc.family) << " re-optimised | " << to_string(fc.family) << " as built, re-run";
  os << " |\n|---|---";
  for (std::size_t f = 0; f < r.families.size(); ++f) os << "|---|---";
  os << "|\n";
  for (std::size_t i = 0; i < r.bare_damping.size(); ++i) {
    os << "| " << percent(r.bare_damping[i].x) << " | " << bare_cell(r.bare_damping[i]);
    for (const FamilyComparison& fc : r.families) os << " | " << with_ratio(fc.damping[i]) << " | " << with_ratio(fc.damping_rerun[i]);
    os << " |\n";
  }
  return os.str();
}

std::string budget_sweep_markdown(const ComparisonResult& r) {
  const std::vector<std::string> findings = budget_findings(r);
  if (findings.empty()) return "";
  std::ostringstream os;
  std::size_t k = 0;
  for (const std::string unit : {"m", "rad"}) {
    const auto cols = columns(r, &FamilyComparison::budget_sweep, unit);
    if (cols.empty() || cols[0].points->empty()) continue;
    os << "\n## " << (unit == "m" ? "Travel budget" : "Swing budget") << ": t_a [s] and the " << kind_text(unit) << " used\n\n"
       << findings[k++] << "\n\n| " << kind_text(unit) << " budget [" << unit << "]";
    for (const Column& c : cols) os << " | " << c.name;
    os << " |\n|---";
    for (std::size_t f = 0; f < cols.size(); ++f) os << "|---";
    os << "|\n";
    for (std::size_t i = 0; i < cols[0].points->size(); ++i) {
      os << "| " << num((*cols[0].points)[i].x, "%.4g");
      for (const Column& c : cols) {
        const ComparisonPoint& p = (*c.points)[i];
        os << " | " << with_ratio(p);
        if (p.ok && p.infeasible.empty()) os << ", " << kind_text(unit) << " " << num(p.max_abs_coordinate) << " " << unit;
      }
      os << " |\n";
    }
  }
  return os.str();
}

namespace {

// The curves of the comparison: the bare arm's, then each family's in the registry's order.
std::vector<std::pair<std::string, const EffectiveDampingCurve*>> amplitude_curves(const ComparisonResult& r) {
  std::vector<std::pair<std::string, const EffectiveDampingCurve*>> c{{"bare-arm", &r.bare_arm_amplitude_damping}};
  for (const FamilyComparison& fc : r.families) c.push_back({to_string(fc.family), &fc.amplitude_damping});
  return c;
}

// "3.1 % at 0.052 m"
std::string at_text(const DampingPoint& p) { return num(100.0 * p.zeta_eff) + " % at " + num(p.amplitude_m) + " m"; }

}  // namespace

json amplitude_damping_json(const EffectiveDampingCurve& c) { return to_json(c, false); }

std::vector<std::string> amplitude_damping_sentences(const ComparisonResult& r) {
  std::vector<std::string> out;
  for (const auto& [name, c] : amplitude_curves(r)) {
    std::ostringstream os;
    os << (name == "bare-arm" ? "bare arm" : name) << ": ";
    if (c->points.empty()) {
      os << "no damping-against-amplitude curve (" << c->note << ").";
      out.push_back(os.str());
      continue;
    }
    const auto [lo, hi] = std::minmax_element(c->points.begin(), c->points.end(),
                                              [](const DampingPoint& a, const DampingPoint& b) { return a.zeta_eff < b.zeta_eff; });
    os << "zeta_eff " << at_text(c->points.front()) << " (the first window)";
    for (double f : {0.1, 0.01})
      if (const std::optional<DampingPoint> p = damping_at_fraction(*c, f)) os << ", " << at_text(*p) << " (" << num(100.0 * f) << " % of it)";
    os << ", " << at_text(c->points.back()) << " (the last, " << (c->reached_floor ? "at the noise floor" : "where the run ends") << ")"
       << "; between " << num(100.0 * lo->zeta_eff) << " and " << num(100.0 * hi->zeta_eff) << " % over " << c->points.size() << " windows.";
    out.push_back(os.str());
  }
  return out;
}

std::string amplitude_damping_markdown(const ComparisonResult& r) {
  std::ostringstream os;
  os << "\n## Damping against amplitude\n\nThe link mode's effective damping ratio over the decay of each recorded run at the "
        "design impact (the cycle-mean energy of the mode, a log decrement over " << r.bare_arm_amplitude_damping.window_cycles
     << " cycles, windows sliding by one; "
        "damping_vs_amplitude.csv has every window).\n\n";
  for (const std::string& s : amplitude_damping_sentences(r)) os << "- " << s << "\n";
  return os.str();
}

json linear_response_json(const LinearResponse& l) {
  json j = {{"mu", l.mu}, {"tuning", l.tuning}, {"ok", l.curve.ok}};
  if (!l.curve.ok) {
    j["failure"] = l.curve.failure;
    return j;
  }
  j["omega_primary_rad_s"] = l.curve.omega_primary_rad_s;
  json fp = json::array();
  for (std::size_t i = 0; i < 2; ++i)
    fp.push_back({{"frequency_ratio", l.den_hartog[i].frequency_ratio}, {"den_hartog", l.den_hartog[i].amplitude}, {"measured", l.measured[i]}});
  j["fixed_points"] = fp;
  const auto peak = std::max_element(l.curve.with_absorber.begin(), l.curve.with_absorber.end());
  j["peak"] = {{"frequency_ratio", l.curve.frequency_ratio[static_cast<std::size_t>(peak - l.curve.with_absorber.begin())]}, {"amplitude", *peak}};
  return j;
}

std::string linear_response_finding(const ComparisonResult& r) {
  std::ostringstream os;
  for (const FamilyComparison& fc : r.families) {
    if (!fc.linear_response) continue;
    const LinearResponse& l = *fc.linear_response;
    os << (os.tellp() > 0 ? " " : "") << to_string(fc.family) << " (mu = " << num(l.mu) << ", tuned to " << num(l.tuning, "%.4g") << "): ";
    if (!l.curve.ok) {
      os << "no frequency response (" << l.curve.failure << ").";
      continue;
    }
    const auto peak = std::max_element(l.curve.with_absorber.begin(), l.curve.with_absorber.end());
    os << "|tip| over the static tip at Den Hartog's fixed points g = " << num(l.den_hartog[0].frequency_ratio, "%.4g") << " and "
       << num(l.den_hartog[1].frequency_ratio, "%.4g") << " is " << num(l.measured[0], "%.4g") << " and " << num(l.measured[1], "%.4g")
       << " (predicted " << num(l.den_hartog[0].amplitude, "%.4g") << " and " << num(l.den_hartog[1].amplitude, "%.4g")
       << (r.scenario.arm.link_damping_ratio > 0.0 || !r.scenario.arm.modal_damping_ratios.empty() ? ", for an undamped link" : "")
       << "); its peak from g = 0.5 to 1.5 is " << num(*peak, "%.4g") << " at g = "
       << num(l.curve.frequency_ratio[static_cast<std::size_t>(peak - l.curve.with_absorber.begin())], "%.4g") << ".";
  }
  if (os.tellp() <= 0) return "";
  return "Linear frequency response of the tip (a harmonic force at the impact point, the joints held): " + os.str();
}

std::vector<std::string> write_axes_csv(const fs::path& dir, const ComparisonResult& r) {
  std::vector<std::string> written;
  bool linear = false;
  for (const FamilyComparison& fc : r.families) linear = linear || (fc.linear_response && fc.linear_response->curve.ok);
  if (linear) {
    write_file_atomically((dir / "linear_frequency_response.csv").string(), [&](std::ostream& o) {
      o << "family,frequency_ratio,bare_arm,with_absorber\n";
      for (const FamilyComparison& fc : r.families) {
        if (!fc.linear_response || !fc.linear_response->curve.ok) continue;
        const FrequencyResponse& c = fc.linear_response->curve;
        for (std::size_t i = 0; i < c.frequency_ratio.size(); ++i)
          o << to_string(fc.family) << "," << exact(c.frequency_ratio[i]) << "," << exact(c.bare_arm[i]) << "," << exact(c.with_absorber[i]) << "\n";
      }
    });
    written.push_back("linear_frequency_response.csv");
  }
  write_file_atomically((dir / "damping_vs_amplitude.csv").string(), [&](std::ostream& o) {
    o << "family,time_s,amplitude_m,energy_J,zeta_eff\n";
    for (const auto& [name, c] : amplitude_curves(r))
      for (const DampingPoint& p : c->points)
        o << name << "," << exact(p.time_s) << "," << exact(p.amplitude_m) << "," << exact(p.energy_J) << "," << exact(p.zeta_eff) << "\n";
  });
  written.push_back("damping_vs_amplitude.csv");
  if (!r.bare_damping.empty()) {
    write_file_atomically((dir / "damping_sweep.csv").string(), [&](std::ostream& o) {
      o << "link_damping_ratio,bare_arm_attenuation_time_s,bare_arm_censored,bare_arm_status";
      for (const FamilyComparison& fc : r.families) {
        const std::string c = csv_name(to_string(fc.family));
        o << "," << c << "_attenuation_time_s," << c << "_censored," << c << "_ratio_to_bare_arm," << c << "_max_abs_coordinate," << c
          << "_status," << c << "_rerun_attenuation_time_s," << c << "_rerun_censored," << c << "_rerun_status";
      }
      o << "\n";
      for (std::size_t i = 0; i < r.bare_damping.size(); ++i) {
        const BareArmPoint& b = r.bare_damping[i];
        o << exact(b.x);
        if (b.ok) o << "," << exact(b.bare_arm.attenuation_time_s) << "," << (b.bare_arm.censored ? 1 : 0) << "," << (b.bare_arm.censored ? "censored" : "attenuated");
        else o << ",,,failed";
        for (const FamilyComparison& fc : r.families) {
          const ComparisonPoint& p = fc.damping[i];
          const ComparisonPoint& q = fc.damping_rerun[i];
          if (p.ok) o << "," << exact(p.attenuation_time_s) << "," << (p.censored ? 1 : 0) << "," << (p.benefit ? exact(p.benefit->ratio_to_bare_arm) : "") << ","
                      << exact(p.max_abs_coordinate) << "," << point_status(p);
          else o << ",,,,,failed";
          if (q.ok) o << "," << exact(q.attenuation_time_s) << "," << (q.censored ? 1 : 0) << "," << point_status(q);
          else o << ",,,failed";
        }
        o << "\n";
      }
    });
    written.push_back("damping_sweep.csv");
  }
  bool any = false;
  for (const FamilyComparison& fc : r.families) any = any || !fc.budget_sweep.empty();
  if (any) {
    write_file_atomically((dir / "budget_sweep.csv").string(), [&](std::ostream& o) {
      o << "family,budget,budget_unit,attenuation_time_s,censored,max_abs_coordinate,ratio_to_bare_arm,status\n";
      for (const FamilyComparison& fc : r.families)
        for (const ComparisonPoint& p : fc.budget_sweep) {
          o << to_string(fc.family) << "," << exact(p.x) << "," << fc.budget_unit;
          if (p.ok) o << "," << exact(p.attenuation_time_s) << "," << (p.censored ? 1 : 0) << "," << exact(p.max_abs_coordinate) << ","
                      << (p.benefit ? exact(p.benefit->ratio_to_bare_arm) : "") << "," << point_status(p) << "\n";
          else o << ",,,,,failed\n";
        }
    });
    written.push_back("budget_sweep.csv");
  }
  return written;
}

std::vector<Figure> axes_figures(const ComparisonResult& r, const fs::path& dir) {
  std::vector<Figure> out;
  const std::string style = "set datafile missing ''\nset logscale y\nset offsets graph 0.03, graph 0.03, 0, 0\n";
  if (!r.bare_damping.empty()) {
    std::ostringstream s;
    s << style << "set title " << gp("Attenuation against the link's structural damping")
      << "\nset xlabel 'link damping ratio [%]'\nset ylabel 't_a [s]'\nplot " << gp_file(dir / "damping_sweep.csv")
      << " using ($1*100):2 with linespoints lw 2 dt 2 lc rgb '#555555' title 'bare arm'";
    for (std::size_t f = 0; f < r.families.size(); ++f)
      s << ", '' using ($1*100):" << 5 + 8 * f << " with linespoints lw 2 pt 7 lc rgb '" << family_colour(f) << "' title '"
        << to_string(r.families[f].family) << " re-optimised'";
    s << "\n";
    out.push_back({"damping", "t_a against the link damping ratio, each family re-optimised at each, the bare arm dashed. " + damping_finding(r),
                   s.str(), {"damping_sweep.csv"}});
  }
  {
    std::ostringstream s;
    s << "set datafile missing ''\nset logscale x\nset title " << gp("Damping against amplitude")
      << "\nset xlabel 'link mode amplitude at the tip [m]'\nset ylabel 'effective damping ratio [%]'\nplot ";
    const auto curves = amplitude_curves(r);
    for (std::size_t f = 0; f < curves.size(); ++f)
      s << (f ? ", ''" : gp_file(dir / "damping_vs_amplitude.csv")) << " using 3:(strcol(1) eq '" << curves[f].first
        << "' ? 100*$5 : 1/0) with lines lw 2 " << (f ? std::string("lc rgb '") + family_colour(f - 1) + "'" : "dt 2 lc rgb '#555555'")
        << " title '" << (f ? curves[f].first : "bare arm") << "'";
    s << "\n";
    std::string caption = "The link mode's effective damping ratio against its amplitude over the decay of each recorded run.";
    for (const std::string& t : amplitude_damping_sentences(r)) caption += " " + t;
    out.push_back({"amplitude_damping", caption, s.str(), {"damping_vs_amplitude.csv"}});
  }
  std::vector<std::size_t> linear;
  for (std::size_t f = 0; f < r.families.size(); ++f)
    if (r.families[f].linear_response && r.families[f].linear_response->curve.ok) linear.push_back(f);
  if (!linear.empty()) {
    std::ostringstream s;
    s << style << "set title " << gp("Linear frequency response of the tip")
      << "\nset xlabel " << gp("frequency / the bare arm's link frequency") << "\nset ylabel '|tip| / static tip'\nplot " << gp_file(dir / "linear_frequency_response.csv")
      << " using 2:(strcol(1) eq '" << to_string(r.families[linear[0]].family) << "' ? $3 : 1/0) with lines lw 2 dt 2 lc rgb '#555555' title 'bare arm'";
    for (std::size_t f : linear)
      s << ", '' using 2:(strcol(1) eq '" << to_string(r.families[f].family) << "' ? $4 : 1/0) with lines lw 2 lc rgb '" << family_colour(f)
        << "' title '" << to_string(r.families[f].family) << "'";
    s << "\n";
    out.push_back({"linear_response", linear_response_finding(r), s.str(), {"linear_frequency_response.csv"}});
  }
  const std::vector<std::string> findings = budget_findings(r);
  std::size_t k = 0;
  for (const std::string unit : {"m", "rad"}) {
    const auto cols = columns(r, &FamilyComparison::budget_sweep, unit);
    if (cols.empty() || cols[0].points->empty()) continue;
    std::ostringstream s;
    s << style << "set logscale x\nset title " << gp(unit == "m" ? "Attenuation against the travel budget" : "Attenuation against the swing budget")
      << "\nset xlabel '" << kind_text(unit) << " budget [" << unit << "]'\nset ylabel 't_a [s]'\nplot ";
    for (std::size_t f = 0; f < cols.size(); ++f)
      s << (f ? ", ''" : gp_file(dir / "budget_sweep.csv")) << " using 2:(strcol(1) eq '" << cols[f].name
        << "' && strcol(8) ne 'infeasible' ? $4 : 1/0) with linespoints lw 2 pt 7 lc rgb '" << family_colour(f) << "' title '" << cols[f].name << "'";
    s << "\n";
    out.push_back({unit == "m" ? "budget_travel" : "budget_swing",
                   "t_a against the budget, each family re-optimised under each (infeasible budgets left out). " + findings[k++], s.str(),
                   {"budget_sweep.csv"}});
  }
  return out;
}

}  // namespace absorber::detail
