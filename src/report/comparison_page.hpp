#pragma once
// absorber-compare's interactive report.html: the answer (each family's t_a at the design impact,
// the findings, the warnings: a quick study, failures), the sweeps with censored and failed runs
// drawn as such, the energy shares, every table as HTML.
#include <string>
#include <vector>

#include "absorber/search/compare.hpp"

namespace absorber::detail {

// quick: absorber-compare --quick (labelled as a first look).
std::string comparison_page(const ComparisonResult& r, const std::vector<std::string>& findings, bool quick);

}  // namespace absorber::detail
