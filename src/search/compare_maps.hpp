#pragma once
// The winner maps of absorber-compare (compare.hpp): the grid of cells, each family's search in
// each (by the study's own search, handed in), and the winner and margin of every cell.
// Internal to the search layer: compare.cpp calls it.
#include <functional>
#include <optional>
#include <string>

#include "absorber/search/compare.hpp"

namespace absorber::detail {

// Family f re-optimised on scenario s with its largest coordinate limited to `budget` (the row's
// budget of its kind; the search tightens it with the bounds file's own limit, written to
// *limit); the point's x is the column's factor.
using CellSearch =
    std::function<ComparisonPoint(std::size_t family, const Scenario& s, double factor, double budget, std::optional<double>* limit)>;

// The searches the maps will run (for the study's progress and the cost stated in the output).
int winner_map_searches(const ComparisonOptions& o, std::size_t families);
// The options' map fields: empty when valid, else the rule broken.
std::string winner_map_options_error(const ComparisonOptions& o);
// Both maps (impact level, payload) over r's families and options; the simulations are the caller's.
WinnerMaps winner_maps(const ComparisonResult& r, const CellSearch& search);

}  // namespace absorber::detail
