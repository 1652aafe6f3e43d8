#pragma once
// The linear frequency response of the arm's tip to a harmonic force at the impact point, with and
// without an absorber: the model's own right-hand side linearised about rest (central
// differences, the joints held), the force entering as the impact does (the velocity jump of a
// unit impulse, M^-1 h of eq 18), |tip| over the bare arm's static tip deflection for the same
// force. For a TMD on an undamped link this is Den Hartog's problem: every damping's curve passes
// through the same two fixed points (tests/test_effective_damping.cpp checks them).
#include <array>
#include <string>
#include <vector>

#include "absorber/model/model.hpp"

namespace absorber {

struct FrequencyResponse {
  bool ok = false;
  std::string failure;
  double omega_primary_rad_s = 0.0;    // the bare arm's linear link frequency (the axis' unit)
  std::vector<double> frequency_ratio; // g = w / omega_primary
  std::vector<double> bare_arm;        // |tip| / static tip of the bare arm
  std::vector<double> with_absorber;   // the same with the design
};

// g: the frequency ratios to evaluate (> 0). The design must be a point absorber (its stroke the
// last coordinate) or the rod; the scenario's joint motion is replaced by joints held at rest.
FrequencyResponse tip_frequency_response(const Model& model, const AbsorberDesign& design, const std::vector<double>& g);

// Den Hartog's fixed points of a TMD of mass ratio mu (m u(r)^2 / M) tuned to f (its frequency
// over the primary's): the roots g of g^4 - 2 g^2 (1 + f^2 + mu f^2) / (2 + mu) + 2 f^2 / (2 + mu)
// = 0, and the amplitude every damping's curve has there, that of the locked system,
// 1 / |1 - g^2 (1 + mu)| (at f = 1 / (1 + mu) both sqrt(1 + 2 / mu)).
struct FixedPoint {
  double frequency_ratio = 0.0, amplitude = 0.0;
};
std::array<FixedPoint, 2> den_hartog_fixed_points(double mu, double f);

}  // namespace absorber
