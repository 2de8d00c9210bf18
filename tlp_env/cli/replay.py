"""``tlp replay`` (view a recording in rerun, save an .rrd, re-simulate) and ``tlp recover``
(salvage an unfinished recording). Both need the telemetry extra."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from .common import HelpFormatter, check_input_file, check_output_file, format_size
from .errors import UsageError

__all__ = ["build_recover", "build_replay", "run_recover", "run_replay"]


def run_replay(args: argparse.Namespace) -> int:
    """Run ``tlp replay``; status 1 if the re-simulation deviates from the recording."""
    import mcap  # noqa: F401  optional extra: telemetry

    from logging_tools.reader import RecordingError, read_recording  # optional extra: telemetry

    check_input_file(args.recording, "the recording")
    if args.save:
        check_output_file(args.save, "--save")
    if args.save or not args.resimulate:
        from logging_tools.replay import to_rerun  # optional extra: telemetry (rerun)
    try:
        rec = read_recording(args.recording)
    except RecordingError as exc:
        raise UsageError(str(exc)) from None
    status = 0
    if args.resimulate:
        from logging_tools.resimulation import resimulate  # optional extra: telemetry

        report = resimulate(args.recording)
        print(report.summary())
        status = 0 if report.reproduced else 1
    if args.save or not args.resimulate:
        t0 = time.perf_counter()
        if args.save:
            to_rerun(rec, save=args.save, lateral_scale=args.lateral_scale)
            print(f"wrote {args.save} ({format_size(args.save.stat().st_size)}) in "
                  f"{time.perf_counter() - t0:.2f} s: {rec.n_steps} steps")
        else:
            try:
                to_rerun(rec, spawn=True, lateral_scale=args.lateral_scale)
            except RuntimeError as exc:  # no viewer binary, no display
                raise UsageError(f"cannot spawn the rerun viewer "
                                 f"({str(exc).splitlines()[0]}); on a headless machine write "
                                 f"a file instead: tlp replay {args.recording} --save "
                                 "out.rrd") from None
    return status


def build_replay(sub: Any) -> None:
    """Add ``tlp replay`` to the sub-parsers ``sub``."""
    p = sub.add_parser(
        "replay", help="view a recording in rerun (or save an .rrd; or re-simulate it)",
        formatter_class=HelpFormatter,
        description="Replay an MCAP recording in the rerun viewer (spawned), or write it to "
                    "an .rrd file with --save (headless machines). --resimulate re-runs the "
                    "episode from the recorded metadata and actions and reports the largest "
                    "deviation from the recording (exit status 1 if any).",
    )
    p.add_argument("recording", help="the .mcap file")
    p.add_argument("--save", "--out", dest="save", metavar="OUT.rrd", type=Path, default=None,
                   help="write an .rrd file instead of spawning the viewer")
    p.add_argument("--resimulate", action="store_true",
                   help="re-run the episode and compare (no viewer unless --save)")
    p.add_argument("--lateral-scale", type=float, default=10.0,
                   help="magnification of lateral displacements in the side view [-]")
    p.set_defaults(func=run_replay)
    p.set_defaults(_parser=p)


def run_recover(args: argparse.Namespace) -> int:
    """Run ``tlp recover``; status 1 if nothing could be salvaged."""
    import mcap  # noqa: F401  optional extra: telemetry

    from logging_tools.reader import RecordingError  # optional extra: telemetry
    from logging_tools.salvage import recover  # optional extra: telemetry

    check_input_file(args.input, "the input recording")
    check_output_file(args.out, "--out")
    try:
        report = recover(args.input, args.out)
    except RecordingError as exc:
        raise UsageError(str(exc)) from None
    print(report.summary())
    return 0 if report.messages else 1


def build_recover(sub: Any) -> None:
    """Add ``tlp recover`` to the sub-parsers ``sub``."""
    p = sub.add_parser(
        "recover", help="salvage an unfinished or damaged recording",
        formatter_class=HelpFormatter,
        description="Salvage an MCAP recording that was not finished (its process was "
                    "killed) or is damaged: keep every complete chunk whose CRC checks and "
                    "write a complete, indexed file. The input is only read.",
    )
    p.add_argument("input", help="the damaged .mcap file")
    p.add_argument("--out", "-o", "--output", dest="out", required=True, metavar="OUT.mcap",
                   help="the salvaged .mcap file to write")
    p.set_defaults(func=run_recover)
    p.set_defaults(_parser=p)
