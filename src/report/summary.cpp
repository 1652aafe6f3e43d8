#include "absorber/dynamics/impact.hpp"
#include "absorber/report/summary.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "absorber/analysis/effective_damping.hpp"
#include "report/hardware_report.hpp"
#include "model/families/family.hpp"

namespace absorber {

using nlohmann::json;

namespace {

json trig(const TrigCoefficient& t) { return {{"const", t.c0}, {"cos_q2", t.ccos}, {"sin_q2", t.csin}}; }

bool same_design(const AbsorberDesign& a, const AbsorberDesign& b) {
  auto eq = [](double x, double y) { return std::abs(x - y) <= 1e-12 * std::max(std::abs(x), std::abs(y)); };
  return eq(a.m3_kg, b.m3_kg) && eq(a.c2_N_m_s_per_rad, b.c2_N_m_s_per_rad) && eq(a.rc3_m, b.rc3_m) && eq(a.r_m, b.r_m);
}

json crossing_time(const LevelCrossing& c) { return c.time_s; }

// Damping against amplitude of a recorded run: the decay after the impact (or from the start).
EffectiveDampingOptions amplitude_damping_options(const Model& model) {
  EffectiveDampingOptions o;
  if (model.scenario().impact.enabled) o.start_time_s = model.scenario().impact.time_s;
  return o;
}

}  // namespace

json coefficients_json(const Model& model, const Coefficients& c) {
  const ModeIntegrals& I = model.integrals();
  const NondimensionalCoefficients n = nondimensional(c, model.scenario().arm.l2_m);
  json j;
  j["mode_shape"] = {{"kind", to_string(model.mode().kind())},
                     {"lambda", model.mode().lambda()},
                     {"u1_tip", I.u1_tip},
                     {"B2_kg", I.B2_kg},
                     {"B3_kg_m", I.B3_kg_m},
                     {"B4_kg", I.B4_kg},
                     {"k11_strain_energy_N_per_m", I.k11_N_per_m},
                     {"k11_paper_form_N_per_m", I.k11_paper_form_N_per_m}};
  j["note"] = "b1, b6, b9, b10 and d1, d6, d9, d10 depend on q2 as const + cos_q2*cos(q2) + sin_q2*sin(q2)";
  j["equations"] = "eqs (25)-(29) and (64) as printed (the paper model), whichever model ran";
  j["physical"] = {{"u1r", c.u1r},
                   {"beta_r_per_m", c.beta_r_per_m},
                   {"B1r_per_m", c.B1r_per_m},
                   {"m11_kg", c.m11_kg},
                   {"c11_N_s_per_m", c.c11_N_s_per_m},
                   {"k11_N_per_m", c.k11_N_per_m},
                   {"m22_kg_m2", c.m22_kg_m2},
                   {"c22_N_m_s_per_rad", c.c22_N_m_s_per_rad},
                   {"k22_N_m_per_rad", c.k22_N_m_per_rad},
                   {"Izz3_kg_m2", c.Izz3_kg_m2},
                   {"b1_kg", trig(c.b1)},
                   {"b2_kg", c.b2},
                   {"b3_kg_per_m", c.b3},
                   {"b4_kg_per_m", c.b4},
                   {"b5_kg_m", c.b5},
                   {"b6_kg_m", trig(c.b6)},
                   {"b7_kg_m", c.b7},
                   {"b8_kg_m", c.b8},
                   {"b9_kg_m", trig(c.b9)},
                   {"b10_kg_m2", trig(c.b10)},
                   {"b11_kg_m2", c.b11},
                   {"omega_phi_rad_s", c.omega_phi_rad_s},
                   {"omega_beta_rad_s", c.omega_beta_rad_s}};
  j["nondimensional"] = {{"d1", trig(n.d1)},  {"d2", n.d2},   {"d3", n.d3},       {"d4", n.d4},
                         {"d5", n.d5},        {"d6", trig(n.d6)}, {"d7", n.d7},   {"d8", n.d8},
                         {"d9", trig(n.d9)},  {"d10", trig(n.d10)}, {"d11", n.d11}, {"d12", n.d12},
                         {"eta11", n.eta11},  {"eta22", n.eta22}, {"omega_phi_beta", n.omega_phi_beta},
                         {"v", n.v}};
  return j;
}

json metrics_json(const Metrics& m) {
  json r = json::object(), rc = json::object();
  const char* keys[3] = {"50", "25", "10"};
  for (int k = 0; k < 3; ++k) {
    r[keys[k]] = crossing_time(m.reductions[k]);
    rc[keys[k]] = m.reductions[k].censored;
  }
  return {{"peak_endpoint_deflection_m", m.peak_endpoint_deflection_m},
          {"peak_time_s", m.peak_time_s},
          {"threshold_m", m.attenuation.level_m},
          {"attenuation_time_s", m.attenuation.time_s},
          {"censored", m.attenuation.censored},
          {"ever_above_threshold", m.attenuation.ever_reached},
          {"residual_deflection_m", m.residual_deflection_m},
          {"reduction_times_s", r},
          {"reduction_censored", rc},
          {"max_abs_beta_rad", m.max_abs_beta_rad},
          {"envelope_attenuation_time_s", m.envelope_attenuation.time_s},
          {"envelope_censored", m.envelope_attenuation.censored},
          {"decay_integral_m2_s", m.decay_integral_m2_s}};
}

std::string scenario_statement(const Model& model) {
  std::ostringstream os;
  const auto& im = model.scenario().impact;
  if (!im.enabled) return "no impact";
  os.precision(6);
  if (model.calibrated()) {
    os << "CALIBRATED scenario: the impact speed " << model.impact_speed_m_s() << " m/s was solved for so that the "
       << "uncontrolled endpoint peak is " << *im.target_peak_m << " m (the paper prints 0.3 m/s, which gives "
       << "orders of magnitude less with Table 1; see docs/model.md, Impact and calibration)";
  } else {
    os << "impact as given: " << im.mass_kg << " kg at " << model.impact_speed_m_s() << " m/s";
  }
  // The same impact in terms a designer can relate to (an impulse, a 2 kg tool's speed, the tip's jump).
  os << ". In other terms: " << impact_sentence(impact_equivalents(model));
  return os.str();
}

namespace {
// Whether the absorber will engage at all, for a person: the threshold beside the impact's amplitude.
std::string activation_line(const ActivationEstimate& a) {
  if (!a.failure.empty()) return "  activation estimate: the slow flow failed (" + a.failure + ")\n";
  char buf[320];
  if (!a.engages && a.growth_rate_per_s > 0.0 && !(a.absorber_amplitude_rad > 0.0))
    std::snprintf(buf, sizeof buf,
                  "  activation threshold %.4g m < link amplitude %.4g m after the impact, but the absorber is exactly at "
                  "rest (beta0 = 0; beta = 0 is invariant): it does NOT engage\n",
                  a.threshold_m, a.link_amplitude_m);
  else if (a.engages && !a.first_exchange_time_s)
    std::snprintf(buf, sizeof buf,
                  "  activation threshold %.4g m < link amplitude %.4g m after the impact: the absorber engages\n",
                  a.threshold_m, a.link_amplitude_m);
  else if (a.engages)
    std::snprintf(buf, sizeof buf,
                  "  activation threshold %.4g m < link amplitude %.4g m after the impact: the absorber engages; "
                  "first exchange predicted %.4g s after the impact\n",
                  a.threshold_m, a.link_amplitude_m, *a.first_exchange_time_s);
  else
    std::snprintf(buf, sizeof buf,
                  "  activation threshold %.4g m > link amplitude %.4g m after the impact: the absorber does NOT engage\n",
                  a.threshold_m, a.link_amplitude_m);
  return buf;
}
}  // namespace

json summary_json(const Model& model, const std::optional<AbsorberDesign>& design, const SimulationResult& res,
                  const std::optional<ActivationEstimate>& activation) {
  const Coefficients& c = res.coefficients;
  const Scenario& s = model.scenario();
  json j;
  j["model"] = s.model;
  j["integrator"] = to_string(s.simulation.integrator);
  j["rtol"] = s.simulation.rtol;
  j["scenario"] = {{"calibrated", model.calibrated()},
                   {"statement", scenario_statement(model)},
                   {"calibration_iterations", model.calibration_iterations()},
                   {"description", s.description}};
  j["family"] = design ? json(to_string(design->family)) : json(nullptr);
  if (res.point_absorber) {
    const PointAbsorberConstants& k = *res.point_absorber;
    j["design"] = {{"m_kg", k.m_kg}, {"r_m", k.r_m}};
    j["absorber_constants"] = {{"tuning", k.tuning},
                               {"u1_r", k.u1r},
                               {"primary_mass_kg", k.primary_mass_kg},
                               {"primary_omega_rad_s", k.primary_omega_rad_s},
                               {"mu", k.mu},
                               {"c_N_s_per_m", k.c_N_s_per_m}};
    families::get(k.family).constants_json(k, j["absorber_constants"]);  // the family's spring
  } else if (design)
    j["design"] = {{"m3_kg", design->m3_kg},
                   {"c2_N_m_s_per_rad", design->c2_N_m_s_per_rad},
                   {"rc3_m", design->rc3_m},
                   {"r_m", design->r_m},
                   {"beta0_rad", s.absorber.beta0_rad}};
  else
    j["design"] = nullptr;
  j["omega_phi_rad_s"] = res.omega_phi_rad_s;
  j["omega_beta_rad_s"] = c.has_absorber ? json(res.omega_beta_rad_s) : json(nullptr);
  j["k22_N_m_per_rad"] = c.has_absorber ? json(res.k22_N_m_per_rad) : json(nullptr);
  if (s.model == "exact") j["modes"] = s.modes;
  j["impact_speed_m_s"] = model.impact_speed_m_s();
  j["impact"] = {{"mode", to_string(res.impact.mode)},
                 {"impulse_N_s", res.impact.impulse_N_s},
                 {"h", std::vector<double>(res.impact.h.data(), res.impact.h.data() + res.impact.h.size())},
                 {"delta_phi1_rate_m_s", res.impact.dphi_rate_m_s},
                 {"delta_beta_rate_rad_s", res.impact.dbeta_rate_rad_s},
                 {"delta_q1_rate_rad_s", res.impact.dq1_rate_rad_s},
                 {"delta_q2_rate_rad_s", res.impact.dq2_rate_rad_s}};
  const json m = metrics_json(res.metrics);
  for (auto it = m.begin(); it != m.end(); ++it) j[it.key()] = it.value();
  if (res.point_absorber) {  // the absorber's coordinate is its stroke, in metres
    j.erase("max_abs_beta_rad");
    j["max_abs_stroke_m"] = res.metrics.max_abs_beta_rad;
    j["impact"].erase("delta_beta_rate_rad_s");
    j["impact"]["delta_stroke_rate_m_s"] = res.impact.dbeta_rate_rad_s;
  }
  if (res.energy.tracked)
    j["energy"] = {{"initial_J", res.energy.initial_J},
                   {"before_impact_J", res.energy.before_impact_J},
                   {"after_impact_J", res.energy.after_impact_J},
                   {"final_J", res.energy.final_J},
                   {"dissipated_J", res.energy.dissipated_J},
                   {"absorber_dissipated_J", res.energy.absorber_dissipated_J}};
  j["uncontrolled"] = {{"peak_endpoint_deflection_m", model.uncontrolled().peak_endpoint_deflection_m},
                       {"attenuation_time_s", model.uncontrolled().attenuation_time_s},
                       {"censored", model.uncontrolled().censored}};
  j["bare_arm"] = bare_arm_json(model);
  if (design) {
    j["benefit"] = benefit_json(benefit_over_bare_arm(model, res.metrics));
    j["build_sheet"] = build_sheet_json(model, *design, res.metrics, res.k22_N_m_per_rad);
  }
  json paper = {{"uncontrolled_peak_m", PaperStatements::uncontrolled_peak_m}};
  if (design && same_design(*design, paper_sec8_design())) {
    const auto& t = PaperStatements::sec8_reduction_times_s;
    paper["reduction_times_s"] = {{"50", t[0]}, {"25", t[1]}, {"10", t[2]}};
    paper["attenuation_time_s"] = PaperStatements::sec8_attenuation_time_s;
  }
  if (design && same_design(*design, paper_optimum_design())) {
    paper["attenuation_time_s"] = PaperStatements::optimum_attenuation_time_s;
    paper["residual_deflection_m"] = PaperStatements::optimum_residual_m;
  }
  j["paper_says"] = paper;
  j["rhs_evaluations"] = res.rhs_evaluations;
  j["steps"] = res.steps;
  j["sample_interval_s"] = res.sample_interval_s;
  if (activation) add_activation_json(j, *activation);
  if (!res.response.t_s.empty()) j["damping_vs_amplitude"] = to_json(effective_damping(res, amplitude_damping_options(model)), true);
  return j;
}

void add_activation_json(json& j, const ActivationEstimate& a) {
  if (!a.failure.empty()) {  // reported, never as NaN
    j["activation_threshold_m"] = nullptr;
    j["engages"] = nullptr;
    j["first_exchange_time_s"] = nullptr;
    j["activation"] = {{"failed", a.failure}};
    return;
  }
  j["activation_threshold_m"] = a.threshold_m;
  j["engages"] = a.engages;
  j["first_exchange_time_s"] = a.first_exchange_time_s ? json(*a.first_exchange_time_s) : json(nullptr);
  j["activation"] = {{"basis", "slow flow of eqs (25)-(26) linearised about a2 = 0 at the impact (docs/model.md)"},
                     {"threshold_m", a.threshold_m},
                     {"link_amplitude_m", a.link_amplitude_m},
                     {"growth_rate_per_s", a.growth_rate_per_s},
                     {"absorber_amplitude_rad", a.absorber_amplitude_rad},
                     {"engages", a.engages},
                     {"first_exchange_time_s", j["first_exchange_time_s"]}};
}

namespace {
json complex_list(const Eigen::VectorXcd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back({v(i).real(), v(i).imag()});
  return out;
}
}  // namespace

json slow_flow_summary_json(const Model& model, const AbsorberDesign& design, const SlowFlowResult& sf) {
  SimulationResult r;
  r.ok = true;
  r.coefficients = sf.coefficients;
  r.omega_phi_rad_s = sf.coefficients.omega_phi_rad_s;
  r.omega_beta_rad_s = sf.coefficients.omega_beta_rad_s;
  r.k22_N_m_per_rad = sf.coefficients.k22_N_m_per_rad;
  r.metrics = sf.metrics;
  r.impact = sf.impact;
  r.rhs_evaluations = sf.rhs_evaluations;
  r.steps = sf.steps;
  json j = summary_json(model, design, r, sf.activation);  // of this flow (the same numbers unless undamped)
  j["model"] = "slowflow";
  j["sample_interval_s"] = sf.samples.size() > 1 ? json(sf.samples[1].t_s - sf.samples[0].t_s) : json(nullptr);
  j["metrics_basis"] = "envelope |x_static| + a1 of the slow flow (crest of |delta|), not the full response";
  const SlowFlowParameters& p = sf.parameters;
  const EquilibriumAnalysis& e = sf.equilibria;
  j["slow_flow"] = {
      {"epsilon", sf.epsilon},
      {"omega_phi_beta", p.omega},
      {"detuning", p.detuning},
      {"eta11", p.nd.eta11},
      {"eta22", p.nd.eta22},
      {"d4", p.nd.d4},
      {"d5", p.nd.d5},
      {"d12", p.nd.d12},
      {"v", p.nd.v},
      {"energy_after_impact", sf.energy_after_impact},
      {"max_relative_energy_change", sf.max_relative_energy_change},
      {"first_exchange_time_s", sf.first_exchange_time_s ? json(*sf.first_exchange_time_s) : json(nullptr)},
      {"equilibrium",
       {{"statement", "a1 = a2 = 0, any gamma (eq 70); eigenvalues in the scaled slow time T1 = epsilon omega_beta t"},
        {"mu1", e.mu1},
        {"mu2", e.mu2},
        {"polar_eigenvalues", complex_list(e.polar_eigenvalues)},
        {"cartesian_eigenvalues", complex_list(e.cartesian_eigenvalues)},
        {"decay_rates_per_s", {-e.mu1 * sf.epsilon * p.omega_beta_rad_s, -e.mu2 * sf.epsilon * p.omega_beta_rad_s}}}}};
  return j;
}

std::string slow_flow_summary_text(const Model& model, const AbsorberDesign& design, const SlowFlowResult& sf) {
  const Metrics& m = sf.metrics;
  const ActivationEstimate& a = sf.activation;
  char buf[512];
  std::ostringstream os;
  os << "absorber-sim: slow flow of eqs (56)-(61) (2:1 internal resonance), epsilon " << sf.epsilon << "\n";
  os << "  " << scenario_statement(model) << "\n";
  std::snprintf(buf, sizeof buf, "  design: m3 = %.6g kg, c2 = %.6g N m s/rad, rc3 = %.6g m, r = %.6g m, beta0 = %.3g rad\n",
                design.m3_kg, design.c2_N_m_s_per_rad, design.rc3_m, design.r_m, model.scenario().absorber.beta0_rad);
  os << buf;
  std::snprintf(buf, sizeof buf, "  omega_phi/omega_beta = %.9g, v = %.6g (eq 64)\n", sf.parameters.omega, sf.parameters.nd.v);
  os << buf;
  os << activation_line(a);
  std::snprintf(buf, sizeof buf, "  envelope: peak %.6g m, t_a to %.6g m %.6g s%s, residual %.6g m, max a2 %.6g rad\n",
                m.peak_endpoint_deflection_m, m.attenuation.level_m, m.attenuation.time_s,
                m.attenuation.censored ? " (CENSORED)" : "", m.residual_deflection_m, m.max_abs_beta_rad);
  os << buf;
  if (sf.first_exchange_time_s) {
    std::snprintf(buf, sizeof buf, "  first exchange (a1 minimum) %.4g s after the impact\n", *sf.first_exchange_time_s);
    os << buf;
  }
  std::snprintf(buf, sizeof buf, "  E = a1^2 + v a2^2 after the impact %.6g, max relative change %.3g; %ld RHS, %ld steps\n",
                sf.energy_after_impact, sf.max_relative_energy_change, sf.rhs_evaluations, sf.steps);
  os << buf;
  return os.str();
}

std::string summary_text(const Model& model, const std::optional<AbsorberDesign>& design, const SimulationResult& res,
                         const std::optional<ActivationEstimate>& activation) {
  const Metrics& m = res.metrics;
  char buf[512];
  std::ostringstream os;
  os << "absorber-sim: model " << model.scenario().model << ", " << to_string(model.scenario().simulation.integrator)
     << ", rtol " << model.scenario().simulation.rtol << "\n";
  os << "  " << scenario_statement(model) << "\n";
  if (res.point_absorber) {
    const PointAbsorberConstants& k = *res.point_absorber;
    os << families::get(k.family).design_line(k);
    std::snprintf(buf, sizeof buf, "  omega_phi = %.6g rad/s (arm alone: %.6g rad/s)\n", res.omega_phi_rad_s, k.primary_omega_rad_s);
  } else if (design) {
    std::snprintf(buf, sizeof buf, "  design: m3 = %.6g kg, c2 = %.6g N m s/rad, rc3 = %.6g m, r = %.6g m, beta0 = %.3g rad\n",
                  design->m3_kg, design->c2_N_m_s_per_rad, design->rc3_m, design->r_m, model.scenario().absorber.beta0_rad);
    os << buf;
    std::snprintf(buf, sizeof buf, "  omega_phi = %.6g rad/s, omega_beta = %.6g rad/s, k22 = %.6g N m/rad\n",
                  res.omega_phi_rad_s, res.omega_beta_rad_s, res.k22_N_m_per_rad);
  } else {
    os << "  no absorber\n";
    std::snprintf(buf, sizeof buf, "  omega_phi = %.6g rad/s\n", res.omega_phi_rad_s);
  }
  os << buf;
  std::snprintf(buf, sizeof buf, "  impact: %.6g N s, delta phi1_rate = %.6g m/s\n", res.impact.impulse_N_s,
                res.impact.dphi_rate_m_s);
  os << buf;
  std::snprintf(buf, sizeof buf, "  peak endpoint deflection %.6g m (uncontrolled %.6g m; paper: 0.0881 m)\n",
                m.peak_endpoint_deflection_m, model.uncontrolled().peak_endpoint_deflection_m);
  os << buf;
  if (!m.attenuation.ever_reached)
    std::snprintf(buf, sizeof buf, "  t_a: 0 s: |delta| never reaches the threshold %.6g m after the impact\n",
                  m.attenuation.level_m);
  else
    std::snprintf(buf, sizeof buf, "  t_a to %.6g m: %.6g s%s\n", m.attenuation.level_m, m.attenuation.time_s,
                  m.attenuation.censored ? " (CENSORED: still above at the end of the horizon)" : "");
  os << buf;
  std::snprintf(buf, sizeof buf, res.point_absorber ? "  residual (last %.3g s): %.6g m; max |stroke| %.6g m\n"
                                                    : "  residual (last %.3g s): %.6g m; max |beta| %.6g rad\n",
                model.scenario().metrics.residual_window_s, m.residual_deflection_m, m.max_abs_beta_rad);
  os << buf;
  std::snprintf(buf, sizeof buf, "  reduction to 50/25/10 %% of the uncontrolled peak: %.4g%s / %.4g%s / %.4g%s s\n",
                m.reductions[0].time_s, m.reductions[0].censored ? "+" : "", m.reductions[1].time_s,
                m.reductions[1].censored ? "+" : "", m.reductions[2].time_s, m.reductions[2].censored ? "+" : "");
  os << buf;
  if (activation) os << activation_line(*activation);
  if (design) os << "  " << benefit_over_bare_arm(model, m).message << "\n";
  else
    os << "  the bare arm: t_a " << model.uncontrolled().attenuation_time_s << " s" << (model.uncontrolled().censored ? " (censored)" : "")
       << ", residual " << model.uncontrolled().residual_deflection_m << " m\n";
  if (!res.response.t_s.empty()) {
    const EffectiveDampingCurve c = effective_damping(res, amplitude_damping_options(model));
    if (c.points.empty()) {
      os << "  damping against amplitude: " << c.note << "\n";
    } else {
      std::snprintf(buf, sizeof buf, "  damping against amplitude (link mode): zeta_eff %.3g %% at %.3g m, %.3g %% at %.3g m (%s)\n",
                    100.0 * c.points.front().zeta_eff, c.points.front().amplitude_m, 100.0 * c.points.back().zeta_eff,
                    c.points.back().amplitude_m, c.reached_floor ? "the noise floor" : "the run's end");
      os << buf;
    }
  }
  std::snprintf(buf, sizeof buf, "  %ld RHS evaluations, %ld steps\n", res.rhs_evaluations, res.steps);
  os << buf;
  return os.str();
}

void write_response_csv(std::ostream& out, const Response& r) {
  out << "t_s,endpoint_deflection_m,phi1_m,beta_rad,phi1_rate_m_s,beta_rate_rad_s\n";
  char buf[256];
  for (std::size_t i = 0; i < r.t_s.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", r.t_s[i], r.endpoint_deflection_m[i], r.phi1_m[i],
                  r.beta_rad[i], r.phi1_rate_m_s[i], r.beta_rate_rad_s[i]);
    out << buf;
  }
}

void write_modal_amplitudes_csv(std::ostream& out, const SlowFlowResult& r) {
  out << "t_s,a1_m,a2_rad,gamma_rad,E,envelope_m\n";
  out.precision(10);
  for (const ModalSample& s : r.samples)
    out << s.t_s << ',' << s.a1_m << ',' << s.a2_rad << ',' << s.gamma_rad << ',' << s.energy << ',' << s.envelope_m << '\n';
}

}  // namespace absorber
