#include "absorber/dynamics/simulate.hpp"

#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>

#include "absorber/core/error.hpp"
#include "absorber/model/absorber_family.hpp"
#include "dynamics/exact_model.hpp"
#include "absorber/model/motion.hpp"
#include "core/fast_trig.hpp"
#include "dynamics/floating_frame.hpp"
#include "dynamics/integrator.hpp"
#include "dynamics/phases.hpp"
#include "dynamics/small_nvector.hpp"

namespace absorber {

namespace {

constexpr int kMaxState = 2 * (ExactArm::kMaxModes + 3);
static_assert(kMaxState <= detail::kMaxSmallState);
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
  virtual int joints() const { return 0; }        // joint angles leading the state (free joints)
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

 private:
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
  }
  bool accelerations(double t, const double* eta, const double* eta_dot, double* a, std::string* error) override {
    const Coefficients& c = c_;
    const double phi = eta[0], beta = eta[1], phid = eta_dot[0], betad = eta_dot[1];
    const JointState j = joint_motion(model_.scenario().motion, t);
    double sq, cq;
    detail::sincos_fast(j.q2, &sq, &cq);
    const double qsum = j.q1_rate + j.q2_rate;
    double f1 = -c.c11_N_s_per_m * phid - (c.k11_N_per_m - c.b1.at(cq, sq) * j.q1_acc - c.b2 * j.q2_acc) * phi +
                c.b3 * phid * phid + c.b5 * betad * betad - c.b6.at(cq, sq) * j.q1_acc - c.b7 * j.q2_acc +
                c.b8 * qsum * qsum - c.b9.at(cq, sq) * j.q1_rate * j.q1_rate;
    add_pulse(phi, &f1);
    if (!c.has_absorber) {
      a[0] = f1 / c.m11_kg;
      a[1] = 0.0;
      return true;
    }
    const double f2 =
        -c.c22_N_m_s_per_rad * betad - (c.k22_N_m_per_rad - c.b10.at(cq, sq) * j.q1_acc - c.b11 * j.q2_acc) * beta;
    const double m11 = c.m11_kg - c.b4 * phi, m12 = -c.b5 * beta, m22 = c.m22_kg_m2;
    const double det = m11 * m22 - m12 * m12;
    if (!(det > 1e-12 * std::abs(m11 * m22))) {
      std::ostringstream os;
      os << "mass matrix of eqs (25)-(26) singular at t = " << t << " s (phi1 = " << phi << " m, beta = " << beta << " rad)";
      *error = os.str();
      return false;
    }
    a[0] = (m22 * f1 - m12 * f2) / det;
    a[1] = (m11 * f2 - m12 * f1) / det;
    return true;
  }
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
};

