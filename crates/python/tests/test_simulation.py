"""The steppable Simulation: step() is simulate(), the caller's own inputs go in through
step_with(), and bad inputs are refused before anything advances."""

from __future__ import annotations

import numpy as np
import pytest

import multiaxle

# The paper's lane change, cut to 6 s (past the first lane change) to keep the suite short.
DLC = "dlc-80kmh-mu04"
SHORT = {"duration_s": 6.0}
# The built-in controller's channels (held from its last sample).
CONTROL = {"yaw_rate_ref_radps", "beta_ref_rad", "mz_nm", "mz_ff_nm", "mz_fb_nm", "weight_a"}


def same_run(a: multiaxle.RunResult, b: multiaxle.RunResult) -> None:
    assert list(a.timeseries) == list(b.timeseries)
    for name in a.timeseries:
        assert a.timeseries[name].tobytes() == b.timeseries[name].tobytes(), name
    assert a.summary == b.summary
    for name in ("friction_work_j", "wear_index", "mean_fz_n", "distance_m"):
        assert a.wear[name].tobytes() == b.wear[name].tobytes(), name


@pytest.mark.parametrize("controller", ["edrive", "mdrive"])
def test_step_to_the_end_is_simulate(controller):
    sim = multiaxle.Simulation(DLC, controller=controller, **SHORT)
    assert sim.status == "running" and sim.time == 0.0 and sim.period == 0.01
    periods = 1
    while sim.step() == "running":
        periods += 1
    # 600 periods of 10 ms: the one that reaches 6 s records the final instant and ends.
    assert periods == 600 and sim.status == "completed" and sim.outcome == {"status": "completed"}
    assert abs(sim.time - 6.0) < 1e-12
    same_run(sim.finish(), multiaxle.simulate(DLC, controller=controller, **SHORT))


@pytest.mark.parametrize("controller", ["edrive", "mdrive"])
def test_the_controllers_own_torques_through_step_with_reproduce_step(controller):
    # Record the built-in controller's torques period by period, then hand exactly those
    # torques in from Python: the run must be the same bit for bit.
    sim = multiaxle.Simulation(DLC, controller=controller, **SHORT)
    recorded = []
    while sim.running:
        sim.step()
        recorded.append(sim.torques)
    reference = sim.finish()
    assert len({t.tobytes() for t in recorded}) > 100, "the torques change over the run"

    sim = multiaxle.Simulation(DLC, controller=controller, **SHORT)
    for torques in recorded:
        assert sim.step_with(torques=torques) in ("running", "completed")
        assert sim.torques.tobytes() == torques.tobytes()
    assert sim.status == "completed"
    same_run(sim.finish(), reference)


def test_the_drivers_own_steering_through_step_with_reproduces_step():
    reference = multiaxle.simulate(DLC, **SHORT)
    commands = reference.timeseries["delta1_rad"]  # one row per 10 ms period
    sim = multiaxle.Simulation(DLC, **SHORT)
    k = 0
    while sim.running:
        sim.step_with(steer=float(commands[k]))
        k += 1
    same_run(sim.finish(), reference)


def test_torques_as_a_list_or_float32_array_are_accepted():
    runs = []
    for convert in (lambda t: t, list, tuple, lambda t: t.astype(np.float32).astype(np.float64)):
        sim = multiaxle.Simulation(DLC, duration_s=0.5)
        while sim.running:
            sim.step_with(torques=convert(np.full(16, 500.0)))
        runs.append(sim.finish())
    for r in runs[1:]:
        same_run(r, runs[0])
    sim = multiaxle.Simulation(DLC, duration_s=0.5)
    sim.step_with(torques=np.full(16, 500.0, dtype=np.float32))
    sim.step_with(torques=np.full((2, 16), 500.0)[:, 0].repeat(8))  # a non-contiguous view
    assert sim.time == pytest.approx(0.02)


