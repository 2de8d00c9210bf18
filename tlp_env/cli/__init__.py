"""The ``tlp`` command line: the top layer of tlp-env (it imports downward, nothing imports
it).

One module per group of commands: :mod:`.simulate`, :mod:`.run` (``tlp run``), :mod:`.replay`
(``replay``, ``recover``), :mod:`.campaign`, :mod:`.agents` (``train``, ``evaluate``);
:mod:`.common`, :mod:`.summary` and :mod:`.errors` hold the shared flags, the summary table
and :class:`~.errors.UsageError`. ``tlp --help`` builds a parser from :data:`COMMANDS` and
imports no command module; ``tlp COMMAND --help`` imports that command's module, which
imports no numpy, scipy, numba, gymnasium, torch, pydantic, mcap or rerun at its top (the
bounds its help states come from light modules such as :mod:`agents.constants`): heavy
libraries load only when a command runs (``tests/test_imports.py``). Every user
mistake ends in one line ``tlp: error: ...`` on stderr and exit status 2, before any long
work and without leaving a partial output file; a missing optional extra says what to
install.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from typing import Any

from .. import __version__

__all__ = ["COMMANDS", "UsageError", "build_parser", "main"]

#: The sub-commands in the order of ``tlp --help``: name -> (module of :mod:`tlp_env.cli`,
#: the function in it that adds the parser, the one-line help that parser has;
#: ``tests/test_cli.py`` checks that the two help texts agree).
COMMANDS: dict[str, tuple[str, str, str]] = {
    "run": ("run", "build",
            "run one recorded episode (the main job) and print its response"),
    "simulate": ("simulate", "build", "simulate one sea state and print a summary"),
    "replay": ("replay", "build_replay",
               "view a recording in rerun (or save an .rrd; or re-simulate it)"),
    "recover": ("replay", "build_recover", "salvage an unfinished or damaged recording"),
    "campaign": ("campaign", "build", "run a Monte Carlo / grid campaign from a TOML spec"),
    "train": ("train", "build_train", "train a station-keeping agent (stable-baselines3)"),
    "evaluate": ("agents", "build_evaluate",
                 "compare passive, the classical controllers and an agent on held-out sea "
                 "states"),
}


def __getattr__(name: str) -> Any:
    if name == "UsageError":  # the one error type, from the module that defines it
        from .errors import UsageError

        return UsageError
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def build_parser(commands: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The ``tlp`` argument parser (imports nothing heavy).

    Parameters
    ----------
    commands : sequence of str, optional
        The sub-commands whose full parsers are built (default: all of them); the others
        are listed with their one-line help only, and building them imports no command
        module.
    """
    parser = argparse.ArgumentParser(
        prog="tlp",
        description="tlp-env: single-tendon tension leg platform simulator. All quantities "
                    "are SI (m, s, N, kg, rad); +y is the wave direction.",
    )
    parser.add_argument("--version", action="version", version=f"tlp-env {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    full = set(COMMANDS if commands is None else commands)
    for name, (module, builder, summary) in COMMANDS.items():
        if name in full:
            getattr(importlib.import_module(f".{module}", __name__), builder)(sub)
        else:
            sub.add_parser(name, help=summary)
    return parser


def _command(argv: Sequence[str]) -> list[str]:
    """The sub-command named in ``argv`` (the first argument that is not an option: ``tlp``
    itself has no option that takes a value), as a list of at most one name."""
    first = next((a for a in argv if not a.startswith("-")), None)
    return [first] if first in COMMANDS else []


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
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(_command(argv))
    args = parser.parse_args(argv)
    from .errors import UsageError, named_value_error
    from .extras import check_extras, missing_extra_message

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
