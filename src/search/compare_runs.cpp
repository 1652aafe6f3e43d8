// absorber-compare's searches and sweeps as contexts of a run-wide executor (compare_runs.hpp).
#include "search/compare_runs.hpp"

#include <omp.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <type_traits>

#include "absorber/analysis/calibration.hpp"
#include "absorber/dynamics/simulate.hpp"
#include "dynamics/run_batch.hpp"
#include "search/compare_lockstep.hpp"
#include "search/compare_searches.hpp"

namespace absorber::detail {

namespace {

// A built design travels as its bytes (hex in the description): its numbers exactly.
static_assert(std::is_trivially_copyable_v<AbsorberDesign>, "AbsorberDesign travels as bytes");
std::string hex(const AbsorberDesign& d) {
  static const char digits[] = "0123456789abcdef";
  const auto* p = reinterpret_cast<const unsigned char*>(&d);
  std::string s;
  for (std::size_t i = 0; i < sizeof d; ++i) {
    s += digits[p[i] >> 4];
    s += digits[p[i] & 15];
  }
  return s;
}
AbsorberDesign from_hex(const std::string& s) {
  if (s.size() != 2 * sizeof(AbsorberDesign)) throw std::invalid_argument("a sweep's design of " + std::to_string(s.size()) + " digits");
  AbsorberDesign d;
  unsigned char b[sizeof d];
  const auto value = [](char c) { return c <= '9' ? c - '0' : c - 'a' + 10; };
  for (std::size_t i = 0; i < sizeof d; ++i) b[i] = static_cast<unsigned char>(value(s[2 * i]) * 16 + value(s[2 * i + 1]));
  std::memcpy(&d, b, sizeof d);
  return d;
}

}  // namespace

OptimizeOptions pinned(const OptimizeProblem& p, double mass_kg, const ComparisonOptions& o, std::optional<double> limit) {
  OptimizeOptions opt = p.options;
  const VariableRange pin{mass_kg, mass_kg * (1.0 + 1e-9)};
  // The first of a family's variables is always its added mass (DesignBounds::ranges).
  opt.bounds.ranges[0] = pin;
  opt.threads = o.threads;
  opt.companion_runs = false;
  if (o.pso_iterations) opt.pso.iterations = *o.pso_iterations;
  if (limit) opt.constraints.max_abs_beta_rad = limit;
  return opt;
}

// JSON keeps a double's every digit (nlohmann writes the shortest form that reads back exactly).
namespace {
nlohmann::json search_json(std::size_t family, double mass_kg, std::optional<double> limit, const Scenario& scenario) {
  nlohmann::json j{{"kind", "search"}, {"family", family}, {"mass_kg", mass_kg}, {"scenario", to_json(scenario)}};
  j["limit"] = limit ? nlohmann::json(*limit) : nlohmann::json();
  return j;
}
// The search a description names: its options (the study's, pinned) and its scenario's model.
OptimizeOptions search_options(const ComparisonProblem& problem, const ComparisonOptions& options, const nlohmann::json& j) {
  const auto f = j.at("family").get<std::size_t>();
  const std::optional<double> limit = j.at("limit").is_null() ? std::nullopt : std::optional<double>(j.at("limit").get<double>());
  return pinned(problem.families.at(f), j.at("mass_kg").get<double>(), options, limit);
}

// Every search's model built on the threads, as the study's jobs build theirs; a scenario that
// cannot be built leaves its search out (the driver's job failed the same way and sends none).
std::shared_ptr<LocalRuns> lockstep_runs(const ComparisonProblem& problem, const ComparisonOptions& options, const nlohmann::json& searches) {
  const long n = static_cast<long>(searches.size());
  std::vector<std::optional<Model>> models(searches.size());
#pragma omp parallel for num_threads(std::max(1, options.threads)) schedule(dynamic, 1)
  for (long i = 0; i < n; ++i) {
    const nlohmann::json& s = searches[static_cast<std::size_t>(i)];
    try {
      if (!s.is_null()) models[static_cast<std::size_t>(i)].emplace(build_model(parse_scenario(s.at("scenario"))));
    } catch (...) {  // nothing may leave the parallel region
    }
  }
  auto runs = std::make_shared<LockstepRuns>(searches.size(), options.threads);
  for (std::size_t k = 0; k < models.size(); ++k)
    if (models[k]) runs->add(k, std::move(*models[k]), search_options(problem, options, searches[k]));
  return runs;
}
}  // namespace

std::string search_context(std::size_t family, double mass_kg, std::optional<double> limit, const Scenario& scenario) {
  return search_json(family, mass_kg, limit, scenario).dump();
}

std::string lockstep_context(const std::vector<SearchJob>& jobs) {
  nlohmann::json j{{"kind", "lockstep"}, {"searches", nlohmann::json::array()}};
  for (const SearchJob& job : jobs) j["searches"].push_back(job.search ? search_json(job.family, job.mass_kg, job.limit, job.scenario) : nlohmann::json());
  return j.dump();
}

SweepRuns::SweepRuns(const std::vector<std::optional<Scenario>>& scenarios, std::vector<std::optional<AbsorberDesign>> designs, int threads)
    : scenarios_(scenarios), models_(scenarios.size()), failures_(scenarios.size()), designs_(std::move(designs)), threads_(std::max(1, threads)) {
  const long n = static_cast<long>(scenarios.size());
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
  for (long i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!scenarios[k]) continue;
    try {
      models_[k].emplace(build_model(*scenarios[k]));
    } catch (const std::exception& e) {
      failures_[k] = std::string("the scenario could not be built: ") + e.what();
    }
  }
}

