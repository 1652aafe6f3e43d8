#pragma once
// The equations of one model for the kernel's drivers (simulate.cpp on SUNDIALS, ensemble/ over
// SIMD lanes): the paper's eqs (25)-(26), the point absorbers on the link's mode, the exact model
// with prescribed or free joints, and the first-order right-hand side y' = f(t, y) over them.
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "absorber/dynamics/simulate.hpp"
#include "absorber/model/absorber_family.hpp"
#include "absorber/model/motion.hpp"
#include "core/fast_trig.hpp"
#include "dynamics/end_stops.hpp"
#include "dynamics/exact_model.hpp"
#include "dynamics/floating_frame.hpp"
#include "dynamics/paper_kernel.hpp"
#include "dynamics/small_nvector.hpp"

namespace absorber::detail {

constexpr int kMaxState = 2 * (ExactArm::kMaxModes + 3);
static_assert(kMaxState <= kMaxSmallState);
constexpr int kMaxStateWithEnergy = kMaxState + 2;  // + dissipated by all dampers, by the absorber's

// The equations of one model. The state is (eta, eta_dot) with eta = (phi_1..phi_N, beta).
class Dynamics {
 public:
  virtual ~Dynamics() = default;
  virtual int dofs() const = 0;
  virtual bool accelerations(double t, const double* eta, const double* eta_dot, double* eta_ddot, std::string* error) = 0;
  virtual double tip(const double* eta) const = 0;
  virtual double tip_rate(const double* eta, const double* eta_dot) const = 0;
  virtual double energy(const double* eta, const double* eta_dot) const = 0;  // joints at rest
  virtual double tip_amplitude_for_energy(double e) const = 0;
  virtual ImpactOutcome impact(const JointState& j, const double* eta, double* eta_dot) = 0;
  virtual void start_pulse(double force_N) = 0;  // 0 switches it off
  // Power dissipated by the dampers, >= 0 (SimulateOptions::track_energy).
  virtual double dissipated_power(const double* eta, const double* eta_dot) const = 0;
  // The absorber's own damper (on the last coordinate, whose rate leads the rates' end).
  virtual double absorber_damping() const = 0;
  // The power the absorber alone dissipates: its damper's, and its end stops' where it has them.
  virtual double absorber_dissipated_power(const double* eta, const double* eta_dot) const {
    (void)eta;
    return absorber_damping() * eta_dot[dofs() - 1] * eta_dot[dofs() - 1];
  }
  virtual int joints() const { return 0; }        // joint angles leading the state (free joints)
  // The exact model with prescribed joints: its arm's numbers, for the ensemble's SIMD lanes
  // (nullptr for the other models: the paper model's lanes have paper_numbers(), the rest call
  // accelerations() one by one).
  virtual const FloatingFrameArm* prescribed_arm() const { return nullptr; }
  virtual double pulse_force_N() const { return 0.0; }
  // The paper model: its numbers in paper_kernel.hpp's fields (nullptr for the other models), and
  // whether it has the rod, for the ensemble's SIMD lanes.
  virtual const double* paper_numbers() const { return nullptr; }
  virtual bool paper_absorber() const { return false; }
  double omega_phi = 1.0, omega_beta = 1.0, k22 = 0.0;
};

// What the modal models share (the paper's rod and the point absorbers on the link's one mode):
// the endpoint u1(l2) phi, the energy bound, and the pulse's generalised force on phi.
class ModalLinkDynamics : public Dynamics {
 public:
  ModalLinkDynamics(const Model& m, const Coefficients& c) : model_(m), c_(c) {}
  int dofs() const override { return 2; }
  double tip(const double* eta) const override { return c_.u1_tip * eta[0]; }
  double tip_rate(const double*, const double* eta_dot) const override { return c_.u1_tip * eta_dot[0]; }
  // V >= 1/2 k11 phi^2: the endpoint amplitude energy e can give.
  double tip_amplitude_for_energy(double e) const override {
    return c_.u1_tip * std::sqrt(2.0 * std::max(e, 0.0) / c_.k11_N_per_m);
  }
  void start_pulse(double force_N) override {
    const ImpactSettings& im = model_.scenario().impact;
    pulse_force_ = force_N;
    pulse_u_ = model_.mode().u(model_.impact_position_m());
    pulse_B1_ = model_.B1(model_.impact_position_m());
    dir_x_ = im.direction_x2;
    dir_y_ = im.direction_y2;
  }

