#!/usr/bin/python3
"""Faults injected into absorber-opt runs, checked against the uninterrupted run.

usage: fault_injection.py MODE PROBLEM ABSORBER_OPT SOURCE_DIR
  MODE     interrupt  SIGINT and SIGKILL at TRIALS seeded moments each, chosen by progress (the
                      run's stretches before, between and after its checkpoints split evenly
                      among them); every resume (or, with no checkpoint written yet, a fresh
                      start) ends with the uninterrupted run's files
           disk-full  a file size limit (ulimit -f) stops the checkpoint's write mid-run: a clear
                      message, a non-zero exit, the previous checkpoint intact and resumable; a
                      file where the checkpoint's directory should be: exit 2 before any search
           corrupt    a checkpoint's snapshot with bytes changed or cut at seeded places: exit 2
                      naming --resume and why, never a crash; its journal (with a record cut
                      mid-write past the snapshot's, as a kill leaves it) cut or changed at seeded
                      places: before the bytes the snapshot covers, exit 2 naming the journal;
                      past them, the uninterrupted run's files; the journal missing: exit 2
           rank-kill  under `mpirun -np 2`, worker rank 1 killed (SIGKILL) once the first checkpoint
                      is written: the job ends within seconds, mpirun naming the rank; the checkpoint
                      resumed on one process with another thread count ends with the uninterrupted
                      (threaded) run's files
  PROBLEM  nominal (two restarts), robust (robust search, then its nominal companion search) or
           multi (multi-objective search)
The reference of every comparison is the uninterrupted run's output files (timing fields aside),
compared exactly. Runs as root too: a file size limit and a file in place of a directory stop
root, where chmod would not.
"""
import json
import os
import random
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

MODE, PROBLEM, OPT, SRC = sys.argv[1:5]
TRIALS = 7  # per signal and problem: 14 interruptions a problem, 21 a signal over the three problems
SEED = {"nominal": 11, "robust": 12, "multi": 13}[PROBLEM]
TIMING = re.compile(r"(wall|elapsed|seconds|duration|timing|time_taken|started|finished|date|cpu_s|run_time|runtime|threads|host|version|git)", re.I)
WALL = re.compile(r"in [0-9.e+-]+ s on")  # optimum.md's wall time: "... in 3.9 s on 2 thread(s)"
CHECKS = {"modal_extra_modes": 0, "damping_table": False}
IMPACT_S, T_END_S = 1.0, 6.0
# The runs' OpenMP threads sleep when idle instead of spinning: a quarter of a run's CPU was
# libgomp's spin-wait (perf), time taken from the tests beside this one on a shared machine. The
# files do not depend on it: a result is the same on any thread count, and waiting is not work.
ENV = dict(os.environ, OMP_WAIT_POLICY="PASSIVE")


def problem_file(work):
    """A small copy of one of the repository's bounds files (a fraction of a second a run)."""
    name = {"nominal": "paper", "robust": "robust", "multi": "wide"}[PROBLEM]
    d = json.load(open(os.path.join(SRC, "bounds", name + ".json")))
    d["scenario"]["model"] = "paper"
    # A short horizon: the impact at 1 s, 5 s after it (the residual window's length). Every
    # simulation of every phase is shorter (a run's CPU a third of a 20 s horizon's with the impact
    # at 10 s: bench/README.md, "Test suite"); the phases, their checkpoints and the files
    # compared are the same.
    d["scenario"].setdefault("impact", {})["time_s"] = IMPACT_S
    d["scenario"].setdefault("simulation", {})["t_end_s"] = T_END_S
    d.setdefault("checks", {}).update(CHECKS)
    d["pso"].update({"iterations": 3, "swarm_size": 4})
    d.setdefault("polish", {})["max_evaluations"] = 6
    # Two free variables (rc3 and r held at the box's middle): a small landscape around the optimum
    # (the multi-objective problem keeps its four: its constraints want them).
    for name in ("rc3_m", "r_m") if PROBLEM != "multi" else ():
        v = d["variables"].get(name)
        if v:
            v["lower"] = v["upper"] = round(0.5 * (v["lower"] + v["upper"]), 6)
    if PROBLEM == "nominal":
        d["pso"]["restarts"] = 2
    if PROBLEM == "robust":
        d["pso"]["iterations"] = 2
        d["uncertainty"].update({"samples": 3, "validation_samples": 4, "impact_time_s": {"lower": IMPACT_S, "upper": IMPACT_S + 2.0}})
    path = os.path.join(work, PROBLEM + ".json")
    json.dump(d, open(path, "w"))
    return path


