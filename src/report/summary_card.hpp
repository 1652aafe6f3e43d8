#pragma once
// The card at the top of every report page: the answer (the optimum or the design, its t_a, the
// bare arm's, the build sheet) and the warnings (active bounds, a cliff, mechanical demands, a
// quick study, what was left out). Blocks a run's files lack are left out, not guessed.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace absorber::detail {

// A build sheet's parts (optimum.json /optimum/build_sheet, linked_responses.json's build_sheets)
// as (part, value) rows, numbers to 5 digits: the card and the design panel print them alike.
std::vector<std::pair<std::string, std::string>> build_sheet_rows(const nlohmann::json& sheet);

std::string optimum_card(const nlohmann::json& optimum, const std::vector<std::string>& notes);
std::string simulation_card(const nlohmann::json& summary, const std::vector<std::string>& notes);
// Any other page: big numbers (value, what), a body and its warnings.
std::string plain_card(const std::string& heading, const std::vector<std::pair<std::string, std::string>>& numbers,
                       const std::string& body_html, const std::vector<std::string>& warnings);

}  // namespace absorber::detail
