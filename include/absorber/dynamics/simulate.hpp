#pragma once
// simulate(model, workspace, design): eqs (25)-(26) with f1 = f2 = 0 under the prescribed joint
// motion, the impact, and the attenuation metrics. SUNDIALS stays behind the Workspace.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absorber/model/absorber_family.hpp"
#include "absorber/model/coefficients.hpp"
#include "absorber/dynamics/impact.hpp"
#include "absorber/dynamics/metrics.hpp"
#include "absorber/model/model.hpp"

namespace absorber {

// The response on the sample grid (only when SimulateOptions::record is set).
// beta_rad and beta_rate_rad_s hold the absorber's own coordinate: the rod's angle, or for a point
// absorber (tmd, nes) its stroke z [m] and rate [m/s] relative to the beam.
struct Response {
  std::vector<double> t_s, endpoint_deflection_m, phi1_m, beta_rad, phi1_rate_m_s, beta_rate_rad_s;
  std::vector<double> dissipated_energy_J;           // with SimulateOptions::track_energy: all dampers
  std::vector<double> absorber_dissipated_energy_J;  // and the absorber's own damper
};

struct SimulateOptions {
  bool record = false;            // keep the sampled response
  // Early stop: once |delta| is at or above the threshold later than this absolute time, the run's
  // t_a is already worse than a known best; it stops and says so (metrics then partial).
  std::optional<double> stop_if_above_after_s;
  // The same for the decay integral (Metrics::decay_integral_m2_s), which only grows.
  std::optional<double> stop_if_integral_above_m2_s;
  // Overrides the reference peak used for reduction times (default: the model's uncontrolled peak).
  std::optional<double> reference_peak_m;
  // Early stop once the response is settled for good: after the impact, when the endpoint
  // amplitude the remaining energy could produce, u1(l2) sqrt(2 E / k11), plus a bound on the
  // joint-driven (quasi-static) deflection, is below half the threshold. t_a and the peak are
  // then final; the residual is not (the run did not reach the last window).
  bool stop_when_settled = false;
  // Integrates the energy the dampers dissipate as one more state (every model and family):
  // SimulationResult::energy then holds the balance.
  bool track_energy = false;
};

// The energy balance of a run with SimulateOptions::track_energy, joints at rest or not (with the
// prescribed joint motion the joints also do work, which the balance then leaves out).
struct EnergyBalance {
  bool tracked = false;
  double initial_J = 0.0;        // T + V at t = 0 (the rod's beta0 stores some)
  double before_impact_J = 0.0;  // T + V just before the impact
  double after_impact_J = 0.0;   // just after (an impulsive impact): the input is the difference
  double final_J = 0.0;          // at the end of the run
  double dissipated_J = 0.0;     // by the dampers from t = 0 to the end
  double absorber_dissipated_J = 0.0;  // of which by the absorber's own damper (c2, or c)
};

struct SimulationResult {
  bool ok = false;
  std::string failure;          // why it failed (ok == false)
  bool stopped_early = false;   // by stop_if_above_after_s or stop_if_integral_above_m2_s: metrics are lower bounds
  bool settled_early = false;   // by SimulateOptions::stop_when_settled: residual not computed
  double end_time_s = 0.0;      // where the run ended
  Coefficients coefficients;        // of eqs (25)-(26) for this design (whatever the model); a point absorber's: the link's
  std::optional<PointAbsorberConstants> point_absorber;  // a tmd or nes design, resolved on this arm
  double omega_phi_rad_s = 0.0;     // the model's own linear link frequency
  double omega_beta_rad_s = 0.0;    // and absorber frequency (2:1 tuned to the former)
  double k22_N_m_per_rad = 0.0;
  Metrics metrics;  // max_abs_beta_rad: the absorber's coordinate (a point absorber's stroke, in m)
  EnergyBalance energy;
  ImpactOutcome impact;
  long rhs_evaluations = 0;
  long steps = 0;
  double sample_interval_s = 0.0;
  Response response;
};

class Workspace {
 public:
  explicit Workspace(const Model& model);
  ~Workspace();
  Workspace(Workspace&&) noexcept;
  Workspace& operator=(Workspace&&) noexcept;
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

 private:
  struct Impl;  // the integrator driver (src/dynamics/integrator.hpp): nothing of SUNDIALS shows here
  std::unique_ptr<Impl> impl_;
  friend SimulationResult simulate(const Model&, Workspace&, const std::optional<AbsorberDesign>&, const SimulateOptions&);
};

// nullopt design: the arm without absorber. Never throws for a failed integration: the result
// says ok = false and why.
SimulationResult simulate(const Model& model, Workspace& ws, const std::optional<AbsorberDesign>& design,
                          const SimulateOptions& options = {});

// The scenario's own design (or none).
SimulationResult simulate(const Model& model, Workspace& ws, const SimulateOptions& options = {});

// The right-hand side simulate() integrates, y' = f(t, y) with y = (eta, eta_dot), for one model
// and design: for benchmarks (ns per evaluation) and tests. Not thread-safe; one per thread.
class RightHandSide {
 public:
  RightHandSide(const Model& model, const std::optional<AbsorberDesign>& design);
  ~RightHandSide();
  RightHandSide(const RightHandSide&) = delete;
  RightHandSide& operator=(const RightHandSide&) = delete;
  int size() const;  // 2 x degrees of freedom
  // False (and why in *error) where the model is singular.
  bool operator()(double t_s, const double* y, double* dy, std::string* error);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Bound on the endpoint deflection the prescribed joint motion drives quasi-statically
// (3 x the static response to the largest joint accelerations and rates; 0 without motion).
double joint_driven_deflection_bound_m(const Model& model, const Coefficients& c);

// Sample interval of the recorded response: samples_per_period per linear link period.
double sample_interval_s(const Model& model, double omega_phi_rad_s);

}  // namespace absorber
