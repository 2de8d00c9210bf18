"""The ``tlp campaign`` sub-command (registered in :data:`tlp_env.cli.COMMANDS`).

Building the parser imports nothing heavy; the campaign machinery is imported when the
command runs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

__all__ = ["build_parser", "main"]

_DESCRIPTION = """\
Run stochastic response campaigns: the runs a spec defines (grids and Monte Carlo samples of
configuration fields, sea states and load cases), their statistics (mean, std, min, max,
mean of the highest third, spectral peak; SI units, after the wave ramp), one NetCDF file,
figures and a report.md in DIR. Finished runs are written to DIR/runs as they finish;
running the same command again skips them. With several specs, each goes to DIR/NAME.
"""


def build_parser(sub: Any) -> None:
    """Add the ``campaign`` parser to the ``tlp`` sub-parsers."""
    p = sub.add_parser(
        "campaign", help="run a Monte Carlo / grid campaign from a TOML spec",
        description=_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("specs", nargs="+", metavar="SPEC.toml", help="campaign spec file(s)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="campaign directory (with several specs: parent of one per spec)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, metavar="N",
                       help="local worker processes (default: all cores; 1: in this process)")
    where.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                       help="run on this Dask scheduler")
    where.add_argument("--dask-local", type=int, default=None, metavar="N",
                       help="start a Dask LocalCluster with N workers")
    p.add_argument("--restart", action="store_true",
                   help="discard finished runs in DIR (needed when the spec changed)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--no-report", action="store_true", help="skip report.md")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar on stderr (default: on a terminal)")
    p.add_argument("--start-method", choices=("spawn", "forkserver"), default="spawn",
                   help="start method of local worker processes")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    """Run the campaigns of ``args`` (parsed by :func:`build_parser`)."""
    from .backends import make_backend
    from .runner import run
    from .spec import load_spec
    from .store import ResumeError

    specs = [load_spec(s) for s in args.specs]
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise ValueError(f"campaign names must differ to share --out, got {names}")
    out = Path(args.out)
    backend = make_backend(args.workers, args.scheduler, args.dask_local,
                           context=args.start_method)
    status = 0
    try:
        for spec in specs:
            target = out if len(specs) == 1 else out / spec.name
            try:
                res = run(spec, target, backend=backend, progress=args.progress,
                          restart=args.restart, plots=not args.no_plots,
                          report=not args.no_report)
            except ResumeError as exc:
                print(f"tlp campaign: error: {exc}", file=sys.stderr)
                status = 2
                continue
            print(f"{spec.name}: {res.n_runs} runs ({res.n_new} run now on "
                  f"{res.backend}, {res.n_skipped} already done), {res.n_failed} failed; "
                  f"{res.wall_time:.1f} s wall")
            for i, reason in res.failures()[:10]:
                print(f"  run {i} failed: {reason}")
            print(f"  results {res.result_file}" + (f", report {res.report}" if res.report
                                                     else ""))
    finally:
        backend.close()
    return status
