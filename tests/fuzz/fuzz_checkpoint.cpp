// libFuzzer target: the checkpoint reader. Any bytes: a checkpoint file's state or an InputError
// (checksum, JSON); any JSON, its checksum aside (so that the mutations reach the fields), is
// restored into a run of a small problem (bounds below, the corpus's checkpoints are of it) or is
// an InputError: never a crash, a leak or undefined behaviour. The bytes split at their first
// newline are also a snapshot and its journal (the corpus's journal-*: FILE, then FILE.journal):
// the whole state, restored, or an InputError.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "absorber/analysis/calibration.hpp"
#include "absorber/core/error.hpp"
#include "absorber/search/checkpoint.hpp"
#include "absorber/search/optimize.hpp"

namespace {
// tests/fuzz/corpus/checkpoint/*: absorber-opt --bounds (this) --threads 1 --checkpoint FILE (journal-*: FILE
// then FILE.journal; the others: the whole state).
constexpr const char* kBounds = R"({"scenario": {"model": "paper", "simulation": {"t_end_s": 20}},
  "variables": {"m3_kg": {"lower": 0.05, "upper": 0.3}, "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001},
                "rc3_m": {"lower": 0.1, "upper": 0.5}, "r_m": {"lower": 0.2, "upper": 0.8}},
  "pso": {"swarm_size": 2, "iterations": 1, "seed": 1, "restarts": 2}, "polish": {"max_evaluations": 2},
  "checks": {"modal_extra_modes": 0, "damping_table": false}})";

const absorber::OptimizeProblem& problem() {
  static const absorber::OptimizeProblem p = absorber::parse_bounds(nlohmann::json::parse(kBounds));
  return p;
}
const absorber::Model& model() {
  static const absorber::Model m = absorber::build_model(problem().scenario);
  return m;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)absorber::checkpoint_file_state(text);
  } catch (const absorber::InputError&) {
  }
  absorber::OptimizeOptions o = problem().options;
  o.threads = 1;
  const auto restore = [&](const nlohmann::json& state) {
    if (state.is_null()) return;  // no state: not a resume
    o.resume = state;
    try {
      absorber::check_checkpoint(model(), o);
    } catch (const absorber::InputError&) {
    }
  };
  const std::size_t line = text.find('\n');
  if (line != std::string::npos) {
    try {
      restore(absorber::checkpoint_state_with_journal(text.substr(0, line + 1), text.substr(line + 1)));
    } catch (const absorber::InputError&) {
    }
  }
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return 0;
  restore(j.is_object() && j.contains("state") ? j.at("state") : j);
  return 0;
}
