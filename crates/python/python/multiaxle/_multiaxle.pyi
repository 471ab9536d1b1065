"""Type stubs of the native module multiaxle._multiaxle (re-exported by multiaxle).

Units are SI and in the names: [s], [m], [rad], [rad/s], [N], [N·m], speeds in the gains
table in [km/h].
"""

from os import PathLike
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Union, final

import numpy as np
import numpy.typing as npt

from ._result import RunResult

__all__ = [
    "__version__",
    "CONTROLLERS",
    "REFERENCES",
    "VEHICLES",
    "SCENARIOS",
    "TIRES",
    "simulate",
    "gains",
    "tire_curves",
    "Simulation",
]
__version__: str
#: Names accepted as ``controller=``, the CLI's: ``"edrive"`` (the paper's direct-yaw-moment
#: control, rule-based allocation), ``"edrive-wls"`` (optimal allocation, friction-ellipse
#: bound), ``"edrive-wls-grip"`` (optimal allocation, whole-grip bound), ``"edrive-wear"``
#: (wear-aware optimal allocation), ``"mdrive"`` (mechanical-driveline baseline, even torque).
CONTROLLERS: List[str]
#: Names accepted as ``reference=``: ``"paper"`` (the paper's reference model) and
#: ``"friction-limited"`` (yaw-rate target bounded by 0.85 μ g / u).
REFERENCES: List[str]
#: Built-in vehicle names; the first (``"paper-8x8"``) is the default.
VEHICLES: List[str]
#: Built-in scenario names: the repository's ``scenarios/*.toml`` at build time.
SCENARIOS: List[str]
#: Built-in tire names for :func:`tire_curves`.
TIRES: List[str]

#: A built-in name, a TOML file path, or a dict with the fields of the TOML file; ``None``
#: where a default exists (the default vehicle ``"paper-8x8"``, the tire ``"heavy-ua"``).
_Source = Union[str, "PathLike[str]", Mapping[str, Any]]
#: ``"running"``, ``"completed"``, or how the run stopped: ``"spin"``, ``"left_course"``,
#: ``"non_finite"``.
_Status = Literal["running", "completed", "spin", "left_course", "non_finite"]
_FloatArray = npt.NDArray[np.float64]

def simulate(
    scenario: _Source,
    vehicle: Optional[_Source] = None,
    controller: str = "edrive",
    *,
    reference: str = "paper",
    wear_weight: Optional[float] = None,
    plant_step_s: Optional[float] = None,
    **overrides: Any,
) -> RunResult:
    """Runs ``scenario`` closed-loop (driver, controller, 38-DOF plant) to its end.

    ``controller``: one of :data:`CONTROLLERS`; ``reference``: one of :data:`REFERENCES`;
    ``wear_weight`` [–]: the wear weight of ``"edrive-wear"`` only (default 0.1); the
    allocation and reference used are ``summary["allocation"]`` and ``summary["reference"]``.
    ``plant_step_s`` [s]: integration step instead of 0.002 (it must divide 0.01). Any other
    keyword overrides the scenario field of that name; a dict value merges into the table
    (``road={"mu": 0.6}``). Bad input raises ``ValueError`` naming the file and field. A spin
    or leaving the course is a result (``summary["outcome"]``), not an error.
    """

def gains(
    vehicle: Optional[_Source] = None,
    speeds: Union[str, float, Sequence[float], npt.ArrayLike, None] = None,
) -> Dict[str, np.ndarray]:
    """The gains table against speed (the columns of ``gains.csv``): ``speed_kmh`` [km/h],
    ``yaw_gain`` [1/s], ``sideslip_gain`` [–], ``yaw_gain_neutral`` [1/s], ``g_ff1``,
    ``g_ff2`` [N·m/rad], ``stable`` (bool), ``r12`` [–], ``weight_a`` [–], ``g_ff``
    [N·m/rad], ``yaw_gain_ff`` [1/s], ``sideslip_gain_ff`` [–], ``lqr_k_beta`` [N·m/rad],
    ``lqr_k_r`` [N·m·s/rad]. ``speeds`` [km/h]: values > 0 or ``"START:STOP:STEP"``; ``None``: ``"5:120:1"``."""

