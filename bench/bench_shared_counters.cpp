// False sharing, measured on a shared machine: the paper model's right-hand side on 2 threads,
// each storing a counter after every call (as the ensemble's register stored its EnsembleStats
// until 2026-12-25), the two counters adjacent (one 64-byte cache line, as a vector of the
// threads' stats had them) or 64 bytes apart. Blocks of 256 calls are timed on the thread's CPU
// clock and classed by whether the other thread made progress during the block (both running) or
// not (alone), so the machine's load does not enter the comparison. bench/README.md has the numbers.
// Usage: bench_shared_counters [seconds per configuration=1.5] [repeats=4]
#include <time.h>

#include <atomic>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>
#include "absorber/analysis/calibration.hpp"
#include "dynamics/dynamics.hpp"
#include "dynamics/kernel_run.hpp"
using namespace absorber;
static double cpu() { timespec t; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
static double wall() { timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
struct Stats { long a = 0, b = 0, c = 0; int w = 0; };  // 32 bytes, as EnsembleStats
Stats adjacent[2];
struct alignas(64) Padded { Stats s; };
Padded padded[2];
alignas(64) std::atomic<long> hb0{0};
alignas(64) std::atomic<long> hb1{0};
volatile double sink;
int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 1.5;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 4;
  Scenario s = paper_scenario(); s.model = "paper"; s.impact.target_peak_m = 0.0881; s.simulation.integrator = IntegratorKind::EnsembleVerner98;
  const Model me = build_model(s);
  for (int rep = 0; rep < repeats; ++rep)
  for (int mode = 0; mode < 2; ++mode) {
    double co_cpu[2] = {0, 0}, solo_cpu[2] = {0, 0};
    long co_n[2] = {0, 0}, solo_n[2] = {0, 0};
    auto body = [&](int k) {
      detail::KernelRun run(me, me.scenario().absorber.design, SimulateOptions{});
      run.begin();
      run.next_phase();
      run.next_phase();
      detail::Dynamics& d = run.dynamics();
      double y[8], f[8];
      for (int i = 0; i < run.state_size(); ++i) y[i] = run.state()[i] + 1e-3 * (i + 1);
      std::string why;
      long* counter = mode == 0 ? &adjacent[k].c : &padded[k].s.c;
      std::atomic<long>& mine = k == 0 ? hb0 : hb1;
      std::atomic<long>& other = k == 0 ? hb1 : hb0;
      long seen = other.load(std::memory_order_relaxed);
      const double end = wall() + seconds;
      double t = 1.0;
      while (wall() < end) {
        const double c0 = cpu();
        for (int i = 0; i < 256; ++i) {
          detail::rhs(&d, t, y, f, &why);
          ++*counter;
          t += 1e-6;
          y[0] += 1e-15 * f[0];
        }
        const double c1 = cpu();
        const long o = other.load(std::memory_order_relaxed);
        if (o != seen) co_cpu[k] += c1 - c0, ++co_n[k]; else solo_cpu[k] += c1 - c0, ++solo_n[k];
        seen = o;
        mine.fetch_add(1, std::memory_order_relaxed);
      }
      sink = y[0];
    };
    std::thread a(body, 0), b(body, 1);
    a.join(); b.join();
    for (int k = 0; k < 2; ++k)
      std::printf("%s thread %d: both running %6ld blocks %.2f ns per rhs | alone %6ld blocks %.2f ns per rhs\n", mode == 0 ? "adjacent" : "padded  ", k,
                  co_n[k], co_n[k] ? 1e9 * co_cpu[k] / (256.0 * co_n[k]) : 0.0, solo_n[k], solo_n[k] ? 1e9 * solo_cpu[k] / (256.0 * solo_n[k]) : 0.0);
  }
}
