#include "dynamics/ensemble/ensemble.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "dynamics/butcher.hpp"
#include "dynamics/ensemble/exact_lanes.hpp"
#include "dynamics/ensemble/paper_lanes.hpp"
#include "dynamics/integrator.hpp"
#include "dynamics/ensemble/lane_kernels.hpp"

namespace absorber::detail {

namespace {

// The controller: ARKODE's defaults for an explicit method (its PID controller with k1 = 0.58,
// k2 = 0.21, k3 = 0.1 over the embedding's order, safety 0.96, bias 1.5 on the error, growth at
// most 20 per step and 1e4 on the first, h kept when it would grow by less than 1.5, a failed step cut to [0.1, 1) of h and to 0.3 after
// two failures, no growth right after a failure); kMaxFailures failures in a row end the run.
constexpr double kK1 = 0.58, kK2 = 0.21, kK3 = 0.1, kSafety = 0.96, kBias = 1.5, kGrowth = 20.0, kFirstGrowth = 1e4;
constexpr double kFixedLow = 1.0, kFixedHigh = 1.5;
constexpr double kFailMin = 0.1, kFailAfterTwo = 0.3, kTiny = 1e-10;
constexpr int kMaxFailures = kMaxErrorTestFailures;  // integrator.hpp: the SUNDIALS driver's too
constexpr long kMaxStepsPerPhase = 10'000'000;  // as the SUNDIALS driver's: a runaway, not work
constexpr int kMaxM = kMaxStateWithEnergy;
static_assert(kMaxM <= ensemble::kMaxLaneComponents);

struct Table {
  int stages = 0, order_embedded = 0;
  std::vector<double> c, b, e;       // e = b - d: the error estimate's weights
  std::vector<std::vector<double>> A;
  // Row s of A without its zeros: the stages a_nz[s][k] multiplies (j_nz[s][k], ascending).
  std::vector<std::vector<int>> j_nz;
  std::vector<std::vector<double>> a_nz;
};

const Table& table() {
  static const Table t = [] {
    const ExplicitTable& v = verner98();
    Table t;
    t.stages = v.stages;
    t.order_embedded = v.embedded_order;
    t.c = v.c;
    t.b = v.b;
    t.A = v.A;
    for (int j = 0; j < v.stages; ++j) t.e.push_back(v.b[j] - v.d[j]);
    t.j_nz.resize(static_cast<std::size_t>(v.stages));
    t.a_nz.resize(static_cast<std::size_t>(v.stages));
    for (int s = 0; s < v.stages; ++s)
      for (int j = 0; j < s; ++j)
        if (v.A[s][j] != 0.0) {
          t.j_nz[s].push_back(j);
          t.a_nz[s].push_back(v.A[s][j]);
        }
    return t;
  }();
  return t;
}

ensemble::LaneKernels kernels_for(int width) {
  if (width >= 8) return ensemble::lane_kernels_w8();
  if (width >= 4) return ensemble::lane_kernels_w4();
  return ensemble::lane_kernels_w1();
}

using RhsFn = bool (*)(void*, double, const double*, double*, std::string*);

// One lane's own integration state (scalar: the same code for every W).
struct Lane {
  KernelRun* run = nullptr;
  std::unique_ptr<KernelRun> owned;  // when the batch gave the run away
  long index = -1;
  RhsFn f = nullptr;
  double t = 0.0, h = 0.0, t_end = 0.0;
  double e1 = 1.0, e2 = 1.0;  // the controller's error history (ARKODE starts it at 1)
  double eta_max = kFirstGrowth;
  int failures = 0;
  long steps_phase = 0, steps = 0, rhs = 0;
  bool last = false;  // this attempt ends at the phase's end
  // Where its slopes come from: a SIMD right-hand side (the exact model's or the paper model's
  // pack), else one by one.
  enum class Simd { None, Exact, Paper } simd = Simd::None;
  // One by one: the exact model's scalar kernel called directly (ExactOneLaneFn) when it has one,
  // else its Dynamics through f.
  ensemble::ExactOneLaneFn exact_one = nullptr;
  ff::FFData arm;
  bool sec8 = false;
  double pulse_force_N = 0.0;
};

ensemble::ExactLanesFn exact_lanes_for(int width) {
  if (width >= 8) return ensemble::exact_lanes_w8();
  if (width >= 4) return ensemble::exact_lanes_w4();
  return nullptr;  // one lane: the scalar instance of the same source, through accelerations()
}

ensemble::PaperLanesFn paper_lanes_for(int width) {
  if (width >= 8) return ensemble::paper_lanes_w8();
  if (width >= 4) return ensemble::paper_lanes_w4();
  return nullptr;  // one lane: the scalar instance of the same source, through accelerations()
}

template <int W>
class Ensemble {
 public:
  Ensemble(ensemble::LaneKernels k, EnsembleStats* stats) : k_(k), stats_(stats), T_(table()), exact_(exact_lanes_for(W)),
                                                           paper_(paper_lanes_for(W)) {
    std::fill(std::begin(y_), std::end(y_), 0.0);
    std::fill(std::begin(Y_), std::end(Y_), 0.0);
    std::fill(std::begin(y_new_), std::end(y_new_), 0.0);
    std::fill(std::begin(atol_), std::end(atol_), 1.0);
    std::fill(std::begin(h_), std::end(h_), 0.0);
    K_.assign(static_cast<std::size_t>(T_.stages * kMaxM * W), 0.0);
  }
  // The counts go to the caller's stats once, at the end: several threads' stats may share a
  // cache line (a vector of them), and a store to it at every right-hand side made the line
  // travel between the cores at that rate (bench/README.md).
  ~Ensemble() {
    if (!stats_) return;
    stats_->iterations += counts_.iterations;
    stats_->lane_attempts += counts_.lane_attempts;
    stats_->lane_slots += counts_.lane_slots;
    stats_->packed_lane_attempts += counts_.packed_lane_attempts;
    stats_->rhs_evaluations += counts_.rhs_evaluations;
  }
  Ensemble(const Ensemble&) = delete;
  Ensemble& operator=(const Ensemble&) = delete;

