"""Shared fixtures: the repository root and the built `multiaxle` command-line binary."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def cli() -> Path:
    """The CLI binary the Python results are compared with: $MULTIAXLE_CLI (set by
    scripts/python-test.sh), else one built in the workspace's target folder."""
    given = os.environ.get("MULTIAXLE_CLI")
    candidates = [Path(given)] if given else []
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    candidates += [target / "release" / "multiaxle", target / "debug" / "multiaxle"]
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    pytest.fail(
        "no multiaxle CLI binary: build it (cargo build -p multiaxle) or set MULTIAXLE_CLI; "
        f"looked at {', '.join(map(str, candidates))}"
    )


def run_cli(cli: Path, *args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *args], cwd=cwd, capture_output=True, text=True)
