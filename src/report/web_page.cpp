#include "report/web_page.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "report/html.hpp"

namespace absorber::detail {

std::string json_for_script(const nlohmann::json& j) {
  // The numbers as the writers rounded them (decimate: 6 and 5 significant digits): the page's
  // data are for looking, the run's files keep all.
  std::string s = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string o;
  o.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && (s[i + 1] == '/' || s[i + 1] == '!')) o += "\\u003c";
    else o += s[i];
  }
  return o;
}

std::string web_page(const std::string& title, const std::string& body, const nlohmann::json& data) {
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width\">\n<title>"
     << html_escape(title) << "</title>\n<style>\n" << report_css() << "</style>\n</head>\n<body>\n" << body;
  if (chart_library_available()) {
    // The library (Apache-2.0, its licence header kept) and the renderer, after the body.
    os << "<script type=\"application/json\" id=\"report-data\">" << json_for_script(data) << "</script>\n<script>\n"
       << chart_library_js() << "\n</script>\n<script>\n" << report_js() << "</script>\n";
  }
  os << "</body>\n</html>\n";
  return os.str();
}

std::string figure_html(const std::string& id, const std::string& caption_html, const std::string& size) {
  return "<figure id=\"" + html_escape(id) + "\">\n<div class=\"chart" + (size.empty() ? "" : " " + size) + "\" id=\"chart-" +
         html_escape(id) + "\"></div>\n<figcaption>" + caption_html + "</figcaption>\n</figure>\n";
}

std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                       const std::vector<std::string>& row_ids, const std::vector<bool>& numeric) {
  std::ostringstream os;
  os << "<table>\n<thead><tr>";
  for (const auto& h : header) os << "<th>" << html_escape(h) << "</th>";
  os << "</tr></thead>\n<tbody>\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const bool pick = r < row_ids.size() && !row_ids[r].empty();
    os << (pick ? "<tr class=\"pick\" data-design=\"" + html_escape(row_ids[r]) + "\">" : "<tr>");
    for (std::size_t c = 0; c < rows[r].size(); ++c)
      os << (c < numeric.size() && numeric[c] ? "<td class=\"num\">" : "<td>") << html_escape(rows[r][c]) << "</td>";
    os << "</tr>\n";
  }
  os << "</tbody>\n</table>\n";
  return os.str();
}

namespace {
// The page's precision: times to 6 significant digits (a millisecond over a 100 s run), values to
// 5 (the tooltips print 4); the run's CSV files keep every digit.
double round_to(double v, const char* f) { return std::isfinite(v) ? std::stod(format_number(v, f)) : v; }
}  // namespace

nlohmann::json decimate(const std::vector<double>& t, const std::vector<double>& y, double t_shift, double dense_from,
                        double dense_to, int dense_buckets, int sparse_buckets) {
  nlohmann::json out = nlohmann::json::array();
  const std::size_t n = std::min(t.size(), y.size());
  if (n == 0) return out;
  const double t0 = t.front(), t1 = t.back();
  const double dense_w = std::max(1e-12, (dense_to - dense_from) / std::max(1, dense_buckets));
  const double sparse_w = std::max(1e-12, (t1 - t0) / std::max(1, sparse_buckets));
  // The bucket of each sample; within one, its minimum and maximum in time order (a line through
  // them draws the envelope and every peak at a slice's width; the samples between add nothing
  // a screen can show), and the run's first and last samples so that the line spans the run.
  auto bucket = [&](double tt) -> long {
    if (tt >= dense_from && tt < dense_to) return 1000000000L + static_cast<long>((tt - dense_from) / dense_w);
    return static_cast<long>((tt - t0) / sparse_w);
  };
  auto keep = [&](std::size_t k) { out.push_back({round_to(t[k] - t_shift, "%.6g"), round_to(y[k], "%.5g")}); };
  std::size_t i = 0;
  while (i < n) {
    const long b = bucket(t[i]);
    std::size_t lo = i, hi = i, j = i;
    for (; j < n && bucket(t[j]) == b; ++j) {
      if (y[j] < y[lo]) lo = j;
      if (y[j] > y[hi]) hi = j;
    }
    std::vector<std::size_t> kept{lo, hi};
    if (i == 0) kept.push_back(0);
    if (j == n) kept.push_back(n - 1);
    std::sort(kept.begin(), kept.end());
    kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
    for (std::size_t k : kept) keep(k);
    i = j;
  }
  return out;
}

int CsvTable::column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : static_cast<int>(it - header.begin());
}

std::vector<double> CsvTable::numbers(const std::string& name) const {
  const int c = column(name);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) {
    double x = std::numeric_limits<double>::quiet_NaN();
    if (c >= 0 && static_cast<std::size_t>(c) < r.size() && !r[static_cast<std::size_t>(c)].empty()) {
      try {
        x = std::stod(r[static_cast<std::size_t>(c)]);
      } catch (const std::exception&) {
      }
    }
    v.push_back(x);
  }
  return v;
}

CsvTable read_csv(const std::string& path) {
  CsvTable t;
  std::ifstream in(path);
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::string cur;
    bool quoted = false;
    for (char c : l) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) {
        f.push_back(cur);
        cur.clear();
      } else if (c != '\r') cur += c;
    }
    f.push_back(cur);
    return f;
  };
  if (!std::getline(in, line)) return t;
  t.header = split(line);
  while (std::getline(in, line))
    if (!line.empty()) t.rows.push_back(split(line));
  return t;
}

}  // namespace absorber::detail
