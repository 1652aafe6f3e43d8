#include "report/comparison_maps.hpp"

#include <algorithm>
#include <sstream>

#include "model/families/family.hpp"
#include "core/atomic_file.hpp"
#include "report/comparison_common.hpp"
#include "report/html.hpp"
#include "report/web_page.hpp"

namespace absorber::detail {

using json = nlohmann::json;
using namespace cmp;
namespace fs = std::filesystem;

namespace {

std::string map_family_name(const ComparisonResult& r, int f) { return to_string(r.families[static_cast<std::size_t>(f)].family); }

const char* map_title(const WinnerMap& m) {
  return m.axis == "impact_level" ? "Winner map: travel budget x impact level" : "Winner map: travel budget x payload";
}
std::string row_label(const WinnerMaps& w, std::size_t row) {
  return num(w.strokes_m[row], "%.4g") + " m / " + num(w.swings_rad[row], "%.4g") + " rad";
}
std::string column_label(const WinnerMap& m, double factor) {
  return num(factor, "%.4g") + (m.axis == "impact_level" ? "x the impulse" : "x the payload");
}

// The first family on the rod's kernel (-1: none compared).
int rod_index(const ComparisonResult& r) {
  for (std::size_t f = 0; f < r.families.size(); ++f)
    if (families::get(r.families[f].family).kernel() == families::Kernel::Rod) return static_cast<int>(f);
  return -1;
}

bool attenuated(const ComparisonPoint& p) { return p.ok && p.infeasible.empty() && !p.censored; }

// "x3.2" or "x3.2 at least"; "-" without a runner-up.
std::string margin_text(const WinnerCell& c) {
  if (c.margin_bound == "none") return "-";
  // Appended piece by piece: "x" + a temporary trips GCC 12's false -Wrestrict.
  std::string t = "x";
  t += num(c.margin, "%.4g");
  if (c.margin_bound == "at least") t += " at least";
  return t;
}
// A cell in one line: "tmd by x3.2 (0.37 s)", or why there is no winner.
std::string cell_text(const ComparisonResult& r, const WinnerCell& c) {
  if (c.winner < 0) return "no winner (none attenuates within the horizon and its budget)";
  std::string s = map_family_name(r, c.winner) + " " + num(c.families[static_cast<std::size_t>(c.winner)].attenuation_time_s) + " s";
  if (c.runner_up >= 0) s += ", " + margin_text(c) + " over " + map_family_name(r, c.runner_up);
  else s += ", the only feasible family";
  return s;
}

// A family's entry in a cell: its t_a or status, its coordinate against its limit.
std::string entry_text(const ComparisonResult& r, const WinnerCell& c, std::size_t f) {
  const ComparisonPoint& p = c.families[f];
  std::string s = show(p, Measure::Attenuation);
  if (p.ok && p.infeasible.empty()) {
    const std::string& unit = r.families[f].budget_unit;
    s += ", " + num(p.max_abs_coordinate) + (c.limits[f] ? " of " + num(*c.limits[f]) : "") + " " + unit + (c.budget_active[f] ? " (budget active)" : "");
  }
  return s;
}

// Where the rod stands on one map: the cells it wins, or its best ratio to the winner and what
// limits it there (its budget, censoring, infeasibility elsewhere).
std::string rod_text(const ComparisonResult& r, const WinnerMap& m, int rod) {
  const WinnerMaps& w = r.winner_maps;
  std::string name = map_family_name(r, rod), won;
  int censored = 0, infeasible = 0, failed = 0;
  const WinnerCell* best = nullptr;
  double best_ratio = 0.0;
  for (std::size_t i = 0; i < m.cells.size(); ++i) {
    const WinnerCell& c = m.cells[i];
    const ComparisonPoint& p = c.families[static_cast<std::size_t>(rod)];
    const std::string at = row_label(w, c.row) + " and " + column_label(m, c.factor);
    if (c.winner == rod) won += (won.empty() ? "" : "; ") + at + " (" + margin_text(c) + ")";
    censored += p.ok && p.infeasible.empty() && p.censored;
    infeasible += p.ok && !p.infeasible.empty();
    failed += !p.ok;
    if (!attenuated(p) || c.winner < 0 || c.winner == rod) continue;
    const double ratio = p.attenuation_time_s / c.families[static_cast<std::size_t>(c.winner)].attenuation_time_s;
    if (!best || ratio < best_ratio) {
      best = &c;
      best_ratio = ratio;
    }
  }
  std::ostringstream os;
  if (!won.empty()) os << "The rod (" << name << ") wins at " << won << ".";
  else if (!best) os << "The rod (" << name << ") wins nowhere and settles in no cell within the horizon and its budget.";
  else {
    const auto f = static_cast<std::size_t>(rod);
    const ComparisonPoint& p = best->families[f];
    os << "The rod (" << name << ") wins nowhere; it comes closest at " << row_label(w, best->row) << " and " << column_label(m, best->factor)
       << ": " << num(p.attenuation_time_s) << " s against " << map_family_name(r, best->winner) << "'s "
       << num(best->families[static_cast<std::size_t>(best->winner)].attenuation_time_s) << " s (x" << num(best_ratio)
       << " the winner's t_a), its swing " << num(p.max_abs_coordinate) << " of " << num(best->limits[f].value_or(0.0)) << " rad ("
       << (best->budget_active[f] ? "the budget active: it uses >= 99 % of it" : "the budget not active: under 99 % of it") << ").";
  }
  os << " The rod is censored in " << censored << ", infeasible in " << infeasible << " and failed in " << failed << " of " << m.cells.size()
     << " cells.";
  return os.str();
}

std::string finding(const ComparisonResult& r, const WinnerMap& m) {
  std::vector<int> wins(r.families.size(), 0);
  int none = 0;
  double lo = 0.0, hi = 0.0;
  bool any = false;
  for (const WinnerCell& c : m.cells) {
    if (c.winner < 0) {
      ++none;
      continue;
    }
    ++wins[static_cast<std::size_t>(c.winner)];
    if (c.margin_bound == "none") continue;
    lo = any ? std::min(lo, c.margin) : c.margin;
    hi = any ? std::max(hi, c.margin) : c.margin;
    any = true;
  }
  std::ostringstream os;
  os << map_title(m) << " (rows pair a point absorber's travel with the rod's swing; each family re-optimised at "
     << num(r.options.added_mass_kg) << " kg in each of " << m.cells.size() << " cells): ";
  bool first = true;
  for (std::size_t f = 0; f < wins.size(); ++f)
    if (wins[f] > 0) {
      os << (first ? "" : ", ") << map_family_name(r, static_cast<int>(f)) << " wins " << wins[f];
      first = false;
    }
  if (first) os << "no family wins a cell";
  os << (none ? ", no winner in " + std::to_string(none) : "") << " of " << m.cells.size() << " cells";
  if (any) os << "; the winner's margin (the runner-up's t_a over its own) is x" << num(lo, "%.4g") << " to x" << num(hi, "%.4g");
  os << ".";
  if (const int rod = rod_index(r); rod >= 0) os << " " << rod_text(r, m, rod);
  return os.str();
}

}  // namespace

std::vector<std::string> winner_map_findings(const ComparisonResult& r) {
  std::vector<std::string> out;
  for (const WinnerMap& m : r.winner_maps.maps) out.push_back(finding(r, m));
  return out;
}

json winner_maps_json(const ComparisonResult& r) {
  const WinnerMaps& w = r.winner_maps;
  if (w.maps.empty()) return nullptr;
  json rows = json::array();
  for (std::size_t k = 0; k < w.strokes_m.size(); ++k) rows.push_back({{"travel_budget_m", w.strokes_m[k]}, {"swing_budget_rad", w.swings_rad[k]}});
  json maps = json::array();
  for (const WinnerMap& m : w.maps) {
    json cells = json::array();
    for (const WinnerCell& c : m.cells) {
      json fams = json::array();
      for (std::size_t f = 0; f < c.families.size(); ++f) {
        json p = point_json(c.families[f]);
        p["family"] = map_family_name(r, static_cast<int>(f));
        p["limit"] = c.limits[f] ? json(*c.limits[f]) : json(nullptr);
        p["budget_unit"] = r.families[f].budget_unit;
        p["budget_active"] = static_cast<bool>(c.budget_active[f]);
        p["status"] = point_status(c.families[f]);
        fams.push_back(p);
      }
      cells.push_back({{"row", c.row}, {"factor", c.factor}, {"winner", c.winner < 0 ? json(nullptr) : json(map_family_name(r, c.winner))},
                       {"runner_up", c.runner_up < 0 ? json(nullptr) : json(map_family_name(r, c.runner_up))},
                       {"margin", c.margin_bound == "none" ? json(nullptr) : json(c.margin)}, {"margin_bound", c.margin_bound},
                       {"shared_with_the_other_map", c.shared}, {"families", fams}});
    }
    maps.push_back({{"axis", m.axis}, {"factors", m.factors}, {"finding", finding(r, m)}, {"cells", cells}});
  }
  return {{"how", "every family re-optimised at the equal mass in every cell, its largest coordinate limited to the row's budget of its "
                  "kind (the tighter of it and its bounds file's own limit); an impact level scales the design impulse (the impactor's "
                  "speed), a payload the tip mass at the design impact's speed. The winner: the smallest t_a among the runs that attenuate "
                  "within the horizon and meet their budget; the margin: the runner-up's t_a over the winner's (a censored runner-up's "
                  "t_a is a lower bound: the margin is then 'at least'). A budget is active where the optimum uses >= 99 % of it."},
          {"rows", rows}, {"searches", w.searches}, {"simulations", w.simulations}, {"maps", maps}};
}

std::string winner_maps_markdown(const ComparisonResult& r) {
  const WinnerMaps& w = r.winner_maps;
  if (w.maps.empty()) return "";
  std::ostringstream os;
  for (const WinnerMap& m : w.maps) {
    os << "\n## " << map_title(m) << "\n\n" << finding(r, m) << "\n\n| travel / swing budget";
    for (double f : m.factors) os << " | " << column_label(m, f);
    os << " |\n|---";
    for (std::size_t i = 0; i < m.factors.size(); ++i) os << "|---";
    os << "|\n";
    for (std::size_t row = 0; row < w.strokes_m.size(); ++row) {
      os << "| " << row_label(w, row);
      for (std::size_t i = 0; i < m.factors.size(); ++i) os << " | " << cell_text(r, m.at(row, i));
      os << " |\n";
    }
    os << "\nEvery family in every cell (t_a [s]; the travel or swing used of its limit):\n\n| budget | " << (m.axis == "impact_level" ? "impact" : "payload");
    for (const FamilyComparison& fc : r.families) os << " | " << to_string(fc.family);
    os << " |\n|---|---";
    for (std::size_t f = 0; f < r.families.size(); ++f) os << "|---";
    os << "|\n";
    for (const WinnerCell& c : m.cells) {
      os << "| " << row_label(w, c.row) << " | " << num(c.factor, "%.4g") << "x";
      for (std::size_t f = 0; f < c.families.size(); ++f) os << " | " << entry_text(r, c, f);
      os << " |\n";
    }
  }
  os << "\nThe maps cost " << w.searches << " searches, " << w.simulations << " simulations.\n";
  return os.str();
}

bool write_winner_maps_csv(const fs::path& dir, const ComparisonResult& r) {
  const WinnerMaps& w = r.winner_maps;
  if (w.maps.empty()) return false;
  write_file_atomically((dir / "winner_maps.csv").string(), [&](std::ostream& o) {
    o << "map,row,column,travel_budget_m,swing_budget_rad,factor,winner,runner_up,margin,margin_bound,cell_text";
    for (const FamilyComparison& fc : r.families) {
      const std::string c = csv_name(to_string(fc.family));
      o << "," << c << "_attenuation_time_s," << c << "_censored," << c << "_max_abs_coordinate," << c << "_limit," << c << "_budget_active,"
        << c << "_status";
    }
    o << "\n";
    for (const WinnerMap& m : w.maps)
      for (std::size_t k = 0; k < m.cells.size(); ++k) {
        const WinnerCell& c = m.cells[k];
        o << m.axis << "," << c.row << "," << k % m.factors.size() << "," << exact(w.strokes_m[c.row]) << "," << exact(w.swings_rad[c.row]) << ","
          << exact(c.factor) << "," << (c.winner < 0 ? "" : map_family_name(r, c.winner)) << "," << (c.runner_up < 0 ? "" : map_family_name(r, c.runner_up))
          << "," << (c.margin_bound == "none" ? "" : exact(c.margin)) << "," << c.margin_bound << ","
          << (c.winner < 0 ? "no winner" : map_family_name(r, c.winner) + " " + margin_text(c));
        for (std::size_t f = 0; f < c.families.size(); ++f) {
          const ComparisonPoint& p = c.families[f];
          if (p.ok) o << "," << exact(p.attenuation_time_s) << "," << (p.censored ? 1 : 0) << "," << exact(p.max_abs_coordinate);
          else o << ",,,";
          o << "," << (c.limits[f] ? exact(*c.limits[f]) : "") << "," << (c.budget_active[f] ? 1 : 0) << "," << point_status(p);
        }
        o << "\n";
      }
  });
  return true;
}

std::string winner_maps_html(const ComparisonResult& r) {
  const WinnerMaps& w = r.winner_maps;
  if (w.maps.empty()) return "";
  std::ostringstream body;
  body << "<h2>Winner maps</h2>\n<p>Every family re-optimised at " << html_escape(num(r.options.added_mass_kg)) << " kg in every cell; a row "
       << "pairs a point absorber's travel with the rod's swing. Each cell is coloured by the family with the smallest t_a (attenuated within "
          "the horizon and within its budget) and labelled with its margin, the runner-up's t_a over its own; grey: no family qualifies. "
       << w.searches << " searches, " << w.simulations << " simulations.</p>\n";
  const int cw = 170, ch = 48, left = 150, top = 24;
  for (const WinnerMap& m : w.maps) {
    const int legend = 130 * static_cast<int>(r.families.size() + 1);  // every family and "no winner"
    const int width = left + std::max(cw * static_cast<int>(m.factors.size()), legend) + 10, height = top + ch * static_cast<int>(w.strokes_m.size()) + 40;
    std::ostringstream svg;
    svg << "<svg class=\"winner-map\" role=\"img\" width=\"" << width << "\" height=\"" << height << "\" viewBox=\"0 0 " << width << " " << height
        << "\" font-family=\"sans-serif\" font-size=\"12\"><title>" << html_escape(map_title(m)) << "</title>\n";
    for (std::size_t i = 0; i < m.factors.size(); ++i)
      svg << "<text x=\"" << left + cw * static_cast<int>(i) + cw / 2 << "\" y=\"16\" text-anchor=\"middle\">" << html_escape(column_label(m, m.factors[i]))
          << "</text>\n";
    // The largest budget at the top, as a y axis reads.
    for (std::size_t row = 0; row < w.strokes_m.size(); ++row) {
      const int y = top + ch * static_cast<int>(w.strokes_m.size() - 1 - row);
      svg << "<text x=\"" << left - 6 << "\" y=\"" << y + ch / 2 + 4 << "\" text-anchor=\"end\">" << html_escape(row_label(w, row)) << "</text>\n";
      for (std::size_t i = 0; i < m.factors.size(); ++i) {
        const WinnerCell& c = m.at(row, i);
        const int x = left + cw * static_cast<int>(i);
        const std::string fill = c.winner < 0 ? "#bbbbbb" : family_colour(static_cast<std::size_t>(c.winner));
        std::string off;
        for (std::size_t f = 0; f < c.families.size(); ++f)
          if (!attenuated(c.families[f])) off += (off.empty() ? "" : ", ") + map_family_name(r, static_cast<int>(f)) + " " + point_status(c.families[f]);
        svg << "<g><title>" << html_escape(cell_text(r, c) + (off.empty() ? "" : "; " + off)) << "</title><rect x=\"" << x << "\" y=\"" << y
            << "\" width=\"" << cw - 2 << "\" height=\"" << ch - 2 << "\" fill=\"" << fill << "\"/><text x=\"" << x + cw / 2 << "\" y=\"" << y + 20
            << "\" text-anchor=\"middle\" fill=\"#fff\" font-weight=\"bold\">"
            << html_escape(c.winner < 0 ? "no winner" : map_family_name(r, c.winner) + " " + margin_text(c)) << "</text><text x=\"" << x + cw / 2
            << "\" y=\"" << y + 36 << "\" text-anchor=\"middle\" fill=\"#fff\" font-size=\"10\">"
            << html_escape(c.winner < 0 ? "" : num(c.families[static_cast<std::size_t>(c.winner)].attenuation_time_s) + " s") << "</text></g>\n";
      }
    }
    int lx = left;
    for (std::size_t f = 0; f < r.families.size(); ++f, lx += 130)
      svg << "<rect x=\"" << lx << "\" y=\"" << height - 14 << "\" width=\"12\" height=\"12\" fill=\"" << family_colour(f) << "\"/><text x=\"" << lx + 16
          << "\" y=\"" << height - 4 << "\">" << html_escape(map_family_name(r, static_cast<int>(f))) << "</text>\n";
    svg << "<rect x=\"" << lx << "\" y=\"" << height - 14 << "\" width=\"12\" height=\"12\" fill=\"#bbbbbb\"/><text x=\"" << lx + 16 << "\" y=\""
        << height - 4 << "\">no winner</text>\n</svg>";
    body << "<h3>" << html_escape(map_title(m)) << "</h3>\n<figure class=\"winner-map\">" << svg.str() << "<figcaption>" << html_escape(finding(r, m))
         << "</figcaption></figure>\n";
    std::vector<std::string> header{"budget", m.axis == "impact_level" ? "impact" : "payload", "winner, margin"};
    for (const FamilyComparison& fc : r.families) header.push_back(to_string(fc.family) + ": t_a [s], coordinate used");
    std::vector<std::vector<std::string>> rows;
    for (const WinnerCell& c : m.cells) {
      std::vector<std::string> row{row_label(w, c.row), num(c.factor, "%.4g") + "x", cell_text(r, c)};
      for (std::size_t f = 0; f < c.families.size(); ++f) row.push_back(entry_text(r, c, f));
      rows.push_back(row);
    }
    body << html_table(header, rows, {}, std::vector<bool>(header.size(), false));
  }
  return body.str();
}

std::vector<Figure> winner_map_figures(const ComparisonResult& r, const fs::path& dir) {
  std::vector<Figure> out;
  const WinnerMaps& w = r.winner_maps;
  for (const WinnerMap& m : w.maps) {
    std::ostringstream s;
    s << "set datafile missing ''\nset title " << gp(map_title(m)) << "\nunset key\nset xrange [-0.5:" << m.factors.size() - 0.5 << "]\nset yrange [-0.5:"
      << w.strokes_m.size() - 0.5 << "]\nset xtics (";
    for (std::size_t i = 0; i < m.factors.size(); ++i) s << (i ? ", " : "") << gp(column_label(m, m.factors[i])) << " " << i;
    s << ")\nset ytics (";
    for (std::size_t k = 0; k < w.strokes_m.size(); ++k) s << (k ? ", " : "") << gp(row_label(w, k)) << " " << k;
    s << ")\ncolour(w) = ";
    for (std::size_t f = 0; f < r.families.size(); ++f)
      s << "w eq '" << map_family_name(r, static_cast<int>(f)) << "' ? 0x" << std::string(family_colour(f)).substr(1) << " : ";
    s << "0xbbbbbb\nplot " << gp_file(dir / "winner_maps.csv") << " using 3:(strcol(1) eq '" << m.axis
      << "' ? $2 : 1/0):(0.49):(0.49):(colour(strcol(7))) with boxxyerror fs solid 1.0 noborder lc rgb variable, '' using 3:(strcol(1) eq '"
      << m.axis << "' ? $2 : 1/0):11 with labels tc rgb '#ffffff' font ',11'\n";
    out.push_back({m.axis == "impact_level" ? "winner_map_impact" : "winner_map_payload", finding(r, m), s.str(), {"winner_maps.csv"}});
  }
  return out;
}

}  // namespace absorber::detail
