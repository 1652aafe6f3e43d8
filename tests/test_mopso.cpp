// The multi-objective PSO (issue 15) on problems with known fronts, and its parts against
// independent computations.
//   ZDT1 and ZDT2 (Zitzler, Deb and Thiele 2000, 30 variables in [0, 1]): the true front is
//   f2 = 1 - sqrt(f1) (ZDT1) and f2 = 1 - f1^2 (ZDT2) for f1 in [0, 1], so against the reference
//   point (1, 1) its hypervolume is the integral of sqrt(f1), 2/3, and of f1^2, 1/3 (closed forms).
//   DTLZ2 with 3 objectives (Deb, Thiele, Laumanns and Zitzler 2002; 12 variables in [0, 1]): the
//   true front is the unit sphere's positive octant, so against (1, 1, 1) its hypervolume is the
//   unit cube less the octant of the unit ball, 1 - pi/6 (closed form).
//   The hypervolume code against inclusion-exclusion over every subset (an independent formula).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "absorber/search/mopso.hpp"

using namespace absorber;

namespace {

std::vector<double> zdt(const std::vector<double>& x, bool convex) {
  double s = 0.0;
  for (std::size_t i = 1; i < x.size(); ++i) s += x[i];
  const double g = 1.0 + 9.0 * s / static_cast<double>(x.size() - 1), f1 = x[0];
  return {f1, g * (1.0 - (convex ? std::sqrt(f1 / g) : (f1 / g) * (f1 / g)))};
}

MultiBatchEvaluator zdt_batch(bool convex) {
  return [convex](const std::vector<std::vector<double>>& xs, std::vector<ObjectiveVector>& out) {
    for (std::size_t i = 0; i < xs.size(); ++i) out[i] = {zdt(xs[i], convex), 0.0};
  };
}

// DTLZ2, M = 3: g = sum over x_3..x_n of (x_i - 0.5)^2, the front at g = 0.
MultiBatchEvaluator dtlz2_batch() {
  return [](const std::vector<std::vector<double>>& xs, std::vector<ObjectiveVector>& out) {
    const double h = std::acos(-1.0) / 2.0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const auto& x = xs[i];
      double g = 0.0;
      for (std::size_t j = 2; j < x.size(); ++j) g += (x[j] - 0.5) * (x[j] - 0.5);
      out[i] = {{(1 + g) * std::cos(h * x[0]) * std::cos(h * x[1]), (1 + g) * std::cos(h * x[0]) * std::sin(h * x[1]),
                 (1 + g) * std::sin(h * x[0])},
                0.0};
    }
  };
}

Box unit_box(std::size_t d) { return {std::vector<double>(d, 0.0), std::vector<double>(d, 1.0)}; }

// The stated budget: swarm 100, 250 iterations (25 100 evaluations), archive 100, the users' weights.
MopsoOptions zdt_options(std::uint64_t seed) {
  MopsoOptions o;
  o.pso.swarm_size = 100;
  o.pso.iterations = 250;
  o.pso.seed = seed;
  return o;
}

// Inclusion-exclusion: HV = sum over non-empty subsets S of (-1)^(|S|+1) prod_k (r_k - max_{p in S} p_k).
double hypervolume_by_subsets(const std::vector<std::vector<double>>& p, const std::vector<double>& r) {
  const std::size_t n = p.size(), m = r.size();
  double hv = 0.0;
  for (unsigned mask = 1; mask < (1u << n); ++mask) {
    double vol = 1.0;
    int bits = 0;
    for (std::size_t k = 0; k < m; ++k) {
      double worst = -std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < n; ++i)
        if (mask & (1u << i)) worst = std::max(worst, p[i][k]);
      vol *= std::max(0.0, r[k] - worst);
    }
    for (std::size_t i = 0; i < n; ++i) bits += (mask >> i) & 1u;
    hv += (bits % 2 ? 1.0 : -1.0) * vol;
  }
  return hv;
}

}  // namespace

TEST(Hypervolume, MatchesInclusionExclusionIn2DAnd3D) {
  // Pseudo-random points (a fixed LCG), dominated ones and points beyond the reference included.
  unsigned state = 12345;
  auto next = [&] {
    state = state * 1103515245u + 12345u;
    return static_cast<double>((state >> 8) & 0xFFFF) / 65536.0 * 1.2;
  };
  for (std::size_t m : {2u, 3u}) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<std::vector<double>> pts(10, std::vector<double>(m));
      for (auto& p : pts)
        for (double& v : p) v = next();
      const std::vector<double> ref(m, 1.0);
      std::vector<std::vector<double>> below;  // inclusion-exclusion needs the points inside the box
      for (const auto& p : pts) {
        bool in = true;
        for (double v : p) in = in && v < 1.0;
        if (in) below.push_back(p);
      }
      EXPECT_NEAR(hypervolume(pts, ref), hypervolume_by_subsets(below, ref), 1e-12) << m << " " << trial;
    }
  }
  EXPECT_DOUBLE_EQ(hypervolume({{0.0, 0.0, 0.0}}, {1.0, 2.0, 3.0}), 6.0);  // one point: the box
}

