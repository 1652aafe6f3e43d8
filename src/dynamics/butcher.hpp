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
// By the kernel's integrator name: "fehlberg-7-8" (SUNDIALS' own), "prince-dormand-8-7",
// "verner-8-7", "verner-9-8". Throws std::invalid_argument for another name.
ExplicitTable explicit_table(const std::string& name);
// The table with one more stage, c = 1 and row b (the slope at the step's end), weight 0.
ExplicitTable with_end_slope_stage(const ExplicitTable& t);

}  // namespace absorber::detail
