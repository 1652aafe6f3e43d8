"""The one default and the programs' names in Python. References: bounds/paper.json's scenario as
absorber-opt reads it (the main job's), absorber-sim's summary.json for the default run, and the
CLI's --set c2 alias (the paper's name for the rod's damper, c2_N_m_s_per_rad)."""
import json
import os
import subprocess
import tempfile

import pytest

import absorber

SIM = os.environ["ABSORBER_SIM"]
SRC = os.environ["ABSORBER_SOURCE_DIR"]
SHORT = {"simulation": {"t_end_s": 20.0}}  # the default scenario on a shorter horizon
DESIGN = {"m3_kg": 0.05, "rc3_m": 0.1, "r_m": 0.741}


def without_description(d):
    return {k: v for k, v in d.items() if k != "description"}


def test_model_of_nothing_is_the_main_jobs_scenario():
    # Model() and Model({}) are the default, and the default is bounds/paper.json's scenario.
    default = absorber.default_scenario()
    assert default["model"] == "exact" and default["impact"]["target_peak_m"] == 0.0881
    main_job = json.load(open(os.path.join(SRC, "bounds", "paper.json")))["scenario"]
    overlay = dict(default)
    overlay.update(main_job)
    assert without_description(overlay) == without_description(default)
    a, b = absorber.Model(SHORT), absorber.Model(dict(SHORT, model="exact", impact={"target_peak_m": 0.0881}))
    assert a.calibrated and a.impact_speed_m_s == b.impact_speed_m_s  # tolerance 0
    assert without_description(absorber.Model(None).scenario) == without_description(default)


def test_default_run_equals_absorber_sim_without_a_scenario():
    with tempfile.TemporaryDirectory() as d:
        subprocess.run([SIM, "--set", "simulation.t_end_s=20", "--out", d, "--quiet"], check=True)
        cli = json.load(open(os.path.join(d, "summary.json")))
    py = absorber.simulate(absorber.Model(SHORT), record=False).to_dict()
    for key in ("peak_endpoint_deflection_m", "attenuation_time_s", "max_abs_beta_rad", "impact_speed_m_s"):
        assert py[key] == cli[key], key  # the same C++: to the last digit
    assert cli["impact"]["impulse_N_s"] == pytest.approx(0.05 * cli["impact_speed_m_s"], rel=1e-15)


def test_c2_is_the_damper_c2_N_m_s_per_rad():
    model = absorber.Model(SHORT)
    a = absorber.simulate(model, dict(DESIGN, c2=0.0007), record=False)
    b = absorber.simulate(model, dict(DESIGN, c2_N_m_s_per_rad=0.0007), record=False)
    assert a.to_dict()["design"] == b.to_dict()["design"]
    assert a.attenuation_time_s == b.attenuation_time_s  # the same run
    assert a.to_dict()["design"]["c2_N_m_s_per_rad"] == 0.0007
    with pytest.raises(ValueError, match=r"/absorber/c2 = 0.0007: give either c2 or c2_N_m_s_per_rad"):
        absorber.simulate(model, dict(DESIGN, c2=0.0007, c2_N_m_s_per_rad=0.0007))
    with pytest.raises(ValueError, match=r"/absorber/c2_N_m_s_per_rad = -1: must be >= 0"):
        absorber.simulate(model, dict(DESIGN, c2=-1))


def test_impact_in_a_designers_terms():
    m = absorber.Model(dict(SHORT, impact={"impulse_N_s": 10.0}))
    e = m.impact
    assert e["given_as"] == "impulse_N_s" and e["impulse_N_s"] == pytest.approx(10.0, rel=1e-15)
    assert e["tool_speed_m_s"] == pytest.approx(5.0, rel=1e-15)  # a 2 kg tool
    assert m.impact_speed_m_s == pytest.approx(10.0 / 0.05, rel=1e-15)
    d = absorber.Model(dict(SHORT, impact={"initial_tip_deflection_m": 0.02})).impact
    assert d["bare_arm_tip_deflection_m"] == pytest.approx(0.02, rel=1e-12)