 protected:
  // The pulse force's work on phi (y2 through u1(xp), x2 through the foreshortening B1(xp) phi).
  void add_pulse(double phi, double* f1) const {
    if (pulse_force_ != 0.0) *f1 += pulse_force_ * (dir_y_ * pulse_u_ - dir_x_ * pulse_B1_ * phi);
  }
  const Model& model_;
  const Coefficients& c_;
  double pulse_force_ = 0.0, pulse_u_ = 0.0, pulse_B1_ = 0.0, dir_x_ = 0.0, dir_y_ = 1.0;
};

// Eqs (25)-(26), f1 = f2 = 0, solved for (phi_ddot, beta_ddot) through the 2x2 mass matrix of
// the printed equations (the phi phi_ddot and beta beta_ddot terms are inertia, not forcing).
class PaperDynamics final : public ModalLinkDynamics {
 public:
  PaperDynamics(const Model& m, const Coefficients& c) : ModalLinkDynamics(m, c) {
    omega_phi = c.omega_phi_rad_s;
    omega_beta = c.has_absorber ? c.omega_beta_rad_s : 1.0;
    k22 = c.k22_N_m_per_rad;
    // Each field by its name (the array's order is paper_kernel.hpp's); the pulse's stay 0 until
    // start_pulse.
    using namespace paper;
    std::fill(numbers_, numbers_ + kFields, 0.0);
    const auto trig = [&](int f, const TrigCoefficient& b) {
      numbers_[f] = b.c0, numbers_[f + 1] = b.ccos, numbers_[f + 2] = b.csin;
    };
    numbers_[kC11] = c.c11_N_s_per_m, numbers_[kK11] = c.k11_N_per_m, numbers_[kM11] = c.m11_kg;
    numbers_[kC22] = c.c22_N_m_s_per_rad, numbers_[kK22] = c.k22_N_m_per_rad, numbers_[kM22] = c.m22_kg_m2;
    trig(kB1, c.b1), trig(kB6, c.b6), trig(kB9, c.b9), trig(kB10, c.b10);
    numbers_[kB2] = c.b2, numbers_[kB3] = c.b3, numbers_[kB4] = c.b4, numbers_[kB5] = c.b5;
    numbers_[kB7] = c.b7, numbers_[kB8] = c.b8, numbers_[kB11] = c.b11;
    numbers_[kDirY] = 1.0;
  }
  // The one templated source (paper_kernel.hpp) at T = double, on this design's numbers.
  bool accelerations(double t, const double* eta, const double* eta_dot, double* a, std::string* error) override {
    const JointState j = joint_motion(model_.scenario().motion, t);
    const ff::JointsT<double> jt{j.q1, j.q2, j.q1_rate, j.q2_rate, j.q1_acc, j.q2_acc};
    if (paper::accelerations<double>(c_.has_absorber, numbers_, jt, eta, eta_dot, a)) return true;
    std::ostringstream os;
    os << "mass matrix of eqs (25)-(26) singular at t = " << t << " s (phi1 = " << eta[0] << " m, beta = " << eta[1] << " rad)";
    *error = os.str();
    return false;
  }
  void start_pulse(double force_N) override {
    ModalLinkDynamics::start_pulse(force_N);
    numbers_[paper::kPulseForce] = pulse_force_;
    numbers_[paper::kPulseU] = pulse_u_;
    numbers_[paper::kPulseB1] = pulse_B1_;
    numbers_[paper::kDirX] = dir_x_;
    numbers_[paper::kDirY] = dir_y_;
  }
  const double* paper_numbers() const override { return numbers_; }
  bool paper_absorber() const override { return c_.has_absorber; }
  double pulse_force_N() const override { return pulse_force_; }
  double energy(const double* eta, const double* eta_dot) const override {
    return flexible_energy(c_, {eta[0], eta_dot[0], eta[1], eta_dot[1]});
  }
  ImpactOutcome impact(const JointState& j, const double* eta, double* eta_dot) override {
    FlexState x{eta[0], eta_dot[0], eta[1], eta_dot[1]};
    const ImpactOutcome out = apply_impact(model_, c_, j, x);
    eta_dot[0] = x.phi_rate_m_s;
    eta_dot[1] = x.beta_rate_rad_s;
    return out;
  }
  double dissipated_power(const double*, const double* eta_dot) const override {
    return c_.c11_N_s_per_m * eta_dot[0] * eta_dot[0] + c_.c22_N_m_s_per_rad * eta_dot[1] * eta_dot[1];
  }
  double absorber_damping() const override { return c_.has_absorber ? c_.c22_N_m_s_per_rad : 0.0; }

