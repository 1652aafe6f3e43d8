#pragma once
// First bending mode of link 2 (clamped at joint 2, free end with a point tip mass),
// normalised so that u1(l2) = 1: then phi1 is the tip deflection in metres (docs/model.md).
#include <string>

namespace absorber {

enum class ModeShapeKind {
  TipMass,     // exact first clamped-free mode with the tip mass (default)
  Cantilever,  // plain cantilever shape (mu = 0) used as an assumed mode
};

std::string to_string(ModeShapeKind kind);

// First root beta*L of 1 + cos(bL) cosh(bL) + mu bL (cos(bL) sinh(bL) - sin(bL) cosh(bL)) = 0,
// mu = tip mass / beam mass. mu = 0 gives 1.8751040687...
double first_tip_mass_eigenvalue(double mu);

// The n-th root (n = 1, 2, ...): mu = 0 gives 1.875104, 4.694091, 7.854757, ...
double tip_mass_eigenvalue(double mu, int n);

// Frequency-equation residual, exposed so tests can check a root independently.
double tip_mass_frequency_equation(double lambda, double mu);

class ModeShape {
 public:
  // length_m: beam length; mu: tip-mass ratio used for the *shape* (0 for Cantilever);
  // index: which mode (1 = the first).
  ModeShape(ModeShapeKind kind, double length_m, double mu, int index = 1);

  ModeShapeKind kind() const { return kind_; }
  double length_m() const { return length_; }
  double lambda() const { return lambda_; }      // beta*L of the shape
  double mu_of_shape() const { return mu_; }

  double u(double x) const;    // deflection shape, u(L) = 1
  double du(double x) const;   // slope, 1/m
  double d2u(double x) const;  // curvature, 1/m^2
  double d3u(double x) const;  // third derivative, 1/m^3 (boundary checks)

 private:
  ModeShapeKind kind_;
  double length_, mu_, lambda_, k_, s_, scale_;
};

}  // namespace absorber
