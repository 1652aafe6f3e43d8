// The tmd-end-stops family (src/model/families/tmd_end_stops.cpp) and the point-mass kernel's end
// stops (dynamics.hpp's end_stop_force, floating_frame_kernel.hpp's add_end_stop). References:
// the closed form of a mass bouncing between stops on a linear spring-dashpot contact (flight
// times, exit speeds and energy after n contacts), the energy balance (an invariant), the plain
// TMD (the same operations when no stop is reached: equality to the bit), and the scenario rules.
#include <gtest/gtest.h>

#include <cstring>
#include <type_traits>

#include <cmath>
#include <numbers>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/model/absorber_family.hpp"
#include "absorber/report/summary.hpp"
#include "absorber/search/optimize.hpp"
#include "cli_test_helpers.hpp"
#include "dynamics/dynamics.hpp"
#include "model/families/family.hpp"
#include "test_helpers.hpp"

namespace absorber {
namespace {

using nlohmann::json;

const families::Family& end_stops() { return *families::find("tmd-end-stops"); }

// No joint motion, no link damping, impact at 0.5 s, the calibrated impact, 50 g.
Scenario stops_scenario(const std::string& model, double gap_m, double restitution, double t_end = 3.0) {
  Scenario s = test_support::quiet_scenario(t_end);
  s.model = model;
  s.impact.target_peak_m = 0.0881;
  s.absorber.design.family = end_stops().id();
  s.absorber.design.point.m_kg = 0.05;
  s.absorber.design.point.own.set("gap_m", gap_m);
  s.absorber.design.point.own.set("restitution", restitution);
  return s;
}

SimulationResult stops_run(const Model& m, bool record, bool track) {
  Workspace ws(m);
  SimulateOptions o;
  o.record = record;
  o.track_energy = track;
  return simulate(m, ws, m.default_design(), o);
}

TEST(TmdEndStops, IsRegisteredWithTheTmdsVariablesAndReadsItsBoundsFile) {
  const families::Family* f = families::find("tmd-end-stops");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(to_string(f->id()), "tmd-end-stops");
  EXPECT_EQ(f->kernel(), families::Kernel::PointMass);
  const auto& tmd = families::get(AbsorberFamily::Tmd);
  ASSERT_EQ(f->variables().size(), tmd.variables().size());
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(f->variables()[k].name, tmd.variables()[k].name);
    EXPECT_EQ(std::string(variable_names(f->id())[k]), tmd.variables()[k].name);  // the search's names are the family's
  }
  // Its bounds file: the family, its gap and restitution in the scenario, the TMD's box.
  const OptimizeProblem p = read_bounds_file(std::string(ABSORBER_SOURCE_DIR) + "/" + f->bounds_file());
  EXPECT_EQ(p.options.bounds.family, f->id());
  EXPECT_EQ(p.scenario.absorber.design.point.own.get("gap_m").value_or(0.0), 0.02);
  EXPECT_EQ(p.scenario.absorber.design.point.own.get("restitution").value_or(0.0), 0.5);
  const Box b = p.options.bounds.box();
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(b.lower[k], f->default_box()[k].lower) << k;
    EXPECT_EQ(b.upper[k], f->default_box()[k].upper) << k;
  }
}

