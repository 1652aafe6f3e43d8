#pragma once
// absorber-compare's answers beyond the sweeps of the built absorbers: the bare arm and each
// family's benefit over it, the travel budget and each family's verdict under it, the damping
// axis (each family re-optimised per link damping ratio, the bare arm beside) and the budget
// sweep (each family re-optimised per budget), as JSON, Markdown, CSV and gnuplot figures.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absorber/search/compare.hpp"
#include "report/figures.hpp"

namespace absorber::detail {

// One sentence for the damping axis (empty without it); one per coordinate kind of the budget
// sweep (the point absorbers' travel, the rod's swing; none without it).
std::string damping_finding(const ComparisonResult& r);
std::vector<std::string> budget_findings(const ComparisonResult& r);

// comparison.json: "bare_arm" (optimum.json's layout, and link_damping_ratio), a family's
// "benefit", "budget", "damping_axis", "damping_axis_rerun", "budget_sweep", and the top-level
// "budget" and "damping_axis" (null when not run).
nlohmann::json bare_arm_json(const ComparisonResult& r);
void add_family_axes_json(const FamilyComparison& fc, nlohmann::json* family);
nlohmann::json budget_json(const ComparisonResult& r);
nlohmann::json damping_axis_json(const ComparisonResult& r);

// Damping against amplitude (each optimum's recorded run and the bare arm's): its summary in
// comparison.json (the windows, zeta_eff at the first window's amplitude, at 50 %, 10 % and 1 % of
// it and at the last window, the range), one sentence per curve, comparison.md's section, and
// damping_vs_amplitude.csv (always written; its name is in write_axes_csv's list).
nlohmann::json amplitude_damping_json(const EffectiveDampingCurve& c);
std::vector<std::string> amplitude_damping_sentences(const ComparisonResult& r);
std::string amplitude_damping_markdown(const ComparisonResult& r);

// The linear frequency response of each absorber with a linear spring (the TMD's): comparison.json's
// "linear_response" of a family (mu, tuning, Den Hartog's fixed points predicted and measured,
// the curve's peak), one sentence per family (empty without one), and
// linear_frequency_response.csv (written when any family has one).
nlohmann::json linear_response_json(const LinearResponse& l);
std::string linear_response_finding(const ComparisonResult& r);

// The benefit cell of the headline table ("0.5 (at most)"), and the warnings after it: every
// family worse than the bare arm, the budget and every family infeasible under it.
std::string benefit_cell(const FamilyComparison& fc);
std::vector<std::string> headline_warnings(const ComparisonResult& r);
// comparison.md's sections (empty when not run).
std::string damping_markdown(const ComparisonResult& r);
std::string budget_sweep_markdown(const ComparisonResult& r);

// damping_vs_amplitude.csv, and damping_sweep.csv and budget_sweep.csv when run; the names of the
// files written.
std::vector<std::string> write_axes_csv(const std::filesystem::path& dir, const ComparisonResult& r);
// Their gnuplot figures (the page without the chart library, and --export-figures).
std::vector<Figure> axes_figures(const ComparisonResult& r, const std::filesystem::path& dir);

}  // namespace absorber::detail
