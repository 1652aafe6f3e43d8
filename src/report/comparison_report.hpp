#pragma once
// absorber-compare's files: comparison.json (every number, failures with their
// reasons), comparison.md (tables and one sentence per figure, derived from the numbers),
// impact_sweep.csv, payload_sweep.csv, mass_sweep.csv, energy_share.csv, damping_sweep.csv and
// budget_sweep.csv (when run; comparison_axes.hpp), and report.html with the figures
// (interactive: comparison_page.hpp). The writers compute nothing; compare_families() did.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absorber/search/compare.hpp"
#include "report/report.hpp"

namespace absorber {

nlohmann::json comparison_json(const ComparisonResult& r);
// One sentence per figure (impact, payload, added mass, energy), which family wins where.
std::vector<std::string> comparison_findings(const ComparisonResult& r);
std::string comparison_markdown(const ComparisonResult& r);
// export_format ("svg", "pdf", "png"): also the figures at print quality by gnuplot, in DIR/figures/.
ReportOutcome write_comparison(const std::string& dir, const ComparisonResult& r, const std::string& gnuplot = "gnuplot",
                               const std::string& export_format = "", bool quick = false);

}  // namespace absorber
