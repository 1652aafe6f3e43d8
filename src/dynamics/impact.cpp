#include "absorber/dynamics/impact.hpp"

#include "absorber/model/absorber_family.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace absorber {

Eigen::Matrix2d flexible_mass_matrix(const Coefficients& c, const FlexState& x) {
  Eigen::Matrix2d m;
  m(0, 0) = c.m11_kg - c.b4 * x.phi_m;
  m(0, 1) = m(1, 0) = -c.b5 * x.beta_rad;
  m(1, 1) = c.has_absorber ? c.m22_kg_m2 : 1.0;  // no absorber: beta is a dummy coordinate
  return m;
}

Eigen::Vector2d flexible_momentum(const Coefficients& c, const FlexState& x) {
  return flexible_mass_matrix(c, x) * Eigen::Vector2d(x.phi_rate_m_s, x.beta_rate_rad_s);
}

double flexible_energy(const Coefficients& c, const FlexState& x) {
  const Eigen::Vector2d v(x.phi_rate_m_s, c.has_absorber ? x.beta_rate_rad_s : 0.0);
  return 0.5 * v.dot(flexible_mass_matrix(c, x) * v) + 0.5 * c.k11_N_per_m * x.phi_m * x.phi_m +
         0.5 * c.k22_N_m_per_rad * x.beta_rad * x.beta_rad;
}

Eigen::Matrix4d arm_mass_matrix(const Model& model, const Coefficients& c, double q2, const FlexState& x) {
  const ArmParameters& a = model.scenario().arm;
  const double cq = std::cos(q2), sq = std::sin(q2), l1 = a.l1_m, l2 = a.l2_m;
  const double m1 = a.link1_mass_kg(), rho2 = a.mass_per_length_kg_m(), mB = a.tip_mass_kg;
  // Rigid arm about joint 2 in the link-2 frame: beam, tip mass, absorber rod (along y2 at beta = 0).
  double mass2 = rho2 * l2 + mB;
  double Sx = rho2 * l2 * l2 / 2.0 + mB * l2, Sy = 0.0;
  double J2 = rho2 * l2 * l2 * l2 / 3.0 + mB * l2 * l2;
  if (c.has_absorber) {
    const AbsorberDesign& d = c.design;
    mass2 += d.m3_kg;
    Sx += d.m3_kg * d.r_m;
    Sy += d.m3_kg * d.rc3_m;
    J2 += d.m3_kg * (d.r_m * d.r_m + d.rc3_m * d.rc3_m) + c.Izz3_kg_m2;
  }
  const double J1 = m1 * l1 * l1 / 3.0 + m1 * a.s1_m * a.s1_m / 12.0;
  const double cross = l1 * (Sx * cq - Sy * sq);

  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M(0, 0) = J1 + J2 + mass2 * l1 * l1 + 2.0 * cross;
  M(0, 1) = M(1, 0) = J2 + cross;
  M(1, 1) = J2;
  // Rows of eqs (25)-(26): coefficients of q1_ddot, q2_ddot once moved to the left-hand side.
  M(2, 0) = M(0, 2) = c.b6.at(cq, sq) - c.b1.at(cq, sq) * x.phi_m;
  M(2, 1) = M(1, 2) = c.b7 - c.b2 * x.phi_m;
  M.block<2, 2>(2, 2) = flexible_mass_matrix(c, x);
  if (c.has_absorber) {
    M(3, 0) = M(0, 3) = -c.b10.at(cq, sq) * x.beta_rad;
    M(3, 1) = M(1, 3) = -c.b11 * x.beta_rad;
  }
  return M;
}

