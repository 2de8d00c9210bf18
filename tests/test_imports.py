"""What ``import tlp_env``, ``tlp --help`` and every ``tlp COMMAND --help`` load (behaviour,
not time: the wall time is measured by ``benchmarks/bench_help.py``), and the registration
of the gymnasium ids in either import order. Each check runs in a fresh interpreter, whose
``sys.modules`` holds only what that one import brought in."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: what neither the package's import nor the help of the command line may load
HEAVY = ("numba", "scipy", "gymnasium", "torch", "numpy", "pydantic", "mcap", "rerun",
         "tlp_env.physics", "tlp_env.env.core")


def _run(code: str) -> dict:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def _help(*command: str) -> dict:
    """``tlp [COMMAND] --help`` run as ``python -m tlp_env.cli`` in a fresh interpreter: its
    exit status, the help text and the modules of :data:`HEAVY` it loaded."""
    code = f"""
import contextlib, io, json, runpy, sys
sys.argv = ["tlp", *{list(command)!r}, "--help"]
text = io.StringIO()
with contextlib.redirect_stdout(text):
    try:
        runpy.run_module("tlp_env.cli", run_name="__main__")
    except SystemExit as exc:
        status = exc.code
print(json.dumps({{"status": status, "help": text.getvalue(),
                  "loaded": [m for m in {HEAVY!r} if m in sys.modules]}}))
"""
    return _run(code)


def test_tlp_help_imports_no_heavy_module():
    res = _help()
    assert res["status"] == 0
    from tlp_env.cli import COMMANDS

    for name in COMMANDS:  # every command is listed
        assert f"\n    {name} " in res["help"], name
    assert res["loaded"] == []


def _commands() -> list[str]:
    from tlp_env.cli import COMMANDS

    return list(COMMANDS)


@pytest.mark.parametrize("command", _commands())
def test_command_help_imports_no_heavy_module(command):
    """``tlp COMMAND --help`` builds that command's full parser (its flags, defaults and
    bounds) and loads none of the libraries its work needs: they load when it runs."""
    res = _help(command)
    assert res["status"] == 0
    assert res["help"].startswith(f"usage: tlp {command} "), res["help"][:200]
    assert "--help" in res["help"] and "options:" in res["help"]
    assert res["loaded"] == []


def test_import_tlp_env_is_light_and_its_names_load_on_use():
    code = f"""
import json, sys
import tlp_env
before = [m for m in {HEAVY!r} if m in sys.modules]
from tlp_env import SeaState, presets, simulate
res = simulate(presets.quarter_issc(), SeaState(hs=2.0, seed=1), 2.0, output_dt=1.0)
print(json.dumps({{"before": before, "numba": "numba" in sys.modules,
                  "samples": len(res.surge), "finite": bool((abs(res.surge) < 1e3).all())}}))
"""
    res = _run(code)
    assert res["before"] == []
    assert res["numba"]  # simulate() loaded the kernels on first use
    assert res["samples"] == 3 and res["finite"]  # t = 0, 1, 2 s at output_dt = 1 s


ORDERS = {
    "tlp_env first": "import tlp_env; import gymnasium as gym",
    "gymnasium first": "import gymnasium as gym; import tlp_env",
    # a look-up that imports nothing (tlp's check of the extras) before the import
    "look-up between": "import tlp_env, importlib.util; importlib.util.find_spec('gymnasium'); "
                       "import gymnasium as gym",
}


@pytest.mark.parametrize("order", list(ORDERS))
def test_ids_registered_in_either_import_order(order):
    imports = ORDERS[order]
    code = f"""
import json, sys
{imports}
loaded = [m for m in ("tlp_env.physics", "tlp_env.env.core", "numba") if m in sys.modules]
specs = {{i: gym.spec(i).max_episode_steps for i in gym.registry if i.startswith("tlp_env/")}}
env = gym.make("tlp_env/Passive-v0", episode_seconds=2.0)
obs, _ = env.reset(seed=0)
print(json.dumps({{"loaded": loaded, "specs": specs, "obs": len(obs)}}))
"""
    res = _run(code)
    assert res["loaded"] == []  # registering loads no physics: entry points are strings
    # the six ids, each with its default horizon [steps at the 1 s control step]
    assert res["specs"] == {"tlp_env/StationKeeping-v0": 600, "tlp_env/Passive-v0": 600,
                            "tlp_env/StationKeeping-v1": 3600, "tlp_env/Passive-v1": 3600,
                            "tlp_env/StationKeeping-v2": 3600, "tlp_env/Passive-v2": 3600}
    assert res["obs"] > 0


def test_module_prefixed_id_registers_without_importing_tlp_env_first():
    """``gym.make("tlp_env:tlp_env/Passive-v0")`` imports the package itself (gymnasium's
    "module:id" form); the plain id needs ``import tlp_env`` (no gymnasium plugin group)."""
    code = """
import json, gymnasium as gym
env = gym.make("tlp_env:tlp_env/Passive-v0", episode_seconds=2.0)
print(json.dumps({"id": env.spec.id}))
"""
    assert _run(code)["id"] == "tlp_env/Passive-v0"
