"""``tlp replay`` (view a recording in rerun, save an .rrd, re-simulate) and ``tlp recover``
(salvage an unfinished recording). Both need the telemetry extra."""

from __future__ import annotations

import argparse
import os
import stat
import time
from pathlib import Path
from typing import Any

from ..base.files import WriteError, refuse_input_as_output
from .common import HelpFormatter, check_input_file, check_output_file, format_size
from .errors import EXIT_WRITE_FAILED, CommandFailedError, UsageError, one_line_failures

__all__ = ["build_recover", "build_replay", "run_recover", "run_replay"]


def _input_file(path: str, flag: str) -> Path:
    """An existing regular file (a pipe or a device is refused before it is opened)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        mode = None
    if mode is not None and not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
        raise UsageError(f"{flag} {path!r} is not a regular file (a pipe or a device)")
    return check_input_file(path, flag)


def _output_file(path: Path | str, flag: str, inputs: dict[str, Any], force: bool) -> Path:
    """An output that is not one of the ``inputs`` (also through a link) and, without
    ``--force``, does not exist yet."""
    refuse_input_as_output(path, inputs, flag)
    return check_output_file(path, flag, force=force)


@one_line_failures()
def run_replay(args: argparse.Namespace) -> int:
    """Run ``tlp replay``; status 1 if the re-simulation deviates from the recording."""
    import mcap  # noqa: F401  optional extra: telemetry

    from logging_tools.reader import RecordingError, read_recording  # optional extra: telemetry

    from ..env.render import has_display  # (numpy, the kernels: not for --help)

    _input_file(args.recording, "the recording")
    if args.save:
        _output_file(args.save, "--save", {"the recording": args.recording}, args.force)
    elif not args.resimulate and not has_display():  # before rerun's viewer logs its tries
        raise UsageError(f"no display to open the rerun viewer on (DISPLAY and WAYLAND_DISPLAY "
                         f"are unset): write a file instead, tlp replay {args.recording} "
                         "--save out.rrd")
    if args.save or not args.resimulate:
        from logging_tools.replay import to_rerun  # optional extra: telemetry (rerun)
    try:
        rec = read_recording(args.recording)
    except RecordingError as exc:
        raise UsageError(str(exc)) from None
    status = 0
    if args.resimulate:
        from logging_tools.resimulation import resimulate  # optional extra: telemetry

        try:  # (a value read from the recording names its metadata field, never a flag)
            report = resimulate(args.recording)
        except ValueError as exc:
            raise UsageError(f"{args.recording}: {str(exc).splitlines()[0]}") from None
        print(report.summary())
        status = 0 if report.reproduced else 1
    if args.save or not args.resimulate:
        t0 = time.perf_counter()
        if args.save:
            try:
                to_rerun(rec, save=args.save, lateral_scale=args.lateral_scale)
            except WriteError as exc:  # full disk: nothing under --save
                raise CommandFailedError(f"{exc}; nothing was written to --save",
                                         EXIT_WRITE_FAILED) from None
            except ValueError as exc:  # metadata not readable
                raise UsageError(str(exc).splitlines()[0]) from None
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
                    "an .rrd file with --save (headless machines; an existing file only with "
                    "--force). --resimulate re-runs the episode from the recorded metadata "
                    "and actions and reports the largest deviation from the recording (exit "
                    "status 1 if any; a salvaged recording with missing steps is compared "
                    "up to its first gap). A failed write (full disk) is one line, exit "
                    "status 2, and leaves no .rrd.",
    )
    p.add_argument("recording", help="the .mcap file")
    p.add_argument("--save", "--out", dest="save", metavar="OUT.rrd", type=Path, default=None,
                   help="write an .rrd file instead of spawning the viewer")
    p.add_argument("--resimulate", action="store_true",
                   help="re-run the episode and compare (no viewer unless --save)")
    p.add_argument("--lateral-scale", type=float, default=10.0,
                   help="magnification of lateral displacements in the side view [-]")
    p.add_argument("--force", action="store_true", help="overwrite an existing --save file")
    p.set_defaults(func=run_replay, _parser=p)


@one_line_failures()
def run_recover(args: argparse.Namespace) -> int:
    """Run ``tlp recover``; status 1 if nothing could be salvaged."""
    import mcap  # noqa: F401  optional extra: telemetry

    from logging_tools.reader import RecordingError  # optional extra: telemetry
    from logging_tools.salvage import recover  # optional extra: telemetry

    _input_file(args.input, "the input recording")
    _output_file(args.out, "--out", {"the input recording": args.input}, args.force)
    try:
        report = recover(args.input, args.out)
    except RecordingError as exc:
        raise UsageError(str(exc)) from None
    except WriteError as exc:  # full disk: nothing under --out, the input unchanged
        raise CommandFailedError(f"{exc}; nothing was written to --out and the input is "
                                 "unchanged", EXIT_WRITE_FAILED) from None
    print(report.summary())
    return 0 if report.messages else 1


def build_recover(sub: Any) -> None:
    """Add ``tlp recover`` to the sub-parsers ``sub``."""
    p = sub.add_parser(
        "recover", help="salvage an unfinished or damaged recording",
        formatter_class=HelpFormatter,
        description="Salvage an MCAP recording that was not finished (its process was "
                    "killed) or is damaged: keep every complete chunk whose CRC checks and "
                    "write a complete, indexed file (an existing one only with --force). "
                    "The input is only read, and never named as the output.",
    )
    p.add_argument("input", help="the damaged .mcap file")
    p.add_argument("--out", "-o", "--output", dest="out", required=True, metavar="OUT.mcap",
                   help="the salvaged .mcap file to write (not the input)")
    p.add_argument("--force", action="store_true", help="overwrite an existing --out file")
    p.set_defaults(func=run_recover, _parser=p)
