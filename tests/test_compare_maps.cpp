// absorber-compare's winner maps on the small problem of test_compare.cpp (every registered
// family's bounds file, a 30 s horizon, swarm 4, 2 iterations, 5 polish steps), a 2 x 2 grid.
// References: the ranking rule itself recomputed independently from the written files
// (comparison.json, winner_maps.csv), the study's own budget sweep (the nominal cell under a
// budget is the same search on the same scenario, so the same numbers bit for bit), and
// hand-made cells for the rule's edge cases (censored, infeasible, failed, alone).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "absorber/search/compare.hpp"
#include "compare_test_helpers.hpp"
#include "cli_test_helpers.hpp"
#include "model/families/family.hpp"
#include "report/comparison_report.hpp"
#include "report/web_page.hpp"

namespace absorber {
namespace {


ComparisonPoint point(double t_s, bool censored = false, const std::string& infeasible = "", bool ok = true) {
  ComparisonPoint p;
  p.ok = ok;
  p.attenuation_time_s = t_s;
  p.censored = censored;
  p.infeasible = infeasible;
  return p;
}

TEST(CompareMaps, TheRankingRuleOfACell) {
  // The rule (compare.hpp): the smallest t_a among attenuated runs within their budget wins; the
  // margin is the runner-up's t_a over the winner's, a bound when the runner-up is censored.
  WinnerCell c;
  c.families = {point(0.5, false, "travel over the budget"), point(2.0), point(0.8), point(30.0, true)};
  rank_winner_cell(&c);
  EXPECT_EQ(c.winner, 2);  // the faster infeasible design does not win
  EXPECT_EQ(c.runner_up, 1);
  EXPECT_DOUBLE_EQ(c.margin, 2.0 / 0.8);
  EXPECT_EQ(c.margin_bound, "exact");
  c.families = {point(30.0, true), point(1.5), point(0.0, false, "", false)};
  rank_winner_cell(&c);
  EXPECT_EQ(c.winner, 1);
  EXPECT_EQ(c.runner_up, 0);
  EXPECT_DOUBLE_EQ(c.margin, 30.0 / 1.5);
  EXPECT_EQ(c.margin_bound, "at least");
  c.families = {point(1.5), point(0.1, false, "no design within")};
  rank_winner_cell(&c);
  EXPECT_EQ(c.winner, 0);
  EXPECT_EQ(c.runner_up, -1);
  EXPECT_EQ(c.margin_bound, "none");
  c.families = {point(30.0, true), point(30.0, true)};
  rank_winner_cell(&c);
  EXPECT_EQ(c.winner, -1);
  EXPECT_EQ(c.margin_bound, "none");
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

std::string g4(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
std::string g3(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

// The winner and margin of one cell recomputed from (family, status, t_a) triples.
struct Recomputed {
  std::string winner, runner_up;
  double margin = 0.0;
  std::string bound = "none";
};
Recomputed recompute(const std::vector<std::tuple<std::string, std::string, double>>& fams) {
  Recomputed r;
  double tw = 0.0, tr = 0.0;
  for (const auto& [name, status, t] : fams)
    if (status == "attenuated" && (r.winner.empty() || t < tw)) r.winner = name, tw = t;
  if (r.winner.empty()) return r;
  for (const std::string want : {"attenuated", "censored"}) {
    for (const auto& [name, status, t] : fams)
      if (name != r.winner && status == want && (r.runner_up.empty() || t < tr)) r.runner_up = name, tr = t;
    if (!r.runner_up.empty()) {
      r.margin = tr / tw;
      r.bound = want == "attenuated" ? "exact" : "at least";
      return r;
    }
  }
  return r;
}

TEST(CompareMaps, WinnersMarginsAndTheNominalCellFollowFromTheNumbers) {
  ComparisonOptions o;
  o.impact_peaks_m = {0.0881};
  o.payload_factors = {1.0};
  o.added_masses_kg = {0.05};
  o.energy_horizon_s = 5.0;
  o.threads = 2;
  o.budget_strokes_m = {0.02, 0.10};
  o.budget_swings_rad = {M_PI / 2.0, 2.0 * M_PI};
  o.map_strokes_m = o.budget_strokes_m;
  o.map_swings_rad = o.budget_swings_rad;
  o.map_impact_factors = {1.0, 2.0};
  o.map_payload_factors = {0.5, 1.0};
  const ComparisonResult r = compare_families(test::small_comparison_problem(), o);
  const std::size_t n = r.families.size();
  const WinnerMaps& w = r.winner_maps;
  ASSERT_EQ(w.maps.size(), 2u);
  // 2 rows x (2 + 2 columns, the nominal one shared) x every family: the cost in closed form.
  EXPECT_EQ(w.searches, static_cast<int>(2 * 3 * n));
  EXPECT_GT(w.simulations, 0);
  EXPECT_LE(w.simulations, r.simulations);
  for (const WinnerMap& m : w.maps) ASSERT_EQ(m.cells.size(), 4u) << m.axis;

  // The nominal cell (1x impulse; 1x payload) under row k is the budget sweep's point at the same
  // budget: the same search (options, seed) on the same scenario, so bit-identical (tolerance 0).
  for (std::size_t row = 0; row < 2; ++row) {
    const WinnerCell& imp = w.maps[0].at(row, 0);
    const WinnerCell& pay = w.maps[1].at(row, 1);
    ASSERT_EQ(imp.factor, 1.0);
    ASSERT_EQ(pay.factor, 1.0);
    EXPECT_TRUE(imp.shared && pay.shared);
    for (std::size_t f = 0; f < n; ++f) {
      SCOPED_TRACE(to_string(r.families[f].family) + " row " + std::to_string(row));
      const ComparisonPoint& sweep = r.families[f].budget_sweep.at(row);
      for (const ComparisonPoint* p : {&imp.families[f], &pay.families[f]}) {
        EXPECT_EQ(p->ok, sweep.ok);
        EXPECT_EQ(p->attenuation_time_s, sweep.attenuation_time_s);
        EXPECT_EQ(p->max_abs_coordinate, sweep.max_abs_coordinate);
        EXPECT_EQ(p->censored, sweep.censored);
        EXPECT_EQ(p->infeasible, sweep.infeasible);
      }
    }
  }

  const fs::path d = temp_dir("compare-maps");
  write_comparison((d / "c").string(), r);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "c" / "comparison.json"));
  const nlohmann::json& jm = j.at("winner_maps");
  EXPECT_EQ(jm.at("searches").get<int>(), w.searches);
  // Every cell's winner is the argmin of its families' t_a (attenuated, within budget) and its
  // margin the runner-up's over it, recomputed from comparison.json (doubles round-trip exactly).
  std::map<std::string, Recomputed> by_cell;  // "axis row column"
  int rod_attenuated = 0;
  for (const nlohmann::json& m : jm.at("maps")) {
    const std::size_t cols = m.at("factors").size();
    for (std::size_t k = 0; k < m.at("cells").size(); ++k) {
      const nlohmann::json& c = m.at("cells")[k];
      std::vector<std::tuple<std::string, std::string, double>> fams;
      for (const nlohmann::json& f : c.at("families")) {
        const std::string status = f.at("status").get<std::string>();
        fams.emplace_back(f.at("family").get<std::string>(), status, f.value("attenuation_time_s", 0.0));
        if (f.at("family") == "rod-2to1" && status == "attenuated") ++rod_attenuated;
        // Infeasible and failed runs carry their reason, never a fake number.
        if (status == "infeasible") {
          EXPECT_FALSE(f.at("infeasible").get<std::string>().empty());
        }
        if (status == "failed") {
          EXPECT_FALSE(f.contains("attenuation_time_s"));
        }
      }
      const Recomputed want = recompute(fams);
      SCOPED_TRACE(m.at("axis").get<std::string>() + " cell " + std::to_string(k));
      EXPECT_EQ(c.at("winner").is_null() ? "" : c.at("winner").get<std::string>(), want.winner);
      EXPECT_EQ(c.at("runner_up").is_null() ? "" : c.at("runner_up").get<std::string>(), want.runner_up);
      EXPECT_EQ(c.at("margin_bound").get<std::string>(), want.bound);
      if (want.bound != "none") {
        EXPECT_NEAR(c.at("margin").get<double>(), want.margin, 1e-12 * want.margin);
      }
      by_cell[m.at("axis").get<std::string>() + " " + std::to_string(k / cols) + " " + std::to_string(k % cols)] = want;
    }
  }
  // The rod with a free swing (2 pi; it uses ~4.7 rad) settles within the 30 s: the sentence's
  // best-cell branch below is exercised, not only the "settles nowhere" one.
  EXPECT_GT(rod_attenuated, 0);

  // winner_maps.csv: the same ranking recomputed from its columns (%.10g: margins to 1e-9).
  std::ifstream csv(d / "c" / "winner_maps.csv");
  std::string line;
  std::getline(csv, line);
  const std::vector<std::string> header = split(line);
  auto col = [&header](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> v = split(line);
    ASSERT_EQ(v.size(), header.size()) << line;
    std::vector<std::tuple<std::string, std::string, double>> fams;
    for (const FamilyComparison& fc : r.families) {
      std::string c = to_string(fc.family);
      std::replace(c.begin(), c.end(), '-', '_');
      const std::string t = v[col(c + "_attenuation_time_s")];
      fams.emplace_back(to_string(fc.family), v[col(c + "_status")], t.empty() ? 0.0 : std::stod(t));
    }
    const Recomputed want = recompute(fams);
    EXPECT_EQ(v[col("winner")], want.winner) << line;
    EXPECT_EQ(v[col("margin_bound")], want.bound) << line;
    if (want.bound != "none") {
      EXPECT_NEAR(std::stod(v[col("margin")]), want.margin, 1e-9 * want.margin) << line;
    }
    const Recomputed& js = by_cell.at(v[col("map")] + " " + v[col("row")] + " " + v[col("column")]);
    EXPECT_EQ(js.winner, want.winner) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 8);

  // The sentence names the rod's best cell: the smallest ratio of its t_a to the winner's over
  // the cells it does not win, recomputed from comparison.json.
  for (const nlohmann::json& m : jm.at("maps")) {
    const std::string sentence = m.at("finding").get<std::string>();
    SCOPED_TRACE(sentence);
    double best = 0.0;
    std::string where, won;
    for (const nlohmann::json& c : m.at("cells")) {
      const nlohmann::json& rod = c.at("families")[0];
      ASSERT_EQ(rod.at("family"), "rod-2to1");
      const std::size_t row = c.at("row").get<std::size_t>();
      const std::string at = g4(jm.at("rows")[row].at("travel_budget_m").get<double>()) + " m / " +
                             g4(jm.at("rows")[row].at("swing_budget_rad").get<double>()) + " rad and " + g4(c.at("factor").get<double>()) + "x";
      if (c.at("winner") == "rod-2to1") won = at;
      if (rod.at("status") != "attenuated" || c.at("winner").is_null() || c.at("winner") == "rod-2to1") continue;
      double winner_t = 0.0;
      for (const nlohmann::json& f : c.at("families"))
        if (f.at("family") == c.at("winner")) winner_t = f.at("attenuation_time_s").get<double>();
      const double ratio = rod.at("attenuation_time_s").get<double>() / winner_t;
      if (where.empty() || ratio < best) best = ratio, where = at;
    }
    if (!won.empty()) {
      EXPECT_NE(sentence.find("wins at"), std::string::npos);
      EXPECT_NE(sentence.find(won), std::string::npos);
    } else {
      ASSERT_FALSE(where.empty());
      EXPECT_NE(sentence.find("comes closest at " + where), std::string::npos) << where;
      EXPECT_NE(sentence.find("(x" + g3(best) + " the winner's t_a)"), std::string::npos) << best;
    }
  }
  // comparison.md carries the maps; the findings list has one sentence per map.
  std::stringstream md, page;
  md << std::ifstream(d / "c" / "comparison.md").rdbuf();
  page << std::ifstream(d / "c" / "report.html").rdbuf();
  EXPECT_NE(md.str().find("## Winner map: travel budget x impact level"), std::string::npos);
  EXPECT_NE(md.str().find("## Winner map: travel budget x payload"), std::string::npos);
  // The page (interactive, or gnuplot's without the chart library) carries each map's sentence.
  EXPECT_NE(page.str().find("Winner map: travel budget x impact level"), std::string::npos);
  // The interactive page draws each map as a grid of cells coloured by the winner.
  if (detail::chart_library_available()) {
    std::size_t grids = 0;
    for (std::size_t at = page.str().find("<svg class=\"winner-map\""); at != std::string::npos; at = page.str().find("<svg class=\"winner-map\"", at + 1)) ++grids;
    EXPECT_EQ(grids, 2u);
  }
  const std::vector<std::string> findings = comparison_findings(r);
  EXPECT_EQ(std::count_if(findings.begin(), findings.end(), [](const std::string& s) { return s.rfind("Winner map", 0) == 0; }), 2);
  fs::remove_all(d);
}

TEST(CompareMapsCli, BadMapFlagsAreRefused) {
  struct Bad {
    const char* args;
    const char* message;
  };
  const Bad bad[] = {
      {"--map-strokes-m 0.02", "--map-strokes-m = given: needs --winner-maps"},
      {"--map-payloads 1 2", "--map-payloads = given: needs --winner-maps"},
      {"--winner-maps --map-strokes-m 0.02 0.05", "--map-swings-rad = 3 values: a row pairs a travel with a swing"},
      {"--winner-maps --map-strokes-m 0.02 -0.05", "--map-strokes-m = -0.05: must be > 0 m (a travel)"},
      {"--winner-maps --map-swings-rad 1 0 3", "--map-swings-rad = 0: must be > 0 rad (a swing)"},
      {"--winner-maps --map-impact-levels 0 1", "--map-impact-levels = 0: must be > 0 (times the design impulse)"},
      {"--winner-maps --map-payloads 1 1", "--map-payloads = 1: given twice"},
      {"--winner-maps --map-impact-levels x", "--map-impact-levels"},
  };
  for (const Bad& b : bad) expect_compare_refuses(b.args, b.message);
}

}  // namespace
}  // namespace absorber
