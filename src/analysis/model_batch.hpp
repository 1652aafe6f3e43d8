#pragma once
// build_model() for many scenarios at once: their calibrations advance in lock step, each step's
// bare-arm runs one batch (dynamics/run_batch.hpp), so the checks that need several calibrated
// models (more modes, other damping ratios, the paper's cases) run them side by side. Each model
// is build_model()'s for its scenario, bit for bit: the same runs in the same order per scenario.
#include <atomic>
#include <exception>
#include <optional>
#include <vector>

#include "absorber/dynamics/simulate.hpp"
#include "absorber/model/model.hpp"

namespace absorber::detail {

// build_model()'s steps for one scenario: the bare-arm run it waits for (pending()), then
// take(its result) until done(). Throws what build_model() throws, where it would.
class Calibration {
 public:
  explicit Calibration(const Scenario& scenario);
  bool done() const { return stage_ == Stage::Done; }
  const Model& pending() const { return *pending_; }
  static SimulateOptions options();  // every bare-arm run's
  void take(const SimulationResult& run);
  const Model& model() const { return *model_; }

 private:
  static constexpr int kMaxIterations = 12;
  enum class Stage { FirstPeak, Secant, Reference, Relative, Done };
  void end_secant();
  void reference(const SimulationResult& unc);
  void finish(const SimulationResult& unc);

  Model raw_;
  double target_ = 0.0, tolerance_ = 0.0;
  Stage stage_ = Stage::Done;
  std::optional<Model> pending_, model_;
  double v0_ = 0.3, p0_ = 0.0, v1_ = 0.0;  // the secant's last two iterates
  double best_v_ = 0.0, best_err_ = 0.0;
  SimulationResult best_run_;
  int it_ = 0, iterations_ = 0;
  int stalled_ = 0;  // secant iterates in a row that did not improve on the best
  double speed_ = 0.0;
  UncontrolledReference ref_;
};

struct ModelOutcome {
  std::optional<Model> model;
  std::exception_ptr error;  // what build_model() would have thrown
};

// abandon: when it turns true, the calibrations still under way end after the step under way
// (their outcome an error saying so).
std::vector<ModelOutcome> build_models(const std::vector<Scenario>& scenarios, int threads,
                                       const std::atomic<bool>* abandon = nullptr);

}  // namespace absorber::detail
