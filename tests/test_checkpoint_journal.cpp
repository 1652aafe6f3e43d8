// The checkpoint's files (checkpoint.hpp, checkpoint_file.cpp): the snapshot and its journal hold
// the state written last, each evaluation is written once, a resumed run continues the journal,
// a journal cut short or altered gives back the state or is refused, and two runs of one problem
// write the same bytes. The references: the state handed to the writer (an invariant: the files
// hold it), the journal's format as docs/search.md gives it (reimplemented here), the
// uninterrupted run.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "absorber/core/error.hpp"
#include "absorber/search/checkpoint.hpp"
#include "absorber/search/optimize.hpp"
#include "optimize_test_helpers.hpp"

using namespace absorber;
using namespace absorber::test;
namespace fs = std::filesystem;

namespace {

// The states of one run, as the writer receives them (through text, as a file holds them).
const std::vector<nlohmann::json>& run_states() {
  static const std::vector<nlohmann::json> states = [] {
    std::vector<nlohmann::json> s;
    OptimizeOptions o = small_restart_options();
    o.checkpoint = [&](const nlohmann::json& j) { s.push_back(nlohmann::json::parse(j.dump())); };
    optimize(calibrated_model(), o);
    return s;
  }();
  return states;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path temp_path(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("absorber-journal-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

// A journal record as docs/search.md specifies it, written independently of checkpoint_file.cpp.
std::size_t record_bytes(const std::string& list, std::size_t index, const nlohmann::json& e) {
  const std::string payload = nlohmann::json{{"list", list}, {"index", index}, {"evaluation", e}}.dump();
  return std::to_string(payload.size()).size() + 1 + 16 + 1 + payload.size() + 1;
}

using StepHook = std::function<void(const std::string&)>;

// body(hook) in a child process that ends (_exit: no destructor, no cleanup, as a kill leaves the
// files) right after the hook's n-th call; the name of that step, or "" when the body ended first.
std::string stop_after_step(int n, const std::function<void(const StepHook&)>& body) {
  int fds[2];
  if (::pipe(fds) != 0) return "";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    int seen = 0;
    try {
      body([&](const std::string& step) {
        if (++seen < n) return;
        if (::write(fds[1], step.data(), step.size()) < 0) ::_exit(3);
        ::_exit(0);
      });
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(1);
  }
  ::close(fds[1]);
  std::string name;
  char buf[256];
  for (ssize_t k; (k = ::read(fds[0], buf, sizeof buf)) > 0;) name.append(buf, static_cast<std::size_t>(k));
  ::close(fds[0]);
  int status = 0;
  if (pid < 0 || ::waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return "";
  return name;
}

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Every step of a sequence of writes (the files' changes one by one), each a kill: the files
// already hold states[before...] (written by one writer); then `during` (indices into the run's
// states) is written by a new writer (a fresh run into the old name) or, `same_writer`, by the
// same one. After a kill at each step: the files read back as the last state whose snapshot
// landed (the old one while none of `during` did), never refused; a resumed writer then writes
// the run's remaining states, and the files read back as the last state with no other file
// beside them. Returns the states read back after the kills that fell inside a compaction.
std::vector<std::size_t> kill_at_every_step(const std::string& name, const std::vector<std::size_t>& before,
                                            const std::vector<std::size_t>& during, bool same_writer) {
  const auto& states = run_states();
  const fs::path dir = temp_path(name).parent_path() / name, ck = dir / "ck.json";
  const auto body = [&](const StepHook& hook) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    CheckpointWriter first(ck.string());
    for (std::size_t k : before) first.write(states[k]);
    CheckpointWriter second(ck.string());
    CheckpointWriter& w = same_writer ? first : second;
    w.set_step_hook(hook);
    for (std::size_t k : during) w.write(states[k]);
  };
  // The steps uninterrupted, each with its write and whether the snapshot landed at it.
  std::vector<std::pair<std::size_t, std::string>> steps;
  std::size_t at = 0;
  body([&](const std::string& s) {
    steps.emplace_back(at, s);
    if (s.find("snapshot written") != std::string::npos) ++at;
  });
  EXPECT_EQ(at, during.size());
  std::vector<std::size_t> in_compaction;
  std::size_t landed = before.back();  // the state in the files: the old run's until a snapshot lands
  for (std::size_t n = 0; n < steps.size(); ++n) {
    const std::string& step = steps[n].second;
    SCOPED_TRACE(name + ": killed after step " + std::to_string(n + 1) + " (" + step + ") of write " + std::to_string(steps[n].first));
    if (step.find("snapshot written") != std::string::npos) landed = during[steps[n].first];
    const std::string stopped = stop_after_step(static_cast<int>(n + 1), body);
    EXPECT_EQ(stopped, step);
    if (stopped != step) continue;
    try {
      EXPECT_EQ(read_checkpoint_file(ck.string()), states[landed]);
    } catch (const InputError& e) {
      ADD_FAILURE() << "a valid state refused: " << e.what();
      continue;
    }
    if (step.rfind("compaction", 0) == 0) {
      in_compaction.push_back(landed);
      // The resumed run killed too, after its first step (a pending journal renamed into place, a
      // stale one removed, or its first append): the files still read back as the state landed.
      const std::string first = stop_after_step(1, [&](const StepHook& hook) {
        CheckpointWriter w(ck.string());
        w.set_step_hook(hook);
        for (std::size_t k = landed + 1; k < states.size(); ++k) w.write(states[k]);
      });
      EXPECT_TRUE(first == "pending journal renamed" || first == "stale journal removed" || first == "records appended") << first;
      try {
        EXPECT_EQ(read_checkpoint_file(ck.string()), states[landed]) << "the resumed run killed after " << first;
      } catch (const InputError& e) {
        ADD_FAILURE() << "a valid state refused after the resumed run's first step (" << first << "): " << e.what();
        continue;
      }
    }
    // The resumed run (--resume ck --checkpoint ck): its states after the one read back.
    CheckpointWriter resumed(ck.string());
    for (std::size_t k = landed + 1; k < states.size(); ++k) resumed.write(states[k]);
    EXPECT_EQ(read_checkpoint_file(ck.string()), states.back());
    EXPECT_EQ(files_in(dir), (std::vector<std::string>{"ck.json", "ck.json.journal"}));
  }
  std::printf("%s: killed after each of %zu steps (%zu inside a compaction)\n", name.c_str(), steps.size(), in_compaction.size());
  fs::remove_all(dir);
  return in_compaction;
}

}  // namespace

TEST(CheckpointJournal, AKillAtEveryStepOfAWriteLeavesTheLastStateThatLanded) {
  // The reference: the states handed to the writer (a kill between two steps must leave the files
  // holding the last state whose snapshot landed: every earlier step is durable before the next
  // starts), and the uninterrupted run (a resume from such a state ends as it does).
  const auto& states = run_states();
  ASSERT_EQ(states.size(), 8u);
  // A fresh run into an old checkpoint's name (a compaction at its first write, then appends), and
  // a state that does not extend the last (a compaction mid-run: a robust run extended, whose
  // nominal companion search starts afresh).
  const std::vector<std::size_t> fresh = kill_at_every_step("fresh", {0, 1, 2, 3, 4, 5}, {0, 1, 2, 3, 4, 5, 6, 7}, false);
  const std::vector<std::size_t> midrun = kill_at_every_step("midrun", {0, 1, 2, 3, 4, 5}, {2, 3}, true);
  EXPECT_GE(fresh.size(), 2u);  // a compaction has at least two steps (a journal, a snapshot)
  EXPECT_GE(midrun.size(), 2u);
  // The resume from each state a kill inside the fresh run's compaction left: the uninterrupted run.
  OptimizeOptions o = small_restart_options();
  const OptimizeSummary full = optimize(calibrated_model(), o);
  std::vector<std::size_t> resumed_from = fresh;
  std::sort(resumed_from.begin(), resumed_from.end());
  resumed_from.erase(std::unique(resumed_from.begin(), resumed_from.end()), resumed_from.end());
  for (std::size_t k : resumed_from) {
    SCOPED_TRACE("resumed from state " + std::to_string(k));
    OptimizeOptions r = small_restart_options();
    r.resume = states[k];
    const OptimizeSummary s = optimize(calibrated_model(), r);
    expect_same_design(full.optimum.design, s.optimum.design);
    EXPECT_EQ(full.optimum.objective, s.optimum.objective);
    ASSERT_EQ(full.evaluations.size(), s.evaluations.size());
    for (std::size_t e = 0; e < full.evaluations.size(); ++e) EXPECT_EQ(full.evaluations[e].objective, s.evaluations[e].objective) << e;
  }
}

TEST(CheckpointJournal, TheFilesHoldTheLastStateAndEachEvaluationOnce) {
  const auto& states = run_states();
  ASSERT_EQ(states.size(), 8u);  // 2 restarts of 3 iterations: 4 states each
  const fs::path ck = temp_path("once.json");
  CheckpointWriter w(ck.string());
  for (const nlohmann::json& s : states) {
    w.write(s);
    EXPECT_EQ(read_checkpoint_file(ck.string()), s);
  }
  EXPECT_EQ(w.compactions(), 1);  // the first write only: every later state extends the last
  // The journal: its header line, then one record per evaluation of the last state, none twice.
  const nlohmann::json& last = states.back();
  std::size_t want = std::string("absorber-opt checkpoint journal 1 ").size() + 16 + 1;
  for (std::size_t i = 0; i < last.at("evaluations").size(); ++i) want += record_bytes("/evaluations", i, last.at("evaluations")[i]);
  EXPECT_EQ(fs::file_size(checkpoint_journal_path(ck.string())), want);
  // The snapshot holds no evaluation, and names the journal's records and bytes it covers.
  const nlohmann::json snapshot = nlohmann::json::parse(read(ck)).at("state");
  EXPECT_TRUE(snapshot.at("evaluations").empty());
  EXPECT_EQ(snapshot.at("journal").at("records").get<std::size_t>(), last.at("evaluations").size());
  EXPECT_EQ(snapshot.at("journal").at("bytes").get<std::size_t>(), want);
  // A state that does not extend the last (fewer evaluations: another run's) is written by a
  // compaction, and so is a new writer's first state that does not extend the file's.
  w.write(states[1]);
  EXPECT_EQ(w.compactions(), 2);
  EXPECT_EQ(read_checkpoint_file(ck.string()), states[1]);
  CheckpointWriter fresh(ck.string());
  fresh.write(states[0]);
  EXPECT_EQ(fresh.compactions(), 1);
  EXPECT_EQ(read_checkpoint_file(ck.string()), states[0]);
  fresh.write(last);  // extends states[0]: appended, no compaction
  EXPECT_EQ(fresh.compactions(), 1);
  EXPECT_EQ(read_checkpoint_file(ck.string()), last);
  // The snapshot alone is not a checkpoint: refused, naming its journal, not resumed without it.
  EXPECT_THROW(checkpoint_file_state(read(ck)), InputError);
  OptimizeOptions c = small_restart_options();
  c.resume = snapshot;
  // The reason must be the journal rule's, not some other mismatch of the emptied lists.
  try {
    check_checkpoint(calibrated_model(), c);
    ADD_FAILURE() << "a snapshot without its journal was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a snapshot without the evaluations of its journal"), std::string::npos) << e.what();
  }
  fs::remove_all(ck.parent_path());
}

TEST(CheckpointJournal, AResumedRunContinuesTheJournalPastADeadTail) {
  // A run killed after state 4's records were appended but before its snapshot: the journal has
  // a dead tail (here a record cut mid-write). The resumed run's writer continues the files from
  // state 3 (no compaction, the tail cut off); its files are byte for byte those of one writer
  // over every state, and the resume from them is the uninterrupted run.
  const auto& states = run_states();
  const fs::path a = temp_path("resumed.json"), b = temp_path("whole.json");
  {
    CheckpointWriter w(a.string());
    for (std::size_t k = 0; k <= 3; ++k) w.write(states[k]);
  }
  const std::string tail = "9999 0123456789abcdef {\"evaluation\":{\"x\":[0.1";
  std::ofstream(checkpoint_journal_path(a.string()), std::ios::app | std::ios::binary) << tail;
  EXPECT_EQ(read_checkpoint_file(a.string()), states[3]);  // the tail is past the snapshot: ignored
  CheckpointWriter resumed(a.string());
  for (std::size_t k = 4; k < states.size(); ++k) resumed.write(states[k]);
  EXPECT_EQ(resumed.compactions(), 0);
  CheckpointWriter whole(b.string());
  for (const nlohmann::json& s : states) whole.write(s);
  EXPECT_EQ(read(a), read(b));
  EXPECT_EQ(read(checkpoint_journal_path(a.string())), read(checkpoint_journal_path(b.string())));
  // Resumed from the files at state 3 (restart 0 done but for its polish): the uninterrupted run.
  OptimizeOptions o = small_restart_options();
  const OptimizeSummary full = optimize(calibrated_model(), o);
  {
    CheckpointWriter w(b.string());
    for (std::size_t k = 0; k <= 3; ++k) w.write(states[k]);
  }
  o.resume = read_checkpoint_file(b.string());
  const OptimizeSummary r = optimize(calibrated_model(), o);
  expect_same_design(full.optimum.design, r.optimum.design);
  EXPECT_EQ(full.optimum.objective, r.optimum.objective);
  ASSERT_EQ(full.evaluations.size(), r.evaluations.size());
  for (std::size_t k = 0; k < full.evaluations.size(); ++k) EXPECT_EQ(full.evaluations[k].objective, r.evaluations[k].objective) << k;
  fs::remove_all(a.parent_path());
}

TEST(CheckpointJournal, AJournalCutOrAlteredGivesTheStateOrIsRefused) {
  // The files of state 5 with a dead tail of 300 bytes. Seeded: 300 cut lengths and 300
  // single-byte changes of the journal. The rule (docs/search.md): a resume reads the records the
  // snapshot covers (bytes [0, B)) and ignores the rest. So a journal cut at B or later, or
  // changed past B, gives back the state exactly; cut before B, or changed before B (every such
  // byte is the header, a length, a checksum, a payload or a record's end), is refused with an
  // InputError naming --resume. Never another exception, never another state.
  const auto& states = run_states();
  const fs::path ck = temp_path("cut.json");
  CheckpointWriter w(ck.string());
  for (std::size_t k = 0; k <= 5; ++k) w.write(states[k]);
  const std::string snapshot = read(ck);
  const std::size_t covered = nlohmann::json::parse(snapshot).at("state").at("journal").at("bytes").get<std::size_t>();
  std::string journal = read(checkpoint_journal_path(ck.string()));
  ASSERT_EQ(journal.size(), covered);
  journal += std::string(300, 'x');
  std::mt19937_64 rng(5);
  int refused = 0, same = 0, past = 0;
  auto check = [&](const std::string& j, bool expect_same) {
    try {
      EXPECT_EQ(checkpoint_state_with_journal(snapshot, j), states[5]);
      EXPECT_TRUE(expect_same);
      ++same;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "--resume");
      EXPECT_FALSE(expect_same) << e.what();
      ++refused;
    }
  };
  for (int k = 0; k < 300; ++k) {
    const std::size_t n = rng() % (journal.size() + 1);
    past += n >= covered;
    check(journal.substr(0, n), n >= covered);
  }
  for (int k = 0; k < 300; ++k) {
    std::string j = journal;
    const std::size_t at = rng() % j.size();
    j[at] = static_cast<char>(j[at] ^ static_cast<char>(1 + rng() % 255));
    past += at >= covered;
    check(j, at >= covered);
  }
  EXPECT_EQ(same, past);
  EXPECT_EQ(refused + same, 600);
  EXPECT_GE(refused, 300);  // the tail is 300 of ~2e4 bytes: most cuts and changes fall before B
  fs::remove_all(ck.parent_path());
}

TEST(CheckpointJournal, TwoRunsOfOneProblemWriteTheSameBytes) {
  // Deterministic files: the same problem and seed twice (Metrics written field by field, not as
  // the struct's bytes with their padding); the whole-file text of every state too.
  std::vector<std::string> texts[2];
  std::string files[2][2];
  for (int r = 0; r < 2; ++r) {
    const fs::path ck = temp_path("same" + std::to_string(r) + ".json");
    CheckpointWriter w(ck.string());
    OptimizeOptions o = small_restart_options();
    o.checkpoint = [&](const nlohmann::json& j) {
      texts[r].push_back(checkpoint_file_text(j));
      w.write(j);
    };
    optimize(calibrated_model(), o);
    files[r][0] = read(ck);
    files[r][1] = read(checkpoint_journal_path(ck.string()));
  }
  ASSERT_EQ(texts[0].size(), 8u);
  EXPECT_EQ(texts[0], texts[1]);
  EXPECT_EQ(files[0][0], files[1][0]);
  EXPECT_EQ(files[0][1], files[1][1]);
  fs::remove_all(temp_path("x").parent_path());
}

TEST(CheckpointJournal, MetricsTravelFieldByFieldInDeclarationOrder) {
  // docs/search.md's layout, decoded here independently: each double as the 16 hex digits of its
  // bits, each bool as 0 or 1, in Metrics' declaration order; against the run's own evaluations.
  OptimizeOptions o = small_restart_options();
  o.restarts = 1;
  nlohmann::json last;
  o.checkpoint = [&](const nlohmann::json& j) { last = j; };
  const OptimizeSummary s = optimize(calibrated_model(), o);
  const std::size_t n = last.at("evaluations").size();
  ASSERT_GT(n, 0u);
  for (std::size_t k = 0; k < n; ++k) {
    const std::string h = last.at("evaluations")[k].at("metrics").get<std::string>();
    ASSERT_EQ(h.size(), 15u * 16u + 10u);  // 15 doubles, 10 bools
    std::size_t at = 0;
    auto dbl = [&] {  // the bits: NaN and -0 compare too
      const auto v = static_cast<std::uint64_t>(std::stoull(h.substr(at, 16), nullptr, 16));
      at += 16;
      return v;
    };
    const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
    auto flag = [&] { return h.at(at++) == '1'; };
    const Metrics& m = s.evaluations[k].metrics;
    const auto crossing = [&](const LevelCrossing& c) {
      EXPECT_EQ(dbl(), bits(c.level_m));
      EXPECT_EQ(flag(), c.ever_reached);
      EXPECT_EQ(dbl(), bits(c.time_s));
      EXPECT_EQ(flag(), c.censored);
    };
    EXPECT_EQ(dbl(), bits(m.peak_endpoint_deflection_m));
    EXPECT_EQ(dbl(), bits(m.peak_time_s));
    crossing(m.attenuation);
    EXPECT_EQ(dbl(), bits(m.residual_deflection_m));
    for (const LevelCrossing& c : m.reductions) crossing(c);
    EXPECT_EQ(dbl(), bits(m.max_abs_beta_rad));
    crossing(m.envelope_attenuation);
    EXPECT_EQ(dbl(), bits(m.decay_integral_m2_s));
  }
}
