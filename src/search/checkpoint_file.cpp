// A checkpoint's files: the snapshot FILE (the state with its checksum, its evaluation lists
// emptied, replaced atomically at every write) and the journal FILE.journal (the evaluations,
// appended one record each); the reader that puts them together, and the writer.
//
// Two files, not one with a header rewritten in place: the snapshot changes at every write and is
// replaced by a rename (atomic), which a file whose records are appended in place cannot be
// without copying them (the cost the journal removes).
//
// The journal: a line "absorber-opt checkpoint journal 1 ID", then records
//   "<payload bytes, decimal> <FNV-1a 64 of the payload, 16 hex digits> <payload>\n",
// the payload {"evaluation": E, "index": I, "list": "/evaluations"} (the list by its JSON pointer
// in the state). The snapshot's "journal": {"bytes": B, "id": ID, "records": N} names the records
// it covers: the first N, ending at byte B. The consistency rule: resume = the snapshot + exactly
// those records (each complete, its checksum matching, its index the next of its list); bytes past B
// belong to a write whose snapshot never landed (a kill between the two) and are ignored, so a
// resume is the state of the last snapshot, bit for bit. Fewer than N whole records before B is a
// journal cut short or altered: refused.
//
// A compaction (a new journal) never removes the old state before the new one is on disk: the new
// journal goes to FILE.journal.next, then the snapshot naming its ID, then the rename over
// FILE.journal. The reader takes the journal whose header has the snapshot's ID, so a kill at any
// step leaves the old checkpoint or the new one; the next writer finishes or removes what is left.
#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>

#include "absorber/core/error.hpp"
#include "absorber/search/checkpoint.hpp"
#include "core/atomic_file.hpp"

namespace absorber {

namespace {

constexpr const char* kJournalFormat = "absorber-opt checkpoint journal 1";
// The state's evaluation lists: the run's, and a robust run's nominal companion search's.
constexpr std::array<const char*, 2> kLists{"/evaluations", "/companion/evaluations"};

struct JournalPosition {
  std::string id;
  std::size_t records = 0, bytes = 0;
};

// A checkpoint read back: the whole state, the journal's position, whether the snapshot itself
// held evaluations (a self-contained file: checkpoint_file_text).
struct ReadCheckpoint {
  nlohmann::json state;
  std::optional<JournalPosition> position;
  bool inline_evaluations = false;
  std::string journal;  // the journal file read (FILE.journal or the pending one), empty if none
};

const nlohmann::json* list_in(const nlohmann::json& state, const char* pointer) {
  const nlohmann::json::json_pointer p(pointer);
  return state.contains(p) && state.at(p).is_array() ? &state.at(p) : nullptr;
}

// Bytes a terminal can show (a parser's message quotes what it read last).
std::string printable(std::string s) {
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return s;
}

std::string journal_header(const std::string& id) { return std::string(kJournalFormat) + " " + id + "\n"; }

std::string journal_record(const char* list, std::size_t index, const nlohmann::json& evaluation) {
  const std::string payload = nlohmann::json{{"list", list}, {"index", index}, {"evaluation", evaluation}}.dump();
  return std::to_string(payload.size()) + " " + fnv1a64_hex(payload) + " " + payload + "\n";
}

// The state with its evaluation lists emptied (their evaluations go to the journal).
nlohmann::json emptied(const nlohmann::json& node, bool top) {
  nlohmann::json s = nlohmann::json::object();
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (it.key() == "evaluations" && it->is_array())
      s[it.key()] = nlohmann::json::array();
    else if (top && it.key() == "companion" && it->is_object())
      s[it.key()] = emptied(*it, false);
    else
      s[it.key()] = *it;
  }
  return s;
}

// The snapshot's state (its checksum checked) and the journal position it names, the key removed.
ReadCheckpoint snapshot_of_text(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // a syntax error, or a number out of range (406)
    throw InputError("--resume", std::to_string(text.size()) + " bytes", "are not a checkpoint (cut short or altered?): " + printable(e.what()));
  }
  if (!j.is_object() || !j.contains("checksum") || !j.at("checksum").is_string() || !j.contains("state") || !j.at("state").is_object())
    throw InputError("--resume", "the file", "holds no checksum and state: not a checkpoint file");
  const std::string want = j.at("checksum").get<std::string>(), got = "fnv1a64:" + fnv1a64_hex(j.at("state").dump());
  if (want != got)
    throw InputError("--resume", "checksum " + want, "does not match the state's " + got + ": the file was altered or cut short");
  ReadCheckpoint r{j.at("state"), std::nullopt, false, {}};
  for (const char* l : kLists)
    if (const nlohmann::json* list = list_in(r.state, l); list && !list->empty()) r.inline_evaluations = true;
  if (!r.state.contains("journal")) return r;
  const nlohmann::json& p = r.state.at("journal");
  if (!p.is_object() || !p.contains("id") || !p.at("id").is_string() || !p.contains("records") || !p.at("records").is_number_unsigned() ||
      !p.contains("bytes") || !p.at("bytes").is_number_unsigned())
    throw InputError("--resume", "the snapshot's journal " + printable(p.dump()), "is not {\"bytes\": B, \"id\": ID, \"records\": N}");
  r.position = JournalPosition{p.at("id").get<std::string>(), p.at("records").get<std::size_t>(), p.at("bytes").get<std::size_t>()};
  r.state.erase("journal");
  return r;
}

