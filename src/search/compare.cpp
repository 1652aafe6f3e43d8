#include "absorber/search/compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "model/families/family.hpp"

namespace absorber {

namespace {

std::vector<double> default_impact_peaks_m() {
  std::vector<double> p;
  const int n = 9;
  for (int i = 0; i < n; ++i) p.push_back(1e-3 * std::pow(200.0, static_cast<double>(i) / (n - 1)));  // 1 mm .. 0.2 m
  return p;
}

// The scenario without what differs between the families' files (their absorbers, their words).
nlohmann::json shared_part(const Scenario& s) {
  nlohmann::json j = to_json(s);
  j.erase("absorber");
  j.erase("description");
  return j;
}

// The family's search at one added mass: its bounds with the mass pinned (the PSO and the
// polish move the other three variables), none of the report's companion runs.
OptimizeOptions pinned(const OptimizeProblem& p, double mass_kg, const ComparisonOptions& o) {
  OptimizeOptions opt = p.options;
  const VariableRange pin{mass_kg, mass_kg * (1.0 + 1e-9)};
  // DesignBounds keeps the rod's ranges by name and a point family's in an array (optimize.hpp).
  if (opt.bounds.family == AbsorberFamily::Rod2to1) opt.bounds.m3_kg = pin;
  else opt.bounds.point[0] = pin;
  opt.threads = o.threads;
  opt.companion_runs = false;
  if (o.pso_iterations) opt.pso.iterations = *o.pso_iterations;
  return opt;
}

// One point from a run's outcome: ok (with its metrics) or the reason it failed.
ComparisonPoint point_from(double x, const Model& model, bool ok, const std::string& failure, const Metrics& m) {
  ComparisonPoint p;
  p.x = x;
  p.uncontrolled_peak_m = model.uncontrolled().peak_endpoint_deflection_m;
  p.ok = ok;
  p.failure = failure;
  if (!ok) return p;
  p.attenuation_time_s = m.attenuation.time_s;
  p.censored = m.attenuation.censored;
  p.reduction_10_s = m.reductions[2].time_s;
  p.reduction_10_censored = m.reductions[2].censored;
  p.peak_m = m.peak_endpoint_deflection_m;
  p.max_abs_coordinate = m.max_abs_beta_rad;
  return p;
}
ComparisonPoint point_from(double x, const Model& model, const SimulationResult& r) {
  return point_from(x, model, r.ok, r.failure, r.metrics);
}
ComparisonPoint point_from(double x, const Model& model, const DesignEvaluation& e) {
  ComparisonPoint p = point_from(x, model, e.status != EvaluationStatus::Failed && e.status != EvaluationStatus::Rejected,
                                 e.reason, e.metrics);
  p.design = e.design;
  return p;
}

double interpolate(const std::vector<double>& t, const std::vector<double>& y, double at) {
  if (t.empty()) return 0.0;
  if (at <= t.front()) return y.front();
  if (at >= t.back()) return y.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), at) - t.begin());
  const double w = (at - t[k - 1]) / (t[k] - t[k - 1]);
  return y[k - 1] + w * (y[k] - y[k - 1]);
}

// A sweep's scenario: built once, then every family's fixed design on it. A scenario that
// cannot be built (its calibration failed) fails every family's point with the reason.
struct SweepCase {
  double x = 0.0;
  Scenario scenario;
  std::optional<Model> model;
  std::string failure;
};