 private:
  // paper_kernel.hpp's fields (one lane): the coefficients, and the pulse's once it starts.
  double numbers_[paper::kFields];
};

// The end stops' numbers of a point design (end_stops.hpp; none: an infinite gap).
inline EndStops<double> end_stops_of(const PointAbsorberConstants& k) {
  return {k.stop_gap_m, k.stop_stiffness_N_per_m, k.stop_damping_N_s_per_m, k.stop_rate_limit_1_per_s};
}
// The stops' force alone (0 before the gap), for checks of the law. From -0, IEEE's additive
// identity (x + -0 = x for every x, signed zeros too): the law's own force, to the bit.
inline double end_stop_force(const PointAbsorberConstants& k, double z, double zd) {
  double f = -0.0;
  add_end_stop_force(end_stops_of(k), z, zd, &f);
  return f;
}

// A point absorber (tmd, nes) on the link's mode, a modal model. The state is
// (phi, z): w = u1(r) phi + z is the mass's displacement along y2 in link 2's frame, z its stroke
// on the spring. The mass's transverse acceleration there, to first order in w, is
//   a_w = w'' + g,  g = (r + l1 cos q2) q1'' + r q2'' + l1 sin q2 q1'^2 - (q1' + q2')^2 w
// (the frame's own acceleration, the same kinematics that give the rod's u1(r) terms of eqs 25-26).
// Lagrange: m a_w = s, the spring and damper force s = -(k z + k3 z^3 + c z'), and
// m11 phi'' = f1 - u1(r) s, with f1 the link's own terms of eq (25) (no rod). No matrix to invert.
class PointAbsorberDynamics final : public ModalLinkDynamics {
 public:
  PointAbsorberDynamics(const Model& m, const Coefficients& link, const PointAbsorberConstants& k)
      : ModalLinkDynamics(m, link), k_(k), stops_(end_stops_of(k)), l1_(m.scenario().arm.l1_m) {
    omega_phi = link.omega_phi_rad_s;
    omega_beta = k.omega_absorber_rad_s > 0.0 ? k.omega_absorber_rad_s : link.omega_phi_rad_s;
    k22 = 0.0;
  }
  bool accelerations(double t, const double* eta, const double* eta_dot, double* a, std::string*) override {
    const Coefficients& c = c_;
    const double phi = eta[0], z = eta[1], phid = eta_dot[0], zd = eta_dot[1];
    const JointState j = joint_motion(model_.scenario().motion, t);
    double sq, cq;
    sincos_fast(j.q2, &sq, &cq);
    const double qsum = j.q1_rate + j.q2_rate;
    double f1 = -c.c11_N_s_per_m * phid - c.k11_N_per_m * phi - c.b6.at(cq, sq) * j.q1_acc - c.b7 * j.q2_acc -
                c.b9.at(cq, sq) * j.q1_rate * j.q1_rate;
    add_pulse(phi, &f1);
    const double w = k_.u1r * phi + z;
    const double g = (k_.r_m + l1_ * cq) * j.q1_acc + k_.r_m * j.q2_acc + l1_ * sq * j.q1_rate * j.q1_rate - qsum * qsum * w;
    double s = -(k_.k_N_per_m * z + k_.k3_N_per_m3 * z * z * z + k_.c_N_s_per_m * zd);
    add_end_stop_force(stops_, z, zd, &s);
    a[0] = (f1 - k_.u1r * s) / c.m11_kg;
    a[1] = s / k_.m_kg - g - k_.u1r * a[0];
    return true;
  }
  double energy(const double* eta, const double* eta_dot) const override {
    const double phi = eta[0], z = eta[1], phid = eta_dot[0], wd = k_.u1r * eta_dot[0] + eta_dot[1];
    double e = 0.5 * c_.m11_kg * phid * phid + 0.5 * k_.m_kg * wd * wd + 0.5 * c_.k11_N_per_m * phi * phi +
               0.5 * k_.k_N_per_m * z * z + 0.25 * k_.k3_N_per_m3 * z * z * z * z;
    add_end_stop_energy(stops_, z, &e);
    return e;
  }
  // Joints held (eq 18's flexible rows): the impulse acts on the beam, so with M = [[m11 + m u1r^2,
  // m u1r], [m u1r, m]] and h = (h_phi, 0): dphi' = h_phi / m11, dz' = -u1r h_phi / m11, and the
  // mass's own velocity w' does not jump.
  ImpactOutcome impact(const JointState& j, const double* eta, double* eta_dot) override {
    const ImpactSettings& im = model_.scenario().impact;
    ImpactOutcome out;
    out.mode = im.mode;
    out.impulse_N_s = im.mass_kg * model_.impact_speed_m_s();
    const FlexState x{eta[0], eta_dot[0], 0.0, 0.0};
    out.h = out.impulse_N_s * impulse_partials(model_, j.q2, x);
    out.h(3) = 0.0;
    if (im.mode == ImpactMode::Pulse) return out;
    out.dphi_rate_m_s = out.h(2) / c_.m11_kg;
    out.dbeta_rate_rad_s = -k_.u1r * out.dphi_rate_m_s;  // the stroke's rate, m/s
    eta_dot[0] += out.dphi_rate_m_s;
    eta_dot[1] += out.dbeta_rate_rad_s;
    return out;
  }
  double dissipated_power(const double* eta, const double* eta_dot) const override {
    return plus_absorber_power(c_.c11_N_s_per_m * eta_dot[0] * eta_dot[0], eta, eta_dot);
  }
  double absorber_damping() const override { return k_.c_N_s_per_m; }
  double absorber_dissipated_power(const double* eta, const double* eta_dot) const override {
    return plus_absorber_power(-0.0, eta, eta_dot);
  }

