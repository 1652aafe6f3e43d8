#pragma once
// The reproduction table (analysis/reproduction.hpp computes it) rendered: Markdown for README,
// an HTML <table> for report.html. Renders only; computes nothing.
#include <nlohmann/json.hpp>
#include <string>

namespace absorber {

// The same table as Markdown (README) and as an HTML <table> (report.html). A value is shown with
// 4 significant digits; censored times as "> T" (still above the level at the end).
std::string reproduction_markdown(const nlohmann::json& reproduction);
std::string reproduction_html(const nlohmann::json& reproduction);

// The number as the tables print it ("5.164e-05", "71.78", "> 90"); what the tests compare.
std::string reproduction_cell(const nlohmann::json& value);

}  // namespace absorber
