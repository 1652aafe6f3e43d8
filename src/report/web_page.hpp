#pragma once
// The interactive report pages: one self-contained HTML file each, with the chart library
// (ECharts, from the npm lockfile), the pages' own script and style (src/report/web/) and the
// page's data as JSON, all inlined, so that the page opens offline from file://.
// The three are embedded in the program at build time (web_assets.cpp): the installed program
// needs no share directory and a page never depends on where the program was run from.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace absorber::detail {

// False when the build found no chart library (npm ci not run): the pages then fall back to
// gnuplot images and say so.
bool chart_library_available();
std::string_view chart_library_js();
std::string_view report_js();
std::string_view report_css();

// JSON made safe inside <script type="application/json">: "</" cannot end the element early.
std::string json_for_script(const nlohmann::json& j);

// The page: title, body HTML, and `data` ({figures: [...], designs: {...}, initial: id}) for
// report.js. Each figure's container is figure_html's <div id="chart-ID">.
std::string web_page(const std::string& title, const std::string& body, const nlohmann::json& data);
// <figure id=ID> with its chart container and caption (caption is HTML).
std::string figure_html(const std::string& id, const std::string& caption_html, const std::string& size = "");

// A table with a header row; cells are text (escaped); a row whose first entry in `row_ids`
// is non-empty becomes a selectable design (class pick, data-design).
std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                       const std::vector<std::string>& row_ids = {}, const std::vector<bool>& numeric = {});

// A time history thinned for the page: the minimum and maximum of each of `buckets` equal time
// slices, in time order (the envelope and every peak survive), finer over [dense_from, dense_to],
// and the first and last samples; at most 2 points a slice, plus 2. Times are shifted by t_shift.
nlohmann::json decimate(const std::vector<double>& t, const std::vector<double>& y, double t_shift, double dense_from,
                        double dense_to, int dense_buckets, int sparse_buckets);

// A CSV file of a run as columns by header name ("" where a field is empty).
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const;  // -1 when absent
  std::vector<double> numbers(const std::string& name) const;  // NaN where empty or absent
};
CsvTable read_csv(const std::string& path);

}  // namespace absorber::detail