def run(args, **kw):
    return subprocess.run([OPT, "--threads", "2", "--quiet", "--no-report"] + args, capture_output=True, text=True, errors="replace", env=ENV, **kw)


def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if not TIMING.search(k)}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o


def differences(a, b):
    """The output files of a that b lacks or that differ (timing fields and lines aside)."""
    bad = []
    for f in sorted(os.listdir(a)):
        pa, pb = os.path.join(a, f), os.path.join(b, f)
        if not f.endswith((".json", ".csv", ".md")) or f == "manifest.json":
            continue
        if not os.path.exists(pb):
            bad.append(f + " missing")
        elif f.endswith(".json"):
            if strip(json.load(open(pa))) != strip(json.load(open(pb))):
                bad.append(f)
        else:
            la = [WALL.sub("in T s on", l) for l in open(pa) if not TIMING.search(l)]
            lb = [WALL.sub("in T s on", l) for l in open(pb) if not TIMING.search(l)]
            if la != lb:
                bad.append(f)
    return bad


def phase_of(checkpoint):
    s = json.load(open(checkpoint))["state"]
    if "companion" in s:
        return "companion search %d" % s["companion"]["pso"]["iteration"]
    if "mopso" in s:
        return "mopso %d" % s["mopso"]["iteration"]
    return "restart %d pso %d" % (s["restart"], s["pso"]["iteration"])


def snapshot_id(path):
    """The snapshot's identity (a new inode at every write: it is renamed into place), or None."""
    try:
        st = os.stat(path)
        return (st.st_ino, st.st_mtime_ns, st.st_size)
    except OSError:
        return None


def watch(p, ck, until_writes=None):
    """Polls the run's checkpoint every 2 ms: the seconds from `start` of each snapshot written and
    its phase, until the run ends or (until_writes) that many snapshots were seen."""
    start, last, writes = time.time(), None, []
    while p.poll() is None and (until_writes is None or len(writes) < until_writes):
        now = snapshot_id(ck)
        if now is not None and now != last:
            last = now
            try:
                writes.append((time.time() - start, phase_of(ck)))
            except (OSError, ValueError, KeyError):
                last = None  # read as it was replaced: read again
        time.sleep(0.002)
    return writes


def reference(work, bounds):
    """The uninterrupted run: its files; the seconds and phase of each checkpoint it wrote, and the
    seconds to its end."""
    ck = os.path.join(work, "ref.ck")
    start = time.time()
    p = subprocess.Popen([OPT, "--threads", "2", "--quiet", "--no-report", "--bounds", bounds, "--out", os.path.join(work, "ref"),
                          "--checkpoint", ck], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, errors="replace", env=ENV)
    writes = watch(p, ck)
    _, err = p.communicate()
    if p.returncode != 0:
        sys.exit("the uninterrupted run failed: " + err)
    return writes, time.time() - start


def moments(writes, seconds, rng):
    """TRIALS moments a signal, by progress: the run's stretches (before its first checkpoint,
    between two, after its last: the companion runs and the files) split evenly among them
    (stratified), each moment a checkpoint count k and a fraction of the stretch after the k-th."""
    ends = [w[0] for w in writes] + [seconds]
    chosen = []
    for j in range(TRIALS):
        u = (j + rng.random()) / TRIALS * len(ends)
        k = min(int(u), len(ends) - 1)
        begin = ends[k - 1] if k > 0 else 0.0
        chosen.append((k, (u - k) * (ends[k] - begin)))
    return chosen


def stretch_name(writes, k):
    if k == 0:
        return "before the first checkpoint"
    if k == len(writes):
        return "after the last checkpoint (%s)" % writes[-1][1]
    return "after checkpoint %d (%s)" % (k, writes[k - 1][1])


