#pragma once
// Whether the search's restarts agree (search/convergence.hpp), in the report files: optimum.json
// /convergence, optimum.md's section and restarts.csv.
#include <nlohmann/json.hpp>
#include <string>

#include "absorber/search/optimize.hpp"

namespace absorber {

// Null when the run has no verdict (a multi-objective search, nothing to attenuate).
nlohmann::json convergence_json(const OptimizeSummary& s);
// optimum.md's section "Would another seed find it?" ("" without a verdict).
std::string convergence_markdown(const OptimizeSummary& s);
// optimum.json /cross_check (null without one) and optimum.md's paragraph on it ("" without).
nlohmann::json cross_check_json(const OptimizeSummary& s);
std::string cross_check_markdown(const OptimizeSummary& s);
// One row per restart: seed, objective, the design's variables, evaluations, last improvement.
void write_restarts_csv(const std::string& path, const OptimizeSummary& s);

}  // namespace absorber