// A free mass m_eff between stops at +-gap on the kernel's contact force, by RK4 with a fixed
// step far below the contact's duration. Closed forms: the law is homogeneous in (delta, delta'),
// so every contact returns the mass at e times its entry speed (e the requested restitution, which
// the family's damping gives: an independent solution of the same law, dimensionless) and lasts
// the same time; between contacts the mass crosses 2 gap at its speed: the n-th flight takes
// 2 gap / (v0 e^n) and the kinetic energy after n contacts is e^(2n) E0. The contact lasts about
// half a damped period of its spring and dashpot, pi / (omega_c sqrt(1 - zeta^2)) (the rate limit
// changes it by ~1e-4: measured).
TEST(TmdEndStops, AMassBouncingBetweenTheStopsFollowsTheClosedForm) {
  for (double e : {0.3, 0.5, 0.8, 1.0}) {
    SCOPED_TRACE(e);
    const Scenario s = stops_scenario("paper", 0.02, e);
    const Model model = build_model(s);
    const PointAbsorberConstants k = point_absorber_constants(model, model.default_design().value());
    EXPECT_EQ(k.stop_gap_m, 0.02);
    EXPECT_EQ(k.stop_restitution, e);
    // The contact is tuned on the two-body impact's reduced mass, m / (1 + mu).
    const double m_eff = k.m_kg / (1.0 + k.mu);
    const double w_c = std::sqrt(k.stop_stiffness_N_per_m / m_eff);
    const double zeta = k.stop_damping_N_s_per_m / (2.0 * std::sqrt(k.stop_stiffness_N_per_m * m_eff));
    EXPECT_NEAR(families::stop_contact_restitution(zeta, k.stop_rate_limit_1_per_s / w_c), e, 1e-12);
    const double t_half_period = std::numbers::pi / (w_c * std::sqrt(1.0 - zeta * zeta));

    const double v0 = 0.5, gap = k.stop_gap_m;
    double z = 0.0, v = v0, t = 0.0;
    const double h_contact = t_half_period / 4000.0;
    auto acc = [&](double zz, double vv) {
      return std::abs(zz) > k.stop_gap_m ? detail::end_stop_force(k, zz, vv) / m_eff : 0.0;
    };
    const int contacts = 6;
    int n = 0;
    bool in = false;
    double t_in = 0.0, t_out = 0.0, first_duration = 0.0;
    double worst_flight = 0.0, worst_speed = 0.0, worst_energy = 0.0, worst_duration = 0.0;
    while (n < contacts) {
      // In free flight the motion is exact at any step (no force): stride to near the stop.
      const double h = std::abs(z) < gap ? std::max(h_contact, 0.5 * (gap - std::abs(z)) / std::abs(v)) : h_contact;
      const double k1z = v, k1v = acc(z, v);
      const double k2z = v + 0.5 * h * k1v, k2v = acc(z + 0.5 * h * k1z, v + 0.5 * h * k1v);
      const double k3z = v + 0.5 * h * k2v, k3v = acc(z + 0.5 * h * k2z, v + 0.5 * h * k2v);
      const double k4z = v + h * k3v, k4v = acc(z + h * k3z, v + h * k3v);
      const double z1 = z + h / 6.0 * (k1z + 2 * k2z + 2 * k3z + k4z), v1 = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
      const bool in1 = std::abs(z1) > gap;
      // The crossing instant by linear interpolation of |z| - gap inside the step (the force is
      // ~0 there, so z is ~linear in t).
      const double frac = (gap - std::abs(z)) / (std::abs(z1) - std::abs(z));
      if (in1 && !in) {
        t_in = t + frac * h;
        const double flight = n == 0 ? gap / v0 : 2.0 * gap / (std::pow(e, n) * v0);  // the first from the centre
        worst_flight = std::max(worst_flight, std::abs((t_in - t_out) - flight) / flight);
      }
      if (!in1 && in) {
        ++n;
        t_out = t + frac * h;
        const double ve = std::pow(e, n) * v0, vo = std::abs(v + frac * (v1 - v));
        worst_speed = std::max(worst_speed, std::abs(vo - ve) / ve);
        worst_energy = std::max(worst_energy, std::abs(vo * vo - ve * ve) / (ve * ve));
        if (n == 1) first_duration = t_out - t_in;
        worst_duration = std::max(worst_duration, std::abs((t_out - t_in) - first_duration) / first_duration);
      }
      z = z1, v = v1, t += h, in = in1;
    }
    // Tolerances: RK4 at h = 1/4000 of the contact across the kinks of the law (at contact and
    // where the rate limit lets go) and the linear interpolation of the crossings: ~1e-6 expected.
    EXPECT_LT(worst_speed, 1e-5);
    EXPECT_LT(worst_energy, 2e-5);
    EXPECT_LT(worst_flight, 1e-5);
    EXPECT_LT(worst_duration, 1e-5);
    EXPECT_NEAR(first_duration, t_half_period, 1e-3 * t_half_period);
  }
}