def tire_curves(
    tire: Optional[_Source] = None,
    fz: Union[float, Sequence[float], npt.ArrayLike, None] = None,
    mu: float = 0.8,
) -> Dict[str, Any]:
    """Force curves of a tire (the columns of ``tire_curves.csv``): ``sweep`` (list of
    ``"pure_longitudinal"``, ``"pure_lateral"``, ``"combined"``) and arrays ``fz_n`` [N],
    ``kappa`` [–], ``alpha_rad`` [rad], ``fx_n`` [N], ``fy_n`` [N], ``mz_nm`` [N·m].
    ``tire``: ``None`` is ``"heavy-ua"``; ``fz``: up to 16 vertical loads [N] (``None``:
    20, 40 and 60 kN); ``mu``: road friction in (0, 1.5]."""

@final
class Simulation:
    """A closed-loop run stepped by the caller, one controller period (:attr:`period`, 10 ms)
    at a time, optionally with the caller's own steering and/or wheel torques."""

    def __new__(
        cls,
        scenario: _Source,
        vehicle: Optional[_Source] = None,
        controller: str = "edrive",
        *,
        reference: str = "paper",
        wear_weight: Optional[float] = None,
        plant_step_s: Optional[float] = None,
        **overrides: Any,
    ) -> "Simulation":
        """The arguments of :func:`simulate`."""
    def step(self) -> _Status:
        """One period with the built-in driver and controller."""
    def step_with(
        self,
        steer: Optional[float] = None,
        torques: Union[Sequence[float], npt.ArrayLike, None] = None,
    ) -> _Status:
        """One period with the caller's first-axle steering command ``steer`` [rad] and/or
        wheel torques ``torques`` [N·m] (one per wheel, 1l, 1r, 2l, …); ``None`` leaves that
        input to the built-in driver or controller. Non-finite values or a wrong length
        raise ``ValueError`` and nothing advances; after the end, ``RuntimeError``."""
    def advance_to(self, t_s: float) -> _Status:
        """Steps with the built-in driver and controller until scenario time ``t_s`` [s]."""
    def output(self, name: str) -> float:
        """One signal of the current instant by name (``KeyError`` if there is none)."""
    def finish(self) -> RunResult:
        """Ends the run where it stands; the simulation cannot be used afterwards."""
    @property
    def status(self) -> _Status: ...
    @property
    def outcome(self) -> Optional[Dict[str, Any]]:
        """``None`` while running, else the summary's ``outcome`` dict."""
    @property
    def running(self) -> bool: ...
    @property
    def time(self) -> float:
        """Scenario time of the current instant [s]."""
    @property
    def period(self) -> float:
        """Controller period: the time one step advances [s]."""
    @property
    def progress(self) -> float:
        """Fraction of the duration simulated, 0 to 1."""
    @property
    def wheel_count(self) -> int: ...
    @property
    def wheel_labels(self) -> List[str]:
        """``["1l", "1r", "2l", …]``: the order of torques and per-wheel arrays."""
    @property
    def controller(self) -> str:
        """The built-in controller as named when made (one of :data:`CONTROLLERS`)."""
    @property
    def output_names(self) -> List[str]:
        """Names of :attr:`outputs`: the columns of ``timeseries.csv``."""
    @property
    def outputs(self) -> Dict[str, float]:
        """Every signal of the current instant (the controller's channels as of its last
        sample)."""
    @property
    def output_vector(self) -> _FloatArray:
        """:attr:`outputs` as one array in the order of :attr:`output_names`."""
    @property
    def measurements(self) -> Dict[str, Any]:
        """What the built-in controller measures now: ``speed_mps``, ``sideslip_rad``,
        ``yaw_rate_radps``, ``steer_rad``, ``drive_force_demand_n`` (floats) and per wheel
        ``wheel_steer_rad``, ``normal_load_n``, ``lateral_force_n``, ``spin_radps``,
        ``road_mu`` (arrays)."""
    @property
    def torques(self) -> _FloatArray:
        """The wheel torques commanded for the last period [N·m]."""
