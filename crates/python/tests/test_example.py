"""The example under examples/python runs and prints its table."""

from __future__ import annotations

import subprocess
import sys


def test_pi_yaw_sweep_runs(repo):
    script = repo / "examples/python/pi_yaw_sweep.py"
    done = subprocess.run(
        [sys.executable, str(script), "--mu", "0.4,0.8"], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines[0].split()[:2] == ["mu", "drive"]
    assert len(lines) == 1 + 2 * 3, done.stdout
    pi = [l for l in lines if "PI (this script)" in l]
    assert len(pi) == 2 and all(l.rstrip().endswith("completed") for l in pi), done.stdout