TEST(TmdEndStops, EnergyBalanceClosesWithTheContactLosses) {
  // Reference: T + V (the contact's spring included) + everything the dampers dissipated (the
  // contact's dashpot included) is conserved after the impact. With an undamped spring and no
  // link damping the contacts are the only loss; with e = 1 there is none.
  struct Case {
    const char* model;
    double restitution, damping_ratio;
  };
  for (const Case c : {Case{"paper", 0.5, 0.0}, Case{"paper", 1.0, 0.0}, Case{"paper", 0.6, 0.1}, Case{"exact", 0.5, 0.0},
                       Case{"exact", 1.0, 0.0}}) {
    SCOPED_TRACE(std::string(c.model) + " e = " + std::to_string(c.restitution) + " zeta = " + std::to_string(c.damping_ratio));
    Scenario s = stops_scenario(c.model, 0.02, c.restitution, 2.0);
    s.absorber.design.point.frequency_ratio = 1.0;
    s.absorber.design.point.damping_ratio = c.damping_ratio;
    s.simulation.rtol = 1e-10;
    const Model model = build_model(s);
    const SimulationResult r = stops_run(model, false, true);
    ASSERT_TRUE(r.ok) << r.failure;
    const EnergyBalance& b = r.energy;
    const double input = b.after_impact_J - b.before_impact_J;
    ASSERT_GT(input, 0.0);
    EXPECT_GT(r.metrics.max_abs_beta_rad, 0.02);  // it reached the stops
    EXPECT_NEAR(b.initial_J + input, b.final_J + b.dissipated_J, 1e-6 * input);
    EXPECT_NEAR(b.absorber_dissipated_J, b.dissipated_J, 1e-9 * input);  // no link damping: all the absorber's
    if (c.restitution == 1.0 && c.damping_ratio == 0.0) {
      EXPECT_NEAR(b.dissipated_J, 0.0, 1e-12 * input);
    } else if (c.damping_ratio == 0.0) {
      EXPECT_GT(b.dissipated_J, 0.05 * input);  // the contacts took it
    }
  }
}

// Every number of two runs, to the bit.
void expect_identical(const SimulationResult& a, const SimulationResult& b) {
  EXPECT_EQ(metrics_json(a.metrics), metrics_json(b.metrics));
  EXPECT_EQ(a.metrics.peak_endpoint_deflection_m, b.metrics.peak_endpoint_deflection_m);
  EXPECT_EQ(a.metrics.attenuation.time_s, b.metrics.attenuation.time_s);
  EXPECT_EQ(a.metrics.max_abs_beta_rad, b.metrics.max_abs_beta_rad);
  EXPECT_EQ(a.metrics.decay_integral_m2_s, b.metrics.decay_integral_m2_s);
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
  EXPECT_EQ(a.energy.final_J, b.energy.final_J);
  EXPECT_EQ(a.energy.dissipated_J, b.energy.dissipated_J);
  EXPECT_EQ(a.energy.absorber_dissipated_J, b.energy.absorber_dissipated_J);
  EXPECT_EQ(a.response.t_s, b.response.t_s);
  EXPECT_EQ(a.response.endpoint_deflection_m, b.response.endpoint_deflection_m);
  EXPECT_EQ(a.response.phi1_m, b.response.phi1_m);
  EXPECT_EQ(a.response.beta_rad, b.response.beta_rad);
  EXPECT_EQ(a.response.phi1_rate_m_s, b.response.phi1_rate_m_s);
  EXPECT_EQ(a.response.beta_rate_rad_s, b.response.beta_rate_rad_s);
  EXPECT_EQ(a.response.dissipated_energy_J, b.response.dissipated_energy_J);
}

