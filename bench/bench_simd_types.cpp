// Which SIMD type should the ensemble's lanes use? The exact model's lane right-hand side
// (floating_frame_kernel.hpp's ff::accelerations with the Sec 8 joint motion and the pulse, as
// ensemble/exact_lanes_w8.cpp runs it) instantiated over GCC's std::experimental::simd, xsimd and
// Highway, on lanes packed by the library's own ExactLanePack from real designs of
// bounds/paper.json's box, 1 and 3 modes. Prints nanoseconds per lane-RHS call (one call
// computes W lanes; the thread's CPU time), the median of interleaved repeats, the median of the
// repeats' ratios to the library's own call, and whether each type's slopes equal the
// library's exact_lanes_w4/w8 bit for bit (the ensemble's rule: a lane's numbers are a run's alone).
//   bench_simd_types [repeats=101] [calls_per_repeat=2000]
//
// One source, compiled four times (bench/CMakeLists.txt): BENCH_SIMD_PART 4 (-mavx2: std::simd
// and xsimd, the library's W = 4 flags), 8 (-mavx512f: std::simd and xsimd, the library's W = 8
// flags), 41 and 81 (Highway's static AVX2 / AVX3 targets need FMA, BMI2, F16C and AVX512VL/DQ/BW
// as well; std::simd is compiled there again so that the flags' own effect is seen), 0 (main).
// Every part keeps -ffp-contract=off, as the library's kernels do.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "dynamics/ensemble/exact_lanes.hpp"

namespace absorber::detail::ensemble::simd_bench {

// One lane-RHS over any Traits type: exact_lanes_simd.hpp's exact_lanes_n written with Traits only.
template <class T, int W, int N>
void lanes_n(const ExactLanePack& p, bool sec8, const double* t, const double* Y, double* F, unsigned char* bad) {
  using L = lanes::Traits<T>;
  constexpr int n = N + 1;
  T eta[n], eta_dot[n], acc[n];
  for (int a = 0; a < n; ++a) {
    eta[a] = L::load(Y + a * W);
    eta_dot[a] = L::load(Y + (n + a) * W);
  }
  const T tt = L::load(t), pulse = L::load(p.pulse());
  const auto ok = ff::accelerations<T, N>(p.data(), ff::joint_motion<T>(sec8, tt), eta, eta_dot, pulse, acc);
  for (int a = 0; a < n; ++a) {
    for (int l = 0; l < W; ++l) F[a * W + l] = Y[(n + a) * W + l];
    L::store(acc[a], F + (n + a) * W);
  }
  const T okv = L::select(ok, T(1.0), T(0.0));
  for (int l = 0; l < W; ++l) bad[l] = L::lane(okv, l) == 0.0;
}

template <class T, int W>
void lanes(const ExactLanePack& p, bool sec8, const double* t, const double* Y, double* F, unsigned char* bad) {
  if (p.modes() == 1) return lanes_n<T, W, 1>(p, sec8, t, Y, F, bad);
  if (p.modes() == 3) return lanes_n<T, W, 3>(p, sec8, t, Y, F, bad);
  std::fprintf(stderr, "bench_simd_types: only 1 and 3 modes are instantiated\n");
  std::abort();
}

struct Candidate {
  const char* name;
  int width;
  ExactLanesFn fn;
};
// Each part's candidates (none where its library is absent).
std::vector<Candidate> part4();
std::vector<Candidate> part8();
std::vector<Candidate> part41();
std::vector<Candidate> part81();

}  // namespace absorber::detail::ensemble::simd_bench

#if BENCH_SIMD_PART == 4 || BENCH_SIMD_PART == 8
// ---------------------------------------------------------------------------------------- xsimd
#include <xsimd/xsimd.hpp>

