"""The ``tlp`` command line.

``tlp simulate`` runs one simulation and prints a summary table. Sub-commands register
themselves in :data:`COMMANDS`; nothing runs before the arguments are parsed.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["COMMANDS", "main"]

PRESETS = ("quarter_issc", "tall_tlp", "light_hull", "heavy_hull")


def _parse_value(text: str) -> Any:
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    if low in ("none", "null"):
        return None
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def parse_overrides(items: Sequence[str]) -> dict[str, Any]:
    """``["hydro.cd=1.5", "hull.mass=9e6"]`` -> ``{"hydro.cd": 1.5, "hull.mass": 9e6}``."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"tlp: --set expects PATH=VALUE (e.g. hydro.cd=1.5), got {item!r}")
        out[key.strip()] = _parse_value(value.strip())
    return out


def add_sea_state_arguments(p: argparse.ArgumentParser) -> None:
    """Sea-state flags shared by the sub-commands that simulate."""
    g = p.add_argument_group("sea state (SI units; +y is the wave direction)")
    g.add_argument("--hs", type=float, default=0.0, help="significant wave height [m] (0: none)")
    g.add_argument("--tp", type=float, default=None,
                   help="peak period [s] (default: Pierson-Moskowitz 5.003 sqrt(Hs))")
    g.add_argument("--spectrum", choices=("pm", "jonswap"), default="pm")
    g.add_argument("--gamma", type=float, default=3.3, help="JONSWAP peak enhancement [-]")
    g.add_argument("--components", type=int, default=100, help="wave components [-]")
    g.add_argument("--cutoff", type=float, default=None,
                   help="spectrum cut-off frequency [rad/s] (default 3 x peak)")
    g.add_argument("--current", type=float, default=0.0,
                   help="tidal current at the surface [m/s], signed along +y")
    g.add_argument("--current-wind", type=float, default=0.0,
                   help="wind-driven current at the surface [m/s], signed along +y")
    g.add_argument("--profile", choices=("power", "uniform"), default="power",
                   help="current profile: 1/7 power law + linear (eq 102) or uniform")
    g.add_argument("--wind", type=float, default=0.0,
                   help="mean wind at 10 m [m/s], signed along +y")
    g.add_argument("--seed", type=int, default=0, help="wave phase seed")


def sea_state_from_args(args: argparse.Namespace) -> Any:
    from .waves import SeaState

    return SeaState(
        hs=args.hs, tp=args.tp, spectrum=args.spectrum, gamma=args.gamma,
        n_components=args.components, cutoff=args.cutoff, current_tidal=args.current,
        current_wind=args.current_wind, current_profile=args.profile, wind_speed=args.wind,
        seed=args.seed,
    )


def config_from_args(args: argparse.Namespace) -> Any:
    from . import presets

    cfg = getattr(presets, args.preset)()
    overrides = parse_overrides(args.set or [])
    if overrides:
        cfg = cfg.replace(**overrides)
    return cfg