TEST(TmdEndStops, WithAGapBeyondItsFreeTravelItIsThePlainTmdToTheBit) {
  // Both models, the SUNDIALS driver and the ensemble's lanes, the Sec 8 motion on.
  struct Case {
    const char* model;
    IntegratorKind integrator;
  };
  for (const Case c : {Case{"paper", IntegratorKind::Verner98}, Case{"exact", IntegratorKind::Verner98},
                       Case{"exact", IntegratorKind::EnsembleVerner98}, Case{"paper", IntegratorKind::EnsembleVerner98}}) {
    SCOPED_TRACE(std::string(c.model) + " " + to_string(c.integrator));
    Scenario st = stops_scenario(c.model, 1.0, 0.5, 4.0);
    st.motion = MotionKind::Sec8;
    st.simulation.integrator = c.integrator;
    Scenario tmd = st;
    tmd.absorber.design.family = AbsorberFamily::Tmd;
    const Model tmd_model = build_model(tmd);
    const SimulationResult plain = stops_run(tmd_model, true, true);
    ASSERT_TRUE(plain.ok) << plain.failure;
    const double travel = plain.metrics.max_abs_beta_rad;
    ASSERT_GT(travel, 0.05);
    ASSERT_LT(travel, 1.0);  // the gap is beyond the free travel: never reached
    const Model stops_model = build_model(st);
    const SimulationResult a = stops_run(stops_model, true, true);
    ASSERT_TRUE(a.ok) << a.failure;
    EXPECT_EQ(a.point_absorber->k_N_per_m, plain.point_absorber->k_N_per_m);
    expect_identical(a, plain);
    // A gap inside the free travel does change the run (so the comparison above can fail).
    st.absorber.design.point.own.set("gap_m", 0.5 * travel);
    const Model near = build_model(st);
    const SimulationResult b = stops_run(near, false, false);
    ASSERT_TRUE(b.ok) << b.failure;
    EXPECT_LT(b.metrics.max_abs_beta_rad, 0.9 * travel);
    EXPECT_GT(b.metrics.max_abs_beta_rad, 0.5 * travel);  // past the gap, by the contact's compliance
  }
}