  // Runs everything next() gives, refilling lanes as their runs end.
  template <class Next, class Done>
  void run(const Next& next, const Done& done) {
    for (int l = 0; l < W; ++l) refill(l, next, done);
    while (std::any_of(lanes_, lanes_ + W, [](const Lane& a) { return a.run != nullptr; })) {
      attempt();
      for (int l = 0; l < W; ++l)
        if (lanes_[l].run && after_attempt(l)) refill(l, next, done);
    }
  }

 private:
  template <class Next, class Done>
  void refill(int l, const Next& next, const Done& done) {
    Lane& a = lanes_[l];
    if (a.run) {
      done(a.index, a.run->finish());
      a.run = nullptr;
      a.owned.reset();
    }
    long index = -1;
    std::unique_ptr<KernelRun> owned;
    KernelRun* r = nullptr;
    while (next(&index, &owned, &r)) {
      r->begin();
      if (m_ == 0) m_ = r->state_size();
      if (r->state_size() != m_) throw std::logic_error("ensemble: the runs of one batch must have one state size");
      a = Lane{};
      a.run = r;
      a.owned = std::move(owned);
      a.index = index;
      a.f = r->tracks_energy() ? &rhs_with_energy : &rhs;
      if (r->next_phase() && start_phase(l)) return;
      done(index, r->finish());  // nothing to integrate, or it failed at its start
      a.run = nullptr;
      a.owned.reset();
    }
  }

  double lane_value(const double* v, int i, int l) const { return v[i * W + l]; }

