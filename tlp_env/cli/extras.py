"""The optional packages each command needs, checked before any work.

Every command declares here, from its parsed arguments, which optional modules it will
import. :func:`check_extras` looks each one up (``importlib.util.find_spec``: nothing is
imported, nothing is created) before the command starts, and a missing one ends in one line
that names the package and the extra that installs it::

    tlp: error: tlp evaluate --env tlp_env/StationKeeping-v1 needs the optional package
    control (the LQG controller): pip install 'tlp-env[control]'

and exit status 2 (:func:`tlp_env.cli.main`).
"""

from __future__ import annotations

import argparse
import importlib.util
from collections.abc import Callable

from .errors import UsageError

__all__ = ["EXTRA_MODULES", "TORCH_CPU_HINT", "check_extras", "missing_extra_message",
           "needed_modules"]

#: The optional extras of pyproject.toml and the top-level modules each one installs.
EXTRA_MODULES: dict[str, tuple[str, ...]] = {
    "io": ("xarray", "netCDF4"),
    "telemetry": ("gymnasium", "mcap", "mcap_protobuf", "google.protobuf",
                  "foxglove_schemas_protobuf", "rerun"),
    "rl": ("torch", "stable_baselines3", "sb3_contrib", "pydantic", "gymnasium", "tqdm", "rich"),
    "campaign": ("pydantic", "xarray", "netCDF4", "matplotlib", "dask", "distributed",
                 "filelock"),
    "viz": ("matplotlib",),
    "env": ("gymnasium",),
    "control": ("control", "casadi"),
    "bem": ("capytaine",),
}

#: How to get the CPU build of torch (PyPI's default wheel on Linux is the CUDA build).
TORCH_CPU_INDEX = "https://download.pytorch.org/whl/cpu"
TORCH_CPU_HINT = f"pip install torch --index-url {TORCH_CPU_INDEX}, then pip install 'tlp-env[rl]'"

_V1_IDS = ("tlp_env/StationKeeping-v1", "tlp_env/Passive-v1")

Need = tuple[str, str, str]  # (module, extra, what it is for)


def _is_v1(env_id: str | None) -> bool:
    return env_id in _V1_IDS


def _telemetry(rrd: bool, env: bool = True) -> list[Need]:
    out: list[Need] = [("mcap", "telemetry", "MCAP recordings"),
                       ("mcap_protobuf", "telemetry", "MCAP recordings"),
                       ("google.protobuf", "telemetry", "MCAP recordings"),
                       ("foxglove_schemas_protobuf", "telemetry", "MCAP recordings")]
    if env:
        out.append(("gymnasium", "telemetry", "the environment"))
    if rrd:
        out.append(("rerun", "telemetry", "the rerun .rrd file"))
    return out


def _rl(algo: str | None) -> list[Need]:
    out: list[Need] = [("torch", "rl", "the agents' networks"),
                       ("stable_baselines3", "rl", "the agents"),
                       ("gymnasium", "rl", "the environment"),
                       ("pydantic", "rl", "the training configuration"),
                       ("tqdm", "rl", "progress")]
    if algo in ("tqc", "recurrent_ppo"):
        out.append(("sb3_contrib", "rl", f"the {algo} algorithm"))
    return out


_LQG: Need = ("control", "control", "the LQG controller")
_ORACLE: Need = ("casadi", "control", "the preview oracle")


def _selected(policies: str | None, name: str) -> bool:
    """Whether ``--policies`` (None: all) selects ``name``."""
    return policies is None or name in {n.strip() for n in policies.split(",")}


def _config_strings(path: str | None) -> dict[str, str]:
    """The string values of a training config file, read once with its bounds
    (:func:`agents.config_file.read_config_file`); empty if it cannot be read (the command
    then says why)."""
    if not path:
        return {}
    from agents.config_file import read_config_file

    try:
        data = read_config_file(path)
    except (OSError, ValueError):
        return {}
    return {k: v for k, v in data.items() if isinstance(v, str)}


def _run(args: argparse.Namespace) -> list[Need]:
    return _telemetry(rrd=not args.no_rrd)


def _simulate(args: argparse.Namespace) -> list[Need]:
    return [("xarray", "io", "the NetCDF file"), ("netCDF4", "io", "the NetCDF file")] \
        if args.out else []


