#pragma once
// Multi-objective problems with known Pareto fronts, for checking and comparing search engines
//: the test suite and bench_mopso_suite use the same definitions, as pagmo2 ships its
// own zdt and dtlz problems.
//   ZDT1, 2, 3, 4, 6: Zitzler, Deb and Thiele (2000), Evolutionary Computation 8(2); 30 variables
//   (ZDT1-3) or 10 (ZDT4, 6); every variable in [0, 1] except ZDT4's x2..x10 in [-5, 5].
//   DTLZ2 with 3 objectives: Deb, Thiele, Laumanns and Zitzler (2002); 12 variables in [0, 1].
// All are minimised, unconstrained, against the reference point (1, 1) or (1, 1, 1).
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "absorber/search/mopso.hpp"

namespace absorber {

struct TestProblem {
  std::string name;
  Box box;
  std::size_t objectives = 2;
  std::vector<double> reference;   // the hypervolume's reference point
  double true_hypervolume = 0.0;   // of the true front against `reference`
  std::function<std::vector<double>(const std::vector<double>&)> f;
};

// id in {1, 2, 3, 4, 6}; throws std::invalid_argument otherwise. True hypervolumes: ZDT1 and 4
// 2/3, ZDT2 1/3 (integrals of the closed-form fronts 1 - sqrt(f1), 1 - f1^2); ZDT6 (1 - a^3)/3 with
// a = 0.2807753191 the front's smallest f1; ZDT3 the integral over f1 of 1 minus the running
// minimum of 1 - sqrt(f1) - f1 sin(10 pi f1) (its front is the curve's non-dominated pieces),
// by the midpoint rule on 2 000 000 intervals (to ~1e-9).
TestProblem zdt_problem(int id);
// DTLZ2 with 3 objectives and `variables` >= 3 variables: true hypervolume 1 - pi/6 (the unit
// cube less the positive octant of the unit ball).
TestProblem dtlz2_problem(std::size_t variables = 12);

// The problem as a batch evaluator for mopso_minimize (every design feasible).
MultiBatchEvaluator batch_evaluator(const TestProblem& p);

}  // namespace absorber
