// The ensemble integrator against today's kernel (ARKStep, Verner 9(8)) on a batch of designs
// across the main search's box: time per 100 s run, right-hand sides per second, lane utilisation
// (how much of each register did useful work) per width, and the 2-thread efficiency of the batch
// evaluator. Ratios come from one run with the configurations interleaved, repeated; the medians
// are printed, of the wall time and of the process's CPU time (user + system, all threads: on a
// shared machine the wall time of 2 threads says little, their CPU time what the work cost).
// Usage: bench_ensemble [designs=16] [repeats=3] [model=exact|paper|both]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <sys/resource.h>

#include "absorber/analysis/calibration.hpp"
#include "absorber/search/objective.hpp"
#include "dynamics/ensemble/ensemble.hpp"

using namespace absorber;

namespace {

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
double cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

Scenario calibrated(const std::string& model, IntegratorKind kind) {
  Scenario s = paper_scenario();  // the paper as printed: each case sets what it changes
  s.model = model;
  s.impact.target_peak_m = 0.0881;
  s.simulation.integrator = kind;
  return s;
}

std::vector<AbsorberDesign> box_designs(const AbsorberDesign& base, int n) {
  std::vector<AbsorberDesign> d;
  for (int k = 0; k < n; ++k) {
    AbsorberDesign x = base;
    const double u = std::fmod(k * 0.618034, 1.0), v = std::fmod(k * 0.414214, 1.0);
    x.m3_kg = 0.05 + 0.25 * u;
    x.c2_N_m_s_per_rad = 1e-4 + 9e-4 * v;
    x.rc3_m = 0.1 + 0.4 * (1.0 - u);
    x.r_m = 0.2 + 0.6 * v;
    d.push_back(x);
  }
  return d;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Row {
  std::string name;
  std::vector<double> seconds, cpu_seconds;
  double rhs = 0, utilisation = -1;
};

void bench_model(const std::string& model_name, int n, int repeats) {
  const Model ma = build_model(calibrated(model_name, IntegratorKind::Verner98));
  const Model me = build_model(calibrated(model_name, IntegratorKind::EnsembleVerner98));
  const auto designs = box_designs(ma.scenario().absorber.design, n);
  std::vector<std::optional<AbsorberDesign>> od(designs.begin(), designs.end());
  std::vector<Row> rows;
  const int widest = detail::ensemble_width();
  std::vector<int> widths{1};
  if (widest >= 4) widths.push_back(4);
  if (widest >= 8) widths.push_back(8);
  rows.push_back({"ARKStep, 1 thread"});
  for (int w : widths) rows.push_back({"ensemble W=" + std::to_string(w) + ", 1 thread"});
  rows.push_back({"ARKStep evaluator, 2 threads"});
  rows.push_back({"ensemble evaluator, 2 threads"});
  rows.push_back({"ARKStep evaluator, 1 thread"});
  rows.push_back({"ensemble evaluator, 1 thread"});
  const EvaluationOptions eo{false, ObjectiveKind::AttenuationTime, {}};
  for (int rep = 0; rep < repeats; ++rep) {
    std::size_t r = 0;
    {  // today's kernel, one design after the other
      Workspace ws(ma);
      long rhs = 0;
      const double t0 = now_s(), c0 = cpu_s();
      for (const auto& d : designs) rhs += simulate(ma, ws, d, {}).rhs_evaluations;
      rows[r].seconds.push_back(now_s() - t0);
      rows[r].cpu_seconds.push_back(cpu_s() - c0);
      rows[r++].rhs = static_cast<double>(rhs);
    }
    for (int w : widths) {
      detail::EnsembleStats st;
      const double t0 = now_s(), c0 = cpu_s();
      const auto res = detail::simulate_batch(me, od, {SimulateOptions{}}, w, &st);
      rows[r].seconds.push_back(now_s() - t0);
      rows[r].cpu_seconds.push_back(cpu_s() - c0);
      rows[r].rhs = static_cast<double>(st.rhs_evaluations);
      rows[r++].utilisation = st.utilisation();
    }
    for (int threads : {2, 1}) {
      for (const Model* m : {&ma, &me}) {
        BatchDesignEvaluator ev(*m, threads, eo);
        const double t0 = now_s(), c0 = cpu_s();
        const auto out = ev.evaluate(designs, {});
        double rhs = 0;
        for (const auto& e : out) rhs += static_cast<double>(e.rhs_evaluations);
        rows[r].seconds.push_back(now_s() - t0);
        rows[r].cpu_seconds.push_back(cpu_s() - c0);
        rows[r++].rhs = rhs;
      }
    }
  }
  const double base = median(rows[0].seconds);
  std::printf("\n%s model (1 mode), %d designs x 100 s, calibrated impact, %d repeats (median):\n", model_name.c_str(), n, repeats);
  std::printf("  %-32s %12s %12s %14s %8s %12s %14s\n", "configuration", "batch s", "ms per run", "M rhs per s", "vs ARK", "lanes used",
              "CPU ms per run");
  for (const Row& row : rows) {
    const double s = median(row.seconds);
    char util[32] = "-";
    if (row.utilisation >= 0) std::snprintf(util, sizeof util, "%.1f %%", 100.0 * row.utilisation);
    std::printf("  %-32s %12.3f %12.2f %14.2f %8.2f %12s %14.2f\n", row.name.c_str(), s, 1e3 * s / n, row.rhs / s / 1e6, base / s, util,
                1e3 * median(row.cpu_seconds) / n);
  }
  const std::size_t k = rows.size();
  std::printf("  2-thread efficiency (t1 / (2 t2)): ARKStep %.2f, ensemble %.2f\n",
              median(rows[k - 2].seconds) / (2 * median(rows[k - 4].seconds)),
              median(rows[k - 1].seconds) / (2 * median(rows[k - 3].seconds)));
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 16;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  const std::string which = argc > 3 ? argv[3] : "both";
  std::printf("widest ensemble width on this CPU: %d\n", detail::ensemble_width());
  if (which != "paper") bench_model("exact", n, repeats);
  if (which != "exact") bench_model("paper", n, repeats);
}
