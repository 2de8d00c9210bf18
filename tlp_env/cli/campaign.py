"""``tlp campaign``: Monte Carlo and grid campaigns from TOML specs (the campaign extra).

The specs, the output directory and the Dask scheduler are checked before any run starts.
"""

from __future__ import annotations

import argparse
import socket
import sys
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from .common import DescriptionHelpFormatter, check_input_file, check_output_dir
from .errors import UsageError, one_line_failures

__all__ = ["build", "check_scheduler", "run_campaign"]

_DESCRIPTION = """\
Run stochastic response campaigns: the runs a spec defines (grids and Monte Carlo samples of
configuration fields, sea states and load cases), their statistics (mean, std, min, max,
mean of the highest third, spectral peak; SI units, after the wave ramp), one NetCDF file,
figures and a report.md in DIR. Finished runs are written to DIR/runs as they finish;
running the same command again skips them. With several specs, each goes to DIR/NAME.
An existing DIR that is not a campaign directory (no campaign.json) and holds files is
refused without --force; running again on a campaign's own DIR resumes it (not an
overwrite). Exit status 0 if every run succeeded, 3 if some failed (a diverged integration,
a sample the model rejects: the results and the report are written all the same and name
them), 2 for a mistake in the command or the spec, 4 if a file could not be written (a
full disk, a file-size limit: the finished runs are kept, the same command resumes), 130
if interrupted (Ctrl-C: the same). Needs the campaign extra.
"""

#: Seconds to wait for a Dask scheduler to accept a connection before refusing it.
SCHEDULER_TIMEOUT = 5.0


def check_scheduler(address: str, timeout: float = SCHEDULER_TIMEOUT) -> None:
    """Refuse a Dask scheduler address that does not accept a TCP connection.

    Parameters
    ----------
    address : str
        ``tcp://HOST:PORT`` (or ``HOST:PORT``).
    timeout : float
        Connection timeout [s].

    Raises
    ------
    UsageError
        For a malformed address or one that refuses or times out.
    """
    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host, port = None, None
    if parts.scheme not in ("tcp", "tls") or not host or port is None:
        raise UsageError(f"--scheduler must be tcp://HOST:PORT, got {address!r}")
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except OSError as exc:
        raise UsageError(f"--scheduler {address}: no Dask scheduler answers there "
                         f"({exc.strerror or exc})") from None


def check_campaign_dirs(targets: list[Path], force: bool) -> None:
    """Refuse a campaign directory that exists, holds files and is not a campaign's (no
    ``campaign.json``), unless ``force``: a campaign never writes among files it did not
    make. A campaign's own directory is resumed (same spec) or refused by the spec hash.

    Raises
    ------
    UsageError
        Naming ``--out`` and the directory.
    """
    from ..campaign.lock import LOCK  # the campaign package imports numpy: not for --help
    from ..campaign.store import ENTRIES, MANIFEST

    own = {LOCK, *ENTRIES}  # a campaign starting there (it locks, then writes campaign.json)
    for target in targets:
        if force or not target.is_dir() or (target / MANIFEST).exists():
            continue
        foreign = sorted(p.name for p in target.iterdir() if p.name not in own
                         and not (p.name.startswith(".") and p.name.endswith(".tmp")))
        if foreign:
            raise UsageError(f"--out {str(target)!r} already holds files ({foreign[0]!r}...) "
                             "and is not a campaign directory (no campaign.json): choose a "
                             "new or empty directory, or --force to write the campaign there")


def _kept(args: argparse.Namespace) -> str:
    return (f"the finished runs are kept in {args.out} (runs/); the same command resumes "
            "the campaign")


@one_line_failures(_kept)
def run_campaign(args: argparse.Namespace) -> int:
    """Run ``tlp campaign``: status 0; 3 if runs failed (all results written); 2 if a
    campaign directory holds another spec's runs; 4 if a file could not be written and
    130 if interrupted (the finished runs are kept: the same command resumes)."""
    import xarray  # noqa: F401  optional extra: campaign (the result file)

    if not args.no_plots:
        import matplotlib  # noqa: F401  optional extra: campaign (the figures)
    if args.scheduler is not None or args.dask_local is not None:
        import distributed  # noqa: F401  optional extra: campaign (Dask)
    from ..campaign.backends import check_worker_count, make_backend
    from ..campaign.runner import run  # optional extra: campaign (kept off tlp --help)
    from ..campaign.spec import load_spec
    from ..campaign.store import ResumeError

    for path in args.specs:
        check_input_file(path, "the spec file")
    try:
        specs = [load_spec(s) for s in args.specs]
    except ValueError as exc:  # SpecError: names the key (and the file)
        raise UsageError(str(exc)) from None
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise UsageError(f"campaign names must differ to share --out, got {names}")
    out = check_output_dir(args.out, "--out")
    check_campaign_dirs([out] if len(specs) == 1 else [out / n for n in names], args.force)
    for flag, n in (("--workers", args.workers), ("--dask-local", args.dask_local)):
        try:
            check_worker_count(flag, n)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
    if args.scheduler is not None:
        check_scheduler(args.scheduler)
    try:
        backend = make_backend(args.workers, args.scheduler, args.dask_local,
                               context=args.start_method)
    except OSError as exc:
        raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
    status = 0
    try:
        for spec in specs:
            target = out if len(specs) == 1 else out / spec.name
            try:
                res = run(spec, target, backend=backend, progress=args.progress,
                          restart=args.restart, plots=not args.no_plots,
                          report=not args.no_report)
            except ResumeError as exc:
                print(f"tlp: error: {exc}", file=sys.stderr)
                status = 2
                continue
            print(f"{spec.name}: {res.n_runs} runs ({res.n_new} run now on "
                  f"{res.backend}, {res.n_skipped} already done), {res.n_failed} failed; "
                  f"{res.wall_time:.1f} s wall")
            for i, reason in res.failures()[:10]:
                print(f"  run {i} failed: {reason}")
            if res.n_failed:
                status = max(status, 3)
            print(f"  results {res.result_file}" + (f", report {res.report}" if res.report
                                                     else ""))
    finally:
        backend.close()
    return status


def build(sub: Any) -> None:
    """Add ``tlp campaign`` to the sub-parsers ``sub``."""
    p = sub.add_parser(
        "campaign", help="run a Monte Carlo / grid campaign from a TOML spec",
        description=_DESCRIPTION, formatter_class=DescriptionHelpFormatter,
    )
    p.add_argument("specs", nargs="+", metavar="SPEC.toml", type=Path,
                   help="campaign spec file(s)")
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
    p.add_argument("--force", action="store_true",
                   help="write into an existing DIR that holds other files (not a campaign "
                        "directory)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--no-report", action="store_true", help="skip report.md")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=True,
                   help="runs done on stderr: a bar on a terminal, a line every 10 s "
                        "elsewhere")
    p.add_argument("--start-method", choices=("spawn", "forkserver"), default="spawn",
                   help="start method of local worker processes")
    p.set_defaults(func=run_campaign, _parser=p)
