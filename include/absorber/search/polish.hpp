#pragma once
// Local derivative-free polish with NLopt from a start point, within a box.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "absorber/search/pso.hpp"

namespace absorber {

enum class PolishAlgorithm { None, Sbplx, Bobyqa, NelderMead };
std::string to_string(PolishAlgorithm a);

struct PolishOptions {
  PolishAlgorithm algorithm = PolishAlgorithm::Sbplx;
  int max_evaluations = 60;
  double initial_step_fraction = 0.05;  // of each variable's range, pointed away from a near bound
  double xtol_rel = 1e-4;
};

struct PolishResult {
  std::vector<double> x;  // best point seen, within the box; never worse than the start
  double f = 0.0;
  int evaluations = 0;
  std::string result;     // NLopt's outcome ("xtol reached", "roundoff limited (result used)", ...)
  bool interrupted = false;
};

// Minimises f from (x0, f0). f is only called with points clipped into the box. NLopt's
// roundoff_limited counts as a usable result; `stop` forces a stop at the next evaluation.
PolishResult polish_minimize(const PolishOptions& options, const Box& box,
                             const std::function<double(const std::vector<double>&)>& f, const std::vector<double>& x0,
                             double f0, const std::atomic<bool>* stop = nullptr);

}  // namespace absorber