// A point absorber (tmd, nes) on the link's mode, the modal model of issue 14. The state is
// (phi, z): w = u1(r) phi + z is the mass's displacement along y2 in link 2's frame, z its stroke
// on the spring. The mass's transverse acceleration there, to first order in w, is
//   a_w = w'' + g,  g = (r + l1 cos q2) q1'' + r q2'' + l1 sin q2 q1'^2 - (q1' + q2')^2 w
// (the frame's own acceleration, the same kinematics that give the rod's u1(r) terms of eqs 25-26).
// Lagrange: m a_w = s, the spring and damper force s = -(k z + k3 z^3 + c z'), and
// m11 phi'' = f1 - u1(r) s, with f1 the link's own terms of eq (25) (no rod). No matrix to invert.
class PointAbsorberDynamics final : public ModalLinkDynamics {
 public:
  PointAbsorberDynamics(const Model& m, const Coefficients& link, const PointAbsorberConstants& k)
      : ModalLinkDynamics(m, link), k_(k), l1_(m.scenario().arm.l1_m) {
    omega_phi = link.omega_phi_rad_s;
    omega_beta = k.omega_absorber_rad_s > 0.0 ? k.omega_absorber_rad_s : link.omega_phi_rad_s;
    k22 = 0.0;
  }
  bool accelerations(double t, const double* eta, const double* eta_dot, double* a, std::string*) override {
    const Coefficients& c = c_;
    const double phi = eta[0], z = eta[1], phid = eta_dot[0], zd = eta_dot[1];
    const JointState j = joint_motion(model_.scenario().motion, t);
    double sq, cq;
    detail::sincos_fast(j.q2, &sq, &cq);
    const double qsum = j.q1_rate + j.q2_rate;
    double f1 = -c.c11_N_s_per_m * phid - c.k11_N_per_m * phi - c.b6.at(cq, sq) * j.q1_acc - c.b7 * j.q2_acc -
                c.b9.at(cq, sq) * j.q1_rate * j.q1_rate;
    add_pulse(phi, &f1);
    const double w = k_.u1r * phi + z;
    const double g = (k_.r_m + l1_ * cq) * j.q1_acc + k_.r_m * j.q2_acc + l1_ * sq * j.q1_rate * j.q1_rate - qsum * qsum * w;
    const double s = -(k_.k_N_per_m * z + k_.k3_N_per_m3 * z * z * z + k_.c_N_s_per_m * zd);
    a[0] = (f1 - k_.u1r * s) / c.m11_kg;
    a[1] = s / k_.m_kg - g - k_.u1r * a[0];
    return true;
  }
  double energy(const double* eta, const double* eta_dot) const override {
    const double phi = eta[0], z = eta[1], phid = eta_dot[0], wd = k_.u1r * eta_dot[0] + eta_dot[1];
    return 0.5 * c_.m11_kg * phid * phid + 0.5 * k_.m_kg * wd * wd + 0.5 * c_.k11_N_per_m * phi * phi +
           0.5 * k_.k_N_per_m * z * z + 0.25 * k_.k3_N_per_m3 * z * z * z * z;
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
  double dissipated_power(const double*, const double* eta_dot) const override {
    return c_.c11_N_s_per_m * eta_dot[0] * eta_dot[0] + k_.c_N_s_per_m * eta_dot[1] * eta_dot[1];
  }
  double absorber_damping() const override { return k_.c_N_s_per_m; }

 private:
  PointAbsorberConstants k_;
  double l1_;
};

// What both exact-kinematics models share: ExactArm (the impact and the oracle) and its fast
// invariants (FloatingFrameArm, the equations), the frequencies, the energy bound, the pulse.
class ExactArmDynamics : public Dynamics {
 public:
  ExactArmDynamics(const Model& m, const std::optional<AbsorberDesign>& d) : model_(m), arm_(m, d), fast_(arm_) {
    omega_phi = arm_.omega_phi_rad_s();
    omega_beta = d ? arm_.omega_beta_rad_s() : 1.0;
    k22 = arm_.k22_N_m_per_rad();
  }
  double tip_amplitude_for_energy(double e) const override { return arm_.tip_amplitude_for_energy(e); }
  void start_pulse(double force_N) override { pulse_force_ = force_N; }
  // The balance closes with the joints at rest or free without torques; a prescribed motion's
  // work on the arm is not in it.
  double dissipated_power(const double*, const double* y_dot) const override {
    Eigen::Map<const Eigen::VectorXd> v(y_dot + joints(), arm_.dofs());
    return v.dot(arm_.damping() * v);
  }
  double absorber_damping() const override { return arm_.has_absorber() ? arm_.damping()(arm_.dofs() - 1, arm_.dofs() - 1) : 0.0; }

