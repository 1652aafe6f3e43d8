// The report pages' helpers (src/report/web_page.cpp). References: invariants of the min-max
// decimation (each bucket keeps its extremes, so the global ones survive exactly, and at most four
// points per bucket), the HTML rule that "</" ends a script element, and RFC 4180 quoting.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "report/web_page.hpp"

namespace absorber::detail {
namespace {

TEST(WebPage, DecimationKeepsEveryExtremeAndBoundsThePoints) {
  // A decaying oscillation sampled at 1 kHz over 30 s, the impact at 10 s.
  std::vector<double> t, y;
  for (int i = 0; i <= 30000; ++i) {
    t.push_back(1e-3 * i);
    y.push_back(t.back() < 10 ? 0.0 : 0.08 * std::exp(-(t.back() - 10) / 5) * std::sin(2 * M_PI * 7.3 * (t.back() - 10)));
  }
  const nlohmann::json d = decimate(t, y, 10.0, 9.0, 20.0, 500, 200);
  // At most 4 points per bucket: 500 dense + 200 sparse buckets (the sparse ones partly inside).
  EXPECT_LE(d.size(), 4u * (500 + 200));
  EXPECT_GT(d.size(), 500u);
  double lo = 1e9, hi = -1e9, t0 = 1e9, t1 = -1e9;
  for (const auto& p : d) {
    lo = std::min(lo, p[1].get<double>()), hi = std::max(hi, p[1].get<double>());
    t0 = std::min(t0, p[0].get<double>()), t1 = std::max(t1, p[0].get<double>());
  }
  const double ymax = *std::max_element(y.begin(), y.end()), ymin = *std::min_element(y.begin(), y.end());
  EXPECT_NEAR(hi, ymax, 1e-6 * ymax);  // the page keeps 6 significant digits
  EXPECT_NEAR(lo, ymin, 1e-6 * std::abs(ymin));
  EXPECT_NEAR(t0, -10.0, 1e-12);  // shifted to time after the impact, both ends kept
  EXPECT_NEAR(t1, 20.0, 1e-12);
  for (std::size_t i = 1; i < d.size(); ++i) EXPECT_LT(d[i - 1][0].get<double>(), d[i][0].get<double>());
}

TEST(WebPage, ScriptDataCannotCloseItsElement) {
  const nlohmann::json j = {{"caption", "</script><script>alert(1)</script>"}, {"note", "<!-- x"}};
  const std::string s = json_for_script(j);
  EXPECT_EQ(s.find("</"), std::string::npos);
  EXPECT_EQ(s.find("<!"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(s), j);  // the same data once parsed
}

TEST(WebPage, CsvColumnsByNameWithQuotedFields) {
  const auto p = std::filesystem::temp_directory_path() / ("absorber-web-" + std::to_string(::getpid()) + ".csv");
  std::ofstream(p) << "index,reason,attenuation_time_s\n0,\"rejected, on the rod\",\n1,,2.5\n";
  const CsvTable c = read_csv(p.string());
  std::filesystem::remove(p);
  ASSERT_EQ(c.rows.size(), 2u);
  EXPECT_EQ(c.rows[0][1], "rejected, on the rod");
  const auto ta = c.numbers("attenuation_time_s");
  EXPECT_TRUE(std::isnan(ta[0]));
  EXPECT_DOUBLE_EQ(ta[1], 2.5);
  EXPECT_EQ(c.column("absent"), -1);
}

}  // namespace
}  // namespace absorber::detail
