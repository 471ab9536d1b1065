"""The README's Python example runs as printed (matplotlib replaced by a recorder, so that
the test needs no plotting library and can check what would be drawn)."""

from __future__ import annotations

import re
import sys
import types
from typing import Any, List, Tuple

import numpy as np


def readme_example(repo) -> str:
    text = (repo / "README.md").read_text()
    section = text[text.index("### From Python"):]
    match = re.search(r"```python\n(.*?)```", section, re.S)
    assert match, "the README's Python section has a python code block"
    return match.group(1)


def test_the_readme_example_runs(repo, monkeypatch):
    calls: List[Tuple[str, Any, Any]] = []
    pyplot = types.ModuleType("matplotlib.pyplot")

    def record(name):
        return lambda *a, **k: calls.append((name, a, k))

    for name in ("plot", "xlabel", "ylabel", "legend", "show", "savefig"):
        setattr(pyplot, name, record(name))
    matplotlib = types.ModuleType("matplotlib")
    matplotlib.pyplot = pyplot  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "matplotlib", matplotlib)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", pyplot)
    monkeypatch.chdir(repo)
    exec(compile(readme_example(repo), "README.md", "exec"), {})
    plots = [c for c in calls if c[0] == "plot"]
    assert [p[2].get("label") for p in plots] == ["edrive", "mdrive", "reference"]
    for _, (t, y, *_), _ in plots:
        assert len(t) == len(y) == 1401 and np.all(np.isfinite(y))
    assert calls[-1][0] == "show"
