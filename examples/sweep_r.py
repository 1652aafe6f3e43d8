#!/usr/bin/env python3
"""A design script (issue 17): sweep the mounting point r for two absorber families of the same
mass, plot t_a against r into a PNG and print a table.

    PYTHONPATH=build/python python3 examples/sweep_r.py [--points N] [--t-end S] [--out sweep_r.png]

Each family keeps the scenario's other settings: the 2:1 rod (rc3 0.1 m, c2 0.001 N m s/rad) and
a TMD at Warburton's tuning (the default when no frequency or damping ratio is given), both 50 g,
on the paper's calibrated impact in the exact model."""
import argparse

import matplotlib

matplotlib.use("Agg")  # a file, no display
import matplotlib.pyplot as plt
import numpy as np

import absorber


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--points", type=int, default=9)
    ap.add_argument("--t-end", type=float, default=100.0)
    ap.add_argument("--out", default="sweep_r.png")
    a = ap.parse_args()
    model = absorber.Model({"model": "exact", "simulation": {"t_end_s": a.t_end}, "impact": {"target_peak_m": 0.0881}})
    print(model)
    rs = np.linspace(0.25, 0.75, a.points)
    families = {
        "rod-2to1": lambda r: {"family": "rod-2to1", "m3_kg": 0.05, "c2_N_m_s_per_rad": 0.001, "rc3_m": 0.1, "r_m": r},
        "tmd": lambda r: {"family": "tmd", "m_kg": 0.05, "r_m": r},
    }
    ta = {name: [] for name in families}
    for name, design in families.items():
        for r in rs:
            s = absorber.simulate(model, design(float(r)), record=False)
            ta[name].append(float("nan") if s.censored else s.attenuation_time_s)  # censored: no t_a, not plotted
    print(f"{'r [m]':>8} " + " ".join(f"{n + ' t_a [s]':>16}" for n in families))
    for i, r in enumerate(rs):
        print(f"{r:8.3f} " + " ".join(f"{ta[n][i]:16.4f}" for n in families))
    fig, ax = plt.subplots(figsize=(7, 4))
    for name in families:
        ax.plot(rs, ta[name], "o-", label=name)
    ax.set_xlabel("mounting point r [m]")
    ax.set_ylabel("t_a to 1 cm [s]")
    ax.set_yscale("log")
    ax.set_title("t_a against the mounting point, 50 g absorbers (exact model)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
