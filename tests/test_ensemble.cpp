// The ensemble integrator (src/dynamics/ensemble/): a lane's run is the run of that design alone,
// bit for bit, whatever its lane-mates, the batch's order and the register width (the invariant
// the search's determinism rests on); and its numbers agree with ARKStep's with the same Verner
// 9(8) pair at the same rtol (an independent implementation of the integration: SUNDIALS).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>

#include "absorber/analysis/calibration.hpp"
#include "absorber/model/model.hpp"
#include "dynamics/ensemble/ensemble.hpp"
#include "dynamics/ensemble/lane_kernels.hpp"
#include "dynamics/ensemble/paper_lanes.hpp"
#include "dynamics/kernel_run.hpp"

namespace absorber {
namespace {

Scenario calibrated(const std::string& model, double t_end_s, IntegratorKind kind) {
  Scenario s;
  s.model = model;
  s.impact.target_peak_m = 0.0881;
  s.simulation.t_end_s = t_end_s;
  s.simulation.integrator = kind;
  return s;
}

// Designs across the main search's box (bounds/paper.json), the default one first.
std::vector<std::optional<AbsorberDesign>> designs(const Model& m, int n) {
  std::vector<std::optional<AbsorberDesign>> d;
  const AbsorberDesign base = m.scenario().absorber.design;
  d.push_back(base);
  for (int k = 1; k < n; ++k) {
    AbsorberDesign x = base;
    const double u = (k * 0.618034) - static_cast<int>(k * 0.618034), v = (k * 0.414214) - static_cast<int>(k * 0.414214);
    x.m3_kg = 0.05 + 0.25 * u;
    x.c2_N_m_s_per_rad = 1e-4 + 9e-4 * v;
    x.rc3_m = 0.1 + 0.4 * (1.0 - u);
    x.r_m = 0.2 + 0.6 * v;
    d.push_back(x);
  }
  return d;
}

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

void expect_same_bits(const SimulationResult& a, const SimulationResult& b, int i) {
  ASSERT_EQ(a.ok, b.ok) << "design " << i << ": " << a.failure << " / " << b.failure;
  EXPECT_EQ(bits(a.metrics.attenuation.time_s), bits(b.metrics.attenuation.time_s)) << "design " << i;
  EXPECT_EQ(bits(a.metrics.peak_endpoint_deflection_m), bits(b.metrics.peak_endpoint_deflection_m)) << "design " << i;
  EXPECT_EQ(bits(a.metrics.residual_deflection_m), bits(b.metrics.residual_deflection_m)) << "design " << i;
  EXPECT_EQ(bits(a.metrics.max_abs_beta_rad), bits(b.metrics.max_abs_beta_rad)) << "design " << i;
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations) << "design " << i;
  EXPECT_EQ(a.steps, b.steps) << "design " << i;
  EXPECT_EQ(bits(a.end_time_s), bits(b.end_time_s)) << "design " << i;
}

class EnsembleLanes : public ::testing::TestWithParam<std::string> {};

TEST_P(EnsembleLanes, ALaneIsTheRunAloneBitForBit) {
  const Model m = build_model(calibrated(GetParam(), 12.0, IntegratorKind::EnsembleVerner98));
  const auto d = designs(m, 11);
  // Alone: simulate() with the ensemble integrator is one lane (W = 1).
  std::vector<SimulationResult> alone;
  Workspace ws(m);
  for (const auto& x : d) alone.push_back(simulate(m, ws, x, {}));
  // Mixed stops: half the runs with the search's early stops, so lanes end at different times.
  std::vector<SimulateOptions> opts(d.size());
  for (std::size_t i = 0; i < d.size(); i += 2) {
    opts[i].stop_when_settled = true;
    opts[i].stop_if_above_after_s = m.scenario().impact.time_s + 3.0;
  }
  std::vector<SimulationResult> alone_stopped(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) alone_stopped[i] = simulate(m, ws, d[i], opts[i]);
  for (int width : {1, 4, 8}) {
    if (width > detail::ensemble_width()) continue;  // this CPU has no such registers
    const auto forward = detail::simulate_batch(m, d, {SimulateOptions{}}, width);
    auto rd = d;
    std::reverse(rd.begin(), rd.end());
    rd.push_back(d[3]);  // other lane-mates: a duplicate and another order
    const auto backward = detail::simulate_batch(m, rd, {SimulateOptions{}}, width);
    const auto stopped = detail::simulate_batch(m, d, opts, width);
    for (std::size_t i = 0; i < d.size(); ++i) {
      expect_same_bits(forward[i], alone[i], static_cast<int>(i));
      expect_same_bits(backward[d.size() - 1 - i], alone[i], static_cast<int>(i));
      expect_same_bits(stopped[i], alone_stopped[i], static_cast<int>(i));
    }
    expect_same_bits(backward.back(), alone[3], 3);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, EnsembleLanes, ::testing::Values("exact", "paper"));

// The paper model's lanes where they differ from one another: a rectangular force pulse (the
// pulse's term only on the lanes inside it, runs of several lengths so lanes are in and out of
// it at once), a bare-arm run first (the pack's kind changes when it ends) and one among the rod
// designs (its slopes then one by one). The reference, as above: each run alone on one lane.
TEST(EnsembleLanes, PaperLanesWithAPulseAndABareArmAreTheRunAloneBitForBit) {
  Scenario s = calibrated("paper", 12.0, IntegratorKind::EnsembleVerner98);
  s.impact.mode = ImpactMode::Pulse;
  const Model m = build_model(s);
  auto d = designs(m, 10);
  d.insert(d.begin(), std::nullopt);
  d.insert(d.begin() + 6, std::nullopt);
  std::vector<SimulateOptions> opts(d.size());
  for (std::size_t i = 1; i < d.size(); i += 3) opts[i].stop_when_settled = true;
  std::vector<SimulationResult> alone;
  Workspace ws(m);
  for (std::size_t i = 0; i < d.size(); ++i) alone.push_back(simulate(m, ws, d[i], opts[i]));
  for (int width : {4, 8}) {
    if (width > detail::ensemble_width()) continue;  // this CPU has no such registers
    const auto batch = detail::simulate_batch(m, d, opts, width);
    for (std::size_t i = 0; i < d.size(); ++i) expect_same_bits(batch[i], alone[i], static_cast<int>(i));
  }
  EXPECT_TRUE(alone[0].ok && alone[1].ok);  // real runs, not two equal failures
}

// The exact model's pack after a bare-arm run first: its kind (bare arm) holds the register only
// while that run lasts, then the rod designs take it and run packed (PackKind's rule). The count's
// reference is the schedule, replayed from each run's attempts alone (on one lane): every lane
// makes one attempt per register iteration, and a lane whose run ends takes the batch's next run,
// in lane order. A rod begun once the bare arm (lane 0) has ended finds the pack free or held by
// rods, so all its attempts are packed, as are all the bare arm's. With the kind kept for the
// register's life they were not (the packed count was the bare arm's alone). Each lane is still
// the run alone, bit for bit.
TEST(EnsembleLanes, ExactRodsAfterABareArmRunFirstArePackedAndTheRunAloneBitForBit) {
  const Model m = build_model(calibrated("exact", 12.0, IntegratorKind::EnsembleVerner98));
  for (int width : {4, 8}) {
    if (width > detail::ensemble_width()) continue;  // this CPU has no such registers
    auto d = designs(m, 3 * width);
    d.insert(d.begin(), std::nullopt);
    std::vector<SimulationResult> alone;
    std::vector<long> attempts;  // each run's step attempts alone, on one lane
    for (const auto& x : d) {
      detail::EnsembleStats one;
      alone.push_back(detail::simulate_batch(m, {x}, {SimulateOptions{}}, 1, &one).front());
      attempts.push_back(one.lane_attempts);
    }
    std::vector<long> lane_end(static_cast<std::size_t>(width));  // the iteration its run ends at
    long expected_at_least = attempts[0];
    for (std::size_t i = 0; i < d.size(); ++i) {
      std::size_t l = i;  // the first W runs start at once; then the earliest to end, lowest lane first
      if (i >= lane_end.size()) l = static_cast<std::size_t>(std::min_element(lane_end.begin(), lane_end.end()) - lane_end.begin());
      const long start = i < lane_end.size() ? 0 : lane_end[l];
      if (i > 0 && start >= attempts[0]) expected_at_least += attempts[i];
      lane_end[l] = start + attempts[i];
    }
    ASSERT_GT(expected_at_least, attempts[0]) << "W " << width << ": no rod begins after the bare arm";
    detail::EnsembleStats st;
    const auto batch = detail::simulate_batch(m, d, {SimulateOptions{}}, width, &st);
    for (std::size_t i = 0; i < d.size(); ++i) expect_same_bits(batch[i], alone[i], static_cast<int>(i));
    EXPECT_GE(st.packed_lane_attempts, expected_at_least) << "W " << width;
    EXPECT_LE(st.packed_lane_attempts, st.lane_attempts) << "W " << width;
    EXPECT_TRUE(alone[0].ok && alone[1].ok);  // real runs, not equal failures
  }
}

// The lane kernels of every width against the scalar one on the same numbers (the arithmetic the
// bit-for-bit invariant rests on, checked apart from any model).
TEST(EnsembleKernels, EveryWidthComputesTheScalarNumbers) {
  constexpr int m = 6, S = 16;
  std::vector<double> a(S), b(S), e(S), atol(m * 8, 1e-7), h(8), y(m * 8), K(S * m * 8);
  for (int j = 0; j < S; ++j) {
    a[j] = j % 3 ? 0.1 * (j + 1) / 7.0 : 0.0;
    b[j] = 1.0 / (j + 3.0);
    e[j] = j % 2 ? 1e-3 / (j + 1.0) : 0.0;
  }
  for (int l = 0; l < 8; ++l) h[l] = 1e-3 * (l + 1) / 3.0;
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = std::sin(0.37 * i) * 1e-2;
  for (std::size_t i = 0; i < K.size(); ++i) K[i] = std::cos(1.3 * i) * 5.0;
  const auto w1 = detail::ensemble::lane_kernels_w1();
  for (auto kw : {detail::ensemble::lane_kernels_w4(), detail::ensemble::lane_kernels_w8()}) {
    if (kw.width > detail::ensemble_width()) continue;
    const int W = kw.width;
    // Lane l of width W against the scalar kernel on lane l's numbers alone.
    std::vector<double> yw(m * W), Kw(S * m * W), Yw(m * W), yn(m * W), nw(W), aw(m * W);
    for (int l = 0; l < W; ++l)
      for (int i = 0; i < m; ++i) {
        yw[i * W + l] = y[i * 8 + l];
        aw[i * W + l] = atol[i * 8 + l];
        for (int j = 0; j < S; ++j) Kw[(j * m + i) * W + l] = K[(j * m + i) * 8 + l];
      }
    for (int s = 1; s < S; ++s) {
      std::vector<int> jn;
      std::vector<double> an;
      for (int j = 0; j < s; ++j)
        if (a[j] != 0.0) jn.push_back(j), an.push_back(a[j]);
      const int nz = static_cast<int>(jn.size());
      kw.stage_state(m, nz, jn.data(), an.data(), yw.data(), Kw.data(), h.data(), Yw.data());
      for (int l = 0; l < W; ++l) {
        double y1[m], K1[S * m], Y1[m];
        for (int i = 0; i < m; ++i) {
          y1[i] = yw[i * W + l];
          for (int j = 0; j < S; ++j) K1[j * m + i] = Kw[(j * m + i) * W + l];
        }
        w1.stage_state(m, nz, jn.data(), an.data(), y1, K1, &h[l], Y1);
        for (int i = 0; i < m; ++i) EXPECT_EQ(bits(Yw[i * W + l]), bits(Y1[i])) << "W " << W << " stage " << s;
      }
    }
    kw.step_end(m, S, b.data(), e.data(), yw.data(), Kw.data(), h.data(), 1e-6, aw.data(), yn.data(), nw.data());
    for (int l = 0; l < W; ++l) {
      double y1[m], K1[S * m], a1[m], yn1[m], n1;
      for (int i = 0; i < m; ++i) {
        y1[i] = yw[i * W + l];
        a1[i] = aw[i * W + l];
        for (int j = 0; j < S; ++j) K1[j * m + i] = Kw[(j * m + i) * W + l];
      }
      w1.step_end(m, S, b.data(), e.data(), y1, K1, &h[l], 1e-6, a1, yn1, &n1);
      EXPECT_EQ(bits(nw[l]), bits(n1)) << "W " << W;
      for (int i = 0; i < m; ++i) EXPECT_EQ(bits(yn[i * W + l]), bits(yn1[i])) << "W " << W;
    }
  }
}

}  // namespace
}  // namespace absorber