class Comparison {
 public:
  Comparison(const ComparisonProblem& p, const ComparisonOptions& o) : p_(p), o_(o) {
    const auto t0 = std::chrono::steady_clock::now();
    r_.options = o;
    if (r_.options.impact_peaks_m.empty()) r_.options.impact_peaks_m = default_impact_peaks_m();
    auto& masses = r_.options.added_masses_kg;
    if (std::find(masses.begin(), masses.end(), o.added_mass_kg) == masses.end()) masses.push_back(o.added_mass_kg);
    std::sort(masses.begin(), masses.end());
    // Every registered family, in the registry's order; the first's scenario is the design one.
    const auto& registered = families::all();
    if (p.families.size() != registered.size())
      throw InputError("the comparison", std::to_string(p.families.size()) + " bounds files",
                       "needs one per registered family (" + std::to_string(registered.size()) + ")");
    const OptimizeProblem& first = p.families.front();
    for (std::size_t f = 0; f < registered.size(); ++f) {
      const std::string name = registered[f]->name();
      if (p.families[f].options.bounds.family != registered[f]->id())
        throw InputError("the " + name + " bounds file", to_string(p.families[f].options.bounds.family), "must name the family " + name);
      if (f > 0 && shared_part(p.families[f].scenario) != shared_part(first.scenario))
        throw InputError("the " + name + " bounds file's /scenario", "differs from the " + registered[0]->noun() + "'s",
                         "the families are compared on one scenario: only /scenario/absorber may differ");
    }
    const Model design = build_model(first.scenario);  // the design impact, calibrated once
    r_.scenario = first.scenario;
    r_.scenario.impact.target_peak_m.reset();
    r_.scenario.impact.speed_m_s = design.impact_speed_m_s();
    r_.design_speed_m_s = design.impact_speed_m_s();
    r_.design_uncontrolled_peak_m = design.uncontrolled().peak_endpoint_deflection_m;
    r_.bare_arm = design.uncontrolled();
    r_.threshold_m = design.threshold_m();
    for (std::size_t f = 0; f < registered.size(); ++f) {
      Scenario s = r_.scenario;
      s.absorber = p.families[f].scenario.absorber;
      family_models_.push_back(build_model(s));
      FamilyComparison fc;
      fc.family = registered[f]->id();
      r_.families.push_back(fc);
    }
    run();
    r_.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  ComparisonResult result() { return std::move(r_); }

 private:
  void run() {
    const std::size_t n_families = r_.families.size();
    // The searches: each family at each added mass (the equal mass among them).
    for (std::size_t f = 0; f < n_families; ++f) {
      for (double m : r_.options.added_masses_kg) {
        const OptimizeSummary s = optimize(family_models_[f], pinned(p_.families[f], m, o_));
        r_.simulations += s.simulations;
        r_.failed += s.failed;
        r_.families[f].mass.push_back(point_from(m, family_models_[f], s.optimum));
        if (m == o_.added_mass_kg) r_.families[f].optimum = s.optimum;
      }
    }
    for (std::size_t f = 0; f < n_families; ++f) energy_run(f);
    // The rod's own studies (the slow flow's activation estimate, its spring as built): the first
    // family on the rod's kernel.
    std::size_t rod = n_families;
    for (std::size_t f = n_families; f-- > 0;)
      if (families::get(r_.families[f].family).kernel() == families::Kernel::Rod) rod = f;
    if (rod < n_families && r_.families[rod].optimum.status != EvaluationStatus::Failed)
      r_.rod_activation = activation_at_impact(family_models_[rod], r_.families[rod].optimum.design);
    // The sweeps, every family's absorber as built (k22, k and c fixed).
    Scenario base = r_.scenario;
    base.absorber.tuning = TuningKind::ExplicitStiffness;
    const double k22 = rod < n_families ? r_.families[rod].k22_N_m_per_rad : 0.0;
    base.absorber.k22_N_m_per_rad = k22 > 0.0 ? k22 : 1.0;
    std::vector<SweepCase> impact, payload;
    for (double peak : r_.options.impact_peaks_m) {
      SweepCase c{peak, base, std::nullopt, ""};
      c.scenario.impact.target_peak_m = peak;
      impact.push_back(c);
    }
    for (double f : r_.options.payload_factors) {
      SweepCase c{f, base, std::nullopt, ""};
      c.scenario.arm.tip_mass_kg *= f;
      payload.push_back(c);
    }
    sweep(impact, &FamilyComparison::impact);
    sweep(payload, &FamilyComparison::payload);
  }

  // The optimum at the design impact, recorded with the energy tracked: the built absorber's
  // constants, and the share of the impact's energy its damper has taken over time.
  void energy_run(std::size_t f) {
    FamilyComparison& fc = r_.families[f];
    fc.fixed_design = fc.optimum.design;
    if (fc.optimum.status == EvaluationStatus::Failed || fc.optimum.status == EvaluationStatus::Rejected) {
      fc.energy_failure = "the search found no design that could be simulated: " + fc.optimum.reason;
      return;
    }
    const Model& model = family_models_[f];
    Workspace ws(model);
    SimulateOptions so;
    so.record = true;
    so.track_energy = true;
    const SimulationResult r = simulate(model, ws, fc.optimum.design, so);
    ++r_.simulations;
    if (!r.ok) {
      ++r_.failed;
      fc.energy_failure = r.failure;
      return;
    }
    fc.k22_N_m_per_rad = r.k22_N_m_per_rad;
    fc.point_constants = r.point_absorber;
    if (r.point_absorber) fc.fixed_design = families::of(fc.fixed_design).as_built(fc.fixed_design, *r.point_absorber);
    const Response& resp = r.response;
    const double t_imp = model.scenario().impact.time_s;
    const double input = r.energy.after_impact_J - r.energy.before_impact_J;
    const double a0 = interpolate(resp.t_s, resp.absorber_dissipated_energy_J, t_imp);
    const double d0 = interpolate(resp.t_s, resp.dissipated_energy_J, t_imp);
    const int n = 60;
    const double t_lo = 0.01, t_hi = std::min(o_.energy_horizon_s, model.scenario().simulation.t_end_s - t_imp);
    for (int i = 0; i < n; ++i) {
      const double tau = t_lo * std::pow(t_hi / t_lo, static_cast<double>(i) / (n - 1));
      EnergySharePoint e;
      e.time_after_impact_s = tau;
      e.absorber_share = (interpolate(resp.t_s, resp.absorber_dissipated_energy_J, t_imp + tau) - a0) / input;
      e.all_dampers_share = (interpolate(resp.t_s, resp.dissipated_energy_J, t_imp + tau) - d0) / input;
      fc.energy.push_back(e);
    }
    fc.absorber_share_at_end = (r.energy.absorber_dissipated_J - a0) / input;
    fc.energy_ok = true;
  }

  void sweep(std::vector<SweepCase>& cases, std::vector<ComparisonPoint> FamilyComparison::*out) {
    const long n = static_cast<long>(cases.size());
#pragma omp parallel for num_threads(o_.threads) schedule(dynamic, 1)
    for (long i = 0; i < n; ++i) {
      SweepCase& c = cases[static_cast<std::size_t>(i)];
      try {
        c.model.emplace(build_model(c.scenario));
      } catch (const std::exception& e) {
        c.failure = std::string("the scenario could not be built: ") + e.what();
      }
    }
    const long nf = static_cast<long>(r_.families.size());
    std::vector<ComparisonPoint> points(cases.size() * r_.families.size());
#pragma omp parallel for num_threads(o_.threads) schedule(dynamic, 1)
    for (long k = 0; k < nf * n; ++k) {
      const SweepCase& c = cases[static_cast<std::size_t>(k / nf)];
      const FamilyComparison& fc = r_.families[static_cast<std::size_t>(k % nf)];
      ComparisonPoint& p = points[static_cast<std::size_t>(k)];
      p.x = c.x;
      if (!c.model) {
        p.failure = c.failure;
        continue;
      }
      if (!fc.energy_ok) {
        p.failure = "no built absorber: " + fc.energy_failure;
        continue;
      }
      try {
        Workspace ws(*c.model);
        p = point_from(c.x, *c.model, simulate(*c.model, ws, fc.fixed_design, SimulateOptions{}));
      } catch (const std::exception& e) {
        p.failure = e.what();
      }
    }
    for (long k = 0; k < nf * n; ++k) {
      ComparisonPoint& p = points[static_cast<std::size_t>(k)];
      ++r_.simulations;
      if (!p.ok) ++r_.failed;
      (r_.families[static_cast<std::size_t>(k % nf)].*out).push_back(std::move(p));
    }
  }

  const ComparisonProblem& p_;
  const ComparisonOptions& o_;
  ComparisonResult r_;
  std::vector<Model> family_models_;
};

}  // namespace