// The journal's records up to the position into the state's lists (see the top of the file).
// `name` names the journal in messages; `journal` holds at least its first position.bytes bytes.
void apply_journal(nlohmann::json& state, const JournalPosition& pos, const std::string& journal, const std::string& name) {
  const std::size_t end = pos.bytes;
  if (journal.size() < end)
    throw InputError("--resume", name, "holds " + std::to_string(journal.size()) + " bytes of the " + std::to_string(end) +
                                           " its checkpoint covers: cut short");
  const std::string header = journal_header(pos.id);
  if (journal.compare(0, header.size(), header) != 0)
    throw InputError("--resume", name, journal.rfind(kJournalFormat, 0) == 0
                                           ? "is another checkpoint's journal (its id is not the snapshot's " + printable(pos.id) + ")"
                                           : std::string("does not begin with \"") + kJournalFormat + " ID\": not a checkpoint journal");
  std::size_t at = header.size(), count = 0;
  while (at < end) {
    const std::size_t start = at;
    const auto bad = [&](const std::string& why) {
      throw InputError("--resume", name, "record " + std::to_string(count + 1) + " (at byte " + std::to_string(start) + ") " + why +
                                             ": the journal was altered or cut short");
    };
    std::size_t length = 0, digits = 0;
    for (; at < end && digits < 10 && journal[at] >= '0' && journal[at] <= '9'; ++at, ++digits) length = 10 * length + static_cast<std::size_t>(journal[at] - '0');
    if (digits == 0 || at >= end || journal[at] != ' ') bad("has no length");
    ++at;
    if (end - at < 18 || length > end - at - 18) bad("is cut short");  // checksum, space, payload, newline
    const std::string sum = journal.substr(at, 16), payload = journal.substr(at + 17, length);
    if (journal[at + 16] != ' ' || journal[at + 17 + length] != '\n') bad("does not end where its length says");
    at += 18 + length;
    if (fnv1a64_hex(payload) != sum) bad("does not match its checksum");
    const nlohmann::json r = nlohmann::json::parse(payload, nullptr, false);
    if (!r.is_object() || !r.contains("list") || !r.at("list").is_string() || !r.contains("index") || !r.at("index").is_number_unsigned() ||
        !r.contains("evaluation") || !r.at("evaluation").is_object())
      bad("is not {\"evaluation\": ..., \"index\": I, \"list\": ...}");
    const std::string list = r.at("list").get<std::string>();
    nlohmann::json* target = nullptr;
    for (const char* l : kLists)
      if (list == l && list_in(state, l)) target = &state.at(nlohmann::json::json_pointer(l));
    if (!target) bad("names a list the snapshot has not: " + printable(list));
    if (r.at("index").get<std::size_t>() != target->size())
      bad("is evaluation " + std::to_string(r.at("index").get<std::size_t>()) + " of a list holding " + std::to_string(target->size()));
    target->push_back(r.at("evaluation"));
    ++count;
  }
  if (count != pos.records)
    throw InputError("--resume", name, "holds " + std::to_string(count) + " records in its first " + std::to_string(end) +
                                           " bytes where its checkpoint covers " + std::to_string(pos.records) + ": altered");
}

std::string read_file(const std::string& path, std::size_t at_most, const std::string& why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("--resume", path, "cannot be read (" + std::string(std::strerror(errno)) + ")" + why);
  std::string text;
  if (at_most == std::string::npos) {
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } else {
    text.resize(at_most);
    in.read(text.data(), static_cast<std::streamsize>(at_most));
    text.resize(static_cast<std::size_t>(in.gcount()));
  }
  return text;
}

// At most the first n bytes of a file; empty if it cannot be read.
std::string head_of(const std::string& path, std::size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string text(n, '\0');
  if (!in) return {};
  in.read(text.data(), static_cast<std::streamsize>(n));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return text;
}