namespace absorber {
namespace {

// Against ARKStep with the same pair at the same rtol (SUNDIALS' controller: an independent
// implementation) and both against the converged run (ARKStep at rtol 1e-10). The metrics come
// from the step points (the crest model), so at rtol 1e-6 they carry the step placement's error:
// ARKStep's own is up to 1.1e-4 on the peak and 2.2e-5 s on t_a on these designs (the default and
// ten across the main search's box, full 100 s runs). The ensemble must be in the same class:
// within twice ARKStep's worst on each design, and its worst within twice ARKStep's worst.
class EnsembleVsArkStep : public ::testing::TestWithParam<std::string> {};

TEST_P(EnsembleVsArkStep, SameNumbersWithinTheIntegrationTolerance) {
  const Model me = build_model(calibrated(GetParam(), 100.0, IntegratorKind::EnsembleVerner98));
  const Model ma = build_model(calibrated(GetParam(), 100.0, IntegratorKind::Verner98));
  Scenario st = calibrated(GetParam(), 100.0, IntegratorKind::Verner98);
  st.simulation.rtol = 1e-10;
  const Model mt = build_model(st);
  const auto d = designs(me, 11);
  const auto ens = detail::simulate_batch(me, d, {SimulateOptions{}});
  Workspace ws(ma), wt(mt);
  constexpr double kPeakRel = 1.1e-4, kTaS = 2.2e-5;  // ARKStep's worst here (see above)
  double worst_peak[2] = {0, 0}, worst_ta[2] = {0, 0};  // ensemble, ARKStep
  for (std::size_t i = 0; i < d.size(); ++i) {
    const SimulationResult a = simulate(ma, ws, d[i], {});
    const SimulationResult tr = simulate(mt, wt, d[i], {});
    ASSERT_TRUE(a.ok && ens[i].ok && tr.ok) << a.failure << ens[i].failure << tr.failure;
    const Metrics &x = ens[i].metrics, &y = a.metrics, &z = tr.metrics;
    EXPECT_EQ(x.attenuation.censored, z.attenuation.censored) << "design " << i;
    EXPECT_NEAR(x.attenuation.time_s, z.attenuation.time_s, 2 * kTaS) << "design " << i;
    EXPECT_NEAR(x.peak_endpoint_deflection_m / z.peak_endpoint_deflection_m, 1.0, 2 * kPeakRel) << "design " << i;
    EXPECT_NEAR(x.attenuation.time_s, y.attenuation.time_s, 3 * kTaS) << "design " << i;
    EXPECT_NEAR(x.peak_endpoint_deflection_m / y.peak_endpoint_deflection_m, 1.0, 3 * kPeakRel) << "design " << i;
    worst_peak[0] = std::max(worst_peak[0], std::abs(x.peak_endpoint_deflection_m / z.peak_endpoint_deflection_m - 1));
    worst_peak[1] = std::max(worst_peak[1], std::abs(y.peak_endpoint_deflection_m / z.peak_endpoint_deflection_m - 1));
    worst_ta[0] = std::max(worst_ta[0], std::abs(x.attenuation.time_s - z.attenuation.time_s));
    worst_ta[1] = std::max(worst_ta[1], std::abs(y.attenuation.time_s - z.attenuation.time_s));
  }
  EXPECT_LE(worst_peak[0], 2 * worst_peak[1]);
  EXPECT_LE(worst_ta[0], 2 * std::max(worst_ta[1], 1e-6));
}

INSTANTIATE_TEST_SUITE_P(Models, EnsembleVsArkStep, ::testing::Values("exact", "paper"));

}  // namespace
}  // namespace absorber