std::string SweepRuns::context() const {
  nlohmann::json j{{"kind", "sweep"}, {"cases", nlohmann::json::array()}, {"designs", nlohmann::json::array()}};
  for (const auto& s : scenarios_) j["cases"].push_back(s ? to_json(*s) : nlohmann::json());
  for (const auto& d : designs_) j["designs"].push_back(d ? nlohmann::json(hex(*d)) : nlohmann::json());
  return j.dump();
}

AbsorberDesign SweepRuns::design(const RunRequest& r) const { return *designs_.at(static_cast<std::size_t>(r.x.at(0))); }

void SweepRuns::run(const std::vector<RunRequest>& requests, std::vector<DesignEvaluation>& out) {
  out.assign(requests.size(), DesignEvaluation{});
  for (const RunRequest& r : requests)  // a wrong request is the caller's bug, not a run's failure
    if (r.x.size() != 1 || r.model >= models_.size() || !models_[r.model] || static_cast<std::size_t>(r.x[0]) >= designs_.size() ||
        !designs_[static_cast<std::size_t>(r.x[0])])
      throw std::out_of_range("a sweep's request of scenario " + std::to_string(r.model));
  // One batch of runs (dynamics/run_batch.hpp): a family's cases share a register's lanes, each
  // run what simulate() gives alone.
  std::vector<RunSpec> runs;
  for (const RunRequest& r : requests) runs.push_back({&*models_[r.model], design(r), SimulateOptions{}});
  std::vector<std::exception_ptr> errors;
  const std::vector<SimulationResult> done = simulate_runs(runs, threads_, &errors);
  for (std::size_t i = 0; i < requests.size(); ++i) {
    DesignEvaluation& e = out[i];
    e.design = *runs[i].design;
    if (errors[i]) {
      e.status = EvaluationStatus::Rejected;  // the run threw: its words, no metrics
      try {
        std::rethrow_exception(errors[i]);
      } catch (const std::exception& ex) {
        e.reason = ex.what();
      } catch (...) {
        e.reason = "the run threw an unknown exception";
      }
      continue;
    }
    e.status = done[i].ok ? EvaluationStatus::Exact : EvaluationStatus::Failed;
    e.reason = done[i].failure;
    e.metrics = done[i].metrics;
  }
}

}  // namespace absorber::detail

namespace absorber {

std::shared_ptr<LocalRuns> comparison_runs(const ComparisonProblem& problem, const ComparisonOptions& options, const std::string& context) {
  using namespace detail;
  const nlohmann::json j = nlohmann::json::parse(context);
  if (j.at("kind") == "search") return search_runs(build_model(parse_scenario(j.at("scenario"))), search_options(problem, options, j));
  if (j.at("kind") == "lockstep") return lockstep_runs(problem, options, j.at("searches"));
  std::vector<std::optional<Scenario>> scenarios;
  for (const auto& s : j.at("cases")) scenarios.push_back(s.is_null() ? std::nullopt : std::optional<Scenario>(parse_scenario(s)));
  std::vector<std::optional<AbsorberDesign>> designs;
  for (const auto& d : j.at("designs")) designs.push_back(d.is_null() ? std::nullopt : std::optional<AbsorberDesign>(from_hex(d.get<std::string>())));
  return std::make_shared<SweepRuns>(scenarios, std::move(designs), options.threads);
}

}  // namespace absorber
