#include "absorber/search/compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/search/shared_executor.hpp"
#include "model/families/family.hpp"
#include "search/compare_maps.hpp"
#include "search/compare_runs.hpp"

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

// The family's travel budget in the options (the point absorbers' stroke, the rod's swing: by the
// name of the family's largest coordinate), and its unit.
std::optional<double> option_budget(AbsorberFamily f, const ComparisonOptions& o, std::string* unit) {
  const bool stroke = families::get(f).coordinate_objective() == "max_abs_stroke_m";
  if (unit) *unit = stroke ? "m" : "rad";
  return stroke ? o.max_stroke_m : o.max_swing_rad;
}

// The tighter of a budget and the bounds file's own limit of the same coordinate.
std::optional<double> tighter(std::optional<double> a, std::optional<double> b) {
  if (a && b) return std::min(*a, *b);
  return a ? a : b;
}

std::string coordinate_text(double v, const std::string& unit) {
  std::ostringstream os;
  os.precision(3);
  os << v << " " << unit;
  return os.str();
}

// A point whose measured largest coordinate exceeds the limit breaks the budget: said, not hidden.
void check_budget(ComparisonPoint& p, const std::optional<double>& limit, const std::string& unit) {
  if (!limit || !p.ok || !p.infeasible.empty() || !(p.max_abs_coordinate > *limit)) return;
  p.infeasible = (unit == "m" ? "travel " : "swing ") + coordinate_text(p.max_abs_coordinate, unit) + " over the budget of " +
                 coordinate_text(*limit, unit);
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
// A search's optimum: infeasible when the search found no design within its constraints.
ComparisonPoint point_from(double x, const Model& model, const DesignEvaluation& e) {
  ComparisonPoint p = point_from(x, model, e.status != EvaluationStatus::Failed && e.status != EvaluationStatus::Rejected,
                                 e.reason, e.metrics);
  p.design = e.design;
  if (p.ok && !e.feasible) {
    std::ostringstream os;
    os.precision(3);
    os << "the search found no design within the constraints (total normalised violation " << e.violations.total() << ")";
    p.infeasible = os.str();
  }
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

// A sweep's scenario: built once, then every family's fixed design on it (or only `family`'s, on
// a scenario of its own). A scenario that cannot be built (its calibration failed), or a case
// failed before (`failure` given), fails its points with the reason.
struct SweepCase {
  double x = 0.0;
  Scenario scenario;
  const Model* model = nullptr;  // the sweep's runs own it
  std::string failure;
  std::optional<std::size_t> family;  // only this family's design (none: every family's)
  bool benefit = false;               // each point's benefit over the bare arm of its scenario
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
      family_scenarios_.push_back(s);
      FamilyComparison fc;
      fc.family = registered[f]->id();
      fc.budget = tighter(p.families[f].options.constraints.max_abs_beta_rad, option_budget(fc.family, o, &fc.budget_unit));
      r_.families.push_back(fc);
    }
    run();
    r_.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  ComparisonResult result() { return std::move(r_); }

 private:
  // The study's steps, planned before the first so that progress can say how far it is.
  int planned_steps() const {
    const int n = static_cast<int>(r_.families.size());
    int steps = n * static_cast<int>(r_.options.added_masses_kg.size()) + 1 + 3;  // searches, recorded runs, sweeps
    steps += n * static_cast<int>(r_.options.link_damping_ratios.size());
    for (const FamilyComparison& fc : r_.families)
      steps += static_cast<int>((fc.budget_unit == "m" ? r_.options.budget_strokes_m : r_.options.budget_swings_rad).size());
    return steps + detail::winner_map_searches(r_.options, r_.families.size());
  }
  void advance() {
    ++step_;
    if (o_.progress) o_.progress({"compare", step_, steps_, std::nan(""), r_.simulations});
  }

  void run() {
    const std::size_t n_families = r_.families.size();
    steps_ = planned_steps();
    // The searches: each family at each added mass (the equal mass among them).
    for (std::size_t f = 0; f < n_families; ++f) {
      FamilyComparison& fc = r_.families[f];
      for (double m : r_.options.added_masses_kg) {
        const OptimizeSummary s = search(f, family_scenarios_[f], family_models_[f], m, fc.budget);
        r_.simulations += s.simulations;
        r_.failed += s.failed;
        ComparisonPoint point = point_from(m, family_models_[f], s.optimum);
        check_budget(point, fc.budget, fc.budget_unit);
        if (m == o_.added_mass_kg) {
          fc.optimum = s.optimum;
          fc.infeasible = point.infeasible;
        }
        fc.mass.push_back(std::move(point));
        advance();
      }
    }
    for (std::size_t f = 0; f < n_families; ++f) {
      energy_run(f);
      if (!r_.families[f].energy_ok) r_.families[f].amplitude_damping.note = "no recorded run: " + r_.families[f].energy_failure;
    }
    bare_arm_run();
    advance();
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
      SweepCase c{peak, base, nullptr, "", std::nullopt, false};
      c.scenario.impact.target_peak_m = peak;
      impact.push_back(c);
    }
    for (double f : r_.options.payload_factors) {
      SweepCase c{f, base, nullptr, "", std::nullopt, false};
      c.scenario.arm.tip_mass_kg *= f;
      payload.push_back(c);
    }
    sweep(impact, &FamilyComparison::impact);
    advance();
    sweep(payload, &FamilyComparison::payload);
    advance();
    damping_axis();
    budget_sweep();
    winner_maps();
  }

  // The structural damping axis: per ratio the bare arm (the impact calibrated to the same bare
  // peak, as the damping table of optimum.json does), each family re-optimised at the equal mass
  // and its design-impact optimum as built re-run.
  void damping_axis() {
    std::vector<SweepCase> reruns;  // per ratio, per family
    for (double zeta : r_.options.link_damping_ratios) {
      Scenario s = p_.families.front().scenario;
      s.arm.link_damping_ratio = zeta;
      s.arm.modal_damping_ratios.clear();
      BareArmPoint bare;
      bare.x = zeta;
      std::optional<Model> bare_model;
      try {
        bare_model.emplace(build_model(s));
        bare.ok = true;
        bare.bare_arm = bare_model->uncontrolled();
        bare.impact_speed_m_s = bare_model->impact_speed_m_s();
      } catch (const std::exception& e) {
        bare.failure = std::string("the scenario could not be built: ") + e.what();
      }
      r_.bare_damping.push_back(bare);
      // The design scenario itself (its damping uniform and equal): its optimum is already known.
      const bool design_point = p_.families.front().scenario.arm.modal_damping_ratios.empty() &&
                                zeta == p_.families.front().scenario.arm.link_damping_ratio;
      for (std::size_t f = 0; f < r_.families.size(); ++f) {
        FamilyComparison& fc = r_.families[f];
        ComparisonPoint opt;
        opt.x = zeta;
        SweepCase rerun{zeta, s, nullptr, "", f, true};  // the design-point optimum as built, re-run
        if (!bare.ok) {
          opt.failure = rerun.failure = bare.failure;
        } else {
          try {
            Scenario sf = s;
            sf.impact.target_peak_m.reset();
            sf.impact.speed_m_s = bare.impact_speed_m_s;
            sf.absorber = p_.families[f].scenario.absorber;
            const Model m = build_model(sf);
            DesignEvaluation best = fc.optimum;
            if (!design_point) {
              const OptimizeSummary os = search(f, sf, m, o_.added_mass_kg, fc.budget);
              r_.simulations += os.simulations;
              r_.failed += os.failed;
              best = os.optimum;
            }
            opt = point_from(zeta, m, best);
            if (opt.ok) opt.benefit = benefit_over_bare_arm(m, best.metrics);
            // As built, as in the other sweeps: the rod's spring k22 kept (not retuned).
            rerun.scenario = sf;
            if (fc.k22_N_m_per_rad > 0.0) {
              rerun.scenario.absorber.tuning = TuningKind::ExplicitStiffness;
              rerun.scenario.absorber.k22_N_m_per_rad = fc.k22_N_m_per_rad;
            }
          } catch (const std::exception& e) {
            opt.failure = rerun.failure = e.what();
            opt.ok = false;
          }
        }
        check_budget(opt, fc.budget, fc.budget_unit);
        fc.damping.push_back(std::move(opt));
        reruns.push_back(std::move(rerun));
        advance();
      }
    }
    sweep(reruns, &FamilyComparison::damping_rerun);
    advance();
  }

  // The budget sweep: each family re-optimised at the equal mass with its largest coordinate
  // limited to each budget of its kind (the tighter of it and the bounds file's own limit).
  void budget_sweep() {
    if (r_.options.budget_strokes_m.empty() && r_.options.budget_swings_rad.empty()) return;
    for (std::size_t f = 0; f < r_.families.size(); ++f) {
      FamilyComparison& fc = r_.families[f];
      const std::vector<double>& budgets = fc.budget_unit == "m" ? r_.options.budget_strokes_m : r_.options.budget_swings_rad;
      for (double b : budgets) {
        const std::optional<double> limit = tighter(p_.families[f].options.constraints.max_abs_beta_rad, b);
        ComparisonPoint point;
        point.x = b;
        try {
          const OptimizeSummary os = search(f, family_scenarios_[f], family_models_[f], o_.added_mass_kg, limit);
          r_.simulations += os.simulations;
          r_.failed += os.failed;
          point = point_from(b, family_models_[f], os.optimum);
          if (point.ok) point.benefit = benefit_over_bare_arm(family_models_[f], os.optimum.metrics);
        } catch (const std::exception& e) {
          point.failure = e.what();
        }
        check_budget(point, limit, fc.budget_unit);
        fc.budget_sweep.push_back(std::move(point));
        advance();
      }
    }
  }

  // The winner maps (compare_maps.cpp): each cell's search is the budget sweep's on the cell's
  // scenario, so the nominal cell under a budget is that budget's sweep point.
  void winner_maps() {
    const long before = r_.simulations;
    r_.winner_maps = detail::winner_maps(r_, [this](std::size_t f, const Scenario& s, double x, double budget, std::optional<double>* limit) {
      *limit = tighter(p_.families[f].options.constraints.max_abs_beta_rad, budget);
      ComparisonPoint point;
      point.x = x;
      try {
        Scenario sf = s;
        sf.absorber = p_.families[f].scenario.absorber;
        const Model m = build_model(sf);
        const OptimizeSummary os = search(f, sf, m, o_.added_mass_kg, *limit);
        r_.simulations += os.simulations;
        r_.failed += os.failed;
        point = point_from(x, m, os.optimum);
        if (point.ok) point.benefit = benefit_over_bare_arm(m, os.optimum.metrics);
      } catch (const std::exception& e) {
        point.failure = e.what();
      }
      check_budget(point, *limit, r_.families[f].budget_unit);
      advance();
      return point;
    });
    r_.winner_maps.simulations = r_.simulations - before;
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
    fc.benefit = benefit_over_bare_arm(model, fc.optimum.metrics);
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
    // The travel of this recorded run (dense output: other step points than the search's run,
    // and the largest coordinate is taken at the step points): over the budget is said, as the
    // measurement's resolution, beside the verdict of the search's own full run.
    fc.recorded_coordinate = r.metrics.max_abs_beta_rad;
    if (fc.budget && fc.infeasible.empty() && r.metrics.max_abs_beta_rad > *fc.budget) {
      std::ostringstream os;
      os.precision(3);
      os << "at the budget's edge: the recorded run of the same design reaches " << r.metrics.max_abs_beta_rad << " " << fc.budget_unit
         << ", " << 100.0 * (r.metrics.max_abs_beta_rad / *fc.budget - 1.0)
         << " % over it (the largest coordinate is taken at the integrator's step points, which differ between the two runs)";
      fc.budget_note = os.str();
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
    fc.amplitude_damping = effective_damping(r, amplitude_damping_options());
    if (fc.point_constants && fc.point_constants->omega_absorber_rad_s > 0.0) linear_response(fc, model);
  }

  // The built absorber's linear frequency response and Den Hartog's fixed points beside it.
  void linear_response(FamilyComparison& fc, const Model& model) {
    LinearResponse l;
    const PointAbsorberConstants& k = *fc.point_constants;
    l.mu = k.mu;
    l.tuning = k.omega_absorber_rad_s / k.primary_omega_rad_s;
    l.den_hartog = den_hartog_fixed_points(l.mu, l.tuning);
    std::vector<double> g;
    const int n = 200;  // midpoints: never g = 1 itself, where an undamped bare arm's response is unbounded
    for (int i = 0; i < n; ++i) g.push_back(0.5 + (i + 0.5) / n);
    g.push_back(l.den_hartog[0].frequency_ratio);
    g.push_back(l.den_hartog[1].frequency_ratio);
    l.curve = tip_frequency_response(model, fc.fixed_design, g);
    r_.simulations += 2;  // the impact's direction, with and without the absorber
    if (l.curve.ok) {
      for (std::size_t i = 0; i < 2; ++i) l.measured[i] = l.curve.with_absorber[n + i];
      for (auto* v : {&l.curve.frequency_ratio, &l.curve.bare_arm, &l.curve.with_absorber}) v->resize(n);
    } else {
      ++r_.failed;
    }
    fc.linear_response = std::move(l);
  }

  // The decay after the impact, its first cycle left out (effective_damping.hpp).
  EffectiveDampingOptions amplitude_damping_options() const {
    EffectiveDampingOptions o;
    o.start_time_s = r_.scenario.impact.time_s;
    return o;
  }

  // The bare arm at the design impact, recorded: its damping against amplitude (the link's own).
  void bare_arm_run() {
    const Model& model = family_models_.front();
    Workspace ws(model);
    SimulateOptions so;
    so.record = true;
    const SimulationResult r = simulate(model, ws, std::nullopt, so);
    ++r_.simulations;
    if (!r.ok) ++r_.failed;
    r_.bare_arm_amplitude_damping = effective_damping(r, amplitude_damping_options());
  }

  // Family f's search at one added mass on the scenario its model was built from: on this
  // process's threads, or through the study's executor (a context of its own).
  OptimizeSummary search(std::size_t f, const Scenario& scenario, const Model& model, double mass_kg, std::optional<double> limit) {
    OptimizeOptions opt = detail::pinned(p_.families[f], mass_kg, o_, limit);
    if (o_.executor) opt.executor = o_.executor->open(search_runs(model, opt), detail::search_context(f, mass_kg, limit, scenario));
    return optimize(model, opt);
  }

  // Every family's built absorber on every case's scenario (or only `family`'s), one batch of
  // runs (detail::SweepRuns) on this process's threads or through the study's executor.
  void sweep(std::vector<SweepCase>& cases, std::vector<ComparisonPoint> FamilyComparison::*out) {
    const std::size_t n = cases.size(), nf = r_.families.size();
    std::vector<std::optional<Scenario>> scenarios;
    for (const SweepCase& c : cases) scenarios.push_back(c.failure.empty() ? std::optional<Scenario>(c.scenario) : std::nullopt);
    std::vector<std::optional<AbsorberDesign>> designs;
    for (const FamilyComparison& fc : r_.families) designs.push_back(fc.energy_ok ? std::optional<AbsorberDesign>(fc.fixed_design) : std::nullopt);
    const auto runs = std::make_shared<detail::SweepRuns>(scenarios, std::move(designs), o_.threads);
    for (std::size_t i = 0; i < n; ++i) {
      cases[i].model = runs->model(i);
      if (!cases[i].model && cases[i].failure.empty()) cases[i].failure = runs->failure(i);
    }
    const auto wanted = [&](std::size_t k) { return !cases[k / nf].family || *cases[k / nf].family == k % nf; };
    std::vector<RunRequest> requests;
    std::vector<std::size_t> slot(n * nf, SIZE_MAX);  // into requests
    for (std::size_t k = 0; k < n * nf; ++k)
      if (wanted(k) && cases[k / nf].model && r_.families[k % nf].energy_ok) {
        slot[k] = requests.size();
        requests.push_back({static_cast<std::uint32_t>(k / nf), {static_cast<double>(k % nf)}, HUGE_VAL, RunMode::Exact});
      }
    std::vector<DesignEvaluation> done;
    if (o_.executor) done = o_.executor->open(runs, runs->context())->run(requests);
    else runs->run(requests, done);
    for (std::size_t k = 0; k < n * nf; ++k) {
      if (!wanted(k)) continue;
      const SweepCase& c = cases[k / nf];
      const FamilyComparison& fc = r_.families[k % nf];
      ComparisonPoint p;
      p.x = c.x;
      if (!c.model) {
        p.failure = c.failure;
      } else if (!fc.energy_ok) {
        p.failure = "no built absorber: " + fc.energy_failure;
      } else if (const DesignEvaluation& e = done[slot[k]]; e.status == EvaluationStatus::Rejected) {
        p.failure = e.reason;  // the run threw
      } else {
        try {
          p = point_from(c.x, *c.model, e.status != EvaluationStatus::Failed, e.reason, e.metrics);
          if (c.benefit && p.ok) p.benefit = benefit_over_bare_arm(*c.model, e.metrics);
          check_budget(p, fc.budget, fc.budget_unit);
        } catch (const std::exception& ex) {
          p.failure = ex.what();
        }
      }
      ++r_.simulations;
      if (!p.ok) ++r_.failed;
      (r_.families[k % nf].*out).push_back(std::move(p));
    }
  }

  const ComparisonProblem& p_;
  const ComparisonOptions& o_;
  ComparisonResult r_;
  std::vector<Model> family_models_;
  std::vector<Scenario> family_scenarios_;  // each family's model was built from
  int step_ = 0, steps_ = 0;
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
  auto positive = [](const std::optional<double>& v) { return !v || (*v > 0.0 && std::isfinite(*v)); };
  if (!positive(max_stroke_m)) return fail("max_stroke_m must be > 0 m");
  if (!positive(max_swing_rad)) return fail("max_swing_rad must be > 0 rad");
  for (double z : link_damping_ratios)
    if (!(z >= 0.0 && z < 1.0)) return fail("every link damping ratio must be in [0, 1)");
  for (double b : budget_strokes_m)
    if (!(b > 0.0) || !std::isfinite(b)) return fail("every stroke budget must be > 0 m");
  for (double b : budget_swings_rad)
    if (!(b > 0.0) || !std::isfinite(b)) return fail("every swing budget must be > 0 rad");
  if (const std::string e = detail::winner_map_options_error(*this); !e.empty()) return fail(e);
  return true;
}

const std::vector<double>& default_link_damping_ratios() {
  static const std::vector<double> z{0.0, 0.002, 0.005, 0.01};
  return z;
}
const std::vector<double>& default_budget_strokes_m() {
  static const std::vector<double> b{0.01, 0.02, 0.05, 0.10, 0.25};
  return b;
}
const std::vector<double>& default_budget_swings_rad() {
  static const std::vector<double> b{M_PI / 4.0, M_PI / 2.0, M_PI, 2.0 * M_PI};
  return b;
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