Eigen::Vector4d impulse_partials(const Model& model, double q2, const FlexState& x) {
  const ImpactSettings& im = model.scenario().impact;
  const double l1 = model.scenario().arm.l1_m;
  const double xp = model.impact_position_m();
  const double delta = model.mode().u(xp) * x.phi_m;          // eq (20)
  const double axial = -0.5 * model.B1(xp) * x.phi_m * x.phi_m;  // eq (23)
  const double dx = im.direction_x2, dy = im.direction_y2;
  Eigen::Vector4d h;
  // Partial velocities of P in the link-2 frame, dotted with the impulse direction.
  h(0) = dx * (l1 * std::sin(q2) - delta) + dy * (l1 * std::cos(q2) + xp + axial);
  h(1) = dx * (-delta) + dy * (xp + axial);
  h(2) = dx * (-model.B1(xp) * x.phi_m) + dy * model.mode().u(xp);
  // P is on the beam, or on the rod's joint housing when |xp - r| < b2 / 2: the housing is fixed
  // to the beam there, so (to first order in its width) P moves as the beam's point xp does and
  // the impulse enters the beam at xp. The rod is reached only through its joint (the mass
  // matrix's coupling), never struck on its body, so beta has no partial velocity.
  h(3) = 0.0;
  return h;
}

ImpactOutcome apply_impact(const Model& model, const Coefficients& c, const JointState& joints, FlexState& x) {
  const ImpactSettings& im = model.scenario().impact;
  ImpactOutcome out;
  out.mode = im.mode;
  out.impulse_N_s = im.mass_kg * model.impact_speed_m_s();  // eqs (14)-(15)
  out.h = out.impulse_N_s * impulse_partials(model, joints.q2, x);
  if (im.mode == ImpactMode::Pulse) return out;

  Eigen::Vector2d dflex;
  if (im.mode == ImpactMode::JointsLocked) {
    // Joints held: eq (18) reduces to M dphi_dot = h_II (the flexible rows only).
    dflex = flexible_mass_matrix(c, x).ldlt().solve(out.h.tail<2>());
  } else {
    const Eigen::Vector4d dchi = arm_mass_matrix(model, c, joints.q2, x).ldlt().solve(out.h);
    out.dq1_rate_rad_s = dchi(0);
    out.dq2_rate_rad_s = dchi(1);
    dflex = dchi.tail<2>();
  }
  if (!c.has_absorber) dflex(1) = 0.0;
  out.dphi_rate_m_s = dflex(0);
  out.dbeta_rate_rad_s = dflex(1);
  x.phi_rate_m_s += dflex(0);
  x.beta_rate_rad_s += dflex(1);
  return out;
}

bool strikes_joint_housing(double impact_position_m, const AbsorberDesign& d, const ArmParameters& arm) {
  return has_rod_kernel(d) && std::abs(impact_position_m - d.r_m) < 0.5 * arm.b2_m;
}

std::optional<std::pair<double, double>> joint_housing_footprint_m(const AbsorberDesign& d, const ArmParameters& arm) {
  if (!has_rod_kernel(d)) return std::nullopt;
  return std::make_pair(d.r_m - 0.5 * arm.b2_m, d.r_m + 0.5 * arm.b2_m);
}

bool impact_on_joint_housing(const Model& model, const AbsorberDesign& d) {
  return model.scenario().impact.enabled && strikes_joint_housing(model.impact_position_m(), d, model.scenario().arm);
}

namespace {
constexpr double kPi = 3.14159265358979323846;

std::string given_key(const ImpactSettings& im) {
  if (im.target_peak_m) return "target_peak_m";
  if (im.impulse_N_s) return "impulse_N_s";
  if (im.peak_force_N) return "peak_force_N";
  if (im.initial_tip_deflection_m) return "initial_tip_deflection_m";
  return "speed_m_s";
}
}  // namespace

double half_sine_residual_factor(double d, double T) {
  const double r = 2.0 * d / T;
  if (std::abs(r - 1.0) < 1e-6) return kPi / 4.0;  // the removable singularity at d = T/2
  return std::abs(std::cos(kPi * d / T)) / std::abs(1.0 - r * r);
}

double rectangular_residual_factor(double d, double T) {
  const double x = kPi * d / T;
  return x == 0.0 ? 1.0 : std::abs(std::sin(x)) / x;
}

