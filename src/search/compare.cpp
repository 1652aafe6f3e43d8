#include "absorber/search/compare.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <sstream>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/search/shared_executor.hpp"
#include "model/families/family.hpp"
#include "search/compare_maps.hpp"
#include "search/compare_points.hpp"
#include "search/compare_runs.hpp"
#include "search/compare_searches.hpp"
#include "search/reference_runs.hpp"

namespace absorber {

namespace {

using detail::check_budget;
using detail::point_from;
using detail::SearchJob;
using detail::tighter;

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
      family_scenarios_.push_back(s);
    }
    build_family_models();
    for (std::size_t f = 0; f < registered.size(); ++f) {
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
  // Each family's model on the design impact, threads at a time (each a bare-arm run); what a
  // build threw is rethrown after the loop, the first family's first.
  void build_family_models() {
    const long n = static_cast<long>(family_scenarios_.size());
    std::vector<std::optional<Model>> built(static_cast<std::size_t>(n));
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n));
#pragma omp parallel for num_threads(std::max(1, o_.threads)) schedule(dynamic, 1)
    for (long i = 0; i < n; ++i) {
      const auto f = static_cast<std::size_t>(i);
      try {
        built[f].emplace(build_model(family_scenarios_[f]));
      } catch (...) {  // nothing may leave the parallel loop
        errors[f] = std::current_exception();
      }
    }
    for (std::size_t f = 0; f < built.size(); ++f) {
      if (errors[f]) std::rethrow_exception(errors[f]);
      family_models_.push_back(std::move(*built[f]));
    }
  }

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

  // Every search of the study, planned first and run together (compare_searches.hpp); the steps
  // after them read their optima in the study's order. A search is a step when it ends.
  void run_searches() {
    const std::size_t nf = r_.families.size();
    for (std::size_t f = 0; f < nf; ++f)
      for (double m : r_.options.added_masses_kg) mass_jobs_.push_back(add_job(f, family_scenarios_[f], &family_models_[f], m, r_.families[f].budget));
    plan_damping_axis();
    for (std::size_t f = 0; f < nf; ++f)
      for (double b : budgets(f))
        budget_jobs_.push_back(add_job(f, family_scenarios_[f], &family_models_[f], o_.added_mass_kg,
                                       tighter(p_.families[f].options.constraints.max_abs_beta_rad, b)));
    // The maps' cells in the order detail::winner_maps() asks for them (winner_maps() below asks again).
    detail::winner_maps(r_, [this](std::size_t f, const Scenario& s, double, double budget, std::optional<double>*) {
      Scenario sf = s;
      sf.absorber = p_.families[f].scenario.absorber;
      map_jobs_.push_back(add_job(f, sf, nullptr, o_.added_mass_kg, tighter(p_.families[f].options.constraints.max_abs_beta_rad, budget)));
      return ComparisonPoint{};
    });
    // A family's searches at every added mass (and under its own budget) run the same reference
    // designs on the same model: each distinct one runs once (reference_runs.hpp).
    ComparisonProblem searched = p_;
    const auto reference_runs = std::make_shared<detail::ReferenceRuns>();
    for (OptimizeProblem& f : searched.families) f.options.reference_runs = reference_runs;
    detail::run_searches(searched, o_, jobs_, [this](std::size_t k) {
      if (auto& s = jobs_[k].summary) {
        s->options.reference_runs.reset();  // the store ends with the searches
        r_.simulations += s->simulations;
        r_.failed += s->failed;
      }
      if (jobs_[k].search) advance();
    });
  }
  std::size_t add_job(std::size_t f, const Scenario& s, const Model* model, double mass_kg, std::optional<double> limit, bool search = true) {
    jobs_.push_back(SearchJob{f, s, model, mass_kg, limit, search, {}, {}, {}});
    return jobs_.size() - 1;
  }
  // A search's outcome: what it threw, rethrown (the step that reads it fails as it did alone).
  const OptimizeSummary& summary(std::size_t job) const {
    if (jobs_[job].error) std::rethrow_exception(jobs_[job].error);
    return *jobs_[job].summary;
  }
  const std::vector<double>& budgets(std::size_t f) const {
    return r_.families[f].budget_unit == "m" ? r_.options.budget_strokes_m : r_.options.budget_swings_rad;
  }

  void run() {
    const std::size_t n_families = r_.families.size();
    steps_ = planned_steps();
    run_searches();
    // Each family at each added mass (the equal mass among them).
    for (std::size_t f = 0; f < n_families; ++f) {
      FamilyComparison& fc = r_.families[f];
      for (std::size_t i = 0; i < r_.options.added_masses_kg.size(); ++i) {
        const double m = r_.options.added_masses_kg[i];
        const OptimizeSummary& s = summary(mass_jobs_[f * r_.options.added_masses_kg.size() + i]);
        ComparisonPoint point = point_from(m, family_models_[f], s.optimum);
        check_budget(point, fc.budget, fc.budget_unit);
        if (m == o_.added_mass_kg) {
          fc.optimum = s.optimum;
          fc.infeasible = point.infeasible;
        }
        fc.mass.push_back(std::move(point));
      }
    }
    energy_runs();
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
  Scenario damping_scenario(double zeta) const {
    Scenario s = p_.families.front().scenario;
    s.arm.link_damping_ratio = zeta;
    s.arm.modal_damping_ratios.clear();
    return s;
  }
  // The design scenario itself (its damping uniform and equal): its optimum is already known.
  bool design_point(double zeta) const {
    return p_.families.front().scenario.arm.modal_damping_ratios.empty() && zeta == p_.families.front().scenario.arm.link_damping_ratio;
  }
  // Family f's scenario at a ratio: the bare arm's calibrated speed made explicit.
  Scenario damping_family_scenario(std::size_t f, double zeta, const BareArmPoint& bare) const {
    Scenario sf = damping_scenario(zeta);
    sf.impact.target_peak_m.reset();
    sf.impact.speed_m_s = bare.impact_speed_m_s;
    sf.absorber = p_.families[f].scenario.absorber;
    return sf;
  }
  // The bare arm at every ratio (each calibrated, threads at a time), then each family's search
  // there (its model only at the design point).
  void plan_damping_axis() {
    const long n = static_cast<long>(r_.options.link_damping_ratios.size());
    r_.bare_damping.assign(static_cast<std::size_t>(n), BareArmPoint{});
#pragma omp parallel for num_threads(std::max(1, o_.threads)) schedule(dynamic, 1)
    for (long i = 0; i < n; ++i) {
      BareArmPoint& bare = r_.bare_damping[static_cast<std::size_t>(i)];
      bare.x = r_.options.link_damping_ratios[static_cast<std::size_t>(i)];
      try {
        const Model bare_model = build_model(damping_scenario(bare.x));
        bare.ok = true;
        bare.bare_arm = bare_model.uncontrolled();
        bare.impact_speed_m_s = bare_model.impact_speed_m_s();
      } catch (const std::exception& e) {
        bare.failure = std::string("the scenario could not be built: ") + e.what();
      } catch (...) {  // nothing may leave the parallel loop
        bare.failure = "the scenario could not be built: an unknown exception";
      }
    }
    for (const BareArmPoint& bare : r_.bare_damping)
      for (std::size_t f = 0; f < r_.families.size(); ++f)
        damping_jobs_.push_back(bare.ok ? add_job(f, damping_family_scenario(f, bare.x, bare), nullptr, o_.added_mass_kg, r_.families[f].budget,
                                                  !design_point(bare.x))
                                        : SIZE_MAX);
  }
  void damping_axis() {
    std::vector<SweepCase> reruns;  // per ratio, per family
    std::size_t k = 0;              // into damping_jobs_
    for (const BareArmPoint& bare : r_.bare_damping) {
      const double zeta = bare.x;
      for (std::size_t f = 0; f < r_.families.size(); ++f, ++k) {
        FamilyComparison& fc = r_.families[f];
        ComparisonPoint opt;
        opt.x = zeta;
        SweepCase rerun{zeta, damping_scenario(zeta), nullptr, "", f, true};  // the design-point optimum as built, re-run
        const SearchJob* job = bare.ok ? &jobs_[damping_jobs_[k]] : nullptr;
        if (!bare.ok) {
          opt.failure = rerun.failure = bare.failure;
        } else {
          try {
            const DesignEvaluation& best = job->search ? summary(damping_jobs_[k]).optimum : fc.optimum;
            if (job->error) std::rethrow_exception(job->error);  // the model could not be built
            const Model& m = job->used_model();
            opt = point_from(zeta, m, best);
            if (opt.ok) opt.benefit = benefit_over_bare_arm(m, best.metrics);
            // As built, as in the other sweeps: the rod's spring k22 kept (not retuned).
            rerun.scenario = job->scenario;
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
        if (!job || !job->search) advance();  // a search was a step when it ended
      }
    }
    sweep(reruns, &FamilyComparison::damping_rerun);
    advance();
  }

  // The budget sweep: each family re-optimised at the equal mass with its largest coordinate
  // limited to each budget of its kind (the tighter of it and the bounds file's own limit).
  void budget_sweep() {
    std::size_t k = 0;  // into budget_jobs_
    for (std::size_t f = 0; f < r_.families.size(); ++f) {
      FamilyComparison& fc = r_.families[f];
      for (double b : budgets(f)) {
        const SearchJob& job = jobs_[budget_jobs_[k++]];
        ComparisonPoint point;
        point.x = b;
        try {
          const OptimizeSummary& os = summary(budget_jobs_[k - 1]);
          point = point_from(b, family_models_[f], os.optimum);
          if (point.ok) point.benefit = benefit_over_bare_arm(family_models_[f], os.optimum.metrics);
        } catch (const std::exception& e) {
          point.failure = e.what();
        }
        check_budget(point, job.limit, fc.budget_unit);
        fc.budget_sweep.push_back(std::move(point));
      }
    }
  }

  // The winner maps (compare_maps.cpp): each cell's search is the budget sweep's on the cell's
  // scenario, so the nominal cell under a budget is that budget's sweep point.
  void winner_maps() {
    std::size_t k = 0;  // into map_jobs_: the cells in the order planned
    r_.winner_maps = detail::winner_maps(r_, [this, &k](std::size_t f, const Scenario&, double x, double, std::optional<double>* limit) {
      const std::size_t j = map_jobs_.at(k++);
      *limit = jobs_[j].limit;
      ComparisonPoint point;
      point.x = x;
      try {
        const OptimizeSummary& os = summary(j);
        const Model& m = jobs_[j].used_model();
        point = point_from(x, m, os.optimum);
        if (point.ok) point.benefit = benefit_over_bare_arm(m, os.optimum.metrics);
      } catch (const std::exception& e) {
        point.failure = e.what();
      }
      check_budget(point, *limit, r_.families[f].budget_unit);
      return point;
    });
    for (std::size_t j : map_jobs_)
      if (jobs_[j].summary) r_.winner_maps.simulations += jobs_[j].summary->simulations;
  }

  // The simulations of the recorded runs, and how many failed.
  struct RunCounts {
    long simulations = 0, failed = 0;
  };
  // Every family's recorded runs, a family a thread at a time (each writes only its own family
  // and counts, summed in order: the same study on any thread count). What a family's runs
  // threw is rethrown after the loop, the first family's first, as one after another would.
  void energy_runs() {
    const long n = static_cast<long>(r_.families.size());
    std::vector<RunCounts> counts(static_cast<std::size_t>(n));
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n));
#pragma omp parallel for num_threads(std::max(1, o_.threads)) schedule(dynamic, 1)
    for (long i = 0; i < n; ++i) {
      const auto f = static_cast<std::size_t>(i);
      try {
        energy_run(f, counts[f]);
      } catch (...) {  // nothing may leave the parallel loop
        errors[f] = std::current_exception();
      }
    }
    for (std::size_t f = 0; f < counts.size(); ++f) {
      if (errors[f]) std::rethrow_exception(errors[f]);
      r_.simulations += counts[f].simulations;
      r_.failed += counts[f].failed;
      if (!r_.families[f].energy_ok) r_.families[f].amplitude_damping.note = "no recorded run: " + r_.families[f].energy_failure;
    }
  }

  // The optimum at the design impact, recorded with the energy tracked: the built absorber's
  // constants, and the share of the impact's energy its damper has taken over time.
  void energy_run(std::size_t f, RunCounts& counts) {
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
    ++counts.simulations;
    if (!r.ok) {
      ++counts.failed;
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
    if (fc.point_constants && fc.point_constants->omega_absorber_rad_s > 0.0) linear_response(fc, model, counts);
  }

  // The built absorber's linear frequency response and Den Hartog's fixed points beside it.
  void linear_response(FamilyComparison& fc, const Model& model, RunCounts& counts) {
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
    counts.simulations += 2;  // the impact's direction, with and without the absorber
    if (l.curve.ok) {
      for (std::size_t i = 0; i < 2; ++i) l.measured[i] = l.curve.with_absorber[n + i];
      for (auto* v : {&l.curve.frequency_ratio, &l.curve.bare_arm, &l.curve.with_absorber}) v->resize(n);
    } else {
      ++counts.failed;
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
  // The study's searches (run_searches()): every one, and which are whose.
  std::vector<SearchJob> jobs_;
  std::vector<std::size_t> mass_jobs_;     // per family, per added mass
  std::vector<std::size_t> damping_jobs_;  // per ratio, per family (SIZE_MAX: the bare arm failed)
  std::vector<std::size_t> budget_jobs_, map_jobs_;
  int step_ = 0, steps_ = 0;
};

}  // namespace

ComparisonResult compare_families(const ComparisonProblem& problem, const ComparisonOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError(error);
  return Comparison(problem, options).result();
}

}  // namespace absorber
