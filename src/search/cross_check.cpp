// The second opinion (OptimizeOptions::cross_check): the whole search and its polish again with
// another algorithm at the same budget and seed. Two algorithms of different kinds that end on
// the same design are better evidence than one that ended there twice; one that finds a lower
// value shows that the answer is not the box's best.
#include <cmath>

#include "absorber/search/convergence.hpp"
#include "absorber/search/optimize.hpp"
#include "model/families/helpers.hpp"
#include "search/cross_check.hpp"
#include "search/optimization.hpp"

namespace absorber::detail {

namespace {
std::string cross_check_num(double v) { return families::format("%.4g", v); }  // the build sheet's and comparison's formatter
}  // namespace

std::optional<OptimizeSummary::CrossCheck> cross_check(const Model& model, const OptimizeOptions& options, const OptimizeSummary& answer,
                                                       const std::function<void(const OptimizeProgress&)>& progress,
                                                       const std::atomic<bool>* stop) {
  OptimizeOptions o = options;
  o.algorithm = options.cross_check;
  o.cross_check.clear();
  o.restarts = 1;
  o.companion_runs = false;  // the optimum alone: the reports describe the answer's
  o.checkpoint = nullptr;
  o.resume = nlohmann::json();
  const std::string label = "cross-check " + o.algorithm;
  std::function<void(const OptimizeProgress&)> relabelled;
  if (progress)
    relabelled = [&](const OptimizeProgress& p) {
      OptimizeProgress q = p;
      q.phase = p.phase == "polish" ? "cross-check polish" : label;
      progress(q);
    };
  const OptimizeSummary other = Optimization(model, o, relabelled, stop).run();
  if (other.interrupted) return std::nullopt;  // half a second opinion is none
  OptimizeSummary::CrossCheck c;
  c.algorithm = o.algorithm;
  c.optimum = other.optimum;
  c.evaluations = static_cast<long>(other.evaluations.size());
  c.simulations = other.simulations;
  const double ours = answer.optimum.objective, theirs = other.optimum.objective;
  c.relative_difference = ours != 0.0 ? (theirs - ours) / std::abs(ours) : 0.0;
  const Box box = options.bounds.box();
  c.design_distance = normalised_distance(design_vector(answer.optimum.design), design_vector(other.optimum.design), box.lower, box.upper);
  c.found_better = theirs < ours * (1.0 - kCrossCheckTolerance);
  const std::string pct = cross_check_num(100.0 * std::abs(c.relative_difference)) + " %";
  if (c.found_better)
    c.sentence = o.algorithm + " at the same budget found " + cross_check_num(theirs) + " s against the answer's " + cross_check_num(ours) +
                 " s (" + pct + " lower): the answer is not the box's best; raise pso.iterations or pso.restarts, "
                 "or take the cross-check's design.";
  else if (std::abs(c.relative_difference) <= kCrossCheckTolerance)
    c.sentence = o.algorithm + " at the same budget ends within " + cross_check_num(100.0 * kCrossCheckTolerance) + " % (" + cross_check_num(theirs) + " s against " + cross_check_num(ours) + " s)" +
                 (c.design_distance > kFlatSpread ? ", at a different design (normalised distance " + cross_check_num(c.design_distance) +
                                                        "): the optimum is flat, several designs are as good."
                                                  : ", at the same design: a second algorithm agrees.");
  else
    c.sentence = o.algorithm + " at the same budget found nothing better (" + cross_check_num(theirs) + " s against " + cross_check_num(ours) +
                 " s, " + pct + " higher).";
  return c;
}

}  // namespace absorber::detail
