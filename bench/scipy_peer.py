#!/usr/bin/env python3
"""An independent implementation of the paper model in Python/SciPy (peer 1).

Everything is written again here from the paper and docs/model.md, not read from the C++ code:
the tip-mass mode shape (brentq on the frequency equation), the integrals (scipy quad), the
coefficients of eqs (25)-(26), the Sec 8 motion, the joints-locked impact of eq (18), the
integration (solve_ivp, DOP853 or LSODA) and the metrics (t_a, peak, residual from a fine grid of
the dense output). It runs absorber-sim on the same inputs and compares.

  /usr/bin/python3 bench/scipy_peer.py --sim build/absorber-sim [--t-end 30] [--method DOP853|LSODA|both]
                                       [--rtol 1e-9] [--check]

Prints the wall time of one simulation in each (absorber-sim's own figure, simulation_wall_time_s,
without process start-up), their ratio, and the agreement of peak, t_a and residual.
--check: exit 1 unless peak, t_a and residual agree to 1e-3 relative (a cross-implementation test).
"""
import argparse
import json
import math
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

# Table 1, Sec 8, docs/model.md
L1, L2, E, RHO, H, B, MB = 1.0, 1.0, 71e9, 2710.0, 0.05, 0.03, 0.3
RHO2 = RHO * H * B
EI = E * B * H**3 / 12.0
M0, T_IMPACT, THRESHOLD = 0.05, 10.0, 0.01


def mode_shape():
    mu = MB / (RHO2 * L2)
    f = lambda l: 1 + math.cos(l) * math.cosh(l) + mu * l * (math.cos(l) * math.sinh(l) - math.sin(l) * math.cosh(l))
    lam = brentq(f, 0.5, 1.9)
    k = lam / L2
    s = (math.cosh(lam) + math.cos(lam)) / (math.sinh(lam) + math.sin(lam))
    raw = lambda x: math.cosh(k * x) - math.cos(k * x) - s * (math.sinh(k * x) - math.sin(k * x))
    c = 1.0 / raw(L2)
    u = lambda x: c * raw(x)
    du = lambda x: c * k * (math.sinh(k * x) + math.sin(k * x) - s * (math.cosh(k * x) - math.cos(k * x)))
    d2u = lambda x: c * k * k * (math.cosh(k * x) + math.cos(k * x) - s * (math.sinh(k * x) + math.sin(k * x)))
    return u, du, d2u


def coefficients(m3, c2, rc3, r):
    u, du, d2u = mode_shape()
    B2 = RHO2 * quad(lambda x: u(x) ** 2, 0, L2, epsabs=1e-14)[0]
    B3 = RHO2 * quad(lambda x: u(x) * x, 0, L2, epsabs=1e-14)[0]
    B4 = RHO2 * quad(lambda x: u(x), 0, L2, epsabs=1e-14)[0]
    k11 = EI * quad(lambda x: d2u(x) ** 2, 0, L2, epsabs=1e-10)[0]
    ur, br, uL = u(r), du(r), u(L2)
    B1r = quad(lambda x: du(x) ** 2, 0, r, epsabs=1e-14)[0]
    m11 = B2 + m3 * (ur**2 + br**2 * rc3**2) + MB * uL**2
    izz = m3 * (2 * rc3) ** 2 / 12
    m22 = izz + m3 * rc3**2
    wphi = math.sqrt(k11 / m11)
    k22 = m22 * (wphi / 2) ** 2  # 2:1 tuning
    c = dict(m11=m11, k11=k11, m22=m22, k22=k22, c22=c2, uL=uL, wphi=wphi)
    c["b1"] = lambda q2: m3 * rc3 * (br**2 * r - B1r) + m3 * L1 * (br**2 * rc3 * math.cos(q2) + B1r * math.sin(q2))
    c["b2"] = m3 * rc3 * (br**2 * r - B1r)
    c["b3"] = m3 * br * rc3 * (ur * br - B1r)
    c["b4"] = 2 * c["b3"]
    c["b5"] = m3 * ur * rc3
    c["b6"] = lambda q2: (m3 * (ur * r + br * rc3**2) - m3 * L1 * (br * rc3 * math.sin(q2) - ur * math.cos(q2))
                          + L1 * B4 * math.cos(q2) + B3 + MB * uL * (L1 * math.cos(q2) + L2))
    c["b7"] = m3 * (ur * r + br * rc3**2) + B3 + MB * uL * L2
    c["b8"] = m3 * rc3 * (ur - br * r)
    c["b9"] = lambda q2: m3 * L1 * (ur * math.sin(q2) + br * rc3 * math.cos(q2)) + L1 * B4 * math.sin(q2)
    c["b10"] = lambda q2: m3 * rc3 * (r + L1 * math.cos(q2))
    c["b11"] = m3 * rc3 * r
    return c


def motion(t):
    w1, w2 = math.pi / 7, math.sqrt(2) / 5
    return (0.1 * w1 * math.cos(w1 * t), -0.1 * w1**2 * math.sin(w1 * t),
            0.1 * math.cos(w2 * t), -0.1 * w2 * math.sin(w2 * t), -0.1 * w2**2 * math.cos(w2 * t))


