#pragma once
// The point absorbers (tmd, nes): their classical tunings and the constants a design
// resolves to on a given arm. The rod's constants are in coefficients.hpp.
#include <cmath>
#include <optional>
#include <string>

#include "absorber/model/coefficients.hpp"
#include "absorber/model/model.hpp"

namespace absorber {

// A TMD tuning: its frequency over the primary's, and its damping ratio (of its own frequency).
struct TmdTuning {
  double frequency_ratio = 1.0;
  double damping_ratio = 0.0;
};
// Den Hartog (1956): harmonic force on an undamped primary, mass ratio mu:
//   f = 1 / (1 + mu), zeta = sqrt(3 mu / (8 (1 + mu)^3)).
TmdTuning den_hartog_tuning(double mu);
// Warburton (1982): impulse (white-noise force) on an undamped primary, minimum of the integral of
// the primary's x^2: f = sqrt(1 + mu/2) / (1 + mu), zeta = sqrt(mu (1 + 3 mu/4) / (4 (1 + mu)(1 + mu/2))).
TmdTuning warburton_tuning(double mu);

// What a point design resolves to on this model's arm: the link mode (without the absorber) is
// the primary, m11 = B2 + m_tip u1(l2)^2 and omega_phi = sqrt(k11 / m11); mu = m u1(r)^2 / m11 is
// the effective mass ratio seen by that mode.
struct PointAbsorberConstants {
  AbsorberFamily family = AbsorberFamily::Tmd;
  double m_kg = 0.0, r_m = 0.0, u1r = 0.0;
  double primary_mass_kg = 0.0, primary_omega_rad_s = 0.0;  // m11 and omega_phi of the arm alone
  double mu = 0.0;
  std::string tuning;  // "warburton" (default), "frequency_ratio", "explicit" (k, c given), "nes"
  double frequency_ratio = 0.0, damping_ratio = 0.0;  // TMD (given or derived from k and c)
  double k_N_per_m = 0.0, c_N_s_per_m = 0.0;          // TMD spring; damper of both
  double k3_N_per_m3 = 0.0;                           // NES
  double omega_absorber_rad_s = 0.0;                  // TMD: sqrt(k / m); NES: 0 (no linear frequency)
  TmdTuning warburton, den_hartog;                    // the classical tunings at this mu, for reference
  // End stops (any point family may set them; default: none, an infinite gap the kernel never
  // reaches): once |z| > stop_gap_m, a spring on the penetration delta and a dashpot whose rate is
  // limited to +-stop_rate_limit_1_per_s delta (so the force starts and ends at 0; docs/architecture.md).
  double stop_gap_m = HUGE_VAL;
  double stop_stiffness_N_per_m = 0.0, stop_damping_N_s_per_m = 0.0, stop_rate_limit_1_per_s = 0.0;
  double stop_restitution = 1.0;  // what stop_damping_N_s_per_m was derived from (reported)
};
PointAbsorberConstants point_absorber_constants(const Model& model, const AbsorberDesign& design);
// The same from the arm's own coefficients (compute_coefficients(model, std::nullopt)), at hand in the kernel.
PointAbsorberConstants point_absorber_constants(const Model& model, const AbsorberDesign& design, const Coefficients& arm);
// Any design's constants for the point-mass kernel, resolved by its family: nullopt for a family
// of another kernel (the rod). What the kernel asks instead of testing the family.
std::optional<PointAbsorberConstants> point_constants_of(const Model& model, const AbsorberDesign& design);
std::optional<PointAbsorberConstants> point_constants_of(const Model& model, const AbsorberDesign& design, const Coefficients& arm);
// Whether the design is simulated by the rod's equations (eqs 25-26), asked of its family.
bool has_rod_kernel(const AbsorberDesign& design);

}  // namespace absorber