 protected:
  const Model& model_;
  ExactArm arm_;
  detail::FloatingFrameArm fast_;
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
bool rhs(void* dynamics, double t, const double* y, double* f, std::string* error) {
  auto& d = *static_cast<Dynamics*>(dynamics);
  const int n = d.dofs();
  for (int i = 0; i < n; ++i) f[i] = y[n + i];
  return d.accelerations(t, y, y + n, f + n, error);
}

// The same with two more states, the energy all dampers and the absorber's alone dissipate
// (SimulateOptions::track_energy).
bool rhs_with_energy(void* dynamics, double t, const double* y, double* f, std::string* error) {
  auto& d = *static_cast<Dynamics*>(dynamics);
  const int n = d.dofs();
  f[2 * n] = d.dissipated_power(y, y + n);
  f[2 * n + 1] = d.absorber_damping() * y[2 * n - 1] * y[2 * n - 1];
  return rhs(dynamics, t, y, f, error);
}

}  // namespace

// Integrator choice, by measurement (bench/work_precision.py, 100 s, calibrated impact, both
// models, against Verner 9(8) at rtol 1e-12): ARKStep with Verner's 9(8) pair at rtol 1e-6 gives the
// peak to 3-4e-6 and t_a to 1-2e-5 s in ~410 k right-hand sides, the accuracy of the former
// kernel (ERKStep, Fehlberg 7(8), rtol 1e-7, ~790 k) at about half the work. CVODE's Adams is
// ~4 x slower per unit of accuracy (its global error is not monotone in rtol over 3600 periods);
// the problem is not stiff. Every table stays selectable ("integrator" in the scenario).
//
// A workspace is one integrator driver (dynamics/integrator.hpp: one SUNContext, its vectors and
// solver memories, kept across runs): a thread owns a workspace.
struct Workspace::Impl {
  detail::Integrator integrator;
};

Workspace::Workspace(const Model&) : impl_(std::make_unique<Impl>()) {}
Workspace::~Workspace() = default;
Workspace::Workspace(Workspace&&) noexcept = default;
Workspace& Workspace::operator=(Workspace&&) noexcept = default;

namespace {

// The equations of the scenario's model for one design (simulate() and RightHandSide alike).
// A point design (tmd, nes) comes with the link's coefficients in c (no rod) and its constants.
std::unique_ptr<Dynamics> make_dynamics(const Model& model, const std::optional<AbsorberDesign>& design,
                                        const Coefficients& c, const std::optional<PointAbsorberConstants>& point) {
  const Scenario& s = model.scenario();
  if (point && s.model != "exact") return std::make_unique<PointAbsorberDynamics>(model, c, *point);
  if (s.model == "exact" && s.motion == MotionKind::Free) return std::make_unique<ExactFreeDynamics>(model, design);
  if (s.model == "exact") return std::make_unique<ExactDynamics>(model, design);
  return std::make_unique<PaperDynamics>(model, c);
}

}  // namespace

struct RightHandSide::Impl {
  Coefficients c;
  std::unique_ptr<Dynamics> dyn;
};

RightHandSide::RightHandSide(const Model& model, const std::optional<AbsorberDesign>& design)
    : impl_(std::make_unique<Impl>()) {
  impl_->c = compute_coefficients(model, design);
  std::optional<PointAbsorberConstants> point;
  if (design && !design->is_rod()) point = point_absorber_constants(model, *design);
  impl_->dyn = make_dynamics(model, design, impl_->c, point);
}
RightHandSide::~RightHandSide() = default;
int RightHandSide::size() const { return 2 * impl_->dyn->dofs(); }
bool RightHandSide::operator()(double t, const double* y, double* dy, std::string* error) {
  return rhs(impl_->dyn.get(), t, y, dy, error);
}

double joint_driven_deflection_bound_m(const Model& model, const Coefficients& c) {
  if (model.scenario().motion == MotionKind::None) return 0.0;
  // Free joints under torque: no bound is known, so the settled stop is off (infinite bound).
  if (model.scenario().motion == MotionKind::Free) return HUGE_VAL;
  // Sec 8 motion: |q1_ddot| <= 0.1 (pi/7)^2, |q2_ddot| <= 0.1 (sqrt 2/5)^2, |q1_dot| <= 0.1 pi/7,
  // |q2_dot| <= 0.1 sqrt 2/5.
  const double a1 = 0.1 * std::pow(std::numbers::pi / 7.0, 2), a2 = 0.1 * 0.08;
  const double v1 = 0.1 * std::numbers::pi / 7.0, v2 = 0.1 * std::numbers::sqrt2 / 5.0;
  auto mag = [](const TrigCoefficient& t) { return std::abs(t.c0) + std::hypot(t.ccos, t.csin); };
  const double force = mag(c.b6) * a1 + std::abs(c.b7) * a2 + std::abs(c.b8) * (v1 + v2) * (v1 + v2) + mag(c.b9) * v1 * v1;
  return 3.0 * c.u1_tip * force / c.k11_N_per_m;
}

double sample_interval_s(const Model& model, double omega_phi_rad_s) {
  return 2.0 * std::numbers::pi / omega_phi_rad_s / model.scenario().simulation.samples_per_period;
}

namespace {

MetricsConfig metrics_config(const Model& model, const Dynamics& dyn, const SimulateOptions& options) {
  const Scenario& s = model.scenario();
  MetricsConfig mc;
  mc.impact_time_s = s.impact.enabled ? s.impact.time_s : 0.0;
  mc.t_end_s = s.simulation.t_end_s;
  mc.threshold_m = model.threshold_m();
  mc.reference_peak_m = options.reference_peak_m.value_or(model.uncontrolled().peak_endpoint_deflection_m);
  mc.residual_window_s = s.metrics.residual_window_s;
  mc.censor_window_s = censor_window_s(dyn.omega_phi);
  mc.omega_rad_s = dyn.omega_phi;
  mc.omega_beta_rad_s = dyn.omega_beta;
  return mc;
}

// One simulate() call: the model's equations on the workspace's integrator, phase by phase
// (run_phases), observed at every step point (metrics, early stops) and, when recorded, on the
// uniform sample grid from the interpolant (so recording changes nothing the metrics see).
class KernelRun {
 public:
  KernelRun(const Model& model, detail::Integrator& integrator, const std::optional<AbsorberDesign>& design,
            const SimulateOptions& options)
      : model_(model), s_(model.scenario()), options_(options), integ_(integrator) {
    res_.coefficients = compute_coefficients(model, design);
    if (design && !design->is_rod()) res_.point_absorber = point_absorber_constants(model, *design, res_.coefficients);
    dyn_ = make_dynamics(model, design, res_.coefficients, res_.point_absorber);
    n_ = dyn_->dofs();
    res_.omega_phi_rad_s = dyn_->omega_phi;
    res_.omega_beta_rad_s = dyn_->omega_beta;
    res_.k22_N_m_per_rad = dyn_->k22;
    dt_ = sample_interval_s(model, dyn_->omega_phi);
    res_.sample_interval_s = dt_;
    acc_.emplace(metrics_config(model, *dyn_, options));
    track_ = options.track_energy;
    m_ = 2 * n_ + (track_ ? 2 : 0);
    integ_.resize(m_);
    integ_.begin_run(track_ ? &rhs_with_energy : &rhs, dyn_.get());
    res_.energy.tracked = track_;
    // The absorber starts at beta0 (beta = 0 never moves; docs/model.md).
    if (res_.coefficients.has_absorber) x_[n_ - 1] = s_.absorber.beta0_rad;
    scale_tolerances();
    settle_level_ = 0.5 * model.threshold_m() - joint_driven_deflection_bound_m(model, res_.coefficients);
  }

