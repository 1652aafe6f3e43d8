"""The Python module against the programs. References: absorber-sim's summary.json and
absorber-opt's optimum.json for the same inputs (the same numbers to the last digit, since both
sides run the same C++), the C++ validation messages, and invariants (array shapes, the callback's
stop, the GIL released). Run by CTest (Python.Module) with PYTHONPATH=build/python."""
import json
import os
import subprocess
import tempfile
import threading
import time

import numpy as np
import pytest

import absorber

SIM = os.environ["ABSORBER_SIM"]
OPT = os.environ["ABSORBER_OPT"]
SRC = os.environ["ABSORBER_SOURCE_DIR"]

# A small exact-model search (30 s horizon, swarm 6, 3 iterations): seconds, not minutes.
SMALL_BOUNDS = {
    "scenario": {"model": "exact", "simulation": {"t_end_s": 30.0}, "impact": {"target_peak_m": 0.0881}},
    "variables": {"m3_kg": {"lower": 0.05, "upper": 0.3}, "c2_N_m_s_per_rad": {"lower": 0.0001, "upper": 0.001},
                  "rc3_m": {"lower": 0.1, "upper": 0.5}, "r_m": {"lower": 0.2, "upper": 0.8}},
    "pso": {"swarm_size": 6, "iterations": 3, "seed": 2},
    "polish": {"max_evaluations": 4},
    "checks": {"modal_extra_modes": 1},  # the hardware checks run, with 2 modes only (cheap)
}

# The same search without the optimum's re-runs at more modes and other link dampings, for the
# tests whose checks do not read them (the callback's stop, the multi-objective archive, the GIL's
# release): about a second less each.
NO_CHECKS = {"modal_extra_modes": 0, "damping_table": False}

SCENARIO = {"model": "exact", "simulation": {"t_end_s": 30.0}, "impact": {"speed_m_s": 200.0}}


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


def numbers(d, skip=("simulation_wall_time_s", "scenario_input", "coefficients", "response_csv")):
    return {k: v for k, v in d.items() if k not in skip}


def test_simulate_equals_absorber_sim_to_the_last_digit():
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "s.json")
        json.dump(SCENARIO, open(path, "w"))
        run([SIM, "--scenario", path, "--out", os.path.join(d, "o"), "--quiet"])
        cli = json.load(open(os.path.join(d, "o", "summary.json")))
    py = absorber.simulate(absorber.Model(SCENARIO)).to_dict()
    assert numbers(py) == numbers(cli)
    assert py["attenuation_time_s"] > 0.0  # the case attenuates: a number worth comparing


def test_arrays_shapes_and_units():
    s = absorber.simulate(absorber.Model(SCENARIO))
    n = len(s.t)
    assert n > 1000
    for a in (s.delta, s.phi1, s.beta, s.phi1_rate, s.beta_rate):
        assert isinstance(a, np.ndarray) and a.shape == (n,) and a.dtype == np.float64
    # Seconds: from 0 to the 30 s horizon, sampled 32 times a link period (the last sample within one).
    assert s.t[0] == 0.0 and 0.0 <= 30.0 - s.t[-1] < 0.01 and np.all(np.diff(s.t) > 0)
    after = s.t >= 10.0  # the impact at 10 s: the peak is the largest |delta| after it (metres)
    assert np.max(np.abs(s.delta[after])) == pytest.approx(s.peak_endpoint_deflection_m, rel=2e-2)
    assert len(absorber.simulate(absorber.Model(SCENARIO), record=False).t) == 0


def test_bad_values_raise_value_error_with_the_cpp_message():
    with pytest.raises(ValueError, match=r"/arm/l2_m = -1: must be > 0"):
        absorber.Model({"arm": {"l2_m": -1}})
    with pytest.raises(ValueError, match=r"/absorber/m3_kg = -1: must be > 0"):
        absorber.simulate(absorber.Model(SCENARIO), {"m3_kg": -1})
    bad = json.loads(json.dumps(SMALL_BOUNDS))
    bad["variables"]["m3_kg"] = {"lower": 0.3, "upper": 0.05}
    with pytest.raises(ValueError, match=r"/variables/m3_kg = .*lower must be <= upper"):
        absorber.optimize(bad)


def test_optimize_equals_absorber_opt_to_the_last_digit():
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "b.json")
        json.dump(SMALL_BOUNDS, open(path, "w"))
        run([OPT, "--bounds", path, "--out", os.path.join(d, "o"), "--quiet", "--no-report", "--threads", "2"])
        cli = json.load(open(os.path.join(d, "o", "optimum.json")))
        rows = open(os.path.join(d, "o", "evaluations.csv")).read().strip().split("\n")[1:]
    py = absorber.optimize(SMALL_BOUNDS, threads=2)
    # The hardware checks' rows too (SMALL_BOUNDS runs them): every companion run the dict carries.
    for k in ("optimum", "polish", "paper_optimum", "scenario_design", "active_bounds", "local_robustness", "evaluations",
              "modal_convergence", "damping_sensitivity", "scans", "beta0_sensitivity", "in_other_model"):
        assert py[k] == cli[k], k
    assert len(py["history"]) == 4  # the initial swarm and 3 iterations
    assert py["history"][-1]["best_objective_s"] == cli["pso"]["best_objective_s"]
    assert len(py["all_evaluations"]) == len(rows)
    # evaluations.csv prints 10 significant digits: equal to that rounding.
    assert [e["objective_s"] for e in py["all_evaluations"]] == pytest.approx([float(r.split(",")[7]) for r in rows], rel=1e-9)


