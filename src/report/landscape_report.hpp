#pragma once
// absorber-landscape's files: landscape.csv (the 2-D grid, gnuplot's grid layout: a
// blank line between rows), scans.csv (1-D scans through the centre over the whole box and finely
// around it), landscape.json (what was run, the best point of each measure, the centre's local
// robustness and nearest jumps) and report.html (heat maps of t_a and the decay integral, the
// scans). The writers compute nothing.
#include <string>
#include <vector>

#include "absorber/search/landscape.hpp"
#include "absorber/search/optimize.hpp"
#include "report/report.hpp"

namespace absorber {

struct LandscapeRun {
  std::string bounds_file;
  AbsorberFamily family = AbsorberFamily::Rod2to1;
  ObjectiveKind objective = ObjectiveKind::AttenuationTime;
  AbsorberDesign center;
  std::string center_source;  // "optimum.json FILE" or "the box's midpoint"
  Landscape2D grid;
  std::vector<Scan1D> scans;
  LocalRobustness robustness;
  double wall_time_s = 0.0;
};

// export_format ("svg", "pdf", "png"): also the figures at print quality by gnuplot, in DIR/figures/.
ReportOutcome write_landscape(const std::string& dir, const Model& model, const LandscapeRun& run,
                              const std::string& gnuplot = "gnuplot", const std::string& export_format = "");

}  // namespace absorber