def test_a_nan_torque_is_refused_and_never_reaches_the_plant():
    sim = multiaxle.Simulation(DLC, **SHORT)
    for _ in range(50):
        sim.step()
    before = (sim.time, sim.output_vector.tobytes(), sim.torques.tobytes())
    torques = np.full(16, 1000.0)
    torques[5] = np.nan
    with pytest.raises(ValueError, match=r"torques\[5\] \(wheel 3r\) = NaN N·m is not finite; the simulation did not advance"):
        sim.step_with(torques=torques)
    with pytest.raises(ValueError, match=r"torques\[0\] \(wheel 1l\) = inf"):
        sim.step_with(torques=[float("inf")] + [0.0] * 15)
    with pytest.raises(ValueError, match=r"4 torques given; the vehicle has 16 wheels"):
        sim.step_with(torques=np.zeros(4))
    with pytest.raises(ValueError, match=r"steer = NaN rad is not finite"):
        sim.step_with(steer=float("nan"))
    with pytest.raises(ValueError, match=r"torques must be 16 numbers.*got str"):
        sim.step_with(torques="1000")
    with pytest.raises(ValueError, match=r"torques must be 16 numbers"):
        sim.step_with(torques=np.zeros((4, 4)).tolist())
    assert (sim.time, sim.output_vector.tobytes(), sim.torques.tobytes()) == before
    # The run goes on as if nothing had been tried.
    while sim.running:
        sim.step()
    same_run(sim.finish(), multiaxle.simulate(DLC, **SHORT))


def test_outputs_are_the_timeseries_columns_of_the_current_instant():
    sim = multiaxle.Simulation(DLC, duration_s=1.0)
    names = sim.output_names
    rows = []
    while sim.running:
        out = sim.outputs
        assert list(out) == names
        vector = sim.output_vector
        assert vector.tolist() == list(out.values())
        assert sim.output("yaw_rate_radps") == out["yaw_rate_radps"]
        rows.append(vector)
        sim.step()
    rows.append(sim.output_vector)  # the final instant, which the last period reached
    r = sim.finish()
    assert names == list(r.timeseries)
    assert len(rows) == len(r.timeseries["t_s"])
    shown = np.array(rows)
    for j, name in enumerate(names):
        recorded = r.timeseries[name]
        if name in CONTROL:
            # The controller's channels are those of its last sample: the row recorded at
            # the start of period k holds sample k, which outputs shows after stepping it.
            # The period that reaches the end also runs the final sample.
            assert shown[1:-1, j].tobytes() == recorded[: len(rows) - 2].tobytes(), name
            assert shown[-1, j] == recorded[-1], name
        else:
            # The plant's and the driver's: what outputs showed before stepping period k.
            assert shown[:, j].tobytes() == recorded[: len(rows)].tobytes(), name


def test_measurements_describe_the_instant_the_controller_sees():
    sim = multiaxle.Simulation(DLC, duration_s=1.0)
    for _ in range(20):
        sim.step()
    m = sim.measurements
    out = sim.outputs
    assert m["speed_mps"] == out["u_mps"]
    assert m["yaw_rate_radps"] == out["yaw_rate_radps"]
    assert m["steer_rad"] == out["delta1_delivered_rad"]
    assert m["drive_force_demand_n"] == out["drive_force_demand_n"]
    assert m["normal_load_n"].tolist() == [out[f"fz_n_{w}"] for w in sim.wheel_labels]
    assert m["road_mu"].tolist() == [0.4] * 16
    with pytest.raises(KeyError, match="no output `yaw_rate`"):
        sim.output("yaw_rate")


def test_advance_to_and_the_end_of_a_run():
    sim = multiaxle.Simulation(DLC, duration_s=1.0)
    assert sim.advance_to(0.25) == "running"
    assert sim.time == pytest.approx(0.25, abs=1e-12)
    assert sim.advance_to(5.0) == "completed"
    assert sim.step() == "completed"
    with pytest.raises(RuntimeError, match="the run has ended"):
        sim.step_with(torques=np.zeros(16))
    r = sim.finish()
    assert r.summary["simulated_s"] == 1.0
    with pytest.raises(RuntimeError, match="finished"):
        sim.step()
    with pytest.raises(RuntimeError, match="finished"):
        sim.outputs


def test_a_spin_is_a_result_not_an_error():
    # The caller holds 0.3 rad (17°) of steering at 80 km/h on μ 0.4.
    sim = multiaxle.Simulation(DLC, controller="mdrive", **SHORT)
    while sim.running:
        sim.step_with(steer=0.3)
    assert sim.status == "spin", sim.outcome
    outcome = sim.outcome
    assert outcome["status"] == "failed" and outcome["kind"] == sim.status
    r = sim.finish()
    assert r.summary["outcome"] == outcome
    # The record stops at the last 10 ms sample before the spin was detected.
    last = r.timeseries["t_s"][-1]
    assert last <= outcome["time_s"] < last + 0.01, (last, outcome)
