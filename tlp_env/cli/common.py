"""Flags and checks shared by the ``tlp`` commands.

* the help formatter (every default shown);
* the platform flags (``--preset`` from :data:`tlp_env.params.presets.NAMES`, ``--set``) and the
  sea-state flags, and the objects they make;
* checks of output paths, made before any long work, so that a mistake never leaves a
  partial file;
* the size of a simulation (memory of its output, number of time steps), refused up front
  when it could not finish;
* whether numba's cache of the compiled simulator is cold.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

from ..base.paths import (
    check_file_name,
    check_input_file,
    check_output_dir,
    check_output_file,
    nearest_existing,
)
from ..base.validation import check_real, parse_value
from ..params import presets
from ..params.config import TLPConfig
from .errors import SEA_FLAGS, UsageError, named_value_error

if TYPE_CHECKING:  # the sea package imports numpy and scipy: loaded when a command runs
    from ..sea import SeaState

__all__ = [
    "HelpFormatter",
    "add_config_arguments",
    "add_sea_state_arguments",
    "check_file_name",
    "check_input_file",
    "check_output_dir",
    "check_output_file",
    "check_positive",
    "check_simulation_size",
    "config_from_args",
    "format_size",
    "nearest_existing",
    "numba_cache_is_cold",
    "parse_overrides",
    "parse_value",
    "sea_state_from_args",
]


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Help that shows every default, unless the help text already states it."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if ("default" in text or action.default is None or action.default is False
                or action.default == argparse.SUPPRESS or action.required):
            return text
        return super()._get_help_string(action)


class DescriptionHelpFormatter(argparse.RawDescriptionHelpFormatter, HelpFormatter):
    """:class:`HelpFormatter` that keeps the line breaks of the description."""


# ============================================================================ values
def parse_overrides(items: Sequence[str] | None, flag: str = "--set",
                    example: str = "hydro.cd=1.5") -> dict[str, Any]:
    """``["hydro.cd=1.5", "hull.mass=9e6"]`` -> ``{"hydro.cd": 1.5, "hull.mass": 9e6}``.

    Raises
    ------
    UsageError
        For an item without ``=`` or without a key (naming ``flag``).
    """
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise UsageError(f"{flag} expects KEY=VALUE (e.g. {flag} {example}), got {item!r}")
        out[key.strip()] = parse_value(value.strip())
    return out


def check_positive(flag: str, value: float, unit: str) -> float:
    """``value`` if it is finite and > 0, else a :class:`UsageError` naming ``flag``."""
    try:
        return float(check_real(flag, value, gt=0.0, unit=unit))  # type: ignore[arg-type]
    except ValueError as exc:
        raise UsageError(str(exc)) from None


# ============================================================================ platform, sea
def add_config_arguments(p: argparse.ArgumentParser) -> None:
    """``--preset`` and ``--set`` (the platform)."""
    p.add_argument("--preset", choices=presets.NAMES, default="quarter_issc",
                   help="platform preset (tlp_env/params/presets.py)")
    p.add_argument("--set", action="append", metavar="PATH=VALUE",
                   help="override a configuration field in SI units, e.g. --set hydro.cd=1.5 "
                        "(repeatable)")


def config_from_args(args: argparse.Namespace) -> TLPConfig:
    """The preset of ``--preset`` with the ``--set`` overrides."""
    cfg = presets.by_name(args.preset)
    overrides = parse_overrides(args.set)
    if overrides:
        try:
            cfg = cfg.replace(**overrides)
        except (TypeError, ValueError) as exc:
            raise UsageError(f"--set: {exc}") from None
    return cfg


def add_sea_state_arguments(p: argparse.ArgumentParser) -> None:
    """Sea-state flags shared by the sub-commands that simulate."""
    g = p.add_argument_group("sea state (SI units; +y is the wave direction)")
    g.add_argument("--hs", type=float, default=0.0, help="significant wave height [m] (0: none)")
    g.add_argument("--tp", type=float, default=None,
                   help="peak period [s] (default: Pierson-Moskowitz 5.003 sqrt(Hs))")
    g.add_argument("--spectrum", choices=("pm", "jonswap"), default="pm",
                   help="wave spectrum: Pierson-Moskowitz or JONSWAP")
    g.add_argument("--gamma", type=float, default=3.3, help="JONSWAP peak enhancement [-]")
    g.add_argument("--components", type=int, default=100, help="wave components [-]")
    g.add_argument("--cutoff", type=float, default=None,
                   help="spectrum cut-off frequency [rad/s] (default: 3 x the peak)")
    g.add_argument("--current", type=float, default=0.0,
                   help="tidal current at the surface [m/s], signed along +y")
    g.add_argument("--current-wind", type=float, default=0.0,
                   help="wind-driven current at the surface [m/s], signed along +y")
    g.add_argument("--profile", choices=("power", "uniform"), default="power",
                   help="current profile: 1/7 power law + linear (eq 102) or uniform")
    g.add_argument("--wind", type=float, default=0.0,
                   help="1-hour mean wind at 10 m [m/s], signed along +y")
    g.add_argument("--wind-spectrum", choices=("steady", "npd", "api"), default="steady",
                   help="gusts: none (steady), the NPD/Frøya or the API RP 2A spectrum")
    g.add_argument("--current-std", type=float, default=0.0,
                   help="standard deviation of the slowly varying tidal current (an "
                        "Ornstein Uhlenbeck process) [m/s]")
    g.add_argument("--current-timescale", type=float, default=3600.0,
                   help="its correlation time [s]")
    g.add_argument("--eddy-to", type=float, default=None,
                   help="eddy onset or decay: the surface tidal current [m/s] reached by a "
                        "half cosine ramp from --current (default: no ramp)")
    g.add_argument("--eddy-start", type=float, default=0.0, help="start of the ramp [s]")
    g.add_argument("--eddy-duration", type=float, default=600.0, help="its duration [s]")
    g.add_argument("--seed", type=int, default=0,
                   help="seed of the wave phases, gusts and current variation [-]")


def sea_state_from_args(args: argparse.Namespace) -> SeaState:
    """The :class:`~tlp_env.sea.SeaState` of the sea-state flags (validated; the table of
    field and flag: :data:`~.errors.SEA_FLAGS`)."""
    from ..sea import SeaState  # numpy, scipy: not for --help

    try:
        return SeaState(**{field: getattr(args, flag[2:].replace("-", "_"))
                           for field, flag in SEA_FLAGS.items()})
    except ValueError as exc:
        raise UsageError(named_value_error(exc, args)) from None


def format_size(n_bytes: float) -> str:
    """``1.2e6`` -> ``"1.20 MB"`` (decimal units)."""
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n_bytes >= 0.1 * scale:
            return f"{n_bytes / scale:.2f} {unit}"
    return f"{n_bytes / 1e3:.1f} kB"


# ============================================================================ run size
def check_simulation_size(cfg: TLPConfig, duration: float, output_dt: float, *,
                          output_flag: str = "--output-dt") -> None:
    """Refuse, before building anything, a simulation that could not finish.

    The output holds ``floor(duration / output_dt) + 1`` samples of the scalar channels and
    the tendon shape (``n_nodes`` values), twice (the integrator's buffer and the
    response); the time step is at most ``numerics.dt`` when that is set, and at most
    ``output_dt`` always.

    Parameters
    ----------
    cfg : TLPConfig
        The platform (``numerics.n_nodes``, ``numerics.dt``).
    duration : float
        Simulated time [s].
    output_dt : float
        Output interval [s].
    output_flag : str
        The flag of ``output_dt`` for the message.

    Raises
    ------
    UsageError
        If the output needs more than :data:`tlp_env.model.simulate.MAX_OUTPUT_BYTES` or the
        run more than :data:`MAX_TIME_STEPS` time steps.
    """
    from ..model.simulate import MAX_TIME_STEPS, check_run_size  # the kernels: not for --help

    try:
        samples = check_run_size(cfg, duration, output_dt)
    except ValueError as exc:
        raise UsageError(f"--duration and {output_flag}: {exc}") from None
    dt = cfg.numerics.dt
    per_output = 1 if dt is None else max(1, math.ceil(output_dt / dt - 1e-9))
    steps = (samples - 1) * per_output
    if steps > MAX_TIME_STEPS:
        where = f"--set numerics.dt={dt:g} s" if dt is not None else output_flag
        raise UsageError(f"--duration {duration:g} s with {where} needs {steps:.3g} time "
                         f"steps, more than the limit of {MAX_TIME_STEPS:.0e}: raise "
                         "numerics.dt (or leave it unset: the stability limit) or shorten "
                         "--duration")


# ============================================================================ numba cache
def numba_cache_is_cold(modules: Sequence[ModuleType]) -> bool:
    """True if a numba function of ``modules`` would compile on its first call.

    A function compiled with ``cache=True`` keeps an index file (``.nbi``) in its
    cache directory (``__pycache__`` by default); the cache is cold when an index is
    missing or older than the module's source (numba then recompiles). Functions
    compiled with ``inline="always"`` have none (their callers hold their code).
    """
    for module in modules:
        source = Path(getattr(module, "__file__", "") or "")
        if not source.is_file():
            continue
        stamp = source.stat().st_mtime
        for obj in vars(module).values():
            cache = getattr(obj, "_cache", None)  # a numba Dispatcher's FunctionCache
            index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
            if index is None or getattr(obj, "__module__", None) != module.__name__:
                continue
            if getattr(obj, "targetoptions", {}).get("inline") == "always":
                continue  # compiled into its callers: no cache of its own
            try:
                if os.stat(index).st_mtime < stamp:
                    return True
            except OSError:
                return True
    return False


def warn(message: str) -> None:
    """Print ``tlp: warning: message`` on stderr."""
    print(f"tlp: warning: {message}", file=sys.stderr)