def rhs(t, y, c):
    phi, phid, beta, betad = y
    q1d, q1dd, q2, q2d, q2dd = motion(t)
    f1 = (-(c["k11"] - c["b1"](q2) * q1dd - c["b2"] * q2dd) * phi + c["b3"] * phid**2 + c["b5"] * betad**2
          - c["b6"](q2) * q1dd - c["b7"] * q2dd + c["b8"] * (q1d + q2d) ** 2 - c["b9"](q2) * q1d**2)
    f2 = -c["c22"] * betad - (c["k22"] - c["b10"](q2) * q1dd - c["b11"] * q2dd) * beta
    a11, a12, a22 = c["m11"] - c["b4"] * phi, -c["b5"] * beta, c["m22"]
    det = a11 * a22 - a12 * a12
    return [phid, (a22 * f1 - a12 * f2) / det, betad, (a11 * f2 - a12 * f1) / det]


def simulate(design, speed, t_end, method, rtol):
    c = coefficients(*design)
    start = time.perf_counter()
    y0 = [0.0, 0.0, 1e-3, 0.0]
    opts = dict(method=method, rtol=rtol, atol=rtol * 1e-5, dense_output=True)
    a = solve_ivp(rhs, (0, T_IMPACT), y0, args=(c,), **opts)
    y = a.y[:, -1].copy()
    # Joints locked: the flexible mass matrix times the velocity jump equals h_II.
    a11, a12, a22 = c["m11"] - c["b4"] * y[0], -c["b5"] * y[2], c["m22"]
    h = M0 * speed * c["uL"]
    det = a11 * a22 - a12 * a12
    y[1] += a22 * h / det
    y[3] += -a12 * h / det
    b = solve_ivp(rhs, (T_IMPACT, t_end), y, args=(c,), **opts)
    wall = time.perf_counter() - start
    t = np.arange(T_IMPACT, t_end, 1e-4)  # ~280 points a period
    d = np.abs(c["uL"] * b.sol(t)[0])
    above = np.nonzero(d >= THRESHOLD)[0]
    ta = (t[above[-1]] - T_IMPACT) if len(above) else 0.0
    residual = d[t >= t_end - 5.0].max()
    return dict(peak=float(d.max()), ta=float(ta), residual=float(residual), wall_s=wall, nfev=a.nfev + b.nfev)


def ours(sim, design, speed, t_end, rtol):
    scen = {"model": "paper", "impact": {"speed_m_s": speed}, "simulation": {"t_end_s": t_end, "rtol": rtol}}
    with tempfile.TemporaryDirectory() as d:
        path = d + "/s.json"
        with open(path, "w") as f:
            json.dump(scen, f)
        sets = ["--set", f"m3_kg={design[0]}", "--set", f"c2={design[1]}", "--set", f"rc3_m={design[2]}", "--set", f"r_m={design[3]}"]
        start = time.perf_counter()
        subprocess.run([sim, "--scenario", path, "--out", d, "--quiet", *sets], check=True)
        wall = time.perf_counter() - start
        with open(d + "/summary.json") as f:
            j = json.load(f)
    return dict(peak=j["peak_endpoint_deflection_m"], ta=j["attenuation_time_s"], residual=j["residual_deflection_m"],
                wall_s=wall, sim_s=j["simulation_wall_time_s"], rhs=j["rhs_evaluations"], integrator=j.get("integrator", "?"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sim", required=True)
    ap.add_argument("--t-end", type=float, default=100.0)
    ap.add_argument("--method", default="DOP853")
    ap.add_argument("--rtol", type=float, default=1e-9)
    ap.add_argument("--speed", type=float, default=523.251, help="impact speed (the calibrated one by default)")
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    design = (0.1, 0.001, 0.2, 0.5)  # the Sec 8 absorber
    cc = ours(args.sim, design, args.speed, args.t_end, args.rtol)
    print(f"absorber-sim ({cc['integrator']}, rtol {args.rtol}): one simulation {cc['sim_s']:.3f} s ({cc['rhs']} RHS); "
          f"whole process (start-up, uncontrolled reference, slow flow) {cc['wall_s']:.3f} s")
    bad = []
    for method in (["DOP853", "LSODA"] if args.method == "both" else [args.method]):
        py = simulate(design, args.speed, args.t_end, method, args.rtol)
        print(f"scipy solve_ivp {method} rtol {args.rtol}: one simulation {py['wall_s']:.2f} s ({py['nfev']} RHS); "
              f"ratio scipy / absorber-sim {py['wall_s'] / cc['sim_s']:.0f}")
        for k in ("peak", "ta", "residual"):
            rel = abs(py[k] - cc[k]) / max(abs(cc[k]), 1e-300)
            print(f"  {k}: scipy {py[k]:.9g}  absorber-sim {cc[k]:.9g}  relative difference {rel:.2e}")
            if rel > 1e-3:
                bad.append(f"{method} {k}")
    if args.check and bad:
        print("disagree beyond 1e-3: " + ", ".join(bad))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
