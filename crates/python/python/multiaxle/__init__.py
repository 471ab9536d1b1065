"""multiaxle: multi-axle vehicles with independently driven wheels, and their stability
controllers, from Python.

- :func:`simulate` runs a scenario closed-loop (driver, controller, 38-DOF plant) and returns
  a :class:`RunResult`: the time series as numpy arrays, the summary, the tire wear.
- :class:`Simulation` is the same run stepped by the caller, one controller period (10 ms)
  at a time; ``step_with(steer=..., torques=...)`` puts the caller's own steering or wheel
  torques in the loop.
- :func:`gains` and :func:`tire_curves` give the tables behind ``multiaxle gains`` and
  ``multiaxle tire curves``.

Vehicles and scenarios are a built-in name (:data:`VEHICLES`, :data:`SCENARIOS`), a TOML
file path or a dict with the fields of the file; a dict is read by the same reader as a
file, so a mistake raises the same ``ValueError``, naming the field. SI units throughout, in
the names (``yaw_rate_radps``, ``fz_n_1l``).
"""

from ._multiaxle import (
    CONTROLLERS,
    REFERENCES,
    SCENARIOS,
    TIRES,
    VEHICLES,
    Simulation,
    __version__,
    gains,
    simulate,
    tire_curves,
)
from ._result import RunResult

__all__ = [
    "CONTROLLERS",
    "REFERENCES",
    "SCENARIOS",
    "TIRES",
    "VEHICLES",
    "RunResult",
    "Simulation",
    "__version__",
    "gains",
    "simulate",
    "tire_curves",
]
