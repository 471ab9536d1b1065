"""`multiaxle.simulate` gives the CLI's numbers: every column of timeseries.csv bit for bit,
the same summary.json and wear.csv."""

from __future__ import annotations

import csv
import json
import math
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest

import multiaxle
from conftest import run_cli

DLC = "scenarios/dlc-80kmh-mu04.toml"


def read_csv(path: Path):
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def bits_equal(text: str, value: float) -> bool:
    """timeseries.csv writes the shortest decimal that reads back as the same double (and
    `NaN` for a non-finite value), so float(text) must give the simulated value's bits."""
    parsed = float(text)
    if math.isnan(parsed) or math.isnan(value):
        return math.isnan(parsed) and math.isnan(value)
    return np.float64(parsed).view(np.uint64) == np.float64(value).view(np.uint64)


@pytest.fixture(scope="module", params=["edrive", "mdrive", "edrive-wls", "edrive-wls-grip"])
def both(request, cli, repo, tmp_path_factory):
    controller = request.param
    out = tmp_path_factory.mktemp(f"cli-{controller}")
    done = run_cli(cli, "simulate", DLC, "--controller", controller, "--out", str(out))
    assert done.returncode == 0, done.stderr
    return out, multiaxle.simulate(str(repo / DLC), controller=controller)


def test_every_timeseries_column_is_bit_identical_to_the_cli(both):
    out, result = both
    header, rows = read_csv(out / "timeseries.csv")
    assert header == list(result.timeseries), "same columns in the same order"
    assert len(rows) == 1401 and all(len(r) == len(header) for r in rows)
    for j, name in enumerate(header):
        column = result.timeseries[name]
        assert column.dtype == np.float64 and column.shape == (len(rows),)
        bad = [i for i, r in enumerate(rows) if not bits_equal(r[j], float(column[i]))]
        assert not bad, f"{name}: rows {bad[:5]} differ, e.g. CSV {rows[bad[0]][j]} vs {column[bad[0]]!r}"


def test_the_csv_text_is_the_shortest_round_trip_form(both):
    # Why the parsed comparison above is the right one: the CLI writes the shortest decimal
    # that reads back as the same double, as Python's repr does; only the spelling may differ
    # (1.5e-5 against 1.5e-05, 0.0001 against 1e-4), not the digits.
    out, result = both
    header, rows = read_csv(out / "timeseries.csv")
    for j, name in enumerate(header):
        for i, r in enumerate(rows):
            value = float(result.timeseries[name][i])
            if math.isfinite(value):
                assert Decimal(r[j]).normalize() == Decimal(repr(value)).normalize(), (name, i, r[j])
            else:
                assert r[j] == "NaN", (name, i, r[j])


def test_summary_is_the_cli_summary_json(both):
    out, result = both
    assert result.summary == json.loads((out / "summary.json").read_text())
    assert result.summary["outcome"] == {"status": "completed"}


def test_wear_is_the_cli_wear_csv(both):
    out, result = both
    header, rows = read_csv(out / "wear.csv")
    assert header == list(result.wear)
    assert len(rows) == 16
    for i, r in enumerate(rows):
        assert int(r[0]) == result.wear["axle"][i]
        assert r[1] == result.wear["side"][i]
        for j, name in enumerate(header[2:], start=2):
            assert bits_equal(r[j], float(result.wear[name][i])), (name, i)


def test_a_plant_step_override_matches_the_cli(cli, repo, tmp_path):
    done = run_cli(cli, "simulate", DLC, "--plant-step", "0.001", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    r = multiaxle.simulate(str(repo / DLC), plant_step_s=0.001)
    header, rows = read_csv(tmp_path / "timeseries.csv")
    j = header.index("y_m")
    assert all(bits_equal(row[j], float(r.timeseries["y_m"][i])) for i, row in enumerate(rows))
    default = multiaxle.simulate(str(repo / DLC))
    assert not np.array_equal(default.timeseries["y_m"], r.timeseries["y_m"]), "the step took effect"


def test_same_inputs_give_bit_identical_outputs(repo):
    a = multiaxle.simulate("dlc-80kmh-mu04")
    b = multiaxle.simulate(str(repo / DLC))
    for name in a.timeseries:
        assert a.timeseries[name].tobytes() == b.timeseries[name].tobytes(), name
    assert a.summary == b.summary
