#include "report/reproduction_tables.hpp"

#include <cstdio>
#include <sstream>

#include "report/html.hpp"

namespace absorber {

using json = nlohmann::json;

std::string reproduction_cell(const json& v) {
  char buf[64];
  if (v.is_object() && v.contains("failed")) return "simulation failed";
  if (v.is_object()) {
    const double t = v.at("value").get<double>();
    if (v.at("censored").get<bool>()) std::snprintf(buf, sizeof buf, "> %.4g", t);
    else std::snprintf(buf, sizeof buf, "%.4g", t);
    return buf;
  }
  if (v.is_number()) {
    std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
    return buf;
  }
  return v.dump();
}

using detail::html_escape;

std::string reproduction_markdown(const json& j) {
  std::ostringstream os;
  os << "| quantity | paper |";
  for (const json& c : j.at("cases")) os << " " << c.at("title").get<std::string>() << " |";
  os << " why they differ |\n|---|---|";
  for (std::size_t i = 0; i < j.at("cases").size(); ++i) os << "---|";
  os << "---|\n";
  for (const json& r : j.at("rows")) {
    os << "| " << r.at("quantity").get<std::string>() << " | " << r.at("paper").get<std::string>() << " |";
    for (const json& c : j.at("cases")) os << " " << reproduction_cell(r.at("values").at(c.at("id").get<std::string>())) << " |";
    os << " " << r.at("why").get<std::string>() << " |\n";
  }
  os << "\nImpact speeds:";
  for (const json& c : j.at("cases"))
    os << " " << c.at("id").get<std::string>() << " " << reproduction_cell(c.at("impact_speed_m_s")) << " m/s;";
  os << " times in s, lengths in m, angles in rad; \"> T\": still above the level at the end (censored).\n";
  return os.str();
}

std::string reproduction_html(const json& j) {
  std::ostringstream os;
  os << "<table class=\"repro\">\n<thead><tr><th>quantity</th><th>paper</th>";
  for (const json& c : j.at("cases")) os << "<th>" << html_escape(c.at("title").get<std::string>()) << "</th>";
  os << "<th>why they differ</th></tr></thead>\n<tbody>\n";
  for (const json& r : j.at("rows")) {
    os << "<tr><td>" << html_escape(r.at("quantity").get<std::string>()) << "</td><td>"
       << html_escape(r.at("paper").get<std::string>()) << "</td>";
    for (const json& c : j.at("cases")) {
      const std::string id = c.at("id").get<std::string>();
      os << "<td class=\"num\" data-case=\"" << id << "\">" << html_escape(reproduction_cell(r.at("values").at(id))) << "</td>";
    }
    os << "<td class=\"why\">" << html_escape(r.at("why").get<std::string>()) << "</td></tr>\n";
  }
  os << "</tbody>\n</table>\n<p class=\"note\">Impact speeds:";
  for (const json& c : j.at("cases"))
    os << " " << html_escape(c.at("title").get<std::string>()) << ": " << reproduction_cell(c.at("impact_speed_m_s")) << " m/s;";
  os << " times in s, lengths in m, angles in rad; &gt; T: still above the level at the end of the run (censored).</p>\n";
  return os.str();
}

}  // namespace absorber