namespace absorber::detail::lanes {
template <class A>
struct Traits<xsimd::batch<double, A>> {
  using T = xsimd::batch<double, A>;
  using Mask = xsimd::batch_bool<double, A>;
  static constexpr int width = static_cast<int>(T::size);
  static T load(const double* p) { return T::load_unaligned(p); }
  static void store(const T& v, double* p) { v.store_unaligned(p); }
  static T sqrt(const T& x) { return xsimd::sqrt(x); }
  static T abs(const T& x) { return xsimd::abs(x); }
  static T floor(const T& x) { return xsimd::floor(x); }
  static T select(const Mask& m, const T& a, const T& b) { return xsimd::select(m, a, b); }
  static bool any(const Mask& m) { return xsimd::any(m); }
  static double lane(const T& v, int l) {
    double b[width];
    v.store_unaligned(b);
    return b[l];
  }
  static void set_lane(T& v, int l, double x) {
    double b[width];
    v.store_unaligned(b);
    b[l] = x;
    v = T::load_unaligned(b);
  }
};
// std::simd with the deduced ABI uses the library's own Traits (lane_math.hpp: any std::simd ABI).
}  // namespace absorber::detail::lanes

namespace absorber::detail::ensemble::simd_bench {
template <int W>
using NativeStd = std::experimental::simd<double, std::experimental::simd_abi::deduce_t<double, W>>;
#if BENCH_SIMD_PART == 4
std::vector<Candidate> part4() {
  using S = std::experimental::fixed_size_simd<double, 4>;
  using X = xsimd::batch<double, xsimd::avx2>;
  static_assert(NativeStd<4>::size() == 4);
  return {{"std::simd, fixed_size ABI", 4, &lanes<S, 4>}, {"std::simd, deduced ABI", 4, &lanes<NativeStd<4>, 4>},
          {"xsimd avx2", 4, &lanes<X, 4>}};
}
#else
std::vector<Candidate> part8() {
  using S = std::experimental::fixed_size_simd<double, 8>;
  using X = xsimd::batch<double, xsimd::avx512f>;
  static_assert(NativeStd<8>::size() == 8);
  return {{"std::simd, fixed_size ABI", 8, &lanes<S, 8>}, {"std::simd, deduced ABI", 8, &lanes<NativeStd<8>, 8>},
          {"xsimd avx512f", 8, &lanes<X, 8>}};
}
#endif
}  // namespace absorber::detail::ensemble::simd_bench

#elif BENCH_SIMD_PART == 41 || BENCH_SIMD_PART == 81
// -------------------------------------------------------------------------------------- Highway
// Highway's vectors have operators among themselves but no constructor from a double and no
// mixed double/vector arithmetic, which the kernel's expressions (0.5 * z, q == 1.0) use: a thin
// wrapper adds them, each one Highway operation.
#include <hwy/highway.h>

namespace absorber::detail::ensemble::simd_bench {
namespace hn = hwy::HWY_NAMESPACE;

template <int W>
struct HwyMask {
  using D = hn::FixedTag<double, W>;
  hn::Mask<D> m;
  friend HwyMask operator!(const HwyMask& a) { return {hn::Not(a.m)}; }
  friend HwyMask operator&&(const HwyMask& a, const HwyMask& b) { return {hn::And(a.m, b.m)}; }
};

template <int W>
struct HwyVec {
  using D = hn::FixedTag<double, W>;
  using M = HwyMask<W>;
  hn::Vec<D> v;
  HwyVec() : v(hn::Zero(D())) {}
  HwyVec(double x) : v(hn::Set(D(), x)) {}  // NOLINT: implicit, as std::simd's broadcast
  explicit HwyVec(hn::Vec<D> x) : v(x) {}
  friend HwyVec operator+(const HwyVec& a, const HwyVec& b) { return HwyVec(hn::Add(a.v, b.v)); }
  friend HwyVec operator-(const HwyVec& a, const HwyVec& b) { return HwyVec(hn::Sub(a.v, b.v)); }
  friend HwyVec operator*(const HwyVec& a, const HwyVec& b) { return HwyVec(hn::Mul(a.v, b.v)); }
  friend HwyVec operator/(const HwyVec& a, const HwyVec& b) { return HwyVec(hn::Div(a.v, b.v)); }
  friend HwyVec operator-(const HwyVec& a) { return HwyVec(hn::Neg(a.v)); }
  HwyVec& operator+=(const HwyVec& b) { return *this = *this + b; }
  HwyVec& operator-=(const HwyVec& b) { return *this = *this - b; }
  friend M operator==(const HwyVec& a, const HwyVec& b) { return {hn::Eq(a.v, b.v)}; }
  friend M operator!=(const HwyVec& a, const HwyVec& b) { return {hn::Ne(a.v, b.v)}; }
  friend M operator<(const HwyVec& a, const HwyVec& b) { return {hn::Lt(a.v, b.v)}; }
  friend M operator>(const HwyVec& a, const HwyVec& b) { return {hn::Gt(a.v, b.v)}; }
  friend M operator<=(const HwyVec& a, const HwyVec& b) { return {hn::Le(a.v, b.v)}; }
  friend M operator>=(const HwyVec& a, const HwyVec& b) { return {hn::Ge(a.v, b.v)}; }
};

}  // namespace absorber::detail::ensemble::simd_bench