 private:
  // p + the absorber's damper + its stops, summed in that order (the total's order). From p = -0,
  // IEEE's additive identity (x + -0 = x for every x, signed zeros too), it is the absorber's own.
  double plus_absorber_power(double p, const double* eta, const double* eta_dot) const {
    p += k_.c_N_s_per_m * eta_dot[1] * eta_dot[1];
    add_end_stop_power(stops_, eta[1], eta_dot[1], &p);
    return p;
  }
  PointAbsorberConstants k_;
  EndStops<double> stops_;
  double l1_;
};

// What both exact-kinematics models share: ExactArm (the impact and the oracle) and its fast
// invariants (FloatingFrameArm, the equations), the frequencies, the energy bound, the pulse.
class ExactArmDynamics : public Dynamics {
 public:
  ExactArmDynamics(const Model& m, const std::optional<AbsorberDesign>& d)
      : model_(m), arm_(m, d), fast_(arm_), stops_(end_stops_of(arm_.stops())) {
    omega_phi = arm_.omega_phi_rad_s();
    omega_beta = d ? arm_.omega_beta_rad_s() : 1.0;
    k22 = arm_.k22_N_m_per_rad();
  }
  double tip_amplitude_for_energy(double e) const override { return arm_.tip_amplitude_for_energy(e); }
  void start_pulse(double force_N) override { pulse_force_ = force_N; }
  // The balance closes with the joints at rest or free without torques; a prescribed motion's
  // work on the arm is not in it.
  double dissipated_power(const double* y, const double* y_dot) const override {
    Eigen::Map<const Eigen::VectorXd> v(y_dot + joints(), arm_.dofs());
    double p = v.dot(arm_.damping() * v);
    add_end_stop_power(stops_, y[dofs() - 1], y_dot[dofs() - 1], &p);
    return p;
  }
  double absorber_damping() const override { return arm_.has_absorber() ? arm_.damping()(arm_.dofs() - 1, arm_.dofs() - 1) : 0.0; }
  double absorber_dissipated_power(const double* y, const double* y_dot) const override {
    double p = Dynamics::absorber_dissipated_power(y, y_dot);
    add_end_stop_power(stops_, y[dofs() - 1], y_dot[dofs() - 1], &p);
    return p;
  }

