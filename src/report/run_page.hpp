#pragma once
// The interactive report.html of an absorber-sim or absorber-opt run: the summary card, the
// response with and without the absorber, the fronts linked to the responses they precompute
// (linked_responses.json), the search, the landscape, the slow flow, then the tables.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/report_runs.hpp"
#include "absorber/search/optimize.hpp"
#include "report/run_facts.hpp"
#include "report/web_page.hpp"

namespace absorber::detail {

std::string run_page(const RunFacts& f, const std::filesystem::path& dir, const std::vector<std::string>& notes,
                     const std::string& tables_html);
// One figure per variable of scans.csv (which: "fine" or "coarse"); `centres` are optimum.json's
// or landscape.json's "scans" entries ({variable, center}). Appends the specs, returns the HTML.
std::string scans_section(const CsvTable& scans, const std::string& which, const nlohmann::json& centres, nlohmann::json* figures);

}  // namespace absorber::detail

namespace absorber {

// The designs a designer compares with the optimum, added to `what` (ids "e" + evaluation index,
// as the page names evaluations, so that its rows and points select them; each at most once in `linked`):
// - the alternatives: the best kAlternatives exactly evaluated, feasible designs that are at
//   least kFlatSpread (search/convergence.hpp's normalised distance) from the optimum and from
//   each other: the other ways of building a good absorber, not the optimum's near copies
//   (those are the scans through the optimum);
// - the swarm's best so far at each iteration (history.csv's best_objective_s: the first
//   evaluation with that objective), at most kHistoryLinks of them evenly over the iterations.
// A multi-objective search links its front instead (the caller does). Sets the torque limit.
inline constexpr std::size_t kAlternatives = 6, kHistoryLinks = 8;
void link_comparison_designs(const OptimizeSummary& s, ReportRunsRequest* what);


}  // namespace absorber
