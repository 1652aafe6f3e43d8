#pragma once
// What absorber-compare's writers share (comparison_report.cpp, comparison_axes.cpp): the
// numbers' text, how a sweep point ranks and reads, its JSON, and the sentence naming the
// winner at each x of a sweep. Internal to the report layer.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absorber/search/compare.hpp"

namespace absorber::detail::cmp {

std::string num(double v, const char* fmt = "%.3g");
std::string exact(double v);  // the CSV files' numbers

double horizon_s(const ComparisonResult& r);  // after the impact
// A family's name as the CSV files' column names spell it ("rod-2to1" -> "rod_2to1").
std::string csv_name(const std::string& family);
// A sweep point's status word in the CSV files and the maps: failed, infeasible, censored or attenuated.
std::string point_status(const ComparisonPoint& p);

// What a sweep's figure and sentence rank by.
enum class Measure { Attenuation, Reduction10 };
double value_of(const ComparisonPoint& p, Measure m);
bool censored_of(const ComparisonPoint& p, Measure m);
// Smaller is better: an attenuated run by its time, then censored runs (at the horizon, a lower
// bound), then runs that break the travel budget, then failed runs.
double rank_key(const ComparisonPoint& p, Measure m, double horizon);
// A table cell: the time, "> t (censored)", "infeasible: why" or "failed".
std::string show(const ComparisonPoint& p, Measure m);

// t_a, then its ratio to the bare arm's in the same scenario (its bound when not exact) and
// "worse than the bare arm" where it is (bold in Markdown, capitals in HTML).
std::string with_ratio(const ComparisonPoint& p, bool markdown = true);

// A family's colour in every figure (the registry's order; cycled beyond eight).
const char* family_colour(std::size_t f);

nlohmann::json point_json(const ComparisonPoint& p);
nlohmann::json sweep_json(const std::vector<ComparisonPoint>& ps);

// One column of a sweep: a family's name and its points (every column has the same x).
struct Column {
  std::string name;
  const std::vector<ComparisonPoint>* points = nullptr;
};
// Every family's points of one sweep, in the registry's order; with `unit` only the families
// whose budget is in that unit ("m": the point absorbers, "rad": the rod).
std::vector<Column> columns(const ComparisonResult& r, std::vector<ComparisonPoint> FamilyComparison::*sweep,
                            const std::string& unit = "");
// "tmd from 1 mm to 0.2 m; nes at 0.5": the winner of each x, runs of the same winner joined;
// wins (one per column) counts each column's wins.
std::string winners(const std::vector<Column>& c, Measure m, double horizon, const std::function<std::string(double)>& label,
                    std::vector<int>* wins);
std::string wins_text(const std::vector<Column>& c, const std::vector<int>& wins, std::size_t n);

}  // namespace absorber::detail::cmp