 protected:
  const Model& model_;
  ExactArm arm_;
  FloatingFrameArm fast_;
  EndStops<double> stops_;  // the point absorber's (none: an infinite gap)
  double pulse_force_ = 0.0;
};

// The exact-kinematics model with prescribed joints: its equations from the inertia invariants
// (floating_frame.hpp); the impact, once per run, from ExactArm itself, the invariants' oracle.
class ExactDynamics final : public ExactArmDynamics {
 public:
  using ExactArmDynamics::ExactArmDynamics;
  int dofs() const override { return arm_.dofs(); }
  bool accelerations(double t, const double* eta, const double* eta_dot, double* a, std::string* error) override {
    return fast_.accelerations(joint_motion(model_.scenario().motion, t), eta, eta_dot, pulse_force_, a, error);
  }
  double tip(const double* eta) const override { return arm_.tip_deflection(eta); }
  double tip_rate(const double*, const double* eta_dot) const override { return arm_.tip_rate(eta_dot); }
  double energy(const double* eta, const double* eta_dot) const override { return fast_.energy(eta, eta_dot); }
  ImpactOutcome impact(const JointState& j, const double* eta, double* eta_dot) override {
    return arm_.apply_impact(j, eta, eta_dot);
  }
  const FloatingFrameArm* prescribed_arm() const override { return &fast_; }
  double pulse_force_N() const override { return pulse_force_; }
};

// The exact model with free joints: chi = (q1, q2, phi_1..phi_N, beta) all integrated, the joints
// driven by constant torques; the impact is the full eq (18). Equations from the invariants; the
// impact, once per run, from ExactArm.
class ExactFreeDynamics final : public ExactArmDynamics {
 public:
  using ExactArmDynamics::ExactArmDynamics;
  int dofs() const override { return arm_.dofs() + 2; }
  int joints() const override { return 2; }
  bool accelerations(double, const double* chi, const double* chi_dot, double* a, std::string* error) override {
    return fast_.free_accelerations(chi, chi_dot, model_.scenario().joint_torques_N_m, pulse_force_, a, error);
  }
  double tip(const double* chi) const override { return arm_.tip_deflection(chi + 2); }
  double tip_rate(const double*, const double* chi_dot) const override { return arm_.tip_rate(chi_dot + 2); }
  double energy(const double* chi, const double* chi_dot) const override { return fast_.free_energy(chi, chi_dot); }
  ImpactOutcome impact(const JointState&, const double* chi, double* chi_dot) override {
    const ImpactSettings& im = model_.scenario().impact;
    ImpactOutcome out;
    out.mode = im.mode;
    out.impulse_N_s = im.mass_kg * model_.impact_speed_m_s();
    out.h = out.impulse_N_s * arm_.impulse_partials(chi[0], chi[1], chi + 2);
    if (im.mode == ImpactMode::Pulse) return out;
    Eigen::VectorXd d = arm_.arm_mass_matrix(chi[0], chi[1], chi + 2).ldlt().solve(out.h);
    if (!arm_.has_absorber()) d(d.size() - 1) = 0.0;
    for (int i = 0; i < d.size(); ++i) chi_dot[i] += d(i);
    out.dq1_rate_rad_s = d(0);
    out.dq2_rate_rad_s = d(1);
    out.dphi_rate_m_s = arm_.tip_rate(d.data() + 2);
    out.dbeta_rate_rad_s = d(d.size() - 1);
    return out;
  }
};

// y' = f(t, y) with y = (eta, eta_dot), for the integrator driver.
inline bool rhs(void* dynamics, double t, const double* y, double* f, std::string* error) {
  auto& d = *static_cast<Dynamics*>(dynamics);
  const int n = d.dofs();
  for (int i = 0; i < n; ++i) f[i] = y[n + i];
  return d.accelerations(t, y, y + n, f + n, error);
}

// The same with two more states, the energy all dampers and the absorber's alone dissipate
// (SimulateOptions::track_energy).
inline bool rhs_with_energy(void* dynamics, double t, const double* y, double* f, std::string* error) {
  auto& d = *static_cast<Dynamics*>(dynamics);
  const int n = d.dofs();
  f[2 * n] = d.dissipated_power(y, y + n);
  f[2 * n + 1] = d.absorber_dissipated_power(y, y + n);
  return rhs(dynamics, t, y, f, error);
}


// The equations of the scenario's model for one design (simulate() and RightHandSide alike).
// A point design (tmd, nes) comes with the link's coefficients in c (no rod) and its constants.
std::unique_ptr<Dynamics> make_dynamics(const Model& model, const std::optional<AbsorberDesign>& design,
                                        const Coefficients& c, const std::optional<PointAbsorberConstants>& point);

}  // namespace absorber::detail
