#include "absorber/search/polish.hpp"

#include <algorithm>
#include <nlopt.hpp>

namespace absorber {

std::string to_string(PolishAlgorithm a) {
  switch (a) {
    case PolishAlgorithm::None: return "none";
    case PolishAlgorithm::Sbplx: return "LN_SBPLX";
    case PolishAlgorithm::Bobyqa: return "LN_BOBYQA";
    case PolishAlgorithm::NelderMead: return "LN_NELDERMEAD";
  }
  return "?";
}

namespace {

nlopt::algorithm nlopt_algorithm(PolishAlgorithm a) {
  switch (a) {
    case PolishAlgorithm::Bobyqa: return nlopt::LN_BOBYQA;
    case PolishAlgorithm::NelderMead: return nlopt::LN_NELDERMEAD;
    default: return nlopt::LN_SBPLX;
  }
}

std::string result_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "maxeval reached";
    case nlopt::MAXTIME_REACHED: return "maxtime reached";
    default: return "code " + std::to_string(static_cast<int>(r));
  }
}

struct Context {
  const Box* box;
  const std::function<double(const std::vector<double>&)>* f;
  const std::atomic<bool>* stop;
  PolishResult* best;
};

double objective(const std::vector<double>& xin, std::vector<double>& /*grad*/, void* data) {
  auto& c = *static_cast<Context*>(data);
  if (c.stop && c.stop->load()) throw nlopt::forced_stop();
  std::vector<double> x = xin;
  for (std::size_t j = 0; j < x.size(); ++j) x[j] = std::clamp(x[j], c.box->lower[j], c.box->upper[j]);
  const double v = (*c.f)(x);
  ++c.best->evaluations;
  if (v < c.best->f) {
    c.best->f = v;
    c.best->x = x;
  }
  return v;
}

}  // namespace

PolishResult polish_minimize(const PolishOptions& o, const Box& box,
                             const std::function<double(const std::vector<double>&)>& f, const std::vector<double>& x0,
                             double f0, const std::atomic<bool>* stop) {
  PolishResult best;
  best.x = x0;
  best.f = f0;
  if (o.algorithm == PolishAlgorithm::None || o.max_evaluations <= 0) {
    best.result = "skipped";
    return best;
  }
  const std::size_t d = box.dim();
  nlopt::opt opt(nlopt_algorithm(o.algorithm), static_cast<unsigned>(d));
  opt.set_lower_bounds(box.lower);
  opt.set_upper_bounds(box.upper);
  opt.set_maxeval(o.max_evaluations);
  opt.set_xtol_rel(o.xtol_rel);
  // Explicit initial step: a fraction of each range, pointed away from a bound the start sits on.
  std::vector<double> step(d);
  for (std::size_t j = 0; j < d; ++j) {
    const double h = o.initial_step_fraction * (box.upper[j] - box.lower[j]);
    step[j] = x0[j] + h <= box.upper[j] ? h : -h;
  }
  opt.set_initial_step(step);
  Context ctx{&box, &f, stop, &best};
  opt.set_min_objective(objective, &ctx);
  std::vector<double> x = x0;
  for (std::size_t j = 0; j < d; ++j) x[j] = std::clamp(x[j], box.lower[j], box.upper[j]);
  double fx = f0;
  try {
    best.result = result_name(opt.optimize(x, fx));
  } catch (const nlopt::roundoff_limited&) {
    best.result = "roundoff limited (result used)";
  } catch (const nlopt::forced_stop&) {
    best.result = "interrupted";
    best.interrupted = true;
  } catch (const std::exception& e) {
    best.result = std::string("failed: ") + e.what();
  }
  return best;  // the best point seen, which includes the start: never worse
}

}  // namespace absorber