def interrupt(work, bounds):
    writes, seconds = reference(work, bounds)
    if not writes:
        return ["the uninterrupted run wrote no checkpoint the test saw"]
    rng = random.Random(SEED)
    failures, phases, hit = [], [], set()
    plan = [(signal.SIGINT, m) for m in moments(writes, seconds, rng)] + [(signal.SIGKILL, m) for m in moments(writes, seconds, rng)]
    for trial, (sig, (k, delay)) in enumerate(plan):
        d = os.path.join(work, "t%d" % trial)
        os.makedirs(d)
        ck = os.path.join(d, "ck.json")
        p = subprocess.Popen([OPT, "--threads", "2", "--quiet", "--no-report", "--bounds", bounds, "--out", os.path.join(d, "a"),
                              "--checkpoint", ck], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, errors="replace", env=ENV)
        watch(p, ck, until_writes=k)
        time.sleep(delay)
        ended = p.poll() is not None  # the run finished before the moment (a faster machine than the reference's)
        if not ended:
            p.send_signal(sig)
        _, err = p.communicate(timeout=120)
        # SIGINT: done, interrupted, (a multi-objective run stopped early) nothing feasible yet, or
        # killed before the program set its handler.
        allowed = (0, 130, 3, -signal.SIGINT) if sig == signal.SIGINT else (0, -signal.SIGKILL)
        if p.returncode not in allowed:
            failures.append("trial %d: %s gave exit %d: %s" % (trial, sig.name, p.returncode, err[-300:]))
            continue
        resumed = os.path.exists(ck)
        hit.add(k)
        where = stretch_name(writes, k) + (", the run ended first" if ended else "")
        phases.append((sig.name, where, delay, phase_of(ck) if resumed else "no checkpoint yet: a fresh start"))
        again = ["--resume", ck, "--checkpoint", ck] if resumed else ["--checkpoint", ck]
        r = run(["--bounds", bounds, "--out", os.path.join(d, "r")] + again)
        if r.returncode != 0:
            failures.append("trial %d: the resume gave exit %d: %s" % (trial, r.returncode, r.stderr[-300:]))
            continue
        bad = differences(os.path.join(work, "ref"), os.path.join(d, "r"))
        if bad:
            failures.append("trial %d (%s %s + %.3f s, resumed from %s): differs in %s" % ((trial,) + phases[-1] + (bad,)))
        shutil.rmtree(d, ignore_errors=True)
    # Whatever the moments hit: the uninterrupted run's last checkpoint (the last restart's end;
    # the robust run's nominal companion search; the multi-objective search's end) resumed.
    last = os.path.join(work, "ref.ck")
    r = run(["--bounds", bounds, "--out", os.path.join(work, "last"), "--resume", last])
    bad = differences(os.path.join(work, "ref"), os.path.join(work, "last")) if r.returncode == 0 else ["exit %d" % r.returncode]
    if bad:
        failures.append("the last checkpoint (%s) resumed: %s %s" % (phase_of(last), bad, r.stderr[-300:]))
    for p in phases:
        print("%s %s + %.3f s: resumed from %s" % p)
    print("the last checkpoint (%s) resumed" % phase_of(last))
    # The stretches hit are the plan's (moments() spreads them by construction): printed, not checked.
    print("uninterrupted run: %.2f s, %d checkpoints; %d interruptions (%d a signal) in %d of its %d stretches; %d failures"
          % (seconds, len(writes), len(plan), TRIALS, len(hit), len(writes) + 1, len(failures)))
    return failures


