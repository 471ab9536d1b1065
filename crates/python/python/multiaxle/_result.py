"""The result of a finished run (``multiaxle.simulate`` or ``Simulation.finish``)."""

from __future__ import annotations

import importlib
from typing import Any, Dict

import numpy as np


class RunResult:
    """What one closed-loop run produced: the time series, the summary and the tire wear.

    Attributes:
        timeseries: dict of float64 numpy arrays, one per column of ``timeseries.csv``, in
            column order and under the same names (SI units in the names: ``t_s`` [s],
            ``yaw_rate_radps`` [rad/s], ``fz_n_3l`` [N], ...); one entry per recorded sample
            (every ``output_interval_s`` of the scenario).
        summary: dict with the fields of ``summary.json`` (errors against the reference
            model, max |β|, path error, speeds, ``outcome``, ...); the units are in the keys.
        wear: dict of arrays with the columns of ``wear.csv``, one entry per wheel (1L, 1R,
            2L, ...): ``axle`` (1-based, int), ``side`` (``"L"``/``"R"``),
            ``friction_work_j`` [J], ``wear_index`` [N²·m²], ``mean_fz_n`` [N],
            ``distance_m`` [m].
    """

    __slots__ = ("timeseries", "summary", "wear")

    def __init__(
        self,
        timeseries: Dict[str, np.ndarray],
        summary: Dict[str, Any],
        wear: Dict[str, Any],
    ) -> None:
        self.timeseries = timeseries
        self.summary = summary
        wear = dict(wear)
        wear["side"] = np.asarray(wear["side"], dtype=str)
        self.wear = wear

    def to_pandas(self) -> Any:
        """The time series as a ``pandas.DataFrame`` (columns as in ``timeseries.csv``).

        pandas is not a dependency of multiaxle: this raises ``ImportError`` without it.
        ``pandas.DataFrame(result.wear)`` gives the wear table the same way.
        """
        try:
            # Imported by name: pandas is optional, and its stubs need not be installed.
            pd = importlib.import_module("pandas")
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError(
                "RunResult.to_pandas() needs pandas, which multiaxle does not install: "
                "pip install pandas"
            ) from e
        return pd.DataFrame(self.timeseries)

    def __repr__(self) -> str:
        s = self.summary
        rows = len(self.timeseries.get("t_s", ()))
        outcome = s.get("outcome", {}).get("status", "?")
        return (
            f"RunResult(scenario={s.get('scenario')!r}, vehicle={s.get('vehicle')!r}, "
            f"controller={s.get('controller')!r}, outcome={outcome!r}, rows={rows})"
        )