// The journal the snapshot's ID names: FILE.journal, or the pending FILE.journal.next of a
// compaction stopped after its snapshot landed and before that journal was renamed into place.
// Neither: FILE.journal (its refusal names why).
std::string journal_named(const std::string& path, const std::string& id) {
  const std::string header = journal_header(id), journal = checkpoint_journal_path(path), pending = checkpoint_pending_journal_path(path);
  if (head_of(journal, header.size()) != header && head_of(pending, header.size()) == header) return pending;
  return journal;
}

ReadCheckpoint read_checkpoint_files(const std::string& path) {
  const std::string text = read_file(path, std::string::npos, "");
  ReadCheckpoint r;
  try {
    r = snapshot_of_text(text);
  } catch (const InputError& e) {
    throw InputError("--resume", path, e.value() + " " + e.rule());
  }
  if (!r.position || r.position->records == 0) return r;
  const std::string journal = journal_named(path, r.position->id);
  r.journal = journal;
  std::error_code ec;
  const auto size = std::filesystem::file_size(journal, ec);
  const std::string holds = ": it holds the checkpoint's last " + std::to_string(r.position->records) + " evaluations";
  if (ec) throw InputError("--resume", journal, "cannot be read (" + ec.message() + ")" + holds);
  // Its first B bytes, no more: a larger number than the file's size is refused before reading.
  apply_journal(r.state, *r.position, read_file(journal, std::min<std::uintmax_t>(size, r.position->bytes), holds), journal);
  return r;
}

// The text to the end of the file, every byte, then on disk (fsync) before the snapshot that
// covers it replaces the last one.
void append_durably(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot append to " + path + ": " + std::strerror(errno));
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = n < 0 ? errno : ENOSPC;
      ::close(fd);
      throw std::runtime_error("cannot write " + path + ": " + std::strerror(e));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int e = errno;
    ::close(fd);
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(e));
  }
}

// The files as a compaction leaves them finished, before a writer changes them: the pending
// journal that the snapshot names renamed into place; one that no snapshot names (a compaction
// stopped before its snapshot landed, or a write that failed) removed. The step done, or "".
std::string settle_journals(const std::string& path, const ReadCheckpoint& disk) {
  const std::string journal = checkpoint_journal_path(path), pending = checkpoint_pending_journal_path(path);
  if (!disk.journal.empty() && disk.journal == pending) {
    rename_durably(pending, journal);
    return "pending journal renamed";
  }
  std::error_code ec;
  if (!std::filesystem::exists(pending, ec)) return "";
  std::filesystem::remove(pending, ec);
  if (ec) throw std::runtime_error("cannot remove " + pending + ": " + ec.message());
  return "stale journal removed";
}

}  // namespace

std::string fnv1a64_hex(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

std::string checkpoint_journal_path(const std::string& checkpoint_path) { return checkpoint_path + ".journal"; }

std::string checkpoint_pending_journal_path(const std::string& checkpoint_path) { return checkpoint_journal_path(checkpoint_path) + ".next"; }

std::string checkpoint_file_text(const nlohmann::json& state) {
  const std::string body = state.dump();
  return "{\"checksum\":\"fnv1a64:" + fnv1a64_hex(body) + "\",\"state\":" + body + "}\n";
}

nlohmann::json checkpoint_file_state(const std::string& text) {
  ReadCheckpoint r = snapshot_of_text(text);
  if (r.position && r.position->records > 0)
    throw InputError("--resume", "the checkpoint", "keeps " + std::to_string(r.position->records) +
                                                       " evaluations in its journal (FILE.journal beside FILE): read both");
  return std::move(r.state);
}

nlohmann::json checkpoint_state_with_journal(const std::string& snapshot_text, const std::string& journal_text) {
  ReadCheckpoint r = snapshot_of_text(snapshot_text);
  if (r.position && r.position->records > 0) apply_journal(r.state, *r.position, journal_text, "the journal");
  return std::move(r.state);
}

nlohmann::json read_checkpoint_file(const std::string& path) { return read_checkpoint_files(path).state; }

CheckpointWriter::CheckpointWriter(std::string path) : path_(std::move(path)), journal_(checkpoint_journal_path(path_)) {}

void CheckpointWriter::write(const nlohmann::json& state) {
  try {
    if (fresh_ ? continues(state) : extends(state))
      append(state);
    else
      compact(state);
    fresh_ = false;
  } catch (...) {
    fresh_ = true;  // the files hold the last state; the next write starts from them
    throw;
  }
}

// The checkpoint at the path, whole, with its evaluations all in its journal, and `state` extends
// every list of it: continued (its journal cut to the snapshot's records, a dead tail dropped).
bool CheckpointWriter::continues(const nlohmann::json& state) {
  ReadCheckpoint disk;
  try {
    disk = read_checkpoint_files(path_);
  } catch (const InputError&) {
    return false;
  }
  if (const std::string done = settle_journals(path_, disk); !done.empty()) step(done);
  if (disk.inline_evaluations || !disk.position || disk.position->records == 0) return false;
  counts_.clear();
  last_.clear();
  for (const char* l : kLists) {
    const nlohmann::json* had = list_in(disk.state, l);
    if (!had) continue;
    const nlohmann::json* now = list_in(state, l);
    if (!now || now->size() < had->size()) return false;
    for (std::size_t i = 0; i < had->size(); ++i)
      if ((*now)[i] != (*had)[i]) return false;
    counts_.emplace_back(l, had->size());
    last_.push_back(had->empty() ? nlohmann::json() : had->back());
  }
  if (::truncate(journal_.c_str(), static_cast<off_t>(disk.position->bytes)) != 0)
    throw std::runtime_error("cannot write " + journal_ + ": " + std::strerror(errno));
  id_ = disk.position->id;
  records_ = disk.position->records;
  journal_bytes_ = disk.position->bytes;
  return true;
}

// Every list journaled is still there, as long, its last evaluation the same (the lists only grow).
bool CheckpointWriter::extends(const nlohmann::json& state) const {
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    const nlohmann::json* now = list_in(state, counts_[i].first.c_str());
    if (!now || now->size() < counts_[i].second || (counts_[i].second > 0 && (*now)[counts_[i].second - 1] != last_[i])) return false;
  }
  return true;
}

