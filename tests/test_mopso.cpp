// The multi-objective PSO on problems with known fronts, and its parts against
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
#include "absorber/search/test_problems.hpp"

using namespace absorber;

namespace {

// The problems (ZDT1, ZDT2, DTLZ2) are the library's (test_problems.hpp, checked below and against
// pagmo's own definitions in bench_mopso_suite); the true hypervolumes here are the closed forms.
MultiBatchEvaluator zdt_batch(bool convex) { return batch_evaluator(zdt_problem(convex ? 1 : 2)); }
std::vector<double> zdt(const std::vector<double>& x, bool convex) { return zdt_problem(convex ? 1 : 2).f(x); }
MultiBatchEvaluator dtlz2_batch() { return batch_evaluator(dtlz2_problem(12)); }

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

TEST(Hypervolume, ContributionsMatchHandWorkedCases) {
  // 3-D, against (1, 1, 1), by inclusion-exclusion by hand: P = (0.5, 0.5, 0.5) alone 0.125,
  // Q = (0, 0.8, 0.8) and R = (0.8, 0, 0.8) 0.04 each; P^Q = P^R = 0.02, Q^R = P^Q^R = 0.008; all
  // three 0.165, without P 0.072, without Q (or R) 0.145: contributions 0.093, 0.02, 0.02.
  const std::vector<double> c = hypervolume_contributions({{0.5, 0.5, 0.5}, {0.0, 0.8, 0.8}, {0.8, 0.0, 0.8}}, {1.0, 1.0, 1.0});
  EXPECT_NEAR(c[0], 0.093, 1e-15);
  EXPECT_NEAR(c[1], 0.02, 1e-15);
  EXPECT_NEAR(c[2], 0.02, 1e-15);
  // 2-D: a non-dominated point's contribution is the rectangle between its neighbours (closed
  // form); a dominated point and one beyond the reference contribute nothing ((4.5, 5.5) lies in
  // the region A, B and C all dominate, so it changes no rectangle either).
  const std::vector<double> d = hypervolume_contributions({{1.0, 5.0}, {2.0, 3.0}, {4.0, 1.0}, {4.5, 5.5}, {11.0, 0.5}}, {10.0, 10.0});
  EXPECT_NEAR(d[0], (2.0 - 1.0) * (10.0 - 5.0), 1e-12);
  EXPECT_NEAR(d[1], (4.0 - 2.0) * (5.0 - 3.0), 1e-12);
  EXPECT_NEAR(d[2], (10.0 - 4.0) * (3.0 - 1.0), 1e-12);
  EXPECT_EQ(d[3], 0.0);
  EXPECT_EQ(d[4], 0.0);
}

TEST(Mopso, LeadersAreTheMembersInsideTheReferenceBoxThatAddMostHypervolume) {
  // By hand. Inside the box (10, 10): A, B, C, with contributions 5, 4 and 12 (the rectangles
  // above); D lies beyond it (a censored t_a, say), E is infeasible. The tenth is one member: C.
  const std::vector<ObjectiveVector> m = {{{1.0, 5.0}, 0.0}, {{2.0, 3.0}, 0.0}, {{4.0, 1.0}, 0.0}, {{0.5, 20.0}, 0.0}, {{0.0, 0.0}, 1.0}};
  EXPECT_EQ(leader_pool(m, {10.0, 10.0}), (std::vector<std::size_t>{2}));
  // Nobody inside (0.1, 0.1): the whole archive's crowding; its +inf members are C and E (objective
  // 1's ends) and D (objective 2's top; E is its bottom), all tied, all taken.
  EXPECT_EQ(leader_pool(m, {0.1, 0.1}), (std::vector<std::size_t>{2, 3, 4}));
  // 30 members on f1 = t^2, f2 = 1 - t (t = i / 29) against (2, 2): member i's rectangle is
  // (2i + 1) / 29^3 for 0 < i < 29, i = 0's (1 / 29^2) (2 - 1), i = 29's (2 - 1) / 29. The tenth
  // is 3 members: 29 (0.0345), 28 (57 / 29^3) and 27 (55 / 29^3), above i = 0 (29 / 29^3).
  std::vector<ObjectiveVector> line;
  for (int i = 0; i < 30; ++i) line.push_back({{std::pow(i / 29.0, 2), 1.0 - i / 29.0}, 0.0});
  EXPECT_EQ(leader_pool(line, {2.0, 2.0}), (std::vector<std::size_t>{29, 28, 27}));
  // Ties at the cutoff are taken: two members with equal rectangles against (3, 3).
  const std::vector<ObjectiveVector> twins = {{{1.0, 2.0}, 0.0}, {{2.0, 1.0}, 0.0}};
  EXPECT_EQ(leader_pool(twins, {3.0, 3.0}), (std::vector<std::size_t>{0, 1}));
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
// iterations, archive 100) the archive reaches 0.62 / 0.63 of the true hypervolume (seeds 1, 2;
// its members lie ~0.07 outside the sphere on average: slow convergence in the 10 distance
// variables), where pagmo's nsga2 with the same population and generations reaches 0.81 / 0.79
// (its final population; measured 2026-12-15; 0.59 / 0.56 with crowding-distance leaders). The
// bound, 0.5, guards against a further loss.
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

TEST(TestProblems, FrontsAndTrueHypervolumesMatchTheirClosedForms) {
  // On the front (g = 1: x2.. = 0; ZDT4's Rastrigin terms vanish there too) f2 is the closed form.
  for (int id : {1, 2, 4}) {
    const TestProblem p = zdt_problem(id);
    for (double f1 : {0.0, 0.25, 0.81, 1.0}) {
      std::vector<double> x(p.box.dim(), 0.0);
      x[0] = f1;
      EXPECT_NEAR(p.f(x)[1], id == 2 ? 1.0 - f1 * f1 : 1.0 - std::sqrt(f1), 1e-14) << p.name << " f1 " << f1;
    }
    EXPECT_NEAR(p.true_hypervolume, id == 2 ? 1.0 / 3.0 : 2.0 / 3.0, 1e-15);
  }
  // ZDT6: the front's smallest f1 is the minimum of 1 - exp(-4 x) sin^6(6 pi x) on [0, 1]
  // (a grid of 10^6 points), and the hypervolume the integral of f1^2 above it.
  const TestProblem z6 = zdt_problem(6);
  double a = 1.0;
  for (int i = 0; i <= 1000000; ++i) {
    std::vector<double> x(10, 0.0);
    x[0] = i / 1e6;
    a = std::min(a, z6.f(x)[0]);
  }
  EXPECT_NEAR(a, 0.2807753191, 1e-8);
  EXPECT_NEAR(z6.true_hypervolume, (1.0 - a * a * a) / 3.0, 1e-8);
  // ZDT3: the integral against an independent computation, the hypervolume (sweep) of 200 001
  // points on its g = 1 curve; the staircase's shortfall is O(1 / n).
  const TestProblem z3 = zdt_problem(3);
  std::vector<std::vector<double>> curve;
  for (int i = 0; i <= 200000; ++i) {
    std::vector<double> x(30, 0.0);
    x[0] = i / 200000.0;
    curve.push_back(z3.f(x));
  }
  EXPECT_NEAR(z3.true_hypervolume, hypervolume(curve, {1.0, 1.0}), 2e-5);
  // DTLZ2: with x3.. = 0.5 (g = 0) every point is on the unit sphere.
  const TestProblem d2 = dtlz2_problem(12);
  for (double u : {0.0, 0.3, 1.0}) {
    std::vector<double> x(12, 0.5);
    x[0] = u;
    x[1] = 1.0 - u;
    const std::vector<double> f = d2.f(x);
    EXPECT_NEAR(f[0] * f[0] + f[1] * f[1] + f[2] * f[2], 1.0, 1e-14);
  }
  EXPECT_NEAR(d2.true_hypervolume, 1.0 - std::acos(-1.0) / 6.0, 1e-15);
  EXPECT_THROW(zdt_problem(5), std::invalid_argument);
  EXPECT_THROW(dtlz2_problem(2), std::invalid_argument);
}
