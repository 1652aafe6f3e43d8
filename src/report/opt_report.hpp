#pragma once
// The optimiser's report files, written atomically into one directory:
// optimum.json, optimum.md, history.csv, evaluations.csv, pareto.csv, pareto.json.
#include <nlohmann/json.hpp>
#include <string>

#include "absorber/search/optimize.hpp"

namespace absorber {

// A design's variables (by its family's names) and one evaluation, as optimum.json writes them.
nlohmann::json design_json(const AbsorberDesign& d);
nlohmann::json evaluation_json(const DesignEvaluation& e);
nlohmann::json optimum_json(const Model& model, const OptimizeSummary& s);
std::string optimum_markdown(const Model& model, const OptimizeSummary& s);
void write_optimizer_reports(const std::string& dir, const Model& model, const OptimizeSummary& s);

}  // namespace absorber
