"""RunResult: to_pandas() without pandas as a dependency, and what it holds."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

import multiaxle


def test_to_pandas_or_a_clear_message_without_pandas():
    r = multiaxle.simulate("dlc-80kmh-mu04", duration_s=0.5)
    if importlib.util.find_spec("pandas") is None:
        with pytest.raises(ImportError, match="needs pandas, which multiaxle does not install: pip install pandas"):
            r.to_pandas()
        return
    df = r.to_pandas()
    assert list(df.columns) == list(r.timeseries)
    assert np.array_equal(df["yaw_rate_radps"].to_numpy(), r.timeseries["yaw_rate_radps"])


def test_the_result_holds_arrays_and_the_summary():
    r = multiaxle.simulate("step-steer-40kmh-mu08", controller="mdrive", duration_s=2.0)
    assert repr(r).startswith("RunResult(scenario='step-steer-40kmh-mu08', vehicle='paper-8x8', controller='mdrive'")
    assert all(isinstance(v, np.ndarray) and v.dtype == np.float64 for v in r.timeseries.values())
    assert r.wear["side"].tolist() == ["L", "R"] * 8
    assert r.wear["axle"].tolist() == [a for a in range(1, 9) for _ in "LR"]
    assert r.summary["controller"] == "mdrive" and r.summary["simulated_s"] == 2.0
    assert np.isclose(r.wear["friction_work_j"].sum(), r.summary["total_friction_work_j"], rtol=1e-12)
