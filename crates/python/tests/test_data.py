"""gains() and tire_curves() give the tables of `multiaxle gains` and `multiaxle tire curves`."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import multiaxle
from conftest import run_cli


def read_csv(path: Path):
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_gains_are_the_cli_table(cli, tmp_path):
    done = run_cli(cli, "gains", "--speeds", "5:120:5", "--out", str(tmp_path))
    assert done.returncode == 0, done.stderr
    header, rows = read_csv(tmp_path / "gains.csv")
    g = multiaxle.gains("paper-8x8", speeds="5:120:5")
    assert list(g) == header
    assert len(rows) == 24 and all(len(g[c]) == 24 for c in header)
    assert g["stable"].dtype == np.bool_
    for j, name in enumerate(header):
        csv_values = np.array([float(r[j]) for r in rows])
        # gains.csv writes 10 significant digits.
        np.testing.assert_allclose(g[name].astype(float), csv_values, rtol=1e-9, atol=0, err_msg=name)
    same = multiaxle.gains(speeds=np.arange(5.0, 121.0, 5.0))
    for name in header:
        assert np.array_equal(same[name], g[name]), name


def test_gains_refuse_bad_speeds():
    with pytest.raises(ValueError, match=r"speeds\[1\] = 0: every speed must be a number > 0 km/h"):
        multiaxle.gains(speeds=[10.0, 0.0])
    with pytest.raises(ValueError, match=r"speed range `5:1:1`: STOP must be ≥ START"):
        multiaxle.gains(speeds="5:1:1")
    with pytest.raises(ValueError, match=r"speeds: expected a number or a sequence of numbers \[km/h\], got dict"):
        multiaxle.gains(speeds={})
    assert multiaxle.gains(speeds=80.0)["speed_kmh"].tolist() == [80.0]


def test_tire_curves_are_the_cli_table(cli, repo, tmp_path):
    for tire in ("heavy-ua", str(repo / "tires/heavy-mf52.tir")):
        out = tmp_path / Path(tire).stem
        done = run_cli(cli, "tire", "curves", "--tire", tire, "--fz", "25000,50000", "--mu", "0.7", "--out", str(out))
        assert done.returncode == 0, done.stderr
        header, rows = read_csv(out / "tire_curves.csv")
        c = multiaxle.tire_curves(tire, fz=[25000.0, 50000.0], mu=0.7)
        assert set(header) <= set(c), (header, list(c))
        assert len(rows) == len(c["sweep"]) and len(rows) > 1000
        for j, name in enumerate(header):
            if name == "sweep":
                assert [r[j] for r in rows] == list(c["sweep"])
                continue
            csv_values = np.array([float(r[j]) for r in rows])
            # tire_curves.csv rounds: 6 decimals for the slips, 7 significant digits for forces.
            np.testing.assert_allclose(c[name], csv_values, rtol=1e-6, atol=1e-6, err_msg=f"{tire} {name}")


def test_tire_curves_from_a_file_or_a_dict_and_bad_input(repo):
    ua = multiaxle.tire_curves("heavy-ua", fz=40000.0)
    assert len(ua["fz_n"]) == len(ua["sweep"]) and set(ua["fz_n"]) == {40000.0}
    from_file = multiaxle.tire_curves(str(repo / "tires/heavy-ua.toml"), fz=40000.0)
    tomllib = pytest.importorskip("tomllib")
    with (repo / "tires/heavy-ua.toml").open("rb") as f:
        spec = tomllib.load(f)
    from_dict = multiaxle.tire_curves(spec, fz=40000.0)
    for name in ("fx_n", "fy_n", "mz_nm"):
        assert from_file[name].tobytes() == from_dict[name].tobytes(), name
    spec["rated_load"] = spec.pop("rated_load_n")
    with pytest.raises(ValueError, match=r"<dict>: .*rated_load"):
        multiaxle.tire_curves(spec)
    with pytest.raises(ValueError, match=r"fz\[1\] = -1: every load must be a number > 0 N"):
        multiaxle.tire_curves(fz=[1000.0, -1.0])
    with pytest.raises(ValueError, match=r"fz: at most 16 loads, got 17"):
        multiaxle.tire_curves(fz=np.linspace(1e3, 1e4, 17))
    with pytest.raises(ValueError, match=r"mu: must be in \(0, 1.5\], got 2"):
        multiaxle.tire_curves(mu=2.0)
    with pytest.raises(ValueError, match=r"tire `nope`: no built-in tire.*heavy-ua"):
        multiaxle.tire_curves("nope")