#include <experimental/simd>

#include "core/fast_trig.hpp"
#include "dynamics/lane_math.hpp"

namespace absorber {
namespace {

// Distance in units in the last place between two doubles of one sign.
long ulps(double a, double b) {
  if (a == b) return 0;
  const auto ia = std::bit_cast<std::int64_t>(a), ib = std::bit_cast<std::int64_t>(b);
  return std::abs(ia - ib);
}

// The lanes' sin and cos (lane_math.hpp): the scalar instance is core/fast_trig.hpp's sincos_fast
// bit for bit, a register of 8 gives each lane the scalar value, and both are within 2 ulp of the
// library's std::sin and std::cos (the scalar path's rule) over the arguments the right-hand sides
// see and beyond (|x| up to 1e3 rad, the library's range above 2^19 included).
TEST(EnsembleTrig, VectorSinCosIsTheScalarOneWithin2UlpOfTheLibrary) {
  using V = std::experimental::fixed_size_simd<double, 8>;
  long worst = 0;
  for (int k = 0; k < 200000; ++k) {
    double x[8];
    for (int l = 0; l < 8; ++l) {
      const int i = 8 * k + l;
      x[l] = (i % 3 == 0 ? 1e3 : i % 3 == 1 ? 10.0 : 0.5) * std::sin(0.7 * i + 0.1) + (i % 97 == 0 ? 1e6 : 0.0);
    }
    V s, c;
    detail::lanes::sincos(V(x, std::experimental::element_aligned), &s, &c);
    for (int l = 0; l < 8; ++l) {
      double s1, c1, s0, c0;
      detail::lanes::sincos(x[l], &s1, &c1);
      detail::sincos_fast(x[l], &s0, &c0);
      ASSERT_EQ(bits(s1), bits(s0)) << x[l];
      ASSERT_EQ(bits(c1), bits(c0)) << x[l];
      ASSERT_EQ(bits(s[l]), bits(s0)) << x[l];
      ASSERT_EQ(bits(c[l]), bits(c0)) << x[l];
      worst = std::max({worst, ulps(s[l], std::sin(x[l])), ulps(c[l], std::cos(x[l]))});
    }
  }
  EXPECT_LE(worst, 2);
}

// The paper model's SIMD right-hand side (paper_lanes_w4/w8) against its scalar one
// (PaperDynamics::accelerations, every single run's) on each lane's own numbers: a design per
// lane, a state and a time per lane, a force pulse on every other lane, and one lane at the
// singular mass matrix (phi = m11 / b4 makes m11 - b4 phi = 0, so det = -(b5 beta)^2 < 0): the
// same slopes bit for bit, and the singular lane flagged where the scalar path fails.
TEST(EnsembleKernels, PaperLanesAreTheScalarRightHandSideBitForBit) {
  const Model m = build_model(calibrated("paper", 12.0, IntegratorKind::EnsembleVerner98));
  const auto d = designs(m, 8);
  for (const auto& [W, fn] : {std::pair{4, detail::ensemble::paper_lanes_w4()}, std::pair{8, detail::ensemble::paper_lanes_w8()}}) {
    if (W > detail::ensemble_width()) continue;  // this CPU has no such registers
    std::vector<std::unique_ptr<detail::KernelRun>> runs;
    detail::ensemble::PaperLanePack pack(W);
    std::vector<double> t(W), Y(4 * W), F(4 * W);
    std::vector<unsigned char> bad(W);
    for (int l = 0; l < W; ++l) {
      runs.push_back(std::make_unique<detail::KernelRun>(m, d[l], SimulateOptions{}));
      detail::Dynamics& dyn = runs.back()->dynamics();
      dyn.start_pulse(l % 2 ? 3.0 + l : 0.0);
      ASSERT_TRUE(pack.pack(l, dyn.paper_numbers(), dyn.paper_absorber(), true, l == 0));
      t[l] = 10.0 + 0.37 * l;
      const double y[4] = {2e-3 * std::sin(1.0 + l), 0.3 * std::cos(0.5 * l), 0.05 * std::cos(2.0 + l), 1.5 * std::sin(0.3 * l)};
      for (int i = 0; i < 4; ++i) Y[i * W + l] = y[i];
    }
    const double* v = runs[2]->dynamics().paper_numbers();
    ASSERT_NE(v[detail::paper::kB4], 0.0);
    Y[0 * W + 2] = v[detail::paper::kM11] / v[detail::paper::kB4];
    fn(pack, t.data(), Y.data(), F.data(), bad.data());
    for (int l = 0; l < W; ++l) {
      double y[4], f[4];
      for (int i = 0; i < 4; ++i) y[i] = Y[i * W + l];
      std::string why;
      const bool ok = detail::rhs(&runs[l]->dynamics(), t[l], y, f, &why);
      EXPECT_EQ(ok, l != 2) << "W " << W << " lane " << l << ": " << why;
      EXPECT_EQ(bad[l] != 0, !ok) << "W " << W << " lane " << l;
      if (!ok) continue;
      for (int i = 0; i < 4; ++i) EXPECT_EQ(bits(F[i * W + l]), bits(f[i])) << "W " << W << " lane " << l << " component " << i;
    }
  }
}

// The one-lane kernels against the Runge-Kutta sums written out as the textbook has them (Hairer,
// Norsett and Wanner, Solving ODEs I, II.1): per component, Y_i = y_i + h sum_{j<s} a_sj K_ji and
// y_new_i = y_i + h sum_j b_j K_ji from 0.0 over j ascending, zero coefficients skipped, and the
// error's weighted RMS norm; bit for bit, since the kernels must keep exactly these operations in
// this order (every single run's numbers and the lanes' invariant depend on it). m = 4, 6 and 8
// take the unrolled instances, 10 the run-time loop.
TEST(EnsembleKernels, OneLaneIsTheTextbookSumsBitForBit) {
  constexpr int S = 16;
  const auto w1 = detail::ensemble::lane_kernels_w1();
  for (int m : {4, 6, 8, 10}) {
    std::vector<double> A(S * S), b(S), e(S), y(m), K(S * m), atol(m);
    for (int s = 0; s < S; ++s)
      for (int j = 0; j < s; ++j) A[s * S + j] = (s + j) % 4 == 1 ? 0.0 : std::sin(0.7 * s + 0.3 * j) / (s + 1.0);
    for (int j = 0; j < S; ++j) {
      b[j] = j > 0 && j < 6 ? 0.0 : 1.0 / (j + 2.0);
      e[j] = j % 3 == 2 ? 0.0 : 1e-3 * std::cos(1.1 * j);
    }
    for (int i = 0; i < m; ++i) {
      y[i] = std::sin(0.37 * i + 0.1) * 1e-2;
      atol[i] = 1e-8 * (i + 1);
    }
    for (int q = 0; q < S * m; ++q) K[q] = std::cos(1.3 * q) * 5.0;
    const double h = 2.7e-3, rtol = 1e-6;
    for (int s = 0; s < S; ++s) {
      std::vector<int> jn;
      std::vector<double> an;
      for (int j = 0; j < s; ++j)
        if (A[s * S + j] != 0.0) jn.push_back(j), an.push_back(A[s * S + j]);
      std::vector<double> Y(m);
      w1.stage_state(m, static_cast<int>(jn.size()), jn.data(), an.data(), y.data(), K.data(), &h, Y.data());
      for (int i = 0; i < m; ++i) {
        double acc = 0.0;
        for (int j = 0; j < s; ++j)
          if (A[s * S + j] != 0.0) acc = acc + A[s * S + j] * K[j * m + i];
        EXPECT_EQ(bits(Y[i]), bits(y[i] + h * acc)) << "m " << m << " stage " << s << " component " << i;
      }
    }
    std::vector<double> yn(m);
    double norm = 0.0;
    w1.step_end(m, S, b.data(), e.data(), y.data(), K.data(), &h, rtol, atol.data(), yn.data(), &norm);
    double sum = 0.0;
    for (int i = 0; i < m; ++i) {
      double ab = 0.0, ae = 0.0;
      for (int j = 0; j < S; ++j) {
        if (b[j] != 0.0) ab = ab + b[j] * K[j * m + i];
        if (e[j] != 0.0) ae = ae + e[j] * K[j * m + i];
      }
      EXPECT_EQ(bits(yn[i]), bits(y[i] + h * ab)) << "m " << m << " component " << i;
      const double w = (h * ae) / (rtol * std::abs(y[i]) + atol[i]);
      sum = sum + w * w;
    }
    EXPECT_EQ(bits(norm), bits(std::sqrt(sum / m))) << "m " << m;
  }
}

}  // namespace
}  // namespace absorber