  SimulationResult run() {
    const ImpactSettings& im = s_.impact;
    const double t_imp = im.enabled ? im.time_s : 0.0;
    if (track_) res_.energy.initial_J = dyn_->energy(x_, x_ + n_);
    observe(0.0);
    if (options_.record) {
      res_.response.t_s.reserve(static_cast<std::size_t>(s_.simulation.t_end_s / dt_) + 8);
      record(0.0, x_);
    }
    for (const detail::RunPhase& ph :
         detail::run_phases(im.enabled, t_imp, im.mode == ImpactMode::Pulse ? im.pulse_duration_s : 0.0, s_.simulation.t_end_s)) {
      if (res_.stopped_early || res_.settled_early) break;
      if (ph.starts_with_impact) {
        // Velocities jump (impulsive modes) or the pulse force switches on; positions are unchanged.
        if (track_) res_.energy.before_impact_J = dyn_->energy(x_, x_ + n_);
        res_.impact = dyn_->impact(joint_motion(s_.motion, t_imp), x_, x_ + n_);
        if (track_) res_.energy.after_impact_J = dyn_->energy(x_, x_ + n_);
        if (im.mode == ImpactMode::Pulse) dyn_->start_pulse(res_.impact.impulse_N_s / im.pulse_duration_s);
      }
      if (!ph.pulse) dyn_->start_pulse(0.0);
      if (ph.end_s <= ph.begin_s) continue;
      if (!integrate(ph)) return std::move(res_);
    }
    res_.metrics = acc_->finish();
    if (track_) {
      res_.energy.final_J = dyn_->energy(x_, x_ + n_);
      res_.energy.dissipated_J = x_[2 * n_];
      res_.energy.absorber_dissipated_J = x_[2 * n_ + 1];
    }
    res_.ok = true;
    return std::move(res_);
  }

