#pragma once
// The immutable model: a validated scenario plus everything derived from it once (mode shape,
// design-independent integrals, the resolved impact speed, the uncontrolled reference).
// Algorithms take it by const reference; per-run memory lives in a Workspace (simulate.hpp).
//
// Data only: the two numbers that need simulations (the calibrated impact speed and the
// uncontrolled reference) are computed by build_model() (analysis/calibration.hpp), the call
// every user makes, and handed in through with_calibration().
#include <memory>
#include <optional>

#include "absorber/model/mode_shape.hpp"
#include "absorber/model/quadrature.hpp"
#include "absorber/model/scenario.hpp"

namespace absorber {

// Design-independent integrals of the mode shape over link 2 (eqs 24-26).
struct ModeIntegrals {
  double B2_kg = 0.0;           // rho2 * int u1^2
  double B3_kg_m = 0.0;         // rho2 * int u1 x
  double B4_kg = 0.0;           // rho2 * int u1
  double k11_N_per_m = 0.0;     // E2 I2 * int u1''^2 (strain energy form, docs/model.md)
  double k11_paper_form_N_per_m = 0.0;  // E2 I2 * int u1'''' u1 as printed (differs with a tip mass)
  double u1_tip = 1.0;          // u1(l2)
};

// The bare arm: the response without absorber in the same scenario (model, modes, damping,
// impact). The reference of reduction times, relative thresholds and of every result's benefit.
struct UncontrolledReference {
  double peak_endpoint_deflection_m = 0.0;
  double attenuation_time_s = 0.0;
  bool censored = false;
  double residual_deflection_m = 0.0;
};

class Model {
 public:
  // Validates and derives (mode shape, integrals); the impact speed as the scenario gives it and
  // no uncontrolled reference yet (a relative threshold is then 0). Throws InputError.
  // Most callers want build_model() (analysis/calibration.hpp) instead.
  static Model uncalibrated(const Scenario& scenario);

  // This model with the impact speed resolved (after `iterations` secant steps, 0: as given) and
  // the uncontrolled reference known.
  Model with_calibration(double impact_speed_m_s, int calibration_iterations,
                         const UncontrolledReference& uncontrolled) const;

  const Scenario& scenario() const { return scenario_; }
  const ModeShape& mode() const { return mode_; }
  const ModeIntegrals& integrals() const { return integrals_; }
  const GaussLegendreRule& rule() const { return rule_; }

  // B1(x) = int_0^x u1'^2 (eq 24), by the same quadrature.
  double B1(double x_m) const;

  double impact_speed_m_s() const { return impact_speed_m_s_; }
  double impact_position_m() const;
  bool calibrated() const { return scenario_.impact.target_peak_m.has_value(); }
  int calibration_iterations() const { return calibration_iterations_; }
  const UncontrolledReference& uncontrolled() const { return uncontrolled_; }

  // Threshold of t_a in metres (absolute, or relative to the uncontrolled peak).
  double threshold_m() const;

  // The design of the scenario, or none when the absorber is disabled.
  std::optional<AbsorberDesign> default_design() const;

 private:
  explicit Model(const Scenario& s);
  Scenario scenario_;
  ModeShape mode_;
  GaussLegendreRule rule_;
  ModeIntegrals integrals_;
  double impact_speed_m_s_ = 0.0;
  int calibration_iterations_ = 0;
  UncontrolledReference uncontrolled_;
};

}  // namespace absorber
