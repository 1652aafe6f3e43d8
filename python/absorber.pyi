# Type stubs of the module `absorber` (python/absorber_module.cpp).
from typing import Any, Callable, Optional, Union

import numpy as np

def default_scenario() -> dict[str, Any]:
    """The default scenario (the main job's: Table 1, Sec 8's motion and absorber, exact model, impact
    calibrated to an uncontrolled peak of 0.0881 m) as a dict; Model() and Model({}) build it."""

class Model:
    """An immutable, calibrated model of a scenario dict over the default (None or {}: the default itself);
    ValueError names the JSON pointer and rule."""
    def __init__(self, scenario: Optional[dict[str, Any]] = None) -> None: ...
    @property
    def scenario(self) -> dict[str, Any]: ...
    @property
    def impact_speed_m_s(self) -> float: ...
    @property
    def threshold_m(self) -> float: ...
    @property
    def impact(self) -> dict[str, Any]: ...  # impulse_N_s, impactor and 2 kg tool speeds, the bare arm's tip jump
    @property
    def calibrated(self) -> bool: ...
    @property
    def uncontrolled_peak_m(self) -> float: ...
    @property
    def bare_arm(self) -> dict[str, Any]: ...  # the arm without absorber in this scenario

class Simulation:
    """One simulation: metrics as attributes, summary.json's dict by to_dict(), arrays when recorded."""
    ok: bool
    attenuation_time_s: float
    censored: bool
    peak_endpoint_deflection_m: float
    residual_deflection_m: float
    max_abs_beta_rad: float
    envelope_attenuation_time_s: float
    decay_integral_m2_s: float
    t: np.ndarray          # time [s]
    delta: np.ndarray      # endpoint deflection [m]
    phi1: np.ndarray       # modal coordinate [m]
    beta: np.ndarray       # absorber angle [rad] (a point absorber's stroke [m])
    phi1_rate: np.ndarray  # [m/s]
    beta_rate: np.ndarray  # [rad/s]
    benefit: dict[str, Any] | None  # against the bare arm; None without an absorber
    def modal_check(self, extra_modes: int = 2) -> dict[str, Any]: ...
    def to_dict(self) -> dict[str, Any]: ...

def simulate(model: Model, design: Optional[dict[str, Any]] = None, record: bool = True, absorber: bool = True) -> Simulation:
    """Simulates with a design dict (keys as in a scenario's "absorber", and c2 for c2_N_m_s_per_rad);
    absorber=False: the arm alone."""

def slow_flow(model: Model, design: Optional[dict[str, Any]] = None) -> dict[str, Any]:
    """The slow flow of a rod design: absorber-sim --model slowflow's summary."""

def activation(model: Model, design: Optional[dict[str, Any]] = None) -> dict[str, Any]:
    """The slow flow's activation estimate at the impact."""

def optimize(bounds: Union[dict[str, Any], str], threads: Optional[int] = None,
             callback: Optional[Callable[[dict[str, Any]], Optional[bool]]] = None) -> dict[str, Any]:
    """absorber-opt's search on a bounds dict or file: optimum.json's dict plus history, all_evaluations and
    pareto_mass (a multi-objective search: multi_objective with the whole archive). The callback gets each iteration's progress; returning False stops the search."""