 private:
  // Absolute tolerances scaled by the expected size of each state, so rtol means the same
  // whether the impact gives micrometres (Table 1) or centimetres (calibrated), and per phase:
  // before the impact only the joint-driven response (micrometres) is there to resolve; the
  // impact's amplitude would make the tolerance 1e5 times too loose for it (issue 12).
  void scale_tolerances() {
    const ImpactSettings& im = s_.impact;
    const Coefficients& c = res_.coefficients;
    const double xp = model_.impact_position_m();
    const double impulse = im.enabled ? im.mass_kg * model_.impact_speed_m_s() : 0.0;
    impact_amp_ = impulse * std::abs(model_.mode().u(xp)) / (c.m11_kg * c.omega_phi_rad_s);
    forced_amp_ = (std::abs(c.b6.c0) + std::abs(c.b6.ccos) + std::abs(c.b7)) * 0.1 / c.k11_N_per_m;
    s_beta_ = std::max(std::abs(s_.absorber.beta0_rad), 1e-9);
  }
  void set_tolerances(bool before_impact) {
    const double rtol = s_.simulation.rtol;
    const double s_phi = before_impact ? std::max(forced_amp_, 1e-12) : std::max({impact_amp_, forced_amp_, 1e-12});
    double* a = integ_.abs_tolerances();
    for (int i = 0; i < n_; ++i) {
      const bool beta = i == n_ - 1, joint = i < dyn_->joints();
      const double scale = joint ? 1e-2 : beta ? s_beta_ : s_phi;  // joint angles: ~0.01 rad
      const double rate = joint ? 1.0 : beta ? std::max(dyn_->omega_beta, 1.0) : dyn_->omega_phi;
      a[i] = rtol * scale;
      a[n_ + i] = rtol * scale * rate;
    }
    // The dissipated energy: on the scale of the strain energy at the expected amplitude.
    if (track_) a[2 * n_] = a[2 * n_ + 1] = rtol * 0.5 * res_.coefficients.k11_N_per_m * s_phi * s_phi;
  }

  void observe(double t) { acc_->add(t, dyn_->tip(x_), dyn_->tip_rate(x_, x_ + n_), x_[n_ - 1], x_[2 * n_ - 1]); }
  void record(double t, const double* v) {
    Response& r = res_.response;
    r.t_s.push_back(t);
    r.endpoint_deflection_m.push_back(dyn_->tip(v));  // eq (20) at x2 = l2
    r.phi1_m.push_back(v[dyn_->joints()]);
    r.phi1_rate_m_s.push_back(v[n_ + dyn_->joints()]);
    r.beta_rad.push_back(v[n_ - 1]);
    r.beta_rate_rad_s.push_back(v[2 * n_ - 1]);
    if (track_) {
      r.dissipated_energy_J.push_back(v[2 * n_]);
      r.absorber_dissipated_energy_J.push_back(v[2 * n_ + 1]);
    }
  }
  // Early stop once the remaining energy cannot bring the endpoint back to the threshold.
  bool settled(double t) const {
    const ImpactSettings& im = s_.impact;
    const double forced_until = im.time_s + (im.mode == ImpactMode::Pulse ? im.pulse_duration_s : 0.0);
    if (!options_.stop_when_settled || !im.enabled || t <= forced_until || !(settle_level_ > 0.0)) return false;
    return dyn_->tip_amplitude_for_energy(dyn_->energy(x_, x_ + n_)) < settle_level_;
  }
  // The state after a step: finite, and within ten link lengths, beyond which no model here means
  // anything (a runaway, e.g. at absurd speeds): the run fails with that reason instead of
  // integrating to overflow.
  bool state_is_sane(const double* y, double t) {
    for (int i = 0; i < 2 * n_; ++i) {
      if (!std::isfinite(y[i])) {
        std::ostringstream os;
        os << "non-finite state at t = " << t << " s";
        res_.failure = os.str();
        return false;
      }
    }
    const double runaway_m = 10.0 * s_.arm.l2_m;
    if (const double tip = std::abs(dyn_->tip(y)); !(tip <= runaway_m)) {
      std::ostringstream os;
      os << "the endpoint deflection reached " << tip << " m at t = " << t << " s, more than ten link lengths ("
         << runaway_m << " m): outside every model's range (a runaway)";
      res_.failure = os.str();
      return false;
    }
    return true;
  }