  // A phase's start: the run's state and tolerances into the lane, the controller reset (the
  // integrator restarts at each discontinuity), and the first step.
  bool start_phase(int l) {
    Lane& a = lanes_[l];
    KernelRun& r = *a.run;
    const RunPhase& ph = r.phase();
    double x[kMaxM], tol[kMaxM], f0[kMaxM], f1[kMaxM], x1[kMaxM];
    for (int i = 0; i < m_; ++i) x[i] = r.state()[i];
    r.tolerances(tol);
    for (int i = 0; i < m_; ++i) {
      y_[i * W + l] = x[i];
      atol_[i * W + l] = tol[i];
    }
    a.t = ph.begin_s;
    a.t_end = ph.end_s;
    a.simd = Lane::Simd::None;
    a.exact_one = nullptr;
    if (!r.tracks_energy() && r.scenario().motion != MotionKind::Free) {
      if (const FloatingFrameArm* arm = r.dynamics().prescribed_arm()) {
        a.exact_one = ensemble::exact_one_lane(arm->modes());
        a.arm = arm->data();
        a.sec8 = r.scenario().motion == MotionKind::Sec8;
        a.pulse_force_N = r.dynamics().pulse_force_N();
      }
    }
    if (exact_ && !r.tracks_energy() && r.scenario().motion != MotionKind::Free) {
      if (const FloatingFrameArm* arm = r.dynamics().prescribed_arm()) {
        if (!pack_) pack_.emplace(W, arm->modes());
        const bool sec8 = r.scenario().motion == MotionKind::Sec8;
        if (pack_->modes() == arm->modes() &&
            pack_->pack(l, arm->data(), sec8, r.dynamics().pulse_force_N(), !pack_used_by_another(l, Lane::Simd::Exact)))
          a.simd = Lane::Simd::Exact;
      }
    }
    if (paper_ && !r.tracks_energy()) pack_paper(l);
    a.e1 = a.e2 = 1.0;
    a.eta_max = kFirstGrowth;
    a.failures = 0;
    a.steps_phase = 0;
    const double rtol = r.scenario().simulation.rtol;
    std::string why;
    if (!eval(a, a.t, x, f0, &why)) return fail_rhs(l, a.t, why);
    // ARKODE's estimate (arkHin): the step whose second-order term is half the tolerance,
    // h = 0.5 sqrt(2 / ||y''||) with y'' from a difference of slopes, within [hlb, tdist / 10].
    // Small on purpose: the step then grows by the controller, so the first crest after the
    // impact is seen from several step points, as with ARKStep.
    const double tdist = a.t_end - a.t;
    const double hub = 0.1 * tdist, hlb = 100.0 * 2.220446049250313e-16 * std::max(std::abs(a.t), std::abs(a.t_end));
    double hg = std::sqrt(hlb * hub), hnew = hg;
    for (int it = 0; it < 2; ++it) {
      for (int i = 0; i < m_; ++i) x1[i] = x[i] + hg * f0[i];
      if (!eval(a, a.t + hg, x1, f1, &why)) return fail_rhs(l, a.t + hg, why);
      double n2 = 0.0;
      for (int i = 0; i < m_; ++i) {
        const double w = ((f1[i] - f0[i]) / hg) / (rtol * std::abs(x[i]) + tol[i]);
        n2 += w * w;
      }
      const double ydd = std::sqrt(n2 / m_);
      hnew = ydd * hub * hub > 2.0 ? std::sqrt(2.0 / ydd) : std::sqrt(hg * hub);
      if (hnew / hg > 0.5 && hnew / hg < 2.0) break;
      hg = hnew;
    }
    a.h = std::clamp(0.5 * hnew, hlb, hub);
    return true;
  }

  bool eval(Lane& a, double t, const double* y, double* f, std::string* why) {
    ++a.rhs;
    if (stats_) ++counts_.rhs_evaluations;
    if (a.exact_one) {
      if (a.exact_one(a.arm, a.sec8, a.pulse_force_N, t, y, f)) return true;
      *why = "the exact model's mass matrix is not positive definite";  // FloatingFrameArm's words
      return false;
    }
    return a.f(&a.run->dynamics(), t, y, f, why);
  }