def test_the_callback_may_stop_the_search():
    seen = []

    def callback(p):
        seen.append(p["iteration"])
        return not (p["phase"] == "pso" and p["iteration"] >= 1)  # False after iteration 1

    s = absorber.optimize(dict(SMALL_BOUNDS, checks=NO_CHECKS), threads=1, callback=callback)
    assert s["interrupted"] is True
    assert s["pso"]["iterations_done"] == 1
    assert seen[:2] == [0, 1]


def test_the_gil_is_released_during_simulation_and_search():
    count = [0]
    done = threading.Event()

    def counter():
        while not done.is_set():
            count[0] += 1
            time.sleep(0.001)

    t = threading.Thread(target=counter)
    t.start()
    try:
        before = count[0]
        # Two modes over 100 s: ~0.3 s of C++ (one mode over 30 s is now ~15 ms, too short for
        # the counter to show anything under load).
        absorber.simulate(absorber.Model(dict(SCENARIO, modes=2, simulation={"t_end_s": 100.0})))
        during_sim = count[0] - before
        before = count[0]
        absorber.optimize(dict(SMALL_BOUNDS, checks=NO_CHECKS), threads=1)  # ~1 s of C++ without the checks' re-runs
        during_opt = count[0] - before
    finally:
        done.set()
        t.join()
    assert during_sim > 5 and during_opt > 50, (during_sim, during_opt)


def test_reprs_read_well():
    m = absorber.Model(SCENARIO)
    assert repr(m).startswith("Model(model='exact', calibrated=False")
    assert repr(absorber.simulate(m, record=False)).startswith("Simulation(attenuation_time_s=")
    assert absorber.default_scenario()["arm"]["l2_m"] == 1.0


def test_ctrl_c_stops_a_search_like_the_cli():
    # A search of 1000 iterations; SIGINT after the first progress line: the search stops at the
    # next iteration and KeyboardInterrupt reaches the script (which says how far it got).
    import signal
    import sys
    script = (
        "import absorber, json, sys\n"
        f"b = json.loads({json.dumps(json.dumps(SMALL_BOUNDS))})\n"
        "b['pso']['iterations'] = 1000\n"
        "seen = []\n"
        "def cb(p):\n"
        "    seen.append(p['iteration']); print('progress', p['iteration'], flush=True)\n"
        "try:\n"
        "    absorber.optimize(b, threads=1, callback=cb)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted after', max(seen), flush=True); sys.exit(3)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, env=dict(os.environ))
    first = p.stdout.readline()
    assert first.startswith("progress"), first
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=120)
    assert p.returncode == 3, out
    assert int(out.strip().split()[-1]) < 1000


def test_a_multi_objective_search_returns_its_archive():
    # The same front as pareto.json's: every member non-dominated, the knee among them.
    b = json.loads(json.dumps(SMALL_BOUNDS))
    b["variables"]["m3_kg"]["lower"] = 0.01
    b["variables"]["c2_N_m_s_per_rad"]["upper"] = 0.01
    b["objectives"] = ["attenuation_time_s", "residual_deflection_m"]
    b["checks"] = NO_CHECKS
    mo = absorber.optimize(b, threads=2)["multi_objective"]
    names = mo["objectives"]
    pts = [[m["objectives"][n] for n in names] for m in mo["archive"]]
    assert len(pts) == mo["archive_size"] >= 2
    for p in pts:
        assert not any(all(q[k] <= p[k] for k in range(2)) and q != p for q in pts)
    assert sum(m["knee"] for m in mo["archive"]) == 1


def test_every_result_carries_the_bare_arm_and_flags_a_worse_design():
    # Reference: the closed-form definitions (ratio = t_a / t_a of the bare arm) and the C++
    # verdict for the main job's optimum at 1 % link damping, where the bare arm settles first
    # (tests/test_hardware_checks.cpp shows the same numbers from the library).
    sc = {"model": "exact", "simulation": {"t_end_s": 20.0}, "metrics": {"residual_window_s": 2.0},
          "impact": {"target_peak_m": 0.0881}, "arm": {"link_damping_ratio": 0.01}}
    model = absorber.Model(sc)
    bare = model.bare_arm
    assert bare["modes"] == 1 and bare["modal_damping_ratios"] == [0.01]
    s = absorber.simulate(model, {"m3_kg": 0.05, "c2_N_m_s_per_rad": 0.000999955, "rc3_m": 0.1, "r_m": 0.7409722})
    d = s.to_dict()
    assert d["bare_arm"] == bare
    assert s.benefit == d["benefit"]
    assert s.benefit["worse_than_bare_arm"] is True
    assert s.benefit["ratio_to_bare_arm"] == pytest.approx(s.attenuation_time_s / bare["attenuation_time_s"], rel=1e-12)
    assert absorber.simulate(model, absorber=False).benefit is None
