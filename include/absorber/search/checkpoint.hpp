#pragma once
// A checkpoint file: the whole run's state (OptimizeOptions::checkpoint) with a checksum of it,
// so that a file cut short or altered on disk is refused before anything is resumed from it.
#include <nlohmann/json.hpp>
#include <string>

#include "absorber/model/model.hpp"
#include "absorber/search/optimize.hpp"

namespace absorber {

// The text written to a checkpoint file: {"checksum": ..., "state": STATE}.
std::string checkpoint_file_text(const nlohmann::json& state);

// The state in a checkpoint file's text. Throws InputError ("--resume") naming why for a text
// that is not JSON (a file cut short), has no checksum or state, or whose checksum does not match
// its state (bytes altered).
nlohmann::json checkpoint_file_state(const std::string& text);

// Restores `options.resume` into a run of this problem without searching, as optimize() would
// before its search. Throws InputError ("--resume") for a state of another problem or build, or
// one that does not fit (sizes, values out of range): never another exception.
void check_checkpoint(const Model& model, const OptimizeOptions& options);

}  // namespace absorber
