"""Bad input is a ValueError that names the file and the field, with the CLI's message."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import multiaxle
from conftest import run_cli


def cli_message(done) -> str:
    lines = [l for l in done.stderr.splitlines() if l.startswith("error: ")]
    assert done.returncode != 0 and lines, done.stderr
    return lines[-1][len("error: "):]


def test_a_bad_scenario_field_gives_the_cli_message(cli, repo, tmp_path):
    text = (repo / "scenarios/dlc-80kmh-mu04.toml").read_text()
    bad = tmp_path / "typo.toml"
    bad.write_text(text.replace("[road]\nmu = 0.4", "[road]\nmuu = 0.4"))
    with pytest.raises(ValueError) as e:
        multiaxle.simulate(str(bad))
    message = str(e.value)
    assert "road.muu" in message and "did you mean `mu`" in message, message
    assert message == cli_message(run_cli(cli, "simulate", str(bad), "--out", str(tmp_path / "o")))


def test_a_bad_vehicle_field_gives_the_cli_message(cli, repo, tmp_path):
    text = (repo / "vehicles/paper-8x8.toml").read_text()
    bad = tmp_path / "mine.toml"
    bad.write_text(text.replace("track_m = 2.9", "track_m = -2.9", 2))
    with pytest.raises(ValueError) as e:
        multiaxle.simulate("dlc-80kmh-mu04", vehicle=str(bad))
    message = str(e.value)
    assert "axles[0].track_m" in message and "-2.9" in message, message
    scenario = str(repo / "scenarios/dlc-80kmh-mu04.toml")
    done = run_cli(cli, "simulate", scenario, "--vehicle", str(bad), "--out", str(tmp_path / "o"))
    assert message == cli_message(done)


def vehicle_dict(repo: Path) -> dict:
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    with (repo / "vehicles/paper-8x8.toml").open("rb") as f:
        return tomllib.load(f)


def test_a_dict_vehicle_is_read_by_the_same_reader(repo):
    v = vehicle_dict(repo)
    from_dict = multiaxle.simulate("dlc-80kmh-mu04", vehicle=v, duration_s=2.0)
    builtin = multiaxle.simulate("dlc-80kmh-mu04", duration_s=2.0)
    assert from_dict.timeseries["y_m"].tobytes() == builtin.timeseries["y_m"].tobytes()
    v["body"]["mas_kg"] = v["body"].pop("mass_kg")
    with pytest.raises(ValueError, match=r"<dict>: field `body\.mas_kg`: unknown field `mas_kg`; did you mean `mass_kg`\?"):
        multiaxle.simulate("dlc-80kmh-mu04", vehicle=v)
    v = vehicle_dict(repo)
    v["axles"][1]["track_m"] = -2.9
    with pytest.raises(ValueError, match=r"^<dict>: field `axles\[1\]\.track_m`: must be > 0, got -2\.9$"):
        multiaxle.gains(v)


def test_a_dict_scenario_and_its_mistakes(repo):
    sc = {
        "name": "mine",
        "duration_s": 1.0,
        "initial_speed_kmh": 40.0,
        "road": {"mu": 0.8},
        "maneuver": {"kind": "step_steer", "angle_deg": 5.0, "start_time_s": 0.2},
    }
    r = multiaxle.simulate(sc)
    assert r.summary["scenario"] == "mine" and r.summary["simulated_s"] == 1.0
    with pytest.raises(ValueError, match=r"<dict>: field `road\.mu`: .*got -1"):
        multiaxle.simulate({**sc, "road": {"mu": -1.0}})
    with pytest.raises(ValueError, match=r"<dict>: field `duration_s`: must be a finite number, got NaN"):
        multiaxle.simulate({**sc, "duration_s": float("nan")})
    with pytest.raises(ValueError, match=r"<dict>: field `maneuver\.angle_deg`: None has no TOML form"):
        multiaxle.simulate({**sc, "maneuver": {**sc["maneuver"], "angle_deg": None}})
    with pytest.raises(ValueError, match=r"<dict>: field `maneuver`: every key must be a str"):
        multiaxle.simulate({**sc, "maneuver": {1: 2}})
    looped = dict(sc)
    looped["road"] = looped
    with pytest.raises(ValueError, match=r"<dict>: field `road\.road\.road.*nested more than 32 levels deep"):
        multiaxle.simulate(looped)
    # numpy scalars are numbers.
    r2 = multiaxle.simulate({**sc, "duration_s": np.float64(1.0), "road": {"mu": np.float32(0.8)}})
    assert r2.summary["simulated_s"] == 1.0


def test_overrides_are_checked_by_the_scenario_reader():
    r = multiaxle.simulate("dlc-80kmh-mu04", duration_s=1.5, road={"mu": 0.8})
    assert r.summary["simulated_s"] == 1.5
    assert r.timeseries["t_s"][-1] == 1.5
    # A dict merges into its table: the maneuver keeps its kind and other fields.
    longer = multiaxle.simulate("dlc-80kmh-mu04", duration_s=3.0, maneuver={"start_x_m": 30.0})
    default = multiaxle.simulate("dlc-80kmh-mu04", duration_s=3.0)
    assert abs(longer.timeseries["y_m"][-1]) > 0.1 > abs(default.timeseries["y_m"][-1])
    with pytest.raises(ValueError, match=r"\(with overrides\): field `road\.muu`: unknown field `muu`; did you mean `mu`\?"):
        multiaxle.simulate("dlc-80kmh-mu04", road={"muu": 0.8})
    with pytest.raises(ValueError, match=r"field `duration_s`: .*600"):
        multiaxle.simulate("dlc-80kmh-mu04", duration_s=601.0)
    with pytest.raises(ValueError, match=r"field `speed_kmh`: unknown field"):
        multiaxle.simulate("dlc-80kmh-mu04", speed_kmh=50.0)


@pytest.mark.parametrize(
    "kwargs, pattern",
    [
        (
            {"controller": "pid"},
            r"controller: unknown controller `pid`; one of edrive, edrive-wls, edrive-wls-grip, edrive-wear, mdrive$",
        ),
        ({"reference": "iso"}, r"reference: unknown reference `iso`; one of paper, friction-limited$"),
        ({"wear_weight": 0.5}, r"wear_weight: a wear weight applies to edrive-wear only"),
        ({"plant_step_s": -1.0}, r"plant_step_s: must be a positive number"),
        ({"plant_step_s": float("nan")}, r"plant_step_s: must be a positive number"),
        ({"plant_step_s": 0.003}, r"0\.003 s does not divide"),
        ({"plant_step_s": 5e-5}, r"below the smallest plant step"),
        ({"vehicle": "no-such-vehicle"}, r"no built-in vehicle of that name \(built-ins: paper-8x8, car-2axle\)"),
        ({"vehicle": 3}, r"vehicle: expected a built-in name, a file path or a dict, got int"),
    ],
)
def test_bad_arguments(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        multiaxle.simulate("dlc-80kmh-mu04", **kwargs)


def test_an_unknown_scenario_lists_the_built_ins():
    with pytest.raises(ValueError, match=r"scenario `dlc`: no such file and no built-in.*dlc-80kmh-mu04"):
        multiaxle.simulate("dlc")
    with pytest.raises(ValueError, match=re.escape("nowhere/x.toml: cannot read the file")):
        multiaxle.simulate("nowhere/x.toml")


def test_every_shipped_scenario_is_a_built_in(repo):
    shipped = sorted(p.stem for p in (repo / "scenarios").glob("*.toml"))
    assert multiaxle.SCENARIOS == shipped