def _replay(args: argparse.Namespace) -> list[Need]:
    rrd = bool(args.save) or not args.resimulate
    return _telemetry(rrd=rrd, env=args.resimulate)


def _recover(args: argparse.Namespace) -> list[Need]:
    return _telemetry(rrd=False, env=False)


def _campaign(args: argparse.Namespace) -> list[Need]:
    out: list[Need] = [("pydantic", "campaign", "the spec's schema"),
                       ("xarray", "campaign", "the result file"),
                       ("netCDF4", "campaign", "the result file"),
                       ("filelock", "campaign", "the directory's lock")]
    if not args.no_plots:
        out.append(("matplotlib", "campaign", "the figures"))
    if args.scheduler is not None or args.dask_local is not None:
        out += [("dask", "campaign", "Dask"), ("distributed", "campaign", "Dask")]
    return out


def _train(args: argparse.Namespace) -> list[Need]:
    config = _config_strings(args.config)
    algo = args.algo or config.get("algo")
    env_id = args.env or config.get("env_id")
    residual = args.residual or config.get("residual")
    out = _rl(algo)
    # v1 training evaluates the classical references (the LQG among them) on validation
    # sea states; a residual may ride on the LQG
    if _is_v1(env_id) or residual == "lqg":
        out.append(_LQG)
    return out  # the learning curve is optional (a note on stderr without matplotlib)


def _evaluate(args: argparse.Namespace) -> list[Need]:
    out = _rl(None)
    if _is_v1(args.env):  # the v1 policy set builds the LQG; the oracle needs casadi
        out.append(_LQG)
        if _selected(args.policies, "oracle"):
            out.append(_ORACLE)
    if args.record:
        out += _telemetry(rrd=False)
    if args.plots or (args.json and _is_v1(args.env)):
        out.append(("matplotlib", "viz", "the plots"))
    elif getattr(args, "figure", None):
        out.append(("matplotlib", "viz", "the scorecard's figure"))
    return out


#: command -> the optional modules it needs for these arguments
NEEDS: dict[str, Callable[[argparse.Namespace], list[Need]]] = {
    "run": _run, "simulate": _simulate, "replay": _replay, "recover": _recover,
    "campaign": _campaign, "train": _train, "evaluate": _evaluate,
}


def _present(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # a parent package missing, or hidden (None)
        return False


def needed_modules(args: argparse.Namespace) -> list[Need]:
    """``(module, extra, purpose)`` of every optional module the command needs."""
    needs = NEEDS.get(getattr(args, "command", None) or "")
    return needs(args) if needs is not None else []


def check_extras(args: argparse.Namespace) -> None:
    """Raise :class:`UsageError` naming the first missing optional package and its extra."""
    for module, extra, purpose in needed_modules(args):
        if _present(module):
            continue
        name = module.split(".")[0] if module != "google.protobuf" else "protobuf"
        where = f"tlp {args.command}" + (f" --env {args.env}" if extra == "control"
                                          and getattr(args, "env", None) else "")
        if module == "torch":
            raise UsageError(f"{where} needs torch ({purpose}); for the CPU build: "
                             f"{TORCH_CPU_HINT}")
        torch_first = (f" (torch first, its CPU build: pip install torch --index-url "
                       f"{TORCH_CPU_INDEX})" if extra == "rl" else "")
        raise UsageError(f"{where} needs the optional package {name} ({purpose}): "
                         f"pip install 'tlp-env[{extra}]'{torch_first}")


def missing_extra_message(exc: ImportError, command: str) -> str | None:
    """The one line for an import that failed after the up-front check (a module a command
    imports that :data:`NEEDS` does not list), or None if ``exc`` is not about an extra."""
    name = (exc.name or "").split(".")[0]
    if name == "torch":
        return f"tlp {command} needs torch; for the CPU build: {TORCH_CPU_HINT}"
    package = "protobuf" if name == "google" else name
    chosen = next((extra for extra, modules in EXTRA_MODULES.items()
                   if name in {m.split(".")[0] for m in modules}), None)
    if not name or chosen is None:
        return None
    return f"tlp {command} needs the optional package {package}: pip install 'tlp-env[{chosen}]'"