namespace absorber::detail::lanes {
template <int W>
struct Traits<ensemble::simd_bench::HwyVec<W>> {
  using T = ensemble::simd_bench::HwyVec<W>;
  using Mask = ensemble::simd_bench::HwyMask<W>;
  using D = typename T::D;
  static constexpr int width = W;
  static T load(const double* p) { return T(hwy::HWY_NAMESPACE::LoadU(D(), p)); }
  static void store(const T& x, double* p) { hwy::HWY_NAMESPACE::StoreU(x.v, D(), p); }
  static T sqrt(const T& x) { return T(hwy::HWY_NAMESPACE::Sqrt(x.v)); }
  static T abs(const T& x) { return T(hwy::HWY_NAMESPACE::Abs(x.v)); }
  static T floor(const T& x) { return T(hwy::HWY_NAMESPACE::Floor(x.v)); }
  static T select(const Mask& m, const T& a, const T& b) { return T(hwy::HWY_NAMESPACE::IfThenElse(m.m, a.v, b.v)); }
  static bool any(const Mask& m) { return !hwy::HWY_NAMESPACE::AllFalse(D(), m.m); }
  static double lane(const T& x, int l) {
    double b[W];
    store(x, b);
    return b[l];
  }
  static void set_lane(T& x, int l, double y) {
    double b[W];
    store(x, b);
    b[l] = y;
    x = load(b);
  }
};
// std::simd with the deduced ABI uses the library's own Traits (lane_math.hpp: any std::simd ABI).
}  // namespace absorber::detail::lanes

namespace absorber::detail::ensemble::simd_bench {
template <int W>
using NativeStd = std::experimental::simd<double, std::experimental::simd_abi::deduce_t<double, W>>;
#if BENCH_SIMD_PART == 41
std::vector<Candidate> part41() {
  using S = std::experimental::fixed_size_simd<double, 4>;
  return {{"std::simd fixed_size, Highway's flags", 4, &lanes<S, 4>}, {"Highway (static target)", 4, &lanes<HwyVec<4>, 4>}};
}
#else
std::vector<Candidate> part81() {
  using S = std::experimental::fixed_size_simd<double, 8>;
  return {{"std::simd fixed_size, Highway's flags", 8, &lanes<S, 8>}, {"Highway (static target)", 8, &lanes<HwyVec<8>, 8>}};
}
#endif
}  // namespace absorber::detail::ensemble::simd_bench

#else
// ----------------------------------------------------------------------------------------- main
#include <algorithm>
#include <ctime>
#include <cmath>
#include <map>
#include <memory>

#include "absorber/analysis/calibration.hpp"
#include "absorber/search/optimize.hpp"
#include "dynamics/kernel_run.hpp"

