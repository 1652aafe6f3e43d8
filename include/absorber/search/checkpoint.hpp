#pragma once
// A checkpoint file: the whole run's state (OptimizeOptions::checkpoint) with a checksum of it,
// so that a file cut short or altered on disk is refused before anything is resumed from it.
//
// On disk (CheckpointWriter, read_checkpoint_file): FILE holds a compact snapshot (everything but
// the evaluations since the last compaction), replaced atomically; FILE.journal holds those
// evaluations, appended one self-delimiting, checksummed record each. The snapshot names the
// journal's records it covers (their count and the byte offset they end at): resume = snapshot +
// those records; a record past them (written before a kill cut the snapshot's write) is ignored.
// A compaction writes its new journal to FILE.journal.next and renames it over FILE.journal after
// the snapshot naming it has landed; a reader takes the one whose ID is the snapshot's.
#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "absorber/model/model.hpp"
#include "absorber/search/optimize.hpp"

namespace absorber {

// The text written to a checkpoint file: {"checksum": ..., "state": STATE}; a self-contained
// state (every evaluation inline).
std::string checkpoint_file_text(const nlohmann::json& state);

// The state in a checkpoint file's text. Throws InputError ("--resume") naming why for a text
// that is not JSON (a file cut short), has no checksum or state, or whose checksum does not match
// its state (bytes altered), or a snapshot whose evaluations are in its journal
// (read_checkpoint_file reads both).
nlohmann::json checkpoint_file_state(const std::string& text);

// The journal beside a checkpoint file: FILE.journal.
std::string checkpoint_journal_path(const std::string& checkpoint_path);
// A compaction's new journal until the snapshot naming it has landed and it is renamed over
// FILE.journal: FILE.journal.next. A reader takes it when FILE.journal is not the snapshot's.
std::string checkpoint_pending_journal_path(const std::string& checkpoint_path);

// FNV-1a, 64 bits, as 16 hex digits: the files' checksum (against bytes altered or lost on disk,
// not against a forger).
std::string fnv1a64_hex(const std::string& text);

// Writes a run's successive states to a checkpoint file and its journal. A write appends the
// evaluations new since the last one to the journal (flushed to disk), then replaces the snapshot
// (atomically, flushed), which then covers them: a kill at any moment leaves the last complete
// state readable, and a write costs the new evaluations plus the small snapshot (the bytes over a
// run grow with its length, not with its square). The first write continues the checkpoint
// already at `path` when the state extends it (a resume: the journal's records past its snapshot
// are cut off); otherwise, and whenever a state does not extend the last one, it compacts: a new
// journal with the state's evaluations alone, then the snapshot naming it, then that journal
// renamed over the old one. Throws std::runtime_error naming the system's reason when a file
// cannot be written; a kill or a failed write at any step leaves the last state whose snapshot
// landed readable (the old checkpoint while a compaction's snapshot has not).
class CheckpointWriter {
 public:
  explicit CheckpointWriter(std::string path);
  void write(const nlohmann::json& state);
  // What the writes cost so far (bench/): bytes written to both files, compactions.
  std::size_t bytes_written() const { return bytes_written_; }
  int compactions() const { return compactions_; }
  // Tests: called after each step of a write that changes the files on disk, with the step's
  // name, so that a test can stop the process there (_exit) as a kill would.
  void set_step_hook(std::function<void(const std::string& step)> hook) { step_ = std::move(hook); }

 private:
  bool continues(const nlohmann::json& state);
  bool extends(const nlohmann::json& state) const;
  void compact(const nlohmann::json& state);
  void append(const nlohmann::json& state);
  void write_snapshot(const nlohmann::json& state);
  std::string path_, journal_;
  std::string id_;                    // ties the snapshot to its journal (both files hold it)
  std::size_t records_ = 0;           // records in the journal
  std::size_t journal_bytes_ = 0;     // the journal's size, its header included
  std::vector<std::pair<std::string, std::size_t>> counts_;  // each list's evaluations journaled
  std::vector<nlohmann::json> last_;  // each list's last evaluation journaled (the extension check)
  bool fresh_ = true;                 // nothing written yet, or a write failed: start over
  std::size_t bytes_written_ = 0;
  int compactions_ = 0;
  std::function<void(const std::string&)> step_;
  void step(const std::string& name) const {
    if (step_) step_(name);
  }
};

// The whole state in a checkpoint file and its journal, as the run wrote it. Throws InputError
// ("--resume") naming the file and why: unreadable, cut short or altered (the snapshot's checksum,
// a journal record's length or checksum), or a journal of another checkpoint. Reads only: a
// pending journal (a compaction stopped after its snapshot) is read, not renamed.
nlohmann::json read_checkpoint_file(const std::string& path);

// The state of a checkpoint file's snapshot text and its journal's text: read_checkpoint_file
// without the files (tests, the fuzz target). `journal` is read only if the snapshot covers records.
nlohmann::json checkpoint_state_with_journal(const std::string& snapshot_text, const std::string& journal_text);

// Restores `options.resume` into a run of this problem without searching, as optimize() would
// before its search. Throws InputError ("--resume") for a state of another problem or build, or
// one that does not fit (sizes, values out of range): never another exception.
void check_checkpoint(const Model& model, const OptimizeOptions& options);

}  // namespace absorber
