#!/usr/bin/env python3
"""Runtime distributions (COCO / BBOB style) from bench_runtime_distribution's --trace files: the
table of bench/README.md (printed as Markdown) and the ECDF figure bench/runtime-distribution.png
(gnuplot, pngcairo): per problem, the share of (run, target) pairs reached within n evaluations,
targets f* (1 + 1, 0.1, 0.01) (for f* = 0: 1, 0.1, 0.01), one line per algorithm.

    bench/runtime_distribution.py TRACE.csv [TRACE.csv ...] [--png FILE]

Several trace files are pooled (more seeds, or problems run apart). f* is the closed-form minimum
for the functions and, for the absorber boxes, the best value any run of any algorithm found.
"""
import csv
import math
import os
import subprocess
import sys
import tempfile

KNOWN = {"sphere": 0.0, "rastrigin": 0.0, "two-basins": 0.5}  # the bench's closed-form minima
DELTAS = (1.0, 0.1, 0.01)
COLOURS = ("#9400d3", "#009e73", "#56b4e9", "#e69f00", "#8b4513", "#000000", "#e51e10", "#ff69b4", "#808000")  # in file order

args = sys.argv[1:]
here = os.path.dirname(os.path.abspath(__file__))
png = os.path.join(here, "runtime-distribution.png")
if "--png" in args:
    i = args.index("--png")
    png = args[i + 1]
    del args[i:i + 2]
if not args:
    sys.exit("usage: runtime_distribution.py TRACE.csv [...] [--png FILE]")

runs = {}  # (problem, algorithm, seed) -> (budget, [(evaluation, best so far), ...])
order_p, order_a = [], []
for path in args:
    with open(path) as f:
        for r in csv.DictReader(f):
            # An algorithm run at two budgets is two rows (its settings follow the budget: iterations).
            alg = (r["algorithm"], int(r["budget"]))
            key = (r["problem"], alg, int(r["seed"]))
            if r["problem"] not in order_p:
                order_p.append(r["problem"])
            if alg not in order_a:
                order_a.append(alg)
            runs.setdefault(key, (int(r["budget"]), []))[1].append((int(r["evaluation"]), float(r["best_so_far"])))

best = {}
for p in order_p:
    best[p] = KNOWN.get(p, min(t[-1][1] for (q, _, _), (_, t) in runs.items() if q == p))


def target(p, d):
    return d if best[p] == 0.0 else best[p] * (1.0 + d)


def to_target(trace, tgt):
    return next((n for n, v in trace if v <= tgt), math.inf)


def quantile(v, q):  # the ceil(q n)-th smallest, as the bench prints it
    v = sorted(v)
    return v[max(1, math.ceil(q * len(v))) - 1]


def text(n):
    return "-" if math.isinf(n) else str(n)


print("| problem | algorithm | runs | budget (evaluations) | final best: median / min | runs reaching target 1 / 2 / 3 "
      "| evaluations to target 2: median | evaluations to target 3 (1 %): 25 / 50 / 75 % of runs |")
print("|---|---|---|---|---|---|---|---|")
for p in order_p:
    note = "closed form" if p in KNOWN else "best of every run"
    print(f"| {p} | (f* = {best[p]:.6g}, {note}) | | | | | | |")
    for a in order_a:
        rs = [(b, t) for (q, x, _), (b, t) in sorted(runs.items()) if q == p and x == a]
        if not rs:
            continue
        finals = sorted(t[-1][1] for _, t in rs)
        med = finals[len(finals) // 2] if len(finals) % 2 else 0.5 * (finals[len(finals) // 2 - 1] + finals[len(finals) // 2])
        reached = [sum(to_target(t, target(p, d)) < math.inf for _, t in rs) for d in DELTAS]
        t2 = [to_target(t, target(p, 0.1)) for _, t in rs]
        t3 = [to_target(t, target(p, 0.01)) for _, t in rs]
        m2 = quantile(t2, 0.5) if len(t2) % 2 else 0.5 * (sorted(t2)[len(t2) // 2 - 1] + sorted(t2)[len(t2) // 2])
        print(f"| {p} | {a[0]} | {len(rs)} | {a[1]} | {med:.4g} / {finals[0]:.4g} | "
              f"{reached[0]} / {reached[1]} / {reached[2]} | {text(int(m2) if not math.isinf(m2) else m2)} | "
              f"{text(quantile(t3, 0.25))} / {text(quantile(t3, 0.5))} / {text(quantile(t3, 0.75))} |")

# The ECDF: for each algorithm, the share of its (run, target) pairs reached by n evaluations.
with tempfile.TemporaryDirectory() as tmp:
    cmds = [f"set terminal pngcairo size 1500,{420 * math.ceil(len(order_p) / 3)} font ',10'", f"set output '{png}'",
            f"set multiplot layout {math.ceil(len(order_p) / 3)},3", "set logscale x", "set yrange [0:1]",
            "set key top left", "set termoption noenhanced", "set xlabel 'evaluations'", "set ylabel 'share of (run, target) pairs reached'", "set grid"]
    for p in order_p:
        plots = []
        for k, a in enumerate(order_a):
            rs = [(b, t) for (q, x, _), (b, t) in runs.items() if q == p and x == a]
            if not rs:
                continue
            hits = sorted(n for _, t in rs for d in DELTAS if (n := to_target(t, target(p, d))) < math.inf)
            total = len(rs) * len(DELTAS)
            path = os.path.join(tmp, f"{p}-{k}.dat")
            with open(path, "w") as f:
                f.write("1 0\n")
                for i, n in enumerate(hits):
                    f.write(f"{n} {i / total}\n{n} {(i + 1) / total}\n")
                f.write(f"{max(b for b, _ in rs)} {len(hits) / total}\n")
            style = "lw 2.5" if a[0].startswith("ours") else "lw 1.5"  # ours thicker
            several = len({b for (q, (x, b), _) in runs if q == p and x == a[0]}) > 1
            title = f"{a[0]}, budget {a[1]}" if several else a[0]
            plots.append(f"'{path}' using 1:2 with lines {style} lc rgb '{COLOURS[k % len(COLOURS)]}' title '{title}'")
        cmds.append(f"set title '{p} (f* {best[p]:.4g}; targets f* x (1 + 1, 0.1, 0.01))'" if best[p] else
                    f"set title '{p} (f* = 0; targets 1, 0.1, 0.01)'")
        cmds.append("plot " + ", ".join(plots))
    cmds.append("unset multiplot")
    subprocess.run(["gnuplot"], input="\n".join(cmds) + "\n", text=True, check=True)
print(f"\nfigure: {png}", file=sys.stderr)
