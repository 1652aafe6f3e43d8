#pragma once
// One simulation run as its drivers see it, whatever integrates it (the SUNDIALS driver of
// simulate.cpp, a lane of the ensemble integrator): the model's equations for one design, the
// phases between discontinuities (run_phases) with the impact between them, the absolute
// tolerances of each phase, and what happens at every accepted step point (sanity, metrics,
// early stops). Both drivers share it, so a design's run means the same on either.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absorber/dynamics/metrics.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "dynamics/dynamics.hpp"
#include "dynamics/phases.hpp"

namespace absorber::detail {

MetricsConfig metrics_config(const Model& model, const Dynamics& dyn, const SimulateOptions& options);

class KernelRun {
 public:
  KernelRun(const Model& model, const std::optional<AbsorberDesign>& design, const SimulateOptions& options);

  Dynamics& dynamics() { return *dyn_; }
  const Dynamics& dynamics() const { return *dyn_; }
  int dofs() const { return n_; }
  int state_size() const { return m_; }  // 2 dofs, plus the two dissipated energies when tracked
  bool tracks_energy() const { return track_; }
  const SimulateOptions& options() const { return options_; }
  const Scenario& scenario() const { return s_; }

  // The initial point's observations (and record); once, before the first phase.
  void begin();
  // Moves to the next phase with an interval to integrate, applying the impact (or the pulse's
  // start) on the way; false when none is left or the run stopped early.
  bool next_phase();
  const RunPhase& phase() const { return phases_[static_cast<std::size_t>(phase_)]; }
  // The state at the last step point (the phase's start after next_phase()).
  const double* state() const { return x_; }
  // The current phase's absolute tolerances, into a[0..state_size()).
  void tolerances(double* a) const;

  // A step point's state: finite and within ten link lengths, else the run fails (failure()).
  bool state_is_sane(const double* y, double t);
  enum class Verdict { Continue, Stop };
  // An accepted, sane step point (t, y): the state becomes y; Stop on an early stop (the run
  // ends after this phase), else Continue.
  Verdict accept(double t, const double* y);
  // Recorded runs: the grid times within (t_prev, t] of the step just accepted, in order.
  bool wants_grid(double t) const { return options_.record && next_grid_ * dt_ <= t; }
  double next_grid_time() const { return next_grid_ * dt_; }
  void record_grid(const double* v) { record(next_grid_ * dt_, v); ++next_grid_; }
  // The end of a phase's integration (its last step point t), with the run's counts so far.
  void end_phase(long rhs_evaluations, long steps, double t);
  // The run failed (an integrator failure, a non-sane state): why.
  void fail(const std::string& why) { res_.failure = why; failed_ = true; }
  bool failed() const { return failed_; }
  const std::string& failure() const { return res_.failure; }
  // The result: metrics and energies when the run ended well, else the failure.
  SimulationResult finish();

 private:
  void scale_tolerances();
  void observe(double t);
  void record(double t, const double* v);
  bool settled(double t) const;

  const Model& model_;
  const Scenario& s_;
  SimulateOptions options_;
  SimulationResult res_;
  std::unique_ptr<Dynamics> dyn_;
  std::optional<MetricsAccumulator> acc_;
  std::vector<RunPhase> phases_;
  int phase_ = -1;
  bool failed_ = false;
  int n_ = 0;
  double dt_ = 0.0;
  bool track_ = false;        // SimulateOptions::track_energy, where the dynamics can
  int m_ = 0;                 // state size: 2 n_, plus the two dissipated energies when tracked
  double x_[kMaxStateWithEnergy] = {};  // (eta, eta_dot[, dissipated]) at the last step point
  long next_grid_ = 1;        // index of the next recorded grid time k * dt
  double impact_amp_ = 0.0, forced_amp_ = 0.0, s_beta_ = 0.0, settle_level_ = 0.0;
};

}  // namespace absorber::detail