TEST(Mopso, CrowdingDistanceAndKneeOnAKnownFront) {
  // Points on f2 = 1 - f1 at 0, 0.1, 0.3, 1: interior distances (0.3 - 0)/1 + (0.9 - 0.7)... by hand:
  // for 0.1: (0.3 - 0) in f1 and (1 - 0.7) in f2 -> 0.6; for 0.3: (1 - 0.1) + (0.9 - 0) -> 1.8.
  const std::vector<std::vector<double>> f = {{0.0, 1.0}, {0.1, 0.9}, {0.3, 0.7}, {1.0, 0.0}};
  const std::vector<double> d = crowding_distances(f);
  EXPECT_TRUE(std::isinf(d[0]) && std::isinf(d[3]));
  EXPECT_NEAR(d[1], 0.6, 1e-15);
  EXPECT_NEAR(d[2], 1.8, 1e-15);
  // Knee of a convex front: (0.2, 0.2) is farthest below the chord from (0, 1) to (1, 0).
  EXPECT_EQ(knee_index({{0.0, 1.0}, {0.5, 0.3}, {0.2, 0.2}, {1.0, 0.0}}), 2u);
}

TEST(Mopso, LeadersComeFromTheLeastCrowdedMembersInsideTheReferenceBox) {
  // By hand. Inside the box (10, 10): A, B, C; D lies beyond it (a censored t_a, say), E is
  // infeasible. Among A, B, C the extremes A and C are at +inf: the tenth is one member, and its
  // tie C comes with it. Neither D nor E can lead.
  const std::vector<ObjectiveVector> m = {{{1.0, 5.0}, 0.0}, {{2.0, 3.0}, 0.0}, {{4.0, 1.0}, 0.0}, {{0.5, 20.0}, 0.0}, {{0.0, 0.0}, 1.0}};
  EXPECT_EQ(leader_pool(m, {10.0, 10.0}), (std::vector<std::size_t>{0, 2}));
  // Nobody inside (0.1, 0.1): the whole archive's crowding; its +inf members are C and E (objective
  // 1's ends) and D (objective 2's top; E is its bottom), all tied.
  EXPECT_EQ(leader_pool(m, {0.1, 0.1}), (std::vector<std::size_t>{2, 3, 4}));
  // 30 members on f1 = t^2, f2 = 1 - t (t = i / 29): the tenth is 3 members, the two extremes and
  // the interior one with the widest gap in f1, i = 28.
  std::vector<ObjectiveVector> line;
  for (int i = 0; i < 30; ++i) line.push_back({{std::pow(i / 29.0, 2), 1.0 - i / 29.0}, 0.0});
  EXPECT_EQ(leader_pool(line, {2.0, 2.0}), (std::vector<std::size_t>{0, 29, 28}));
}

TEST(Mopso, ConstrainedDominationFollowsDebsRules) {
  const ObjectiveVector good{{1.0, 1.0}, 0.0}, better{{0.5, 1.0}, 0.0}, bad_small{{0.0, 0.0}, 0.1}, bad_large{{0.0, 0.0}, 0.2};
  EXPECT_TRUE(constrained_dominates(better, good));
  EXPECT_FALSE(constrained_dominates(good, better));
  EXPECT_TRUE(constrained_dominates(good, bad_small));       // feasible beats infeasible, whatever the objectives
  EXPECT_TRUE(constrained_dominates(bad_small, bad_large));  // two infeasible: the smaller violation
  EXPECT_FALSE(constrained_dominates(good, good));
}

