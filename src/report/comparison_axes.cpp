#include "report/comparison_axes.hpp"

#include <algorithm>
#include <sstream>

#include "model/families/family.hpp"
#include "report/atomic_file.hpp"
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
std::string csv_name(const std::string& family) {
  std::string c = family;
  std::replace(c.begin(), c.end(), '-', '_');
  return c;
}

std::string bare_cell(const BareArmPoint& b) {
  if (!b.ok) return "failed";
  return b.bare_arm.censored ? "> " + num(b.bare_arm.attenuation_time_s) + " (censored)" : num(b.bare_arm.attenuation_time_s);
}
// t_a, then its ratio to the bare arm's in the same scenario.
std::string with_ratio(const ComparisonPoint& p) {
  std::string s = show(p, Measure::Attenuation);
  if (p.ok && p.infeasible.empty() && p.benefit) {
    s += " (x" + num(p.benefit->ratio_to_bare_arm) + (p.benefit->bound == "exact" ? "" : ", " + p.benefit->bound) + ")";
    if (p.benefit->worse_than_bare_arm) s += " **worse than the bare arm**";
  }
  return s;
}

std::string status(const ComparisonPoint& p) {
  if (!p.ok) return "failed";
  if (!p.infeasible.empty()) return "infeasible";
  return p.censored ? "censored" : "attenuated";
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

std::vector<std::string> write_axes_csv(const fs::path& dir, const ComparisonResult& r) {
  std::vector<std::string> written;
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
                      << exact(p.max_abs_coordinate) << "," << status(p);
          else o << ",,,,,failed";
          if (q.ok) o << "," << exact(q.attenuation_time_s) << "," << (q.censored ? 1 : 0) << "," << status(q);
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
                      << (p.benefit ? exact(p.benefit->ratio_to_bare_arm) : "") << "," << status(p) << "\n";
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
  const char* colours[8] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  if (!r.bare_damping.empty()) {
    std::ostringstream s;
    s << style << "set title " << gp("Attenuation against the link's structural damping")
      << "\nset xlabel 'link damping ratio [%]'\nset ylabel 't_a [s]'\nplot " << gp_file(dir / "damping_sweep.csv")
      << " using ($1*100):2 with linespoints lw 2 dt 2 lc rgb '#555555' title 'bare arm'";
    for (std::size_t f = 0; f < r.families.size(); ++f)
      s << ", '' using ($1*100):" << 5 + 8 * f << " with linespoints lw 2 pt 7 lc rgb '" << colours[f % 8] << "' title '"
        << to_string(r.families[f].family) << " re-optimised'";
    s << "\n";
    out.push_back({"damping", "t_a against the link damping ratio, each family re-optimised at each, the bare arm dashed. " + damping_finding(r),
                   s.str(), {"damping_sweep.csv"}});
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
        << "' && strcol(8) ne 'infeasible' ? $4 : 1/0) with linespoints lw 2 pt 7 lc rgb '" << colours[f % 8] << "' title '" << cols[f].name << "'";
    s << "\n";
    out.push_back({unit == "m" ? "budget_travel" : "budget_swing",
                   "t_a against the budget, each family re-optimised under each (infeasible budgets left out). " + findings[k++], s.str(),
                   {"budget_sweep.csv"}});
  }
  return out;
}

}  // namespace absorber::detail
