#pragma once
// absorber-compare's winner maps (compare.hpp's WinnerMaps): which family is fastest in each cell
// of (travel budget x impact level) and (travel budget x payload), by how much, and where the rod
// stands; as JSON, Markdown, winner_maps.csv, the page's grids (inline SVG, coloured by the
// winner) and gnuplot figures. The winners and margins were ranked by compare_families().
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absorber/search/compare.hpp"
#include "report/figures.hpp"

namespace absorber::detail {

// One sentence per map (none without maps): the wins, the margins, and where the rod wins or, if
// nowhere, its best ratio to the winner, in which cell, and what limits it there.
std::vector<std::string> winner_map_findings(const ComparisonResult& r);
// comparison.json's "winner_maps" (null without maps).
nlohmann::json winner_maps_json(const ComparisonResult& r);
// comparison.md's sections (empty without maps).
std::string winner_maps_markdown(const ComparisonResult& r);
// winner_maps.csv (when maps ran): one row per cell; returns whether it was written.
bool write_winner_maps_csv(const std::filesystem::path& dir, const ComparisonResult& r);
// The page's section: per map a grid of cells coloured by the winner with the margin, its
// sentence and the table of every family's t_a in every cell.
std::string winner_maps_html(const ComparisonResult& r);
// The maps as gnuplot figures (the page without the chart library, and --export-figures).
std::vector<Figure> winner_map_figures(const ComparisonResult& r, const std::filesystem::path& dir);

}  // namespace absorber::detail