// A new journal with the state's evaluations alone (under a new id) beside the old files, then the
// snapshot that names it, then the new journal renamed over the old one; each step on disk before
// the next. A kill before the snapshot lands leaves the old checkpoint whole (its snapshot and
// journal untouched; the new journal, named by no snapshot, is removed by the next writer); after
// it, the new state (read from the pending journal until the rename, which the next writer does).
void CheckpointWriter::compact(const nlohmann::json& state) {
  std::string records;
  std::size_t n = 0;
  counts_.clear();
  last_.clear();
  for (const char* l : kLists) {
    const nlohmann::json* list = list_in(state, l);
    if (!list) continue;
    for (std::size_t i = 0; i < list->size(); ++i, ++n) records += journal_record(l, i, (*list)[i]);
    counts_.emplace_back(l, list->size());
    last_.push_back(list->empty() ? nlohmann::json() : list->back());
  }
  // Deterministic (two runs of one problem write the same files) and another for another state.
  id_ = fnv1a64_hex(records + emptied(state, true).dump());
  const std::string text = journal_header(id_) + records, pending = checkpoint_pending_journal_path(path_);
  write_text_atomically(pending, text, true);
  step("compaction: new journal written");
  records_ = n;
  journal_bytes_ = text.size();
  bytes_written_ += text.size();
  ++compactions_;
  write_snapshot(state);
  step("compaction: new snapshot written");
  rename_durably(pending, journal_);
  step("compaction: new journal renamed into place");
}

// The evaluations new since the last write, appended; then the snapshot that covers them.
void CheckpointWriter::append(const nlohmann::json& state) {
  std::string records;
  std::size_t n = 0;
  for (const char* l : kLists) {
    const nlohmann::json* list = list_in(state, l);
    if (!list) continue;
    std::size_t k = 0;
    while (k < counts_.size() && counts_[k].first != l) ++k;
    if (k == counts_.size()) {  // a list new in this state (the companion search's first)
      counts_.emplace_back(l, 0);
      last_.emplace_back();
    }
    for (std::size_t i = counts_[k].second; i < list->size(); ++i, ++n) records += journal_record(l, i, (*list)[i]);
    counts_[k].second = list->size();
    if (!list->empty()) last_[k] = list->back();
  }
  if (!records.empty()) append_durably(journal_, records);
  step("records appended");
  records_ += n;
  journal_bytes_ += records.size();
  bytes_written_ += records.size();
  write_snapshot(state);
  step("snapshot written");
}

void CheckpointWriter::write_snapshot(const nlohmann::json& state) {
  nlohmann::json s = emptied(state, true);
  s["journal"] = {{"bytes", journal_bytes_}, {"id", id_}, {"records", records_}};
  const std::string text = checkpoint_file_text(s);
  write_text_atomically(path_, text, true);
  bytes_written_ += text.size();
}

}  // namespace absorber
