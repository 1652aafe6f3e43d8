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
// The landscape through a design: optimum.json's and landscape.json's parts, optimum.md's
// sentence, and scans.csv (every point of the 1-D scans, all three measures).
nlohmann::json local_robustness_json(const LocalRobustness& r, AbsorberFamily family);
std::string local_robustness_sentence(const LocalRobustness& r, AbsorberFamily family);
nlohmann::json scans_json(const std::vector<Scan1D>& scans);
void write_scans_csv(const std::string& path, const std::vector<Scan1D>& scans, const Model& model);
nlohmann::json optimum_json(const Model& model, const OptimizeSummary& s);
// A multi-objective search's part of optimum.json (with_archive: pareto.json's, every member).
nlohmann::json multi_objective_json(const OptimizeSummary& s, bool with_archive);
// A robust design's statistics over its scenarios (null without).
nlohmann::json robust_stats_json(const DesignEvaluation& e);
std::string optimum_markdown(const Model& model, const OptimizeSummary& s);
void write_optimizer_reports(const std::string& dir, const Model& model, const OptimizeSummary& s);

}  // namespace absorber
