#pragma once
// Output files are written to a temporary name in the same directory and renamed into place,
// so a reader never sees a half-written file, and a failed run leaves no file behind.
#include <functional>
#include <ostream>
#include <string>

namespace absorber {

// Creates `dir` (and parents) if needed. Throws std::runtime_error on failure.
void ensure_directory(const std::string& dir);

// Calls write(stream) on a temporary file, then renames it to `path`. On any exception the
// temporary file is removed and the exception propagates.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace absorber
