"""The ``tlp`` command line: the top layer of tlp-env.

It imports downward (the core of :mod:`tlp_env`, :mod:`logging_tools`, :mod:`agents`,
:mod:`tlp_env.campaign`) and nothing imports it. One module per group of commands:

* :mod:`.simulate` — ``tlp simulate``;
* :mod:`.run` — ``tlp run``, one recorded episode (the main job);
* :mod:`.replay` — ``tlp replay``, ``tlp recover``;
* :mod:`.campaign` — ``tlp campaign``;
* :mod:`.agents` — ``tlp train``, ``tlp evaluate``;
* :mod:`.common`, :mod:`.summary`, :mod:`.errors` — shared flags, the summary table, and
  the one error type (:class:`~.errors.UsageError`).

Building the parser imports nothing heavy: gymnasium, mcap, rerun, stable-baselines3,
torch, xarray and dask load when a command runs. Every user mistake ends in one line
``tlp: error: ...`` on stderr and exit status 2, before any long work and without leaving
a partial output file; a missing optional extra says what to install.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from typing import Any

from .. import __version__
from . import agents, campaign, replay, run, simulate
from .errors import UsageError, named_value_error
from .extras import check_extras, missing_extra_message

__all__ = ["COMMANDS", "UsageError", "build_parser", "main"]

#: sub-command builders, in the order of ``tlp --help``: each adds its parser.
COMMANDS: dict[str, Callable[[Any], None]] = {
    "run": run.build,
    "simulate": simulate.build,
    "replay": replay.build_replay,
    "recover": replay.build_recover,
    "campaign": campaign.build,
    "train": agents.build_train,
    "evaluate": agents.build_evaluate,
}


def build_parser() -> argparse.ArgumentParser:
    """The ``tlp`` argument parser with every sub-command (imports nothing heavy)."""
    parser = argparse.ArgumentParser(
        prog="tlp",
        description="tlp-env: single-tendon tension leg platform simulator. All quantities "
                    "are SI (m, s, N, kg, rad); +y is the wave direction.",
    )
    parser.add_argument("--version", action="version", version=f"tlp-env {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for build in COMMANDS.values():
        build(sub)
    return parser


def _error(message: str) -> int:
    lines = message.strip().splitlines() or ["unknown error"]
    print(f"tlp: error: {lines[0]}", file=sys.stderr)
    return 2


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``tlp`` command.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: 0 on success, 2 for a user mistake (one line on stderr), others
        as each command documents (3: ``tlp simulate`` stopped early, ``tlp campaign``
        had failed runs).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        check_extras(args)  # every optional package it needs, before any work
        return int(args.func(args) or 0)
    except UsageError as exc:
        return _error(str(exc))
    except ImportError as exc:  # a missing optional extra
        message = missing_extra_message(exc, args.command)
        if message is None:
            raise
        return _error(message)
    except ValueError as exc:  # the library's validation: names the field
        return _error(named_value_error(exc, args))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