namespace absorber::detail::ensemble::simd_bench {
#ifndef BENCH_SIMD_HAVE_HWY
std::vector<Candidate> part41() { return {}; }  // Highway's headers were not found at configure time
std::vector<Candidate> part81() { return {}; }
#endif
namespace {

// The thread's CPU time, not the wall clock: on a loaded machine the time this thread was not
// running is left out, so the types' ratios do not follow the other processes' load.
double now_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Inputs of one lane-RHS call: the packed arms, and many (t, Y) points in the lane layout.
struct Inputs {
  std::unique_ptr<ExactLanePack> pulsed, unpulsed, mixed;
  std::vector<std::unique_ptr<KernelRun>> runs;  // own the arms the packs were read from
  std::vector<double> t, Y;                      // points * W, points * m * W
  int m = 0, points = 0;
};

// W designs across bounds/paper.json's box (the main job's scenario), each run by the library up
// to its impact in pulse mode: the arm (FFData), the pulse force and the state at the impact come
// from the library (KernelRun, as the ensemble's start_phase packs them). The points are that
// state perturbed, over the Sec 8 motion's times, so the joints and beta vary across lanes.
Inputs make_inputs(int W, int modes, int points) {
  OptimizeProblem prob = read_bounds_file(std::string(ABSORBER_SOURCE_DIR) + "/bounds/paper.json");
  Scenario s = prob.scenario;
  s.modes = modes;
  s.impact.mode = ImpactMode::Pulse;  // the pulse's force path is timed as well
  // One model per mode count (its impact calibration is most of this program's set-up time); the
  // runs refer to it, so it lives to the end.
  static std::map<int, std::unique_ptr<Model>> models;
  if (!models.count(modes)) models[modes] = std::make_unique<Model>(build_model(s));
  const Model& model = *models[modes];
  const DesignBounds& b = prob.options.bounds;
  Inputs in;
  in.pulsed = std::make_unique<ExactLanePack>(W, modes);
  in.unpulsed = std::make_unique<ExactLanePack>(W, modes);
  in.mixed = std::make_unique<ExactLanePack>(W, modes);
  std::vector<double> x0;
  for (int l = 0; l < W; ++l) {
    std::vector<double> x;
    for (std::size_t v = 0; v < b.ranges.size(); ++v) {
      const double u = std::fmod((l + 1) * (0.618034 + 0.1 * static_cast<double>(v)), 1.0);
      x.push_back(b.ranges[v].lower + u * (b.ranges[v].upper - b.ranges[v].lower));
    }
    const AbsorberDesign d = b.to_design(x, model.scenario().absorber.design);
    auto run = std::make_unique<KernelRun>(model, d, SimulateOptions{});
    run->begin();
    while (run->next_phase() && !run->phase().pulse) {
    }
    const FloatingFrameArm* arm = run->dynamics().prescribed_arm();
    const double force = run->dynamics().pulse_force_N();
    // The Sec8 joints' motion (the slopes below are taken with sec8 = true); lane 0 sets the kind.
    if (!arm || force == 0.0 || !in.pulsed->pack(l, arm->data(), true, force, l == 0) ||
        !in.unpulsed->pack(l, arm->data(), true, 0.0, l == 0) || !in.mixed->pack(l, arm->data(), true, l % 2 ? force : 0.0, l == 0)) {
      std::fprintf(stderr, "bench_simd_types: design %d has no prescribed exact arm with a pulse\n", l);
      std::exit(1);
    }
    in.m = 2 * run->dofs();
    for (int i = 0; i < in.m; ++i) x0.push_back(run->state()[i]);
    in.runs.push_back(std::move(run));
  }
  in.points = points;
  in.t.resize(static_cast<std::size_t>(points * W));
  in.Y.resize(static_cast<std::size_t>(points * in.m * W));
  for (int k = 0; k < points; ++k)
    for (int l = 0; l < W; ++l) {
      in.t[k * W + l] = 0.37 * k + 1.9 * l;
      for (int i = 0; i < in.m; ++i) {
        const double wiggle = std::sin(1.3 * k + 0.7 * i + 2.1 * l);  // deterministic, in [-1, 1]
        const double x = x0[l * in.m + i];
        in.Y[(static_cast<std::size_t>(k) * in.m + i) * W + l] = x + (0.5 * std::abs(x) + 0.02) * wiggle;
      }
    }
  return in;
}

// Largest difference in units in the last place between two arrays (0: bit for bit).
long max_ulp(const std::vector<double>& a, const std::vector<double>& b) {
  long worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(double)) == 0) continue;
    std::int64_t ia, ib;
    std::memcpy(&ia, &a[i], 8), std::memcpy(&ib, &b[i], 8);
    if (ia < 0) ia = INT64_MIN - ia;
    if (ib < 0) ib = INT64_MIN - ib;
    worst = std::max(worst, static_cast<long>(std::min<std::int64_t>(std::abs(ia - ib), 1L << 40)));
    if (worst == 0) worst = 1;  // +0 and -0: one bit differs
  }
  return worst;
}