  bool fail_rhs(int l, double t, const std::string& why) {
    std::ostringstream os;
    os << "integration failed near t = " << t << " s (ensemble-verner98): " << why;
    lanes_[l].run->fail(os.str());
    return false;
  }

  // One step attempt of every lane with a run: the stages in lock step (each lane at its own t
  // and h), then the step's end and each lane's error norm.
  void attempt() {
    const int S = T_.stages;
    for (int l = 0; l < W; ++l) {
      Lane& a = lanes_[l];
      h_[l] = 0.0;
      if (!a.run) continue;
      a.last = a.t + a.h >= a.t_end;  // never past the phase's end (a discontinuity follows)
      if (a.last) a.h = a.t_end - a.t;
      h_[l] = a.h;
    }
    if (stats_) {
      ++counts_.iterations;
      for (int l = 0; l < W; ++l) {
        counts_.lane_attempts += lanes_[l].run != nullptr;
        counts_.packed_lane_attempts += lanes_[l].run && lanes_[l].simd != Lane::Simd::None;
      }
      counts_.lane_slots += W;
    }
    bool any_exact = false, any_paper = false;
    for (int l = 0; l < W; ++l) {
      any_exact = any_exact || (lanes_[l].run && lanes_[l].simd == Lane::Simd::Exact);
      any_paper = any_paper || (lanes_[l].run && lanes_[l].simd == Lane::Simd::Paper);
    }
    for (int s = 0; s < S; ++s) {
      k_.stage_state(m_, static_cast<int>(T_.j_nz[s].size()), T_.j_nz[s].data(), T_.a_nz[s].data(), y_, K_.data(), h_, Y_);
      double* Ks = K_.data() + static_cast<std::size_t>(s * m_ * W);
      if (any_exact || any_paper) simd_stage(s, any_exact, any_paper, Ks);
      for (int l = 0; l < W; ++l) {
        Lane& a = lanes_[l];
        if (!a.run || a.simd != Lane::Simd::None || rhs_failed_[l]) continue;
        const double ts = a.t + T_.c[s] * a.h;
        if constexpr (W == 1) {  // the lane layout is the state's: no copies
          if (!eval(a, ts, Y_, Ks, &why_)) {
            rhs_failed_[l] = true;
            fail_rhs(l, ts, why_);
            why_.clear();
          }
          continue;
        }
        double ys[kMaxM], fs[kMaxM];
        for (int i = 0; i < m_; ++i) ys[i] = Y_[i * W + l];
        if (!eval(a, ts, ys, fs, &why_)) {
          rhs_failed_[l] = true;
          fail_rhs(l, ts, why_);
          why_.clear();
          continue;
        }
        for (int i = 0; i < m_; ++i) Ks[i * W + l] = fs[i];
      }
    }
    rtol_ = 0.0;
    for (int l = 0; l < W; ++l)
      if (lanes_[l].run) rtol_ = lanes_[l].run->scenario().simulation.rtol;
    k_.step_end(m_, S, T_.b.data(), T_.e.data(), y_, K_.data(), h_, rtol_, atol_, y_new_, norm_);
  }

  // The paper model's lane l on the paper pack when the register's other paper lanes share its
  // kind (or there are none: then the pack takes its kind), as the exact model's in start_phase.
  void pack_paper(int l) {
    Lane& a = lanes_[l];
    const Dynamics& d = a.run->dynamics();
    const double* numbers = d.paper_numbers();
    if (!numbers) return;
    if (!paper_pack_) paper_pack_.emplace(W);
    if (paper_pack_->pack(l, numbers, d.paper_absorber(), a.run->scenario().motion == MotionKind::Sec8,
                          !pack_used_by_another(l, Lane::Simd::Paper)))
      a.simd = Lane::Simd::Paper;
  }

