#include "report/comparison_common.hpp"

#include <algorithm>
#include <limits>
#include <sstream>

#include "report/html.hpp"
#include "report/opt_report.hpp"
#include "report/hardware_report.hpp"

namespace absorber::detail::cmp {

using json = nlohmann::json;

std::string num(double v, const char* fmt) { return detail::format_number(v, fmt); }
std::string exact(double v) { return num(v, "%.10g"); }

std::string csv_name(const std::string& family) {
  std::string c = family;
  std::replace(c.begin(), c.end(), '-', '_');
  return c;
}
std::string point_status(const ComparisonPoint& p) {
  if (!p.ok) return "failed";
  if (!p.infeasible.empty()) return "infeasible";
  return p.censored ? "censored" : "attenuated";
}

double horizon_s(const ComparisonResult& r) { return r.scenario.simulation.t_end_s - r.scenario.impact.time_s; }

double value_of(const ComparisonPoint& p, Measure m) { return m == Measure::Attenuation ? p.attenuation_time_s : p.reduction_10_s; }
bool censored_of(const ComparisonPoint& p, Measure m) { return m == Measure::Attenuation ? p.censored : p.reduction_10_censored; }

double rank_key(const ComparisonPoint& p, Measure m, double horizon) {
  if (!p.ok) return std::numeric_limits<double>::infinity();
  if (!p.infeasible.empty()) return 20.0 * horizon + value_of(p, m);
  return censored_of(p, m) ? 10.0 * horizon : value_of(p, m);
}

std::string show(const ComparisonPoint& p, Measure m) {
  if (!p.ok) return "failed";
  if (!p.infeasible.empty()) return "infeasible: " + p.infeasible;
  return censored_of(p, m) ? "> " + num(value_of(p, m)) + " (censored)" : num(value_of(p, m));
}

std::string with_ratio(const ComparisonPoint& p, bool markdown) {
  std::string s = show(p, Measure::Attenuation);
  if (p.ok && p.infeasible.empty() && p.benefit) {
    s += " (x" + num(p.benefit->ratio_to_bare_arm) + (p.benefit->bound == "exact" ? "" : ", " + p.benefit->bound) + ")";
    if (p.benefit->worse_than_bare_arm) s += markdown ? " **worse than the bare arm**" : " WORSE than the bare arm";
  }
  return s;
}

const char* family_colour(std::size_t f) {
  static const char* palette[8] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  return palette[f % 8];
}

json point_json(const ComparisonPoint& p) {
  json j = {{"x", p.x}, {"ok", p.ok}, {"uncontrolled_peak_m", p.uncontrolled_peak_m}};
  if (!p.ok) {
    j["failure"] = p.failure;
    return j;
  }
  j["attenuation_time_s"] = p.attenuation_time_s;
  j["censored"] = p.censored;
  j["reduction_10_s"] = p.reduction_10_s;
  j["reduction_10_censored"] = p.reduction_10_censored;
  j["peak_endpoint_deflection_m"] = p.peak_m;
  j["max_abs_coordinate"] = p.max_abs_coordinate;
  if (p.design) j["design"] = design_json(*p.design);
  if (!p.infeasible.empty()) j["infeasible"] = p.infeasible;
  if (p.benefit) j["benefit"] = benefit_json(*p.benefit);
  return j;
}

json sweep_json(const std::vector<ComparisonPoint>& ps) {
  json a = json::array();
  for (const auto& p : ps) a.push_back(point_json(p));
  return a;
}

std::vector<Column> columns(const ComparisonResult& r, std::vector<ComparisonPoint> FamilyComparison::*sweep, const std::string& unit) {
  std::vector<Column> c;
  for (const FamilyComparison& fc : r.families)
    if (unit.empty() || fc.budget_unit == unit) c.push_back({to_string(fc.family), &(fc.*sweep)});
  return c;
}

std::string winners(const std::vector<Column>& c, Measure m, double horizon, const std::function<std::string(double)>& label,
                    std::vector<int>* wins) {
  if (c.empty()) return "";
  const std::size_t n = c[0].points->size();
  std::vector<int> best(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    double key = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < c.size(); ++f) {
      const double k = rank_key((*c[f].points)[i], m, horizon);
      if (k < key) {
        key = k;
        best[i] = static_cast<int>(f);
      }
    }
    if (best[i] >= 0 && wins) ++(*wins)[static_cast<std::size_t>(best[i])];
  }
  std::ostringstream os;
  std::size_t i = 0;
  bool first = true;
  while (i < n) {
    std::size_t j = i;
    while (j + 1 < n && best[j + 1] == best[i]) ++j;
    os << (first ? "" : "; ") << (best[i] < 0 ? "none (all failed)" : c[static_cast<std::size_t>(best[i])].name) << " ";
    const double x0 = (*c[0].points)[i].x, x1 = (*c[0].points)[j].x;
    os << (i == j ? "at " + label(x0) : "from " + label(x0) + " to " + label(x1));
    first = false;
    i = j + 1;
  }
  return os.str();
}

std::string wins_text(const std::vector<Column>& c, const std::vector<int>& wins, std::size_t n) {
  std::ostringstream os;
  for (std::size_t f = 0; f < c.size(); ++f) os << (f ? ", " : "") << c[f].name << " " << wins[f] << " of " << n;
  return os.str();
}

}  // namespace absorber::detail::cmp
