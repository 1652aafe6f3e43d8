#pragma once
// The interactive report.html of an absorber-sim or absorber-opt run: the summary card, the
// response with and without the absorber, the fronts linked to the responses they precompute
// (linked_responses.json), the search, the landscape, the slow flow, then the tables.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "report/run_facts.hpp"
#include "report/web_page.hpp"

namespace absorber::detail {

std::string run_page(const RunFacts& f, const std::filesystem::path& dir, const std::vector<std::string>& notes,
                     const std::string& tables_html);
// One figure per variable of scans.csv (which: "fine" or "coarse"); `centres` are optimum.json's
// or landscape.json's "scans" entries ({variable, center}). Appends the specs, returns the HTML.
std::string scans_section(const CsvTable& scans, const std::string& which, const nlohmann::json& centres, nlohmann::json* figures);

}  // namespace absorber::detail
