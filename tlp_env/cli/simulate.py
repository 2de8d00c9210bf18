"""``tlp simulate``: one simulation of a preset in a sea state, a summary table, NetCDF."""

from __future__ import annotations

import argparse
import json
import time
import warnings
from typing import Any

from ..base.files import atomic_path, library_write_error
from .common import (
    HelpFormatter,
    add_config_arguments,
    add_sea_state_arguments,
    check_output_file,
    check_positive,
    check_simulation_size,
    config_from_args,
    sea_state_from_args,
    warn,
)
from .errors import UsageError, one_line_failures, simulator_errors
from .summary import format_summary, ramp_note, response_statistics

__all__ = ["build", "run_simulate"]


def _loads(text: str) -> Any:
    if text in ("all", "hull"):
        return text
    try:
        return int(text)
    except ValueError:
        raise UsageError(f"--loads must be all, hull or an integer, got {text!r}") from None


def _kept(args: argparse.Namespace) -> str:
    return (f"no {args.out} was written; run the command again" if args.out else
            "nothing was written; run the command again")


@one_line_failures(_kept)
def run_simulate(args: argparse.Namespace) -> int:
    """Run ``tlp simulate``; status 0, 3 if the integration stopped early, 4 if ``--out``
    could not be written (nothing is left under its name), 130 if interrupted."""
    from ..model.simulate import simulate  # the kernels load with the command, not for --help

    cfg = config_from_args(args)
    sea = sea_state_from_args(args)
    loads = _loads(args.loads)
    duration = check_positive("--duration", args.duration, "s")
    output_dt = (cfg.numerics.output_dt if args.output_dt is None
                 else check_positive("--output-dt", args.output_dt, "s"))
    if args.out:
        check_output_file(args.out, "--out", force=args.force)
        import xarray  # noqa: F401  optional extra: io (Response.to_xarray)
    check_simulation_size(cfg, duration, output_dt)
    note = ramp_note(duration, cfg.numerics.ramp_duration)
    if note:
        warn(note)
    progress = args.progress if args.progress is not None else duration >= 3600.0
    t0 = time.perf_counter()
    with simulator_errors(args), warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RuntimeWarning)
        res = simulate(cfg, sea, duration, tendon_loads=loads, start=args.start,
                       initial_surge=args.initial_surge, output_dt=output_dt,
                       progress=progress)
    for w in caught:  # the simulator's warnings (slack, an early stop) as one line each
        if issubclass(w.category, RuntimeWarning):
            warn(str(w.message).splitlines()[0])
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    wall = time.perf_counter() - t0
    if args.json:
        print(json.dumps({"summary": res.summary(), "wall_time": wall, "status": res.status,
                          "events": res.events[:100]}, indent=2))
    else:
        print(f"tlp simulate: {args.preset}, Hs {sea.hs:g} m, current {sea.current_tidal:g} m/s"
              f" ({sea.current_profile}), wind {sea.wind_speed:g} m/s, seed {sea.seed}, "
              f"{duration:g} s, loads {loads}")
        print(format_summary(response_statistics(res), ramp=res.ramp_duration,
                             duration=duration,
                             notes=[f"still-water top tension "
                                    f"{cfg.tension_top_still / 1e6:.2f} MN",
                                    f"status {res.status}"]))
        print(f"wall time {wall:.2f} s ({duration / wall:,.0f} x real time), "
              f"dt {res.dt:.4g} s")
    if args.out:
        with atomic_path(args.out, suffix=".nc") as tmp:  # nothing partial under its name
            try:
                res.to_xarray().to_netcdf(tmp)
            except (OSError, RuntimeError) as exc:  # NetCDF's "HDF error" of a full disk
                raise library_write_error(args.out, tmp, exc) from None
        print(f"wrote {args.out}")
    return 0 if res.status == "ok" else 3


def build(sub: Any) -> None:
    """Add ``tlp simulate`` to the sub-parsers ``sub``."""
    p = sub.add_parser(
        "simulate", help="simulate one sea state and print a summary",
        formatter_class=HelpFormatter,
        description="Simulate the coupled tendon-hull response of a preset TLP to a sea state "
                    "(SI units) and print the statistics after the wave ramp.",
    )
    add_config_arguments(p)
    add_sea_state_arguments(p)
    p.add_argument("--duration", type=float, default=1200.0, help="simulated time [s]")
    p.add_argument("--loads", default="all",
                   help="fluid loads on: all (whole tendon), hull, or an integer k (hull + top "
                        "k tendon nodes)")
    p.add_argument("--start", choices=("static", "rest"), default="static",
                   help="start at the static equilibrium or straight and at rest")
    p.add_argument("--initial-surge", type=float, default=0.0, help="initial hull surge [m]")
    p.add_argument("--output-dt", type=float, default=None,
                   help="output interval [s] (default: the preset's numerics.output_dt)")
    p.add_argument("--out", default=None, metavar="FILE.nc",
                   help="write the response to this NetCDF file (needs the io extra; an "
                        "existing file is refused without --force)")
    p.add_argument("--force", action="store_true", help="replace an existing --out file")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="simulated time done on stderr (default: on for runs of an hour or more)")
    p.set_defaults(func=run_simulate, _parser=p)
