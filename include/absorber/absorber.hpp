#pragma once
// absorber-opt's public API in one include: what a design script needs.
//
//   scenario (parse, validate, default)  ->  Model (data)  ->  build_model (calibrated)  ->
//   simulate / run_slow_flow / activation_at_impact   and   read_bounds_file -> optimize
//   -> summary_json / OptimizeSummary
//
// Layers, lowest first (docs/architecture.md): core, model, dynamics, analysis, search,
// report. Everything else is internal (src/), not installed.
#include "absorber/core/error.hpp"
#include "absorber/model/absorber_family.hpp"
#include "absorber/model/coefficients.hpp"
#include "absorber/model/mode_shape.hpp"
#include "absorber/model/model.hpp"
#include "absorber/model/motion.hpp"
#include "absorber/model/paper.hpp"
#include "absorber/model/quadrature.hpp"
#include "absorber/model/scenario.hpp"
#include "absorber/dynamics/impact.hpp"
#include "absorber/dynamics/metrics.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "absorber/analysis/calibration.hpp"
#include "absorber/analysis/slow_flow.hpp"
#include "absorber/search/algorithm.hpp"
#include "absorber/search/compare.hpp"
#include "absorber/search/evaluator.hpp"
#include "absorber/search/executor.hpp"
#include "absorber/search/landscape.hpp"
#include "absorber/search/mopso.hpp"
#include "absorber/search/objective.hpp"
#include "absorber/search/optimize.hpp"
#include "absorber/search/polish.hpp"
#include "absorber/search/pso.hpp"
#include "absorber/search/robust.hpp"
#include "absorber/search/search_rules.hpp"
#include "absorber/report/summary.hpp"
