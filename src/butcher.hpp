#pragma once
// Explicit Runge-Kutta pairs given to ARKODE as user tables (ARKodeButcherTable_Create), with the
// published coefficients of pairs that SUNDIALS 6.4.1 does not ship. tests/test_butcher.cpp checks
// every order condition (Butcher's rooted trees) of each pair.
#include <string>
#include <vector>

namespace absorber::detail {

struct ExplicitTable {
  std::string name;
  int stages = 0, order = 0, embedded_order = 0;
  std::vector<double> c;               // nodes
  std::vector<std::vector<double>> A;  // A[i] has i entries (strictly lower triangular)
  std::vector<double> b;               // weights of the propagated solution (order `order`)
  std::vector<double> d;               // weights of the embedded solution (order `embedded_order`)
};

const ExplicitTable& verner87();
const ExplicitTable& prince_dormand87();
const ExplicitTable& verner98();

}  // namespace absorber::detail
