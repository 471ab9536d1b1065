"""A μ sweep of the 80 km/h double lane change with your own yaw controller in the loop.

The controller is a PI law on the yaw-rate error, written here in Python: it asks for a
direct yaw moment M_z and makes it by driving the wheels of one side harder than the other
(left/right differential torque), on top of an even split of the driver's drive-force demand.
It runs once per 10 ms controller period through ``Simulation.step_with(torques=...)``; the
driver still steers. The reference yaw rate is the built-in reference model's
(``yaw_rate_ref_radps``), which keeps running during ``step_with``.

For each road friction μ the table compares three drives on the same lane change: no yaw
control (the M-drive's even torque), this PI controller, and the built-in E-drive (the
paper's controller). Like the E-drive, the PI law tracks the paper's reference model, whose
yaw rate is well below what the lane change needs: it trades a smaller yaw-rate error and
sideslip for a larger path error (see the README on the E5 verdict).

    python examples/python/pi_yaw_sweep.py [--mu 0.3,0.4,0.6,0.8] [--kp 2e6] [--ki 1e6]
"""

from __future__ import annotations

import argparse
from typing import Any, Dict, List

import numpy as np

import multiaxle

SCENARIO = "dlc-80kmh-mu04"
# Half the distance between the left and right wheels of an axle [m]: every axle of
# vehicles/paper-8x8.toml has track_m = 2.9.
HALF_TRACK_M = 1.45


class PiYawController:
    """M_z = kp·e + ki·∫e dt on the yaw-rate error e = r_ref − r, turned into wheel torques.

    kp [N·m per rad/s], ki [N·m per rad]; the integral is clamped so that ki·∫e stays within
    ``mz_max`` [N·m] (anti-windup: the motors cannot make more).
    """

    def __init__(self, kp: float, ki: float, period_s: float, mz_max: float = 2.0e5) -> None:
        self.kp, self.ki, self.period_s, self.mz_max = kp, ki, period_s, mz_max
        self.integral = 0.0

    def torques(self, sim: multiaxle.Simulation) -> np.ndarray:
        m = sim.measurements
        error = sim.output("yaw_rate_ref_radps") - m["yaw_rate_radps"]
        self.integral += error * self.period_s
        limit = self.mz_max / self.ki if self.ki > 0 else 0.0
        self.integral = float(np.clip(self.integral, -limit, limit))
        mz = float(np.clip(self.kp * error + self.ki * self.integral, -self.mz_max, self.mz_max))
        # Effective rolling radius from the wheels' spin, as an ECU would estimate it.
        spin = m["spin_radps"]
        radius = m["speed_mps"] / max(float(np.mean(spin)), 1e-3)
        n = sim.wheel_count
        even = m["drive_force_demand_n"] * radius / n
        # Each axle's pair makes 2·ΔF·(track/2) of yaw moment; ΔF on the right wheels pushes
        # the vehicle's nose left (+M_z, ISO).
        delta_force = mz / (n // 2) / (2.0 * HALF_TRACK_M)
        side = np.where(np.arange(n) % 2 == 1, 1.0, -1.0)  # 1l, 1r, 2l, ...: right = +1
        return np.asarray(even + side * delta_force * radius, dtype=np.float64)


def run_pi(mu: float, kp: float, ki: float) -> Dict[str, Any]:
    sim = multiaxle.Simulation(SCENARIO, controller="mdrive", road={"mu": mu})
    pi = PiYawController(kp, ki, sim.period)
    while sim.running:
        sim.step_with(torques=pi.torques(sim))
    return sim.finish().summary


def row(label: str, mu: float, s: Dict[str, Any]) -> List[str]:
    outcome = s["outcome"]["status"]
    if outcome != "completed":
        outcome = f"{s['outcome']['kind']} at {s['outcome']['time_s']:.1f} s"
    return [
        f"{mu:.2f}",
        label,
        f"{s['max_yaw_rate_error_radps']:.4f}",
        f"{np.degrees(s['max_abs_sideslip_rad']):.2f}",
        f"{s['max_lateral_error_m']:.3f}",
        outcome,
    ]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--mu", default="0.3,0.4,0.6,0.8", help="road friction values, comma separated")
    p.add_argument("--kp", type=float, default=2e6, help="proportional gain [N·m/(rad/s)]")
    p.add_argument("--ki", type=float, default=1e6, help="integral gain [N·m/rad]")
    args = p.parse_args()
    header = ["mu", "drive", "max|r-r_ref| [rad/s]", "max|beta| [deg]", "max lat. err [m]", "outcome"]
    rows = []
    for mu in (float(x) for x in args.mu.split(",")):
        none = multiaxle.simulate(SCENARIO, controller="mdrive", road={"mu": mu}).summary
        edrive = multiaxle.simulate(SCENARIO, controller="edrive", road={"mu": mu}).summary
        rows.append(row("no yaw control", mu, none))
        rows.append(row("PI (this script)", mu, run_pi(mu, args.kp, args.ki)))
        rows.append(row("built-in E-drive", mu, edrive))
    widths = [max(len(r[i]) for r in [header] + rows) for i in range(len(header))]
    for r in [header] + rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())


if __name__ == "__main__":
    main()
