// The report pages' helpers (src/report/web_page.cpp). References: invariants of the min-max
// decimation (each bucket keeps its extremes, so every bucket's and the global ones survive to the
// printed digits, and at most two points per bucket plus the run's ends), the HTML rule that "</" ends a script element, and RFC 4180 quoting.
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
  // At most 2 points per bucket (its minimum and maximum): 500 dense + 200 sparse buckets (the
  // sparse ones partly inside), and the run's first and last samples.
  EXPECT_LE(d.size(), 2u * (500 + 200) + 2);
  EXPECT_GT(d.size(), 500u);
  double lo = 1e9, hi = -1e9, t0 = 1e9, t1 = -1e9;
  for (const auto& p : d) {
    lo = std::min(lo, p[1].get<double>()), hi = std::max(hi, p[1].get<double>());
    t0 = std::min(t0, p[0].get<double>()), t1 = std::max(t1, p[0].get<double>());
  }
  const double ymax = *std::max_element(y.begin(), y.end()), ymin = *std::min_element(y.begin(), y.end());
  EXPECT_NEAR(hi, ymax, 5e-5 * ymax);  // the page keeps 5 significant digits of a value
  EXPECT_NEAR(lo, ymin, 5e-5 * std::abs(ymin));
  EXPECT_NEAR(t0, -10.0, 1e-12);  // shifted to time after the impact, both ends kept
  EXPECT_NEAR(t1, 20.0, 1e-12);
  for (std::size_t i = 1; i < d.size(); ++i) EXPECT_LT(d[i - 1][0].get<double>(), d[i][0].get<double>());
  // Every dense bucket (22 ms of a 7.3 Hz oscillation) keeps its own extremes: the largest and
  // smallest kept point in it are its samples' (to 5 digits). A kept point is the sample at its time
  // (1 ms grid), in the bucket decimate puts that sample in.
  const double w = (20.0 - 9.0) / 500;
  auto dense_bucket = [&](std::size_t i) { return t[i] >= 9.0 && t[i] < 20.0 ? static_cast<long>((t[i] - 9.0) / w) : -1L; };
  std::vector<double> smax(500, -1e9), smin(500, 1e9), kmax(500, -1e9), kmin(500, 1e9);
  for (std::size_t i = 0; i < t.size(); ++i)
    if (const long b = dense_bucket(i); b >= 0) smax[b] = std::max(smax[b], y[i]), smin[b] = std::min(smin[b], y[i]);
  for (const auto& p : d) {
    const auto i = static_cast<std::size_t>(std::lround((p[0].get<double>() + 10.0) / 1e-3));
    if (const long b = dense_bucket(i); b >= 0) kmax[b] = std::max(kmax[b], p[1].get<double>()), kmin[b] = std::min(kmin[b], p[1].get<double>());
  }
  for (int b = 0; b < 500; ++b) {
    EXPECT_NEAR(kmax[b], smax[b], 5e-5 * std::abs(smax[b]) + 1e-15) << "bucket " << b;
    EXPECT_NEAR(kmin[b], smin[b], 5e-5 * std::abs(smin[b]) + 1e-15) << "bucket " << b;
  }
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