TEST(Mopso, Zdt1And2ReachNinetyEightPercentOfTheTrueHypervolume) {
  for (bool convex : {true, false}) {
    const double exact = convex ? 2.0 / 3.0 : 1.0 / 3.0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const MopsoResult r = mopso_minimize(zdt_options(seed), unit_box(30), 2, {1.0, 1.0}, zdt_batch(convex));
      const double hv = r.history.back().hypervolume;
      EXPECT_GE(hv, 0.98 * exact) << (convex ? "ZDT1" : "ZDT2") << " seed " << seed << " hv " << hv;
      EXPECT_LE(hv, exact + 1e-12);  // no archive can beat the true front
      EXPECT_EQ(r.evaluations, 100L * 251L);
      // The archive is mutually non-dominated and within its capacity.
      EXPECT_LE(r.archive.size(), 100u);
      for (const auto& a : r.archive)
        for (const auto& b : r.archive) EXPECT_FALSE(dominates(a.value.f, b.value.f));
      // The history is the archive's: it starts lower than it ends.
      EXPECT_GT(r.history.back().hypervolume, r.history.front().hypervolume);
    }
  }
}

// A regression guard and a stated weakness, not a target met: at ZDT's budget (swarm 100 x 250
// iterations, archive 100) the archive reaches 0.59 / 0.56 of the true hypervolume (seeds 1, 2;
// its members lie ~0.1 outside the sphere on average: slow convergence in the 10 distance
// variables), where pagmo's nsga2 with the same population and generations reaches 0.81 / 0.79
// (its final population; measured 2026-12-15). The bound, 0.5, guards against a further loss.
TEST(Mopso, Dtlz2WithThreeObjectivesReachesHalfTheTrueHypervolume) {
  const double exact = 1.0 - std::acos(-1.0) / 6.0;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    const MopsoResult r = mopso_minimize(zdt_options(seed), unit_box(12), 3, {1.0, 1.0, 1.0}, dtlz2_batch());
    const double hv = r.history.back().hypervolume;
    EXPECT_GE(hv, 0.5 * exact) << "DTLZ2 seed " << seed << " hv " << hv;
    EXPECT_LE(hv, exact + 1e-12);
  }
}

TEST(Mopso, SameArchiveWhateverTheBatchOrderOfEvaluation) {
  // The engine draws every random number before it evaluates a batch: an evaluator that computes
  // the batch back to front (as threads might) gives the identical archive.
  const MultiBatchEvaluator reversed = [](const std::vector<std::vector<double>>& xs, std::vector<ObjectiveVector>& out) {
    for (std::size_t i = xs.size(); i-- > 0;) out[i] = {zdt(xs[i], true), 0.0};
  };
  MopsoOptions o = zdt_options(7);
  o.pso.iterations = 40;
  const MopsoResult a = mopso_minimize(o, unit_box(30), 2, {1.0, 1.0}, zdt_batch(true));
  const MopsoResult b = mopso_minimize(o, unit_box(30), 2, {1.0, 1.0}, reversed);
  ASSERT_EQ(a.archive.size(), b.archive.size());
  for (std::size_t i = 0; i < a.archive.size(); ++i) {
    EXPECT_EQ(a.archive[i].x, b.archive[i].x);
    EXPECT_EQ(a.archive[i].evaluation, b.archive[i].evaluation);
  }
}

TEST(Mopso, ConstrainedProblemKeepsOnlyFeasibleDesigns) {
  // ZDT1 with f1 >= 0.5 required: the archive's front is the true one on [0.5, 1] (hypervolume
  // against (1, 1): the integral of sqrt(f1) over [0.5, 1] = 2/3 (1 - 0.5^1.5)).
  const MultiBatchEvaluator constrained = [](const std::vector<std::vector<double>>& xs, std::vector<ObjectiveVector>& out) {
    for (std::size_t i = 0; i < xs.size(); ++i) out[i] = {zdt(xs[i], true), std::max(0.0, 0.5 - xs[i][0]) / 0.5};
  };
  const MopsoResult r = mopso_minimize(zdt_options(2), unit_box(30), 2, {1.0, 1.0}, constrained);
  for (const auto& a : r.archive) EXPECT_GE(a.x[0], 0.5);
  const double exact = 2.0 / 3.0 * (1.0 - std::pow(0.5, 1.5));
  EXPECT_GE(r.history.back().hypervolume, 0.98 * exact);
  EXPECT_LE(r.history.back().hypervolume, exact + 1e-12);
}

TEST(Mopso, InvalidOptionsAreRejected) {
  MopsoOptions o;
  o.archive_size = 1;
  EXPECT_THROW(mopso_minimize(o, unit_box(2), 2, {1, 1}, zdt_batch(true)), std::invalid_argument);
  EXPECT_THROW(mopso_minimize(MopsoOptions{}, unit_box(2), 4, {1, 1, 1, 1}, zdt_batch(true)), std::invalid_argument);
  EXPECT_THROW(mopso_minimize(MopsoOptions{}, unit_box(2), 2, {1}, zdt_batch(true)), std::invalid_argument);
}