// Every point through fn with each of the three packs: the slopes and bad flags, concatenated.
std::vector<double> all_slopes(const Inputs& in, int W, ExactLanesFn fn) {
  std::vector<double> out, F(static_cast<std::size_t>(in.m * W));
  std::vector<unsigned char> bad(static_cast<std::size_t>(W));
  for (const ExactLanePack* p : {in.pulsed.get(), in.unpulsed.get(), in.mixed.get()})
    for (int k = 0; k < in.points; ++k) {
      fn(*p, true, &in.t[k * W], &in.Y[static_cast<std::size_t>(k) * in.m * W], F.data(), bad.data());
      out.insert(out.end(), F.begin(), F.end());
      for (unsigned char c : bad) out.push_back(c);
    }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void bench_width(int W, int modes, const std::vector<Candidate>& cands, int repeats, int calls) {
  const Inputs in = make_inputs(W, modes, 64);
  const ExactLanesFn ref = W == 8 ? exact_lanes_w8() : exact_lanes_w4();
  std::vector<Candidate> all{{"std::simd (library, exact_lanes_w)", W, ref}};
  all.insert(all.end(), cands.begin(), cands.end());
  const std::vector<double> want = all_slopes(in, W, ref);
  {  // the comparison can fail: one flipped last bit of one slope must read as one ulp
    std::vector<double> flipped = want;
    std::uint64_t u;
    std::memcpy(&u, &flipped[0], 8), u ^= 1u, std::memcpy(&flipped[0], &u, 8);
    if (max_ulp(flipped, want) != 1) {
      std::fprintf(stderr, "bench_simd_types: the bit-for-bit comparison missed a flipped bit\n");
      std::exit(1);
    }
  }
  std::vector<std::vector<double>> ns(all.size());
  std::vector<double> F(static_cast<std::size_t>(in.m * W));
  std::vector<unsigned char> bad(static_cast<std::size_t>(W));
  double sink = 0.0;
  for (int r = 0; r < repeats; ++r)
    for (std::size_t c = 0; c < all.size(); ++c) {  // interleaved: every type in every repeat
      const double t0 = now_s();
      for (int i = 0; i < calls; ++i) {
        const int k = i % in.points;
        all[c].fn(*in.pulsed, true, &in.t[k * W], &in.Y[static_cast<std::size_t>(k) * in.m * W], F.data(), bad.data());
        sink += F[static_cast<std::size_t>(in.m * W - 1)];
      }
      ns[c].push_back((now_s() - t0) / calls * 1e9);
    }
  for (std::size_t c = 0; c < all.size(); ++c) {
    const long ulp = max_ulp(all_slopes(in, W, all[c].fn), want);
    std::vector<double> ratio;  // per repeat, against the library's call in the same repeat
    for (int r = 0; r < repeats; ++r) ratio.push_back(ns[c][r] / ns[0][r]);
    std::printf("| %d | %d | %-36s | %8.1f | %5.2f | %s |\n", W, modes, all[c].name, median(ns[c]), median(ratio),
                ulp == 0 ? "yes" : ("no (" + std::to_string(ulp) + " ulp)").c_str());
  }
  if (sink == 12345.678) std::printf("\n");  // keeps the calls
}

}  // namespace
}  // namespace absorber::detail::ensemble::simd_bench

int main(int argc, char** argv) {
  using namespace absorber::detail::ensemble::simd_bench;
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 101, calls = argc > 2 ? std::atoi(argv[2]) : 2000;
  if (repeats < 1 || calls < 1) {
    std::fprintf(stderr, "bench_simd_types: repeats (%s) and calls per repeat must be positive integers\n", argc > 1 ? argv[1] : "");
    return 2;
  }
  std::printf("ns per lane-RHS call (W lanes at once, thread CPU time), median of %d interleaved repeats of %d calls;"
              " vs library: the median of the repeats' ratios; pulse on, Sec 8 motion\n",
              repeats, calls);
  std::printf("| W | modes | type | ns/call | vs library | bit for bit |\n|---|---|---|---|---|---|\n");
  for (int modes : {1, 3}) {
    std::vector<Candidate> c4 = part4(), c8 = part8();
    for (const auto& c : part41()) c4.push_back(c);
    for (const auto& c : part81()) c8.push_back(c);
    bench_width(4, modes, c4, repeats, calls);
    bench_width(8, modes, c8, repeats, calls);
  }
  return 0;
}
#endif