  // Whether a lane other than l runs on the pack s (then the pack keeps its kind: PackKind).
  bool pack_used_by_another(int l, Lane::Simd s) const {
    for (int k = 0; k < W; ++k)
      if (k != l && lanes_[k].run && lanes_[k].simd == s) return true;
    return false;
  }

  // Stage s's slopes of the lanes on a SIMD right-hand side, every lane of a pack at once (the
  // lanes without a run compute on stale numbers, unread). With both packs in one register the
  // paper model's go through a scratch register first, so neither overwrites the other's lanes.
  void simd_stage(int s, bool any_exact, bool any_paper, double* Ks) {
    double ts[W];
    unsigned char bad[W] = {}, bad_paper[W] = {};
    for (int l = 0; l < W; ++l) ts[l] = lanes_[l].run ? lanes_[l].t + T_.c[s] * lanes_[l].h : 0.0;
    if (any_exact) exact_(*pack_, pack_->sec8(), ts, Y_, Ks, bad);
    if (any_paper) {
      double* F = any_exact ? scratch_ : Ks;
      paper_(*paper_pack_, ts, Y_, F, bad_paper);
      if (any_exact)
        for (int l = 0; l < W; ++l)
          if (lanes_[l].simd == Lane::Simd::Paper)
            for (int i = 0; i < m_; ++i) Ks[i * W + l] = F[i * W + l];
    }
    for (int l = 0; l < W; ++l) {
      Lane& a = lanes_[l];
      if (!a.run || a.simd == Lane::Simd::None || rhs_failed_[l]) continue;
      ++a.rhs;
      if (stats_) ++counts_.rhs_evaluations;
      if (a.simd == Lane::Simd::Exact && bad[l]) {
        rhs_failed_[l] = true;
        fail_rhs(l, ts[l], "the exact model's mass matrix is not positive definite");
      } else if (a.simd == Lane::Simd::Paper && bad_paper[l]) {
        rhs_failed_[l] = true;
        paper_failure(l, ts[l]);
      }
    }
  }

  // A paper lane whose mass matrix is singular: its own scalar right-hand side on the same
  // numbers says why (the message names t, phi and beta), as the run alone would have it.
  void paper_failure(int l, double t) {
    Lane& a = lanes_[l];
    double ys[kMaxM], fs[kMaxM];
    for (int i = 0; i < m_; ++i) ys[i] = Y_[i * W + l];
    std::string why;
    if (a.f(&a.run->dynamics(), t, ys, fs, &why)) why = "mass matrix of eqs (25)-(26) singular";
    fail_rhs(l, t, why);
  }

  // The lane's accept or reject, its next step, and what its run makes of an accepted step
  // point; true when the lane's run has ended (refill it).
  bool after_attempt(int l) {
    Lane& a = lanes_[l];
    KernelRun& r = *a.run;
    if (rhs_failed_[l]) {
      rhs_failed_[l] = false;
      return true;
    }
    const double q = T_.order_embedded;
    const double dsm = norm_[l];
    if (!(dsm <= 1.0)) {
      if (++a.failures >= kMaxFailures || !std::isfinite(dsm)) {
        std::ostringstream os;
        os << "integration failed near t = " << a.t << " s (ensemble-verner98): the error test failed " << a.failures
           << " times in a row";
        r.fail(os.str());
        return true;
      }
      double eta = kSafety * std::pow(kBias * dsm, -1.0 / q);
      eta = std::max(eta, kFailMin);
      if (a.failures >= 2) eta = std::min(eta, kFailAfterTwo);
      a.h *= eta;
      a.eta_max = 1.0;
      return false;
    }
    // Accepted.
    const double e0 = std::max(kBias * dsm, kTiny);
    double eta = kSafety * std::pow(e0, -kK1 / q) * std::pow(a.e1, kK2 / q) * std::pow(a.e2, -kK3 / q);
    eta = std::min(eta, a.eta_max);
    if (eta >= kFixedLow && eta < kFixedHigh) eta = 1.0;
    a.e2 = a.e1;
    a.e1 = e0;
    a.eta_max = kGrowth;
    a.failures = 0;
    const double t_old = a.t, h_old = a.h, t_new = a.last ? a.t_end : a.t + a.h;
    a.h *= eta;
    a.t = t_new;
    ++a.steps;
    double x[kMaxM], x0[kMaxM];
    for (int i = 0; i < m_; ++i) {
      x0[i] = y_[i * W + l];
      x[i] = y_[i * W + l] = y_new_[i * W + l];
    }
    if (++a.steps_phase > kMaxStepsPerPhase) {
      r.fail("integration needed more than " + std::to_string(kMaxStepsPerPhase) + " steps in one phase (a runaway or a stiff case)");
      return true;
    }
    if (!r.state_is_sane(x, a.t)) return true;
    if (r.wants_grid(a.t) && !record_grid(l, t_old, h_old, x0, x)) return true;
    const bool stop = r.accept(a.t, x) == KernelRun::Verdict::Stop;
    if (!stop && !a.last) return false;
    r.end_phase(a.rhs, a.steps, a.t);
    if (stop || !r.next_phase()) return true;
    return !start_phase(l);
  }

