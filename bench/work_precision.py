#!/usr/bin/env python3
"""Work-precision diagram of the kernel's integrators, from one bench_simulate run:
RHS evaluations and wall time of one 100 s calibrated simulation against the error of the peak,
per model, each integrator a line over rtol 1e-6..1e-9. Writes bench/work-precision.md (the table)
and bench/work-precision.png (gnuplot, pngcairo).

    bench/work_precision.py [BUILD_DIR]
"""
import json
import os
import subprocess
import sys
import tempfile

build = sys.argv[1] if len(sys.argv) > 1 else "build"
here = os.path.dirname(os.path.abspath(__file__))
out = subprocess.run([os.path.join(build, "bench", "bench_simulate"), "--benchmark_filter=BM_Simulate/",
                      "--benchmark_format=json", "--benchmark_min_time=0.2"], check=True, capture_output=True, text=True).stdout
rows = []
for b in json.loads(out)["benchmarks"]:
    kind, model, case = b["label"].split()
    rtol = "1e-" + b["name"].split("/")[2]
    rows.append(dict(kind=kind, model=model, case=case, rtol=rtol, ms=b["real_time"], rhs=b["rhs"], steps=b["steps"],
                     ns=b["ns_per_rhs"] * 1e9, peak=b["peak_rel_err"], ta=b["ta_abs_err_s"]))
with open(os.path.join(here, "work-precision.md"), "w") as f:
    f.write("| model | impact | integrator | rtol | time | RHS | steps | ns per RHS (with the integrator) | peak rel. error | t_a error |\n")
    f.write("|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        f.write(f"| {r['model']} | {r['case']} | {r['kind']} | {r['rtol']} | {r['ms']:.1f} ms | {r['rhs'] / 1e3:.0f} k | "
                f"{r['steps'] / 1e3:.1f} k | {r['ns']:.0f} | {r['peak']:.1e} | {r['ta']:.1e} s |\n")
kinds = sorted({r["kind"] for r in rows}, key=lambda k: [x["kind"] for x in rows].index(k))
with tempfile.TemporaryDirectory() as tmp:
    plots = []
    for model in ("paper", "exact"):
        for k in kinds:
            path = os.path.join(tmp, f"{model}-{k}.dat")
            with open(path, "w") as f:
                for r in rows:
                    if r["model"] == model and r["kind"] == k and r["case"] == "calibrated":
                        f.write(f"{max(r['peak'], 1e-12)} {r['rhs']} {r['ms']}\n")
            plots.append((model, k, path))
    script = ["set terminal pngcairo size 1100,480 font ',10'", f"set output '{os.path.join(here, 'work-precision.png')}'",
              "set multiplot layout 1,2", "set logscale xy", "set format x '1e%L'", "set grid", "set key bottom left font ',8'",
              "set xlabel 'relative error of the peak (against Verner 9(8) at rtol 1e-12)'",
              "set ylabel 'wall time of one 100 s simulation (ms)'"]
    for model in ("paper", "exact"):
        script.append(f"set title 'work-precision, {model} model, calibrated impact, rtol 1e-6 .. 1e-9'")
        script.append("plot " + ", ".join(f"'{p}' using 1:3 with linespoints title '{k}'" for m, k, p in plots if m == model))
    script.append("unset multiplot")
    subprocess.run(["gnuplot"], input="\n".join(script), text=True, check=True)
print(open(os.path.join(here, "work-precision.md")).read())