def disk_full(work, bounds):
    reference(work, bounds)
    # The limit is per file: the journal (every evaluation) grows with the run, the snapshot little.
    final = max(os.path.getsize(os.path.join(work, "ref.ck")), os.path.getsize(os.path.join(work, "ref.ck.journal")))
    failures = []
    ck = os.path.join(work, "ck.json")
    # Half the last checkpoint's largest file: the first states fit, a later one does not.
    limit = final // 2

    def limited():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    r = subprocess.run([OPT, "--threads", "2", "--quiet", "--no-report", "--bounds", bounds, "--out", os.path.join(work, "a"),
                        "--checkpoint", ck], capture_output=True, text=True, errors="replace", env=ENV, preexec_fn=limited)
    if r.returncode in (0, 2) or r.returncode < 0:
        failures.append("a checkpoint past the size limit gave exit %d (want a run failure): %s" % (r.returncode, r.stderr[-300:]))
    if "checkpoint could not be written" not in r.stderr or "File too large" not in r.stderr:
        failures.append("the message does not say what failed and why: " + r.stderr[-300:])
    if not os.path.exists(ck) or os.path.getsize(ck) > limit:
        failures.append("no intact previous checkpoint")
    else:
        print("size limit %d bytes: stopped at %s (%d bytes); %s" % (limit, phase_of(ck), os.path.getsize(ck), r.stderr.strip()[-200:]))
        leftovers = [f for f in os.listdir(work) if ".tmp." in f]
        if leftovers:
            failures.append("temporary files left: %s" % leftovers)
        r2 = run(["--bounds", bounds, "--out", os.path.join(work, "r"), "--resume", ck])
        bad = differences(os.path.join(work, "ref"), os.path.join(work, "r")) if r2.returncode == 0 else ["exit %d" % r2.returncode]
        if bad:
            failures.append("the resume from the previous checkpoint differs: %s %s" % (bad, r2.stderr[-300:]))
    # A file where the checkpoint's directory should be (root is not stopped by chmod).
    blocker = os.path.join(work, "not-a-directory")
    open(blocker, "w").write("x")
    r = run(["--bounds", bounds, "--out", os.path.join(work, "b"), "--checkpoint", os.path.join(blocker, "ck.json")])
    if r.returncode != 2 or "--checkpoint" not in r.stderr:
        failures.append("a checkpoint in a file's place gave exit %d: %s" % (r.returncode, r.stderr[-300:]))
    else:
        print("checkpoint under a file: exit 2: " + r.stderr.strip())
    return failures


def corrupt(work, bounds):
    reference(work, bounds)
    text = open(os.path.join(work, "ref.ck"), "rb").read()
    journal = open(os.path.join(work, "ref.ck.journal"), "rb").read()
    original = json.loads(text)
    rng = random.Random(SEED)
    failures, changed = [], []
    for k in range(8):
        b = bytearray(text)
        at = rng.randrange(len(b))
        b[at] ^= rng.randrange(1, 256)
        changed.append(("byte %d changed" % at, bytes(b)))
    for k in range(8):
        n = rng.randrange(len(text) - 1)
        changed.append(("cut at %d of %d bytes" % (n, len(text)), text[:n]))
    for what, data in changed:
        try:
            if json.loads(data) == original:
                continue  # reads the same (e.g. 'E' for 'e' in an exponent): not a change
        except (ValueError, UnicodeDecodeError):
            pass
        path = os.path.join(work, "bad.json")
        open(path, "wb").write(data)
        shutil.copy(os.path.join(work, "ref.ck.journal"), path + ".journal")
        r = run(["--bounds", bounds, "--out", os.path.join(work, "c"), "--resume", path])
        if r.returncode != 2 or "--resume" not in r.stderr:
            failures.append("%s: exit %d: %s" % (what, r.returncode, r.stderr[-300:]))
        else:
            print("%s: exit 2: %s" % (what, r.stderr.strip()[:160]))
    return failures + corrupt_journal(work, bounds, text, journal, rng)


