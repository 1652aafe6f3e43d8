#!/usr/bin/python3
"""A scaling model of absorber-opt's batches on N ranks, from a run's measured run costs.

usage: mpi_scaling_model.py CHECKPOINT EVALUATIONS_CSV [--lanes 8] [--scenarios K] [--ranks 1,2,...]

CHECKPOINT is the snapshot of a finished run written with --checkpoint (its journal FILE.journal
beside it holds every evaluation with its right-hand-side count, "rhs"); EVALUATIONS_CSV is the
same run's evaluations.csv (the phase of each evaluation). The search phase's evaluations, in
batches of the swarm's size, are the batches of the model; a run's cost is its right-hand-side
count (the time of a lane's run is its number of steps, and every step of a register costs the
same whether its lanes are full or not).

The model of one batch on N ranks of W lanes: the batch is handed out in guided chunks
(ceil(remaining / (2 N)) runs each, the executor's rule); a rank holds two chunks (it asks for
the next as it starts one) and runs each chunk to its end as one ensemble batch in its W lanes,
each lane refilled as soon as its run ends (so a chunk has its own tail). The batch ends with
its last run (--refill: the optimistic bound where a rank's lanes are refilled across its
chunks, no tail per chunk). Efficiency at N ranks: the
time of all the batches in one process without MPI (each batch one ensemble batch) over N
times their time on N ranks.

With --scenarios K (a robust search: each design run in K scenarios) every design becomes K runs
whose costs are drawn, with a fixed seed, from the measured costs of the whole search phase (the
nominal run's cost distribution standing in for the scenarios' one: an assumption, said in the
output).
"""
import argparse
import csv
import heapq
import json
import math
import os
import random
import sys


def run_costs(checkpoint, evaluations_csv):
    """The search phase's run costs (rhs counts) in the order the search asked for them."""
    phases = {}
    with open(evaluations_csv) as f:
        for row in csv.DictReader(f):
            phases[int(row["index"])] = row["phase"]
    costs = {}
    with open(checkpoint + ".journal") as f:
        f.readline()  # the header line
        for line in f:
            parts = line.split(" ", 2)
            if len(parts) < 3:
                continue
            rec = json.loads(parts[2])
            if rec.get("list") == "/evaluations":
                costs[rec["index"]] = rec["evaluation"]["rhs"]
    search = sorted(i for i, p in phases.items() if p not in ("polish", "front-polish", "companion") and i in costs)
    if not search:
        sys.exit("no search-phase evaluation with a cost in " + checkpoint + ".journal")
    swarm = json.load(open(checkpoint))["state"]["fingerprint"]["swarm_size"]
    return [costs[i] for i in search], swarm


def chunk_time(chunk, lanes):
    """One chunk run as its own ensemble batch: W lanes, each refilled when its run ends."""
    free = [0.0] * lanes
    heapq.heapify(free)
    end = 0.0
    for c in chunk:
        t = heapq.heappop(free) + c
        end = max(end, t)
        heapq.heappush(free, t)
    return end


def batch_time(costs, ranks, lanes):
    """The batch's makespan on `ranks` ranks of `lanes` lanes, guided chunks (see the docstring)."""
    at = 0
    busy_until = [0.0] * ranks
    requests = [(0.0, r) for r in range(ranks)]  # (time a rank asks for a chunk, rank)
    heapq.heapify(requests)
    end = 0.0
    while at < len(costs):
        t, r = heapq.heappop(requests)
        size = max(1, math.ceil((len(costs) - at) / (2 * ranks)))
        chunk = costs[at:at + size]
        at += size
        start = max(t, busy_until[r])
        busy_until[r] = start + chunk_time(chunk, lanes)
        end = max(end, busy_until[r])
        # It holds two chunks: it asks for the next one as it starts this one.
        heapq.heappush(requests, (start, r))
    return end


def batch_time_refill(costs, ranks, lanes):
    """The optimistic bound: a rank's lanes are refilled across its chunks (no tail per chunk)."""
    at = 0
    lane_free = [[0.0] * lanes for _ in range(ranks)]
    requests = [(0.0, r) for r in range(ranks)]
    heapq.heapify(requests)
    end = 0.0
    while at < len(costs):
        t, r = heapq.heappop(requests)
        size = max(1, math.ceil((len(costs) - at) / (2 * ranks)))
        free = lane_free[r]
        last_start = t
        for c in costs[at:at + size]:
            k = min(range(lanes), key=lambda i: free[i])
            last_start = max(free[k], t)
            free[k] = last_start + c
            end = max(end, free[k])
        at += size
        heapq.heappush(requests, (last_start, r))
    return end


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("checkpoint")
    ap.add_argument("evaluations_csv")
    ap.add_argument("--lanes", type=int, default=8)
    ap.add_argument("--scenarios", type=int, default=1)
    ap.add_argument("--ranks", default="1,2,4,8,16,64,128,512")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--refill", action="store_true", help="the optimistic bound: lanes refilled across a rank's chunks")
    a = ap.parse_args()
    if a.lanes < 1 or a.scenarios < 1:
        print("--lanes and --scenarios must be >= 1", file=sys.stderr)
        sys.exit(2)
    costs, swarm = run_costs(a.checkpoint, a.evaluations_csv)
    batches = [costs[i:i + swarm] for i in range(0, len(costs), swarm)]
    rng = random.Random(a.seed)
    if a.scenarios > 1:
        batches = [[rng.choice(costs) for _ in range(len(b) * a.scenarios)] for b in batches]
    ranks = [int(x) for x in a.ranks.split(",")]
    mean = sum(costs) / len(costs)
    print(f"{len(costs)} search runs in {len(batches)} batches of {len(batches[0])} runs"
          f"{' (each design in %d scenarios, costs drawn from the measured ones)' % a.scenarios if a.scenarios > 1 else ''};"
          f" run cost (rhs) mean {mean:.0f}, min {min(costs)}, max {max(costs)} ({max(costs) / min(costs):.0f}x); {a.lanes} lanes a rank")
    # The baseline is one process without MPI: each batch one ensemble batch, no chunks.
    one = sum(chunk_time(b, a.lanes) for b in batches)
    print("ranks  efficiency  busy lanes at best")
    for n in ranks:
        t = sum((batch_time_refill if a.refill else batch_time)(b, n, a.lanes) for b in batches)
        runs = len(batches[0])
        print(f"{n:5d}  {one / (n * t):9.0%}   {min(1.0, runs / (n * a.lanes)):.0%}")


if __name__ == "__main__":
    main()