  // A recorded run's grid within the step just accepted: a quintic through the step's ends, their
  // slopes (the start's is stage 1; the end's one more right-hand side, as ARKStep's end-slope
  // stage) and the slopes at a third and two thirds of the step, evaluated on the cubic Hermite
  // interpolant of the ends (two more right-hand sides, only in steps that hold a grid time): the
  // construction of ARKODE's degree-5 Hermite dense output. A cubic alone left the grid 2-3 times
  // less accurate than the steps (its error does not fall with rtol). Plotting and grid-based
  // measures only: the metrics use the step points.
  bool record_grid(int l, double t0, double h, const double* y0, const double* y1) {
    Lane& a = lanes_[l];
    double f0[kMaxM], f1[kMaxM], fa[kMaxM], fb[kMaxM], ya[kMaxM], yb[kMaxM], v[kMaxM];
    for (int i = 0; i < m_; ++i) f0[i] = K_[static_cast<std::size_t>(i * W + l)];
    std::string why;
    if (!eval(a, a.t, y1, f1, &why)) return fail_rhs(l, a.t, why);
    const auto cubic = [&](double s, double* out) {
      const double s2 = s * s, s3 = s2 * s;
      const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
      for (int i = 0; i < m_; ++i) out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
    };
    cubic(1.0 / 3.0, ya);
    cubic(2.0 / 3.0, yb);
    if (!eval(a, t0 + h / 3.0, ya, fa, &why)) return fail_rhs(l, t0 + h / 3.0, why);
    if (!eval(a, t0 + 2.0 * h / 3.0, yb, fb, &why)) return fail_rhs(l, t0 + 2.0 * h / 3.0, why);
    while (a.run->wants_grid(a.t)) {
      // The basis of p(0), p(1), p'(0), p'(1), p'(1/3), p'(2/3) on [0, 1] (p' per unit s: h f).
      const double s = (a.run->next_grid_time() - t0) / h, s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
      const double b0 = 1 - 30 * s2 + 110 * s3 - 135 * s4 + 54 * s5, b1 = 1 - b0;
      const double c0 = s - 6.5 * s2 + 16.75 * s3 - 18 * s4 + 6.75 * s5;
      const double c1 = -3.25 * s2 + 12.25 * s3 - 15.75 * s4 + 6.75 * s5;
      const double ca = -6.75 * s2 + 33.75 * s3 - 47.25 * s4 + 20.25 * s5;
      const double cb = -13.5 * s2 + 47.25 * s3 - 54 * s4 + 20.25 * s5;
      for (int i = 0; i < m_; ++i) v[i] = b0 * y0[i] + b1 * y1[i] + h * (c0 * f0[i] + c1 * f1[i] + ca * fa[i] + cb * fb[i]);
      a.run->record_grid(v);
    }
    return true;
  }

