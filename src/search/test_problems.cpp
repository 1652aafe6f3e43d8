#include "absorber/search/test_problems.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace absorber {

namespace {

double zdt3_true_hypervolume() {
  // Midpoint rule: the dominated height at f1 is 1 - min over f1' <= f1 of the g = 1 curve.
  const long n = 2000000;
  double low = 1.0, sum = 0.0;
  for (long i = 0; i < n; ++i) {
    const double f1 = (i + 0.5) / n;
    low = std::min(low, 1.0 - std::sqrt(f1) - f1 * std::sin(10.0 * std::numbers::pi * f1));
    sum += 1.0 - low;
  }
  return sum / n;
}

}  // namespace

TestProblem zdt_problem(int id) {
  TestProblem p;
  p.name = "ZDT" + std::to_string(id);
  p.reference = {1.0, 1.0};
  const std::size_t d = (id == 4 || id == 6) ? 10 : 30;
  p.box = {std::vector<double>(d, 0.0), std::vector<double>(d, 1.0)};
  switch (id) {
    case 1:
    case 2:
    case 3:
      p.true_hypervolume = id == 2 ? 1.0 / 3.0 : id == 1 ? 2.0 / 3.0 : zdt3_true_hypervolume();
      p.f = [id](const std::vector<double>& x) {
        double s = 0.0;
        for (std::size_t i = 1; i < x.size(); ++i) s += x[i];
        const double g = 1.0 + 9.0 * s / static_cast<double>(x.size() - 1), r = x[0] / g;
        const double h = id == 1 ? 1.0 - std::sqrt(r) : id == 2 ? 1.0 - r * r : 1.0 - std::sqrt(r) - r * std::sin(10.0 * std::numbers::pi * x[0]);
        return std::vector<double>{x[0], g * h};
      };
      break;
    case 4:
      std::fill(p.box.lower.begin() + 1, p.box.lower.end(), -5.0);
      std::fill(p.box.upper.begin() + 1, p.box.upper.end(), 5.0);
      p.true_hypervolume = 2.0 / 3.0;
      p.f = [](const std::vector<double>& x) {
        double g = 1.0 + 10.0 * static_cast<double>(x.size() - 1);
        for (std::size_t i = 1; i < x.size(); ++i) g += x[i] * x[i] - 10.0 * std::cos(4.0 * std::numbers::pi * x[i]);
        return std::vector<double>{x[0], g * (1.0 - std::sqrt(x[0] / g))};
      };
      break;
    case 6: {
      const double a = 0.2807753191;  // 1 - exp(-4 x) sin^6(6 pi x) at its minimum over [0, 1]
      p.true_hypervolume = (1.0 - a * a * a) / 3.0;
      p.f = [](const std::vector<double>& x) {
        double s = 0.0;
        for (std::size_t i = 1; i < x.size(); ++i) s += x[i];
        const double f1 = 1.0 - std::exp(-4.0 * x[0]) * std::pow(std::sin(6.0 * std::numbers::pi * x[0]), 6);
        const double g = 1.0 + 9.0 * std::pow(s / static_cast<double>(x.size() - 1), 0.25);
        return std::vector<double>{f1, g * (1.0 - (f1 / g) * (f1 / g))};
      };
      break;
    }
    default:
      throw std::invalid_argument("zdt_problem: id " + std::to_string(id) + " is not one of 1, 2, 3, 4, 6");
  }
  return p;
}

TestProblem dtlz2_problem(std::size_t variables) {
  if (variables < 3) throw std::invalid_argument("dtlz2_problem: at least 3 variables");
  TestProblem p;
  p.name = "DTLZ2";
  p.objectives = 3;
  p.reference = {1.0, 1.0, 1.0};
  p.box = {std::vector<double>(variables, 0.0), std::vector<double>(variables, 1.0)};
  p.true_hypervolume = 1.0 - std::numbers::pi / 6.0;
  p.f = [](const std::vector<double>& x) {
    double g = 0.0;
    for (std::size_t j = 2; j < x.size(); ++j) g += (x[j] - 0.5) * (x[j] - 0.5);
    const double h = std::numbers::pi / 2.0;
    return std::vector<double>{(1 + g) * std::cos(h * x[0]) * std::cos(h * x[1]), (1 + g) * std::cos(h * x[0]) * std::sin(h * x[1]),
                               (1 + g) * std::sin(h * x[0])};
  };
  return p;
}

MultiBatchEvaluator batch_evaluator(const TestProblem& p) {
  return [f = p.f](const std::vector<std::vector<double>>& xs, std::vector<ObjectiveVector>& out) {
    for (std::size_t i = 0; i < xs.size(); ++i) out[i] = {f(xs[i]), 0.0};
  };
}

}  // namespace absorber