def format_summary(res: Any, cfg: Any) -> str:
    """The summary table of a response (statistics after the wave ramp)."""
    s = res.summary()
    rows = [
        ("surge mean", s["surge_mean"], "m"),
        ("surge std", s["surge_std"], "m"),
        ("surge max |.|", s["surge_max_abs"], "m"),
        ("set-down mean", s["setdown_mean"], "m"),
        ("set-down max", s["setdown_max"], "m"),
        ("top tension min", s["tension_top_min"] / 1e6, "MN"),
        ("top tension max", s["tension_top_max"] / 1e6, "MN"),
        ("bottom tension min", s["tension_bottom_min"] / 1e6, "MN"),
        ("bottom tension max", s["tension_bottom_max"] / 1e6, "MN"),
        ("pitch std", math.degrees(s["pitch_std"]), "deg"),
        ("pitch max |.|", math.degrees(s["pitch_max_abs"]), "deg"),
        ("min tension (all nodes)", s["min_tension"] / 1e6, "MN"),
        ("slack episodes", s["slack_events"], "-"),
    ]
    width = max(len(r[0]) for r in rows)
    lines = [f"{'quantity':<{width}}  {'value':>12}  unit", "-" * (width + 20)]
    lines += [f"{name:<{width}}  {value:>12.4f}  {unit}" for name, value, unit in rows]
    lines.append(f"(statistics after the {res.ramp_duration:g} s wave ramp; "
                 f"still-water top tension {cfg.tension_top_still / 1e6:.2f} MN; "
                 f"status {res.status})")
    return "\n".join(lines)


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .simulate import simulate

    cfg = config_from_args(args)
    sea = sea_state_from_args(args)
    loads: Any = args.loads
    if loads not in ("all", "hull"):
        try:
            loads = int(loads)
        except ValueError:
            raise SystemExit(
                f"tlp: --loads must be all, hull or an integer, got {loads!r}") from None
    progress = args.progress if args.progress is not None else (
        sys.stderr.isatty() and args.duration >= 3600.0)
    t0 = time.perf_counter()
    res = simulate(cfg, sea, args.duration, tendon_loads=loads, start=args.start,
                   initial_surge=args.initial_surge, output_dt=args.output_dt,
                   progress=progress)
    wall = time.perf_counter() - t0
    if args.json:
        print(json.dumps({"summary": res.summary(), "wall_time": wall, "status": res.status,
                          "events": res.events[:100]}, indent=2))
    else:
        print(f"tlp simulate: {args.preset}, Hs {sea.hs:g} m, current {sea.current_tidal:g} m/s"
              f" ({sea.current_profile}), wind {sea.wind_speed:g} m/s, seed {sea.seed}, "
              f"{args.duration:g} s, loads {loads}")
        print(format_summary(res, cfg))
        print(f"wall time {wall:.2f} s ({args.duration / wall:,.0f} x real time), "
              f"dt {res.dt:.4g} s")
    if args.out:
        res.to_xarray().to_netcdf(args.out)
        print(f"wrote {args.out}")
    return 0 if res.status == "ok" else 3


def _build_simulate(sub: Any) -> None:
    p = sub.add_parser(
        "simulate", help="simulate one sea state and print a summary",
        description="Simulate the coupled tendon-hull response of a preset TLP to a sea state "
                    "(SI units) and print the statistics after the wave ramp.",
    )
    p.add_argument("--preset", choices=PRESETS, default="quarter_issc")
    p.add_argument("--set", action="append", metavar="PATH=VALUE",
                   help="override a configuration field, e.g. --set hydro.cd=1.5 (repeatable)")
    add_sea_state_arguments(p)
    p.add_argument("--duration", type=float, default=1200.0, help="simulated time [s]")
    p.add_argument("--loads", default="all",
                   help="fluid loads on: all (whole tendon), hull, or an integer k (hull + top "
                        "k tendon nodes)")
    p.add_argument("--start", choices=("static", "rest"), default="static")
    p.add_argument("--initial-surge", type=float, default=0.0, help="initial hull surge [m]")
    p.add_argument("--output-dt", type=float, default=None, help="output interval [s]")
    p.add_argument("--out", default=None, help="write the response to this NetCDF file")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="show progress (default: on for runs of an hour or more on a terminal)")
    p.set_defaults(func=_cmd_simulate)


def _build_campaign(sub: Any) -> None:
    from .campaign.cli import build_parser  # argparse only; the machinery loads on use

    build_parser(sub)


def _build_run(sub: Any) -> None:
    from logging_tools.cli import build_run  # argparse only; gymnasium/mcap load on use

    build_run(sub)


def _build_replay(sub: Any) -> None:
    from logging_tools.cli import build_replay  # argparse only; rerun loads on use

    build_replay(sub)


def _build_recover(sub: Any) -> None:
    from logging_tools.cli import build_recover  # argparse only; mcap loads on use

    build_recover(sub)


def _build_train(sub: Any) -> None:
    from agents.cli import build_train  # argparse only; SB3/torch load on use

    build_train(sub)


def _build_evaluate(sub: Any) -> None:
    from agents.cli import build_evaluate  # argparse only; SB3/torch load on use

    build_evaluate(sub)


#: sub-command builders: name -> function(subparsers) adding the parser.
COMMANDS: dict[str, Callable[[Any], None]] = {"simulate": _build_simulate,
                                              "campaign": _build_campaign,
                                              "run": _build_run,
                                              "replay": _build_replay,
                                              "recover": _build_recover,
                                              "train": _build_train,
                                              "evaluate": _build_evaluate}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tlp",
        description="tlp-env: single-tendon tension leg platform simulator. All quantities "
                    "are SI (m, s, N, kg, rad); +y is the wave direction.",
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"tlp-env {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for build in COMMANDS.values():
        build(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``tlp`` command."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:
        print(f"tlp: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