ImpactEquivalents impact_equivalents(const Model& model) {
  const ImpactSettings& im = model.scenario().impact;
  const ModeIntegrals& I = model.integrals();
  ImpactEquivalents e;
  e.enabled = im.enabled;
  e.given = given_key(im);
  e.impulse_N_s = im.enabled ? im.mass_kg * model.impact_speed_m_s() : 0.0;  // as the dynamics apply it
  e.position_m = model.impact_position_m();
  e.impactor_mass_kg = im.mass_kg;
  e.impactor_speed_m_s = im.enabled ? model.impact_speed_m_s() : 0.0;
  e.tool_speed_m_s = e.impulse_N_s / e.tool_mass_kg;
  const double m11 = I.B2_kg + model.scenario().arm.tip_mass_kg * I.u1_tip * I.u1_tip;
  const double omega = std::sqrt(I.k11_N_per_m / m11);
  e.first_period_s = 2.0 * kPi / omega;
  e.tip_velocity_jump_m_s = e.impulse_N_s * im.direction_y2 * model.mode().u(e.position_m) * I.u1_tip / m11;
  e.tip_deflection_m = std::abs(e.tip_velocity_jump_m_s) / omega;
  if (im.mode == ImpactMode::Pulse) {
    e.pulse_shape = "rectangle";
    e.pulse_duration_s = im.pulse_duration_s;
    e.peak_force_N = e.impulse_N_s / im.pulse_duration_s;
    e.pulse_residual_factor = rectangular_residual_factor(im.pulse_duration_s, e.first_period_s);
  } else if (im.peak_force_N) {
    e.pulse_shape = "half-sine";
    e.pulse_duration_s = im.pulse_duration_s;
    e.peak_force_N = *im.peak_force_N;
    e.pulse_residual_factor = half_sine_residual_factor(im.pulse_duration_s, e.first_period_s);
  }
  return e;
}

nlohmann::json impact_equivalents_json(const ImpactEquivalents& e) {
  nlohmann::json j = {{"enabled", e.enabled},
                      {"given_as", e.given},
                      {"impulse_N_s", e.impulse_N_s},
                      {"position_m", e.position_m},
                      {"impactor_mass_kg", e.impactor_mass_kg},
                      {"impactor_speed_m_s", e.impactor_speed_m_s},
                      {"tool_mass_kg", e.tool_mass_kg},
                      {"tool_speed_m_s", e.tool_speed_m_s},
                      {"bare_arm_tip_velocity_jump_m_s", e.tip_velocity_jump_m_s},
                      {"bare_arm_tip_deflection_m", e.tip_deflection_m},
                      {"bare_arm_first_period_s", e.first_period_s}};
  if (e.pulse_shape) {
    j["pulse"] = {{"shape", *e.pulse_shape},
                  {"peak_force_N", *e.peak_force_N},
                  {"duration_s", *e.pulse_duration_s},
                  {"residual_factor_vs_impulse", *e.pulse_residual_factor}};
  }
  return j;
}

std::string impact_sentence(const ImpactEquivalents& e) {
  if (!e.enabled) return "no impact";
  std::ostringstream os;
  os << std::setprecision(3) << "an impulse of " << e.impulse_N_s << " N s at x2 = " << e.position_m << " m ("
     << e.impactor_mass_kg << " kg at " << e.impactor_speed_m_s << " m/s, or a " << e.tool_mass_kg << " kg tool at "
     << e.tool_speed_m_s << " m/s); the bare arm's tip jumps to " << std::abs(e.tip_velocity_jump_m_s)
     << " m/s, a first-mode amplitude of " << e.tip_deflection_m << " m (period " << 1e3 * e.first_period_s << " ms)";
  if (e.pulse_shape)
    os << "; as a " << *e.pulse_shape << " pulse of " << *e.peak_force_N << " N over " << 1e3 * *e.pulse_duration_s
       << " ms it leaves " << *e.pulse_residual_factor << " of the impulse's first-mode amplitude";
  return os.str();
}

}  // namespace absorber