  ensemble::LaneKernels k_;
  EnsembleStats* stats_;
  EnsembleStats counts_;  // this register's, added into *stats_ at the end
  std::string why_;       // a failed right-hand side's reason (empty again once reported)
  const Table& T_;
  ensemble::ExactLanesFn exact_;                 // the SIMD right-hand side (nullptr for W = 1)
  std::optional<ensemble::ExactLanePack> pack_;  // its lanes' arms, made with the first
  ensemble::PaperLanesFn paper_;                 // the paper model's SIMD right-hand side (nullptr for W = 1)
  std::optional<ensemble::PaperLanePack> paper_pack_;  // its lanes' numbers, made with the first
  int m_ = 0;
  Lane lanes_[W];
  bool rhs_failed_[W] = {};
  alignas(64) double y_[kMaxM * W], Y_[kMaxM * W], y_new_[kMaxM * W], atol_[kMaxM * W];
  alignas(64) double scratch_[kMaxM * W];  // the paper lanes' slopes beside the exact model's
  alignas(64) double h_[W], norm_[W];
  double rtol_ = 0.0;
  std::vector<double> K_;
};

template <int W>
void run_width(ensemble::LaneKernels k, const NextRun& next, const RunDone& done, EnsembleStats* stats) {
  Ensemble<W> e(k, stats);
  e.run(
      [&](long* index, std::unique_ptr<KernelRun>* owned, KernelRun** r) {
        if (!next(index, owned)) return false;
        *r = owned->get();
        return true;
      },
      done);
}

}  // namespace

int ensemble_width() {
  static const int w = [] {
    int best = 1;
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2")) best = 4;
    if (__builtin_cpu_supports("avx512f")) best = 8;
    if (const char* cap = std::getenv("ABSORBER_ENSEMBLE_WIDTH")) {
      const int c = std::atoi(cap);
      if (c == 1 || c == 4 || c == 8) best = std::min(best, c);
    }
    return best;
  }();
  return w;
}

void simulate_ensemble(int width, const NextRun& next, const RunDone& done, EnsembleStats* stats) {
  if (width <= 0) width = ensemble_width();
  width = std::min(width, ensemble_width());
  const int w = width >= 8 ? 8 : width >= 4 ? 4 : 1;
  if (stats) stats->width = w;
  if (w == 8) return run_width<8>(kernels_for(8), next, done, stats);
  if (w == 4) return run_width<4>(kernels_for(4), next, done, stats);
  run_width<1>(kernels_for(1), next, done, stats);
}

std::vector<SimulationResult> simulate_batch(const Model& model, const std::vector<std::optional<AbsorberDesign>>& designs,
                                             const std::vector<SimulateOptions>& options, int width, EnsembleStats* stats) {
  std::vector<SimulationResult> out(designs.size());
  std::size_t k = 0;
  simulate_ensemble(
      width,
      [&](long* index, std::unique_ptr<KernelRun>* run) {
        if (k >= designs.size()) return false;
        *index = static_cast<long>(k);
        *run = std::make_unique<KernelRun>(model, designs[k], options.size() == 1 ? options[0] : options.at(k));
        ++k;
        return true;
      },
      [&](long index, SimulationResult&& r) { out[static_cast<std::size_t>(index)] = std::move(r); }, stats);
  return out;
}

SimulationResult simulate_one_lane(KernelRun& run) {
  Ensemble<1> e(kernels_for(1), nullptr);
  SimulationResult out;
  bool given = false;
  e.run(
      [&](long* index, std::unique_ptr<KernelRun>*, KernelRun** r) {
        if (given) return false;
        given = true;
        *index = 0;
        *r = &run;
        return true;
      },
      [&](long, SimulationResult&& res) { out = std::move(res); });
  return out;
}

}  // namespace absorber::detail