  // One phase from a restart of the integrator; false when the run failed (res_.failure says why).
  bool integrate(const detail::RunPhase& ph) {
    double* y = integ_.state();
    for (int i = 0; i < m_; ++i) y[i] = x_[i];
    set_tolerances(s_.impact.enabled && ph.before_impact);
    integ_.start(detail::kernel_method(s_.simulation.integrator, options_.record), ph.begin_s, s_.simulation.rtol, ph.end_s);
    double t = ph.begin_s;
    double v[kMaxStateWithEnergy];
    while (t < ph.end_s) {
      if (!integ_.step(&t)) {
        res_.failure = integ_.failure();
        return false;
      }
      if (!state_is_sane(y, t)) return false;
      if (options_.record) {
        for (; next_grid_ * dt_ <= t; ++next_grid_) {
          if (!integ_.interpolate(next_grid_ * dt_, v)) {
            res_.failure = "interpolation of the recorded response failed";
            return false;
          }
          record(next_grid_ * dt_, v);
        }
      }
      for (int i = 0; i < m_; ++i) x_[i] = y[i];
      observe(t);
      if ((options_.stop_if_above_after_s && acc_->last_above_threshold_s() > *options_.stop_if_above_after_s) ||
          (options_.stop_if_integral_above_m2_s && acc_->decay_integral_so_far_m2_s() > *options_.stop_if_integral_above_m2_s)) {
        res_.stopped_early = true;
        break;
      }
      if (settled(t)) {
        res_.settled_early = true;
        break;
      }
    }
    res_.rhs_evaluations = integ_.rhs_evaluations();
    res_.steps = integ_.steps();
    res_.end_time_s = t;
    return true;
  }

  const Model& model_;
  const Scenario& s_;
  const SimulateOptions& options_;
  detail::Integrator& integ_;
  SimulationResult res_;
  std::unique_ptr<Dynamics> dyn_;
  std::optional<MetricsAccumulator> acc_;
  int n_ = 0;
  double dt_ = 0.0;
  bool track_ = false;        // SimulateOptions::track_energy, where the dynamics can
  int m_ = 0;                 // state size: 2 n_, plus the two dissipated energies when tracked
  double x_[kMaxStateWithEnergy] = {};  // (eta, eta_dot[, dissipated]) at the last step point
  long next_grid_ = 1;        // index of the next recorded grid time k * dt
  double impact_amp_ = 0.0, forced_amp_ = 0.0, s_beta_ = 0.0, settle_level_ = 0.0;
};

}  // namespace

SimulationResult simulate(const Model& model, Workspace& ws, const SimulateOptions& options) {
  return simulate(model, ws, model.default_design(), options);
}

SimulationResult simulate(const Model& model, Workspace& ws, const std::optional<AbsorberDesign>& design,
                          const SimulateOptions& options) {
  return KernelRun(model, ws.impl_->integrator, design, options).run();
}

}  // namespace absorber