TEST(TmdEndStops, ScenarioJsonRoundTripsAndBadInputNamesPointerValueAndRule) {
  json j = to_json(default_scenario());
  j["model"] = "paper";
  j["absorber"] = {{"family", "tmd-end-stops"}, {"m_kg", 0.08},         {"r_m", 0.9},
                   {"gap_m", 0.03},            {"restitution", 0.7}, {"stop_stiffness_N_per_m", 5e4}};
  const Scenario s = parse_scenario(j);
  const PointAbsorberDesign& p = s.absorber.design.point;
  EXPECT_EQ(s.absorber.design.family, end_stops().id());
  EXPECT_EQ(p.own.get("gap_m").value_or(0.0), 0.03);
  EXPECT_EQ(p.own.get("restitution").value_or(0.0), 0.7);
  EXPECT_EQ(p.own.get("stop_stiffness_N_per_m").value_or(0.0), 5e4);
  const Scenario back = parse_scenario(to_json(s));
  EXPECT_EQ(to_json(back), to_json(s));
  EXPECT_EQ(back.absorber.design.point.own.get("gap_m"), p.own.get("gap_m"));
  // The constants carry the given stiffness, and the plain TMD's keys do not know the stops.
  const Model model = build_model(s);
  EXPECT_EQ(point_absorber_constants(model, *model.default_design()).stop_stiffness_N_per_m, 5e4);
  // --set reaches the stops.
  Scenario so = s;
  apply_override(so, "gap_m=0.01");
  EXPECT_EQ(so.absorber.design.point.own.get("gap_m").value_or(0.0), 0.01);

  auto error_of = [&](const char* key, const json& value) {
    json b = j;
    b["absorber"][key] = value;
    try {
      parse_scenario(b);
    } catch (const InputError& e) {
      return std::array<std::string, 3>{e.where(), e.value(), e.rule()};
    }
    return std::array<std::string, 3>{"no error", "", ""};
  };
  EXPECT_EQ(error_of("gap_m", -0.01), (std::array<std::string, 3>{"/absorber/gap_m", "-0.01", "must be > 0"}));
  EXPECT_EQ(error_of("gap_m", 0.0), (std::array<std::string, 3>{"/absorber/gap_m", "0", "must be > 0"}));
  EXPECT_EQ(error_of("restitution", 1.5), (std::array<std::string, 3>{"/absorber/restitution", "1.5", "must be in (0, 1]"}));
  EXPECT_EQ(error_of("restitution", 0.0), (std::array<std::string, 3>{"/absorber/restitution", "0", "must be in (0, 1]"}));
  EXPECT_EQ(error_of("stop_stiffness_N_per_m", -1.0)[0], "/absorber/stop_stiffness_N_per_m");
  EXPECT_EQ(error_of("gap_m", "wide")[2], "must be a number");
  // The stops are not the plain TMD's keys.
  json t = j;
  t["absorber"]["family"] = "tmd";
  EXPECT_THROW(parse_scenario(t), InputError);
  // --set with a bad value names the flag.
  try {
    Scenario sb = s;
    apply_override(sb, "restitution=2");
    FAIL() << "restitution 2 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "--set restitution");
    EXPECT_EQ(e.rule(), "must be in (0, 1]");
  }

  // The command line: exit status 2 and the pointer, value and rule in the message.
  const fs::path d = temp_dir("end-stops");
  json bad = j;
  bad["absorber"]["gap_m"] = -0.02;
  const std::string file = write(d, "bad.json", bad.dump());
  expect_bad("--scenario " + file, "/absorber/gap_m = -0.02: must be > 0");
  fs::remove_all(d);
}


// The stops live in the design's own data: fixed size, so a built design still travels as its
// bytes (absorber-compare's sweep descriptions); a copy of the bytes reads back every value exactly.
TEST(TmdEndStops, OwnDesignDataSurvivesACopyOfTheDesignsBytesAndRefusesOverflow) {
  static_assert(std::is_trivially_copyable_v<AbsorberDesign>);
  AbsorberDesign d;
  d.point.own.set("gap_m", 0.0123);
  d.point.own.set("restitution", 0.61);
  d.point.own.set("gap_m", 0.0125);  // set again: replaced, not added
  EXPECT_EQ(d.point.own.count, 2u);
  unsigned char bytes[sizeof(AbsorberDesign)];
  std::memcpy(bytes, &d, sizeof d);
  AbsorberDesign back;
  std::memcpy(&back, bytes, sizeof back);
  EXPECT_EQ(back.point.own.get("gap_m").value_or(0.0), 0.0125);
  EXPECT_EQ(back.point.own.get("restitution").value_or(0.0), 0.61);
  EXPECT_FALSE(back.point.own.get("stop_stiffness_N_per_m").has_value());
  // Capacity and name length are a family's bug, refused loudly.
  AbsorberDesign full;
  for (std::size_t i = 0; i < PointAbsorberDesign::OwnValues::kCapacity; ++i) full.point.own.set(std::string("v").append(std::to_string(i)), 1.0);
  EXPECT_THROW(full.point.own.set("one_more", 1.0), std::length_error);
  EXPECT_THROW(d.point.own.set(std::string(PointAbsorberDesign::OwnValues::kNameLength + 1, 'x'), 1.0), std::length_error);
}

}  // namespace
}  // namespace absorber
