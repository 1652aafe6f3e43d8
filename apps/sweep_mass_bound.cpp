// A design script: how much does the best attenuation time depend on the heaviest absorber
// allowed? Sweeps the upper bound of m3 and calls the optimiser for each.
//
//   absorber-sweep bounds/paper.json 0.06 0.1 0.2 0.3
//
// It uses only the installed library (find_package(absorber), see tests/consumer/).
#include <absorber/absorber.hpp>
#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s BOUNDS.json M3_UPPER_KG...\n", argv[0]);
    return 2;
  }
  try {
    absorber::OptimizeProblem problem = absorber::read_bounds_file(argv[1]);
    const absorber::Model model = absorber::build_model(problem.scenario);  // built once, shared
    std::printf("m3_upper_kg,m3_kg,c2_N_m_s_per_rad,rc3_m,r_m,attenuation_time_s,censored,residual_deflection_m\n");
    for (int i = 2; i < argc; ++i) {
      absorber::OptimizeOptions options = problem.options;
      options.bounds.range("m3_kg").upper = std::stod(argv[i]);  // a rod bounds file
      std::string error;
      if (!options.IsValid(&error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 2;
      }
      const absorber::OptimizeSummary s = absorber::optimize(model, options);
      const auto& d = s.optimum.design;
      const auto& m = s.optimum.metrics;
      std::printf("%g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%.6g\n", options.bounds.range("m3_kg").upper, d.m3_kg, d.c2_N_m_s_per_rad,
                  d.rc3_m, d.r_m, m.attenuation.time_s, m.attenuation.censored ? 1 : 0, m.residual_deflection_m);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 2;
  }
  return 0;
}
