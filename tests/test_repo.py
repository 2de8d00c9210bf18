"""Repository hygiene: CI runs exactly the README's test command; packaging is declared."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    return re.findall(r"```bash\n(.+?)\n```", text)


def test_ci_runs_the_readme_test_command():
    commands = _readme_commands()
    assert len(commands) >= 2, "README must give the two set-up commands"
    test_cmd = commands[1].strip()
    assert "pytest" in test_cmd
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert test_cmd in [line.strip() for line in ci]


def test_pyproject_declares_core_and_extras():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    deps = " ".join(meta["project"]["dependencies"])
    for core in ("numpy", "scipy", "numba"):
        assert core in deps
    extras = meta["project"]["optional-dependencies"]
    assert "all" in extras and "test" in extras
    assert meta["project"]["scripts"]["tlp"] == "tlp_env.cli:main"
    assert (ROOT / "tlp_env" / "py.typed").exists()


def test_physics_imports_no_framework():
    """The kernels, the sea and the parameters import only numpy, scipy, numba and the
    standard library (README, Architecture); ``sea/drift_bem.py``, the script that recomputes
    the drift table with Capytaine, is the one exception."""
    import ast

    allowed = {"numpy", "scipy", "numba", "math", "dataclasses", "typing", "__future__",
               "collections", "functools", "json", "numbers", "sys", "time", "warnings",
               "hashlib", "os", "pathlib", "itertools", "unicodedata", "re"}  # stdlib
    files = [*sorted((ROOT / "tlp_env" / "physics").glob("*.py")),
             *sorted(p for p in (ROOT / "tlp_env" / "sea").glob("*.py")
                     if p.name != "drift_bem.py"),
             *sorted((ROOT / "tlp_env" / "params").glob("*.py")),
             ROOT / "tlp_env" / "base" / "validation.py"]
    assert len(list((ROOT / "tlp_env" / "sea").glob("*.py"))) >= 8
    for path in files:
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module or ""]
            else:
                continue
            for name in names:
                assert name.split(".")[0] in allowed, f"{path.name} imports {name}"
