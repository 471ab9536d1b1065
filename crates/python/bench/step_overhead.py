"""What a Python loop of ``Simulation.step_with`` costs over the Rust run, on the paper's
14 s E-drive double lane change (1400 controller periods).

Every variant builds the simulation, runs it to the end and builds the result (arrays,
summary). Variants are timed in alternation (one of each per round, so that a busy machine
slows them alike); the table gives the best round of each:

- ``rust``: ``Simulation.advance_to`` the end (the loop in Rust, as ``multiaxle simulate``
  runs it);
- ``simulate``: ``multiaxle.simulate`` (the same, one call);
- ``step``: a Python ``while`` loop of ``sim.step()``;
- ``step_with``: a loop of ``sim.step_with(torques=t)`` with a fixed array (no callback);
- ``pi``: the PI yaw controller of examples/python/pi_yaw_sweep.py in the loop; the time
  spent inside the callback is measured apart and subtracted;
- ``outputs``: ``step_with`` plus reading the ``outputs`` dict (all 149 signals) each period.

    python crates/python/bench/step_overhead.py [--rounds 7]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Callable, Dict, List, Tuple

import numpy as np

import multiaxle

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "examples" / "python"))
from pi_yaw_sweep import PiYawController  # noqa: E402

SCENARIO = "dlc-80kmh-mu04"


def rust() -> Tuple[float, float]:
    t0 = time.perf_counter()
    sim = multiaxle.Simulation(SCENARIO)
    sim.advance_to(1e9)
    sim.finish()
    return time.perf_counter() - t0, 0.0


def simulate() -> Tuple[float, float]:
    t0 = time.perf_counter()
    multiaxle.simulate(SCENARIO)
    return time.perf_counter() - t0, 0.0


def step() -> Tuple[float, float]:
    t0 = time.perf_counter()
    sim = multiaxle.Simulation(SCENARIO)
    while sim.running:
        sim.step()
    sim.finish()
    return time.perf_counter() - t0, 0.0


def step_with() -> Tuple[float, float]:
    t0 = time.perf_counter()
    sim = multiaxle.Simulation(SCENARIO)
    torques = np.full(sim.wheel_count, 500.0)
    while sim.running:
        sim.step_with(torques=torques)
    sim.finish()
    return time.perf_counter() - t0, 0.0


def pi() -> Tuple[float, float]:
    t0 = time.perf_counter()
    # The E-drive still runs beside the PI law (step_with keeps the built-in controller's
    # channels recorded), so the Rust work per period is the same as in the other variants.
    sim = multiaxle.Simulation(SCENARIO)
    controller = PiYawController(2e6, 1e6, sim.period)
    callback = 0.0
    clock = time.perf_counter
    while sim.running:
        c0 = clock()
        torques = controller.torques(sim)
        callback += clock() - c0
        sim.step_with(torques=torques)
    sim.finish()
    return time.perf_counter() - t0, callback


def outputs() -> Tuple[float, float]:
    t0 = time.perf_counter()
    sim = multiaxle.Simulation(SCENARIO)
    torques = np.full(sim.wheel_count, 500.0)
    callback = 0.0
    clock = time.perf_counter
    while sim.running:
        c0 = clock()
        out = sim.outputs
        _ = out["yaw_rate_radps"]
        callback += clock() - c0
        sim.step_with(torques=torques)
    sim.finish()
    return time.perf_counter() - t0, callback


VARIANTS: Dict[str, Callable[[], Tuple[float, float]]] = {
    "rust": rust,
    "simulate": simulate,
    "step": step,
    "step_with": step_with,
    "pi": pi,
    "outputs": outputs,
}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=7)
    args = p.parse_args()
    for f in VARIANTS.values():  # warm-up: page in the code, fill the allocator
        f()
    best: Dict[str, Tuple[float, float]] = {}
    for _ in range(args.rounds):
        for name, f in VARIANTS.items():
            total, callback = f()
            if name not in best or total - callback < best[name][0] - best[name][1]:
                best[name] = (total, callback)
    base = best["rust"][0]
    print(f"{SCENARIO}, 1400 periods, best of {args.rounds} alternating rounds")
    header = ["variant", "wall [ms]", "callback [ms]", "wall - callback [ms]", "/ rust", "per period [us]"]
    rows: List[List[str]] = []
    for name, (total, callback) in best.items():
        net = total - callback
        rows.append(
            [name, f"{1e3 * total:.1f}", f"{1e3 * callback:.1f}", f"{1e3 * net:.1f}",
             f"{net / base:.2f}", f"{1e6 * net / 1400:.1f}"]
        )
    widths = [max(len(r[i]) for r in [header] + rows) for i in range(len(header))]
    for r in [header] + rows:
        print("  ".join(c.rjust(w) for c, w in zip(r, widths)))


if __name__ == "__main__":
    main()
