#pragma once
// Output files are written to a temporary name in the same directory and renamed into place,
// so a reader never sees a half-written file, and a failed run leaves no file behind.
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace absorber {

// Creates `dir` (and parents) if needed. Throws std::runtime_error on failure.
void ensure_directory(const std::string& dir);

// Calls write(stream), writes what it wrote to a temporary file, then renames that to `path`. On
// any failure (a full disk, a file size limit, a directory that is not one) the temporary file is
// removed and std::runtime_error names the system's reason; the file at `path` is untouched.
// `durable`: the file is flushed to disk (fsync) before the rename, and the directory after it,
// so that the rename itself survives a crash of the machine (a checkpoint's files, in order).
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write, bool durable = false);
void write_text_atomically(const std::string& path, const std::string& text, bool durable = false);
// `from` renamed to `to` (atomic: `to` is the old file or the new one), then the directory flushed
// to disk. Throws std::runtime_error naming the system's reason.
void rename_durably(const std::string& from, const std::string& to);

// A run directory belongs to one run (outputs of two runs never mix in one page).
// The names of every file the programs write there.
const std::vector<std::string>& run_file_names();
// Before a run writes its first file: removes what an earlier run left (the run files above and
// its manifest); no other file is touched.
void start_run_directory(const std::string& dir);
// After the run's last file: DIR/manifest.json names the program and the run files present.
// `program` empty: keep the one already named there (absorber-report rebuilding a page).
void write_run_manifest(const std::string& dir, const std::string& program);

}  // namespace absorber
