#pragma once
// What the comparison tests share: a small study over every registered family's own bounds file
// (a family added to the registry joins it), short runs and a tiny search so a study takes seconds.
#include <string>
#include <vector>

#include "absorber/search/compare.hpp"
#include "model/families/family.hpp"

namespace absorber::test {

inline ComparisonProblem small_comparison_problem() {
  std::vector<std::string> files;
  for (const families::Family* f : families::all()) files.push_back(std::string(ABSORBER_SOURCE_DIR) + "/" + f->bounds_file());
  ComparisonProblem p = read_comparison_problem(files);
  for (OptimizeProblem& q : p.families) {
    q.scenario.simulation.t_end_s = 30.0;
    q.options.pso.swarm_size = 4;
    q.options.pso.iterations = 2;
    q.options.polish.max_evaluations = 5;
  }
  return p;
}

}  // namespace absorber::test
