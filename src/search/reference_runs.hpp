#pragma once
// The exact runs of a search's reference designs (the paper's optimum and the scenario's own
// design, Optimization::evaluate_reference_designs), shared by the searches of one study
// (absorber-compare): the searches of a family at every added mass run the same two designs on
// the same model with the same options. Internal to the search layer.
#include <future>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "absorber/search/objective.hpp"

namespace absorber::detail {

class ReferenceRuns {
 public:
  // `designs`' exact runs (no cutoff) on `model` with `options`, `threads` at a time: run here
  // the first time this model, these designs and these options are asked for; later, the first
  // ask's result (waited for while it runs; what it threw, rethrown). A run does not depend on
  // the thread count, so the result is the same bits whichever search asks first. `ran`: whether
  // the runs were made by this call (a search counts only the runs it made). The store keeps
  // no reference to `model`: its address is part of the identity, beside what it was built from.
  std::vector<DesignEvaluation> evaluate(const Model& model, const std::vector<AbsorberDesign>& designs,
                                         const EvaluationOptions& options, int threads, bool& ran);
  long asks() const;      // evaluate() calls
  long repeats() const;   // of them, answered from an earlier ask's runs

 private:
  mutable std::mutex m_;
  std::map<std::string, std::shared_future<std::vector<DesignEvaluation>>> runs_;  // by identity
  long asks_ = 0, repeats_ = 0;
};

// The identity of one ask: the model (its address, its scenario as JSON and its resolved impact
// and reference, each double by its bits), every field of every design and of the options.
// Equal identities give the same runs bit for bit.
std::string reference_identity(const Model& model, const std::vector<AbsorberDesign>& designs, const EvaluationOptions& options);

}  // namespace absorber::detail
