#pragma once
// absorber-landscape's interactive report.html: the centre and its robustness first, the two heat
// maps (viridis, log colour scales in labelled steps, censored and failed cells marked, a click
// shows a cell's design), the scans, and landscape.json's contents as tables.
#include <nlohmann/json.hpp>
#include <string>

#include "report/landscape_report.hpp"
#include "report/web_page.hpp"

namespace absorber::detail {

std::string landscape_page(const Model& model, const LandscapeRun& run, const nlohmann::json& summary, const CsvTable& scans);

}  // namespace absorber::detail
