#pragma once
// What optimum.json (opt_report.cpp) and optimum.md (opt_report_markdown.cpp) share.
#include <string>

#include "absorber/search/optimize.hpp"

namespace absorber::opt_report_detail {

std::string opt_num(double v);  // %.10g
std::string objective_formula(ObjectiveKind k);

// The robust section's counts, one computation for optimum.json and optimum.md alike: the
// impacts on each optimum's joint housing, and the two optima compared on the validation sample.
struct RobustCounts {
  int robust_search_housing = 0, robust_validation_housing = 0, nominal_validation_housing = 0;
  ValidationComparison validation;
};
RobustCounts robust_counts(const Model& model, const OptimizeSummary& s);

}  // namespace absorber::opt_report_detail
