// The Runge-Kutta pairs of the kernel against Butcher's order conditions: for every rooted tree t
// with |t| <= p, b^T Phi(t) = 1 / gamma(t) (Hairer, Norsett, Wanner, Solving ODEs I, Sec II.2).
// Trees are enumerated here (1, 1, 2, 4, 9, 20, 48, 115, 286, 719 of orders 1..10, OEIS A000081),
// so a transcription error in any coefficient shows as a failed condition.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "dynamics/butcher.hpp"

using absorber::detail::ExplicitTable;

namespace {

struct Tree {
  int order = 1;
  double gamma = 1.0;
  std::vector<int> children;  // ids, non-decreasing
};

// All rooted trees up to max_order; a tree's children are earlier trees, so ids are canonical.
std::vector<Tree> rooted_trees(int max_order) {
  std::vector<Tree> trees{Tree{}};
  std::vector<std::vector<int>> by_order(max_order + 1);
  by_order[1] = {0};
  for (int n = 2; n <= max_order; ++n) {
    std::vector<int> pick;
    std::function<void(int, int)> choose = [&](int remaining, int min_id) {
      if (remaining == 0) {
        Tree t;
        t.order = n;
        t.children = pick;
        t.gamma = n;
        for (int c : pick) t.gamma *= trees[c].gamma;
        trees.push_back(t);
        by_order[n].push_back(static_cast<int>(trees.size()) - 1);
        return;
      }
      for (int id = min_id; id < static_cast<int>(trees.size()) && trees[id].order < n; ++id) {
        if (trees[id].order > remaining) continue;
        pick.push_back(id);
        choose(remaining - trees[id].order, id);
        pick.pop_back();
      }
    };
    choose(n - 1, 0);
  }
  return trees;
}

struct Residuals {
  std::vector<double> max_by_order;  // max |b^T Phi(t) - 1/gamma(t)| over trees of each order
};

Residuals order_residuals(const ExplicitTable& T, const std::vector<double>& w, const std::vector<Tree>& trees,
                          int max_order) {
  const int s = T.stages;
  std::vector<std::vector<double>> g(trees.size(), std::vector<double>(s, 1.0));
  Residuals r;
  r.max_by_order.assign(max_order + 1, 0.0);
  for (std::size_t k = 0; k < trees.size(); ++k) {
    for (int c : trees[k].children) {
      for (int i = 0; i < s; ++i) {
        double a = 0.0;
        for (int j = 0; j < i; ++j) a += T.A[i][j] * g[c][j];
        g[k][i] *= a;
      }
    }
    double bt = 0.0;
    for (int i = 0; i < s; ++i) bt += w[i] * g[k][i];
    const int n = trees[k].order;
    r.max_by_order[n] = std::max(r.max_by_order[n], std::abs(bt - 1.0 / trees[k].gamma));
  }
  return r;
}

void expect_order(const ExplicitTable& T) {
  const int top = T.order + 1;
  const std::vector<Tree> trees = rooted_trees(top);
  ASSERT_EQ(static_cast<int>(T.c.size()), T.stages);
  // Row sums are the nodes (the simplifying assumption every table here makes).
  for (int i = 0; i < T.stages; ++i) {
    double sum = 0.0;
    for (double a : T.A[i]) sum += a;
    EXPECT_NEAR(sum, T.c[i], 1e-14 * (1.0 + std::abs(T.c[i]))) << T.name << " row " << i;
  }
  const Residuals prop = order_residuals(T, T.b, trees, top);
  const Residuals emb = order_residuals(T, T.d, trees, top);
  // Coefficients are doubles rounded from 40-digit values, some of size 100: 1e-12 is the rounding.
  for (int n = 1; n <= T.order; ++n) EXPECT_LT(prop.max_by_order[n], 1e-12) << T.name << " order " << n;
  for (int n = 1; n <= T.embedded_order; ++n) EXPECT_LT(emb.max_by_order[n], 1e-12) << T.name << " embedded order " << n;
  // And not one order more: the stated orders are the real ones (so the test can tell them apart).
  EXPECT_GT(prop.max_by_order[T.order + 1], 1e-8) << T.name;
  EXPECT_GT(emb.max_by_order[T.embedded_order + 1], 1e-8) << T.name;
}

}  // namespace

TEST(Butcher, TreeCountsAreOeisA000081) {
  const std::vector<Tree> trees = rooted_trees(10);
  const int expected[] = {0, 1, 1, 2, 4, 9, 20, 48, 115, 286, 719};
  std::vector<int> count(11, 0);
  for (const Tree& t : trees) ++count[t.order];
  for (int n = 1; n <= 10; ++n) EXPECT_EQ(count[n], expected[n]) << "order " << n;
}

TEST(Butcher, Verner87SatisfiesItsOrderConditions) { expect_order(absorber::detail::verner87()); }
TEST(Butcher, PrinceDormand87SatisfiesItsOrderConditions) { expect_order(absorber::detail::prince_dormand87()); }
TEST(Butcher, Verner98SatisfiesItsOrderConditions) { expect_order(absorber::detail::verner98()); }

// SUNDIALS' own Fehlberg 7(8), through the same check (it propagates the 8th-order solution).
TEST(Butcher, SundialsFehlberg78SatisfiesItsOrderConditions) {
  const ExplicitTable T = absorber::detail::explicit_table("fehlberg-7-8");
  EXPECT_EQ(T.order, 8);
  EXPECT_EQ(T.stages, 13);
  expect_order(T);
}

// The recorded runs' extra stage keeps every condition, and its stage value is the step's result.
TEST(Butcher, EndSlopeStageChangesNoSolution) {
  for (const char* name : {"fehlberg-7-8", "prince-dormand-8-7", "verner-8-7", "verner-9-8"}) {
    const ExplicitTable T = absorber::detail::with_end_slope_stage(absorber::detail::explicit_table(name));
    EXPECT_EQ(T.c.back(), 1.0);
    EXPECT_EQ(T.A.back(), std::vector<double>(T.b.begin(), T.b.end() - 1));
    expect_order(T);
  }
}