bool ComparisonOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(added_mass_kg > 0.0) || !std::isfinite(added_mass_kg)) return fail("added_mass_kg must be > 0");
  for (double p : impact_peaks_m)
    if (!(p > 0.0) || !std::isfinite(p)) return fail("every impact peak must be > 0 m");
  for (double f : payload_factors)
    if (!(f > 0.0) || !std::isfinite(f)) return fail("every payload factor must be > 0");
  for (double m : added_masses_kg)
    if (!(m > 0.0) || !std::isfinite(m)) return fail("every added mass must be > 0 kg");
  if (!(energy_horizon_s > 0.01)) return fail("energy_horizon_s must be > 0.01 s");
  if (threads < 1) return fail("threads must be >= 1");
  if (pso_iterations && *pso_iterations < 1) return fail("pso_iterations must be >= 1");
  return true;
}

ComparisonProblem read_comparison_problem(const std::vector<std::string>& files) {
  ComparisonProblem p;
  for (const std::string& f : files) p.families.push_back(read_bounds_file(f));
  return p;
}

ComparisonProblem read_comparison_problem(const std::string& rod_file, const std::string& tmd_file,
                                          const std::string& nes_file) {
  return read_comparison_problem(std::vector<std::string>{rod_file, tmd_file, nes_file});
}

ComparisonResult compare_families(const ComparisonProblem& problem, const ComparisonOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError(error);
  return Comparison(problem, options).result();
}

}  // namespace absorber