def corrupt_journal(work, bounds, snapshot, journal, rng):
    """The snapshot intact, its journal cut or changed: refused before the bytes it covers, the
    uninterrupted run past them (a resume reads exactly the covered records: docs/search.md)."""
    covered = json.loads(snapshot)["state"]["journal"]["bytes"]
    if covered != len(journal):
        return ["the finished run's journal has %d bytes, its snapshot covers %d" % (len(journal), covered)]
    # A record cut mid-write past the snapshot's (a kill between the journal's write and the
    # snapshot's): its first half.
    last = journal[journal.rindex(b"\n", 0, len(journal) - 1) + 1:]
    journal += last[: len(last) // 2]
    failures, cases = [], []
    for k in range(6):
        cases.append(("journal cut at %d (covered %d)", rng.randrange(covered), None))
        cases.append(("journal byte %d changed (covered %d)", rng.randrange(covered), rng.randrange(1, 256)))
    for k in range(2):  # past the covered bytes: each a whole resumed run, the reference's files
        cases.append(("journal cut at %d (covered %d)", rng.randrange(covered, len(journal) + 1), None))
        cases.append(("journal byte %d changed (covered %d)", rng.randrange(covered, len(journal)), rng.randrange(1, 256)))
    path = os.path.join(work, "j.json")
    open(path, "wb").write(snapshot)
    for n, (what, at, flip) in enumerate(cases):
        what = what % (at, covered)
        if flip is None:
            data = journal[:at]
        else:
            data = bytearray(journal)
            data[at] ^= flip
            data = bytes(data)
        open(path + ".journal", "wb").write(data)
        out = os.path.join(work, "j%d" % n)
        r = run(["--bounds", bounds, "--out", out, "--resume", path])
        if at < covered:
            if r.returncode != 2 or "--resume" not in r.stderr or "journal" not in r.stderr:
                failures.append("%s: exit %d (want 2 naming the journal): %s" % (what, r.returncode, r.stderr[-300:]))
            else:
                print("%s: exit 2: %s" % (what, r.stderr.strip()[:200]))
        else:
            bad = differences(os.path.join(work, "ref"), out) if r.returncode == 0 else ["exit %d: %s" % (r.returncode, r.stderr[-300:])]
            if bad:
                failures.append("%s (past the covered bytes): %s" % (what, bad))
            else:
                print("%s: past the covered bytes: the uninterrupted run's files" % what)
    os.remove(path + ".journal")
    r = run(["--bounds", bounds, "--out", os.path.join(work, "m"), "--resume", path])
    if r.returncode != 2 or ".journal" not in r.stderr:
        failures.append("the journal missing: exit %d: %s" % (r.returncode, r.stderr[-300:]))
    else:
        print("journal missing: exit 2: " + r.stderr.strip()[:200])
    return failures


def mpi_rank_pids(out_dir, rank):
    """The processes of our absorber-opt run (by its --out) that are MPI rank `rank`."""
    pids = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            cmd = open("/proc/%s/cmdline" % pid, "rb").read().split(b"\0")
            env = open("/proc/%s/environ" % pid, "rb").read().split(b"\0")
        except OSError:
            continue
        if os.path.basename(cmd[0]) == b"absorber-opt" and out_dir.encode() in cmd and ("OMPI_COMM_WORLD_RANK=%d" % rank).encode() in env:
            pids.append(int(pid))
    return pids


def rank_kill(work, bounds):
    reference(work, bounds)
    env = dict(ENV, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    out, ck = os.path.join(work, "a"), os.path.join(work, "ck.json")
    p = subprocess.Popen(["mpirun", "-np", "2", "--oversubscribe", OPT, "--threads", "1", "--quiet", "--no-report", "--bounds", bounds,
                          "--out", out, "--checkpoint", ck], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                         text=True, errors="replace", env=env)
    failures = []
    deadline = time.time() + 120
    while not os.path.exists(ck) and p.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    victims = mpi_rank_pids(out, 1)
    if p.poll() is not None or not victims:
        p.kill()
        return ["no worker rank to kill (mpirun exit %s, checkpoint %s): %s" % (p.poll(), os.path.exists(ck), p.communicate()[0][-300:])]
    killed = time.time()
    for pid in victims:
        os.kill(pid, signal.SIGKILL)
    try:
        log, _ = p.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        p.kill()
        return ["the job still ran 30 s after rank 1 was killed: a hang"]
    ended = time.time() - killed
    print("rank 1 killed at %s: mpirun exit %d after %.2f s: %s" % (phase_of(ck), p.returncode, ended, " ".join(log.split())[-200:]))
    if p.returncode == 0:
        failures.append("mpirun exit 0 after a rank was killed")
    if ended > 10:
        failures.append("the job took %.1f s to end after rank 1 died (want seconds)" % ended)
    if not re.search(r"rank 1\b", log):
        failures.append("mpirun's message does not name rank 1: " + log[-300:])
    r = run(["--bounds", bounds, "--out", os.path.join(work, "r"), "--resume", ck])  # one process, 2 threads
    bad = differences(os.path.join(work, "ref"), os.path.join(work, "r")) if r.returncode == 0 else ["exit %d: %s" % (r.returncode, r.stderr[-300:])]
    if bad:
        failures.append("the checkpoint of the killed job resumed on threads differs: %s" % bad)
    else:
        print("resumed on one process x 2 threads: the uninterrupted run's files")
    return failures


def main():
    work = tempfile.mkdtemp(prefix="absorber-faults-")
    try:
        bounds = problem_file(work)
        failures = {"interrupt": interrupt, "disk-full": disk_full, "corrupt": corrupt, "rank-kill": rank_kill}[MODE](work, bounds)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for f in failures:
        print("FAIL:", f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
