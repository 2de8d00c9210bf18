"""User mistakes of the ``tlp`` commands: one exception, one wording, one line.

Every command turns a bad input into :class:`UsageError`; :func:`tlp_env.cli.main` prints it
as ``tlp: error: ...`` and exits with status 2. This module also translates the
simulator's failures on extreme inputs (no static equilibrium, an arithmetic overflow, a
singular matrix) into a line that names the flags the user gave.
"""

from __future__ import annotations

import argparse
import functools
import re
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager

from ..base.files import WriteError
from ..base.validation import ValidationError

__all__ = [
    "EXIT_INTERRUPTED",
    "EXIT_WRITE_FAILED",
    "LOAD_FLAGS",
    "CommandFailedError",
    "UsageError",
    "flag_of_field",
    "given_flags",
    "one_line_failures",
    "simulator_errors",
]


class UsageError(Exception):
    """A mistake in the command line: printed as one line ``tlp: error: ...``, status 2.

    Parameters
    ----------
    message : str
        One line that names the flag or input and says what is allowed.
    """


#: Exit status of a command stopped by Ctrl-C (SIGINT): 128 + 2, as a shell reports it.
EXIT_INTERRUPTED = 130

#: Exit status of a command that could not write a result: a full disk, a file-size limit,
#: a read-only file system, a quota (:class:`tlp_env.base.files.WriteError`).
EXIT_WRITE_FAILED = 4


class CommandFailedError(Exception):
    """A command that stops with one line on stderr and a stated exit status.

    Parameters
    ----------
    message : str
        The line (after ``tlp: error: `` or ``tlp: interrupted: ``).
    status : int
        The exit status (:data:`EXIT_WRITE_FAILED`, :data:`EXIT_INTERRUPTED`).
    """

    def __init__(self, message: str, status: int) -> None:
        super().__init__(message)
        self.status = status


def one_line_failures(kept: Callable[[argparse.Namespace], str] | None = None
                      ) -> Callable[[Callable[[argparse.Namespace], int]],
                                    Callable[[argparse.Namespace], int]]:
    """Decorate a command: Ctrl-C and a failed write end in one line, never a traceback.

    * ``KeyboardInterrupt``: ``tlp: interrupted: <what was kept>``, status
      :data:`EXIT_INTERRUPTED` (130);
    * :class:`~tlp_env.base.files.WriteError` (full disk, file-size limit, read-only, quota, a
      link refused): ``tlp: error: cannot write PATH: REASON; <what was kept>``, status
      :data:`EXIT_WRITE_FAILED` (4);
    * :class:`CommandFailedError`: its line and status (the command's own account of what
      it kept and how to resume).

    Parameters
    ----------
    kept : callable, optional
        ``kept(args)``: what the command keeps when stopped and how to resume (default:
        "nothing was written under a result's name").
    """
    def decorate(func: Callable[[argparse.Namespace], int]
                 ) -> Callable[[argparse.Namespace], int]:
        @functools.wraps(func)
        def wrapper(args: argparse.Namespace) -> int:
            note = ""
            try:
                return func(args)
            except CommandFailedError as exc:
                word = "interrupted" if exc.status == EXIT_INTERRUPTED else "error"
                print(f"tlp: {word}: {_one_line(exc)}", file=sys.stderr)
                return exc.status
            except KeyboardInterrupt:
                note = kept(args) if kept is not None else ""
                print(f"tlp: interrupted: {note or _NOTHING_KEPT}", file=sys.stderr)
                return EXIT_INTERRUPTED
            except WriteError as exc:
                note = kept(args) if kept is not None else ""
                print(f"tlp: error: {exc}; {note or _NOTHING_KEPT}", file=sys.stderr)
                return EXIT_WRITE_FAILED
        return wrapper
    return decorate


_NOTHING_KEPT = "nothing was left under a result's name"


#: SeaState field -> the flag that sets it (tlp_env.cli.common.add_sea_state_arguments; read
#: by sea_state_from_args).
SEA_FLAGS = {"hs": "--hs", "tp": "--tp", "spectrum": "--spectrum", "gamma": "--gamma",
             "n_components": "--components", "cutoff": "--cutoff",
             "current_tidal": "--current", "current_wind": "--current-wind",
             "current_profile": "--profile", "wind_speed": "--wind", "seed": "--seed",
             "wind_spectrum": "--wind-spectrum", "current_std": "--current-std",
             "current_timescale": "--current-timescale", "current_ramp_to": "--eddy-to",
             "current_ramp_start": "--eddy-start",
             "current_ramp_duration": "--eddy-duration"}

#: Arguments of simulate() and of the env -> the flag that sets them.
ARGUMENT_FLAGS = {"duration": "--duration", "output_dt": "--output-dt",
                  "tendon_loads": "--loads", "initial_surge": "--initial-surge",
                  "start": "--start"}

_CONFIG_GROUPS = ("tendon", "hull", "site", "hydro", "numerics")
_FIELD = re.compile(r"^([A-Za-z_][\w]*(?:\.[A-Za-z_]\w*)*)\b")
_SEA_FIELD = re.compile(r"\b(SeaState\.[A-Za-z_]\w*)")


def flag_of_field(field: str) -> str | None:
    """The flag that sets a field named in a library message, or None.

    ``"SeaState.tp"`` -> ``"--tp"``; ``"hydro.cd"`` -> ``"--set hydro.cd"``;
    ``"duration"`` -> ``"--duration"``.
    """
    if field.startswith("SeaState."):
        return SEA_FLAGS.get(field.split(".", 1)[1])
    if field.split(".")[0] in _CONFIG_GROUPS and "." in field:
        return f"--set {field}"
    return ARGUMENT_FLAGS.get(field)


def given_flags(args: argparse.Namespace, dests: Iterable[str] | None = None) -> str:
    """The flags the user changed from their defaults, as typed (``"--tp 1e300 --set a=1"``).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of a sub-command whose parser is stored in ``args._parser``.
    dests : iterable of str, optional
        Only these destinations (default: all).
    """
    parser = getattr(args, "_parser", None)
    if parser is None:
        return ""
    wanted = None if dests is None else set(dests)
    words = []
    for action in parser._actions:
        if not action.option_strings or action.dest in ("help", "_parser"):
            continue
        if wanted is not None and action.dest not in wanted:
            continue
        value = getattr(args, action.dest, None)
        if value == action.default or value is None:
            continue
        flag = next((o for o in action.option_strings if o.startswith("--")),
                    action.option_strings[0])
        if isinstance(value, list):
            words += [f"{flag} {v}" for v in value]
        elif isinstance(value, bool):
            words.append(flag if value else f"--no-{flag[2:]}")
        else:
            words.append(f"{flag} {value:g}" if isinstance(value, float) else f"{flag} {value}")
    return " ".join(words)


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0]


def named_value_error(exc: ValueError, args: argparse.Namespace) -> str:
    """The line for a library ``ValueError``: the flag of the field it names first."""
    text = _one_line(exc)
    field = exc.field if isinstance(exc, ValidationError) else None
    if field is not None and field.startswith("-") and text.startswith(field):
        return text  # a check of the command line's own (tlp_env.base.paths, agents.validation)
    if field is None:
        match = _FIELD.match(text) or _SEA_FIELD.search(text)
        field = match.group(1) if match else None
        if field is not None and flag_of_field(field) is None:
            sea = _SEA_FIELD.search(text)  # e.g. "options['sea_state']: SeaState.tp ..."
            field = sea.group(1) if sea else field
    flag = flag_of_field(field) if field else None
    if flag is not None:
        return f"{flag}: {text}"
    inputs = given_flags(args)
    return f"{text} (with {inputs})" if inputs else text


#: Flags of the mean loads (current and wind) that the static equilibrium must hold.
LOAD_FLAGS = ("current", "current_wind", "wind", "profile", "eddy_to", "set", "preset")


@contextmanager
def simulator_errors(args: argparse.Namespace) -> Iterator[None]:
    """Turn the simulator's failures on extreme inputs into :class:`UsageError`.

    ``ValueError`` (validation, ``numpy.linalg.LinAlgError``) names its field's flag;
    no static equilibrium (:class:`tlp_env.EquilibriumError`) says the current and wind
    are beyond what the platform holds; ``ZeroDivisionError``/``OverflowError`` name the
    flags given.
    """
    import numpy as np  # what the command imports anyway; not at module level (tlp --help)

    from ..physics.statics import EquilibriumError

    try:
        yield
    except UsageError:
        raise
    except EquilibriumError as exc:
        loads = given_flags(args, LOAD_FLAGS) or "the default current and wind"
        # the error's text already says the loads are beyond what the platform can hold
        raise UsageError(f"the mean loads of {loads}: {_one_line(exc)}") from None
    except np.linalg.LinAlgError as exc:
        raise UsageError(f"the model cannot be solved for these inputs "
                         f"({given_flags(args) or 'the defaults'}): {_one_line(exc)}; "
                         "check the --set values") from None
    except ValueError as exc:
        raise UsageError(named_value_error(exc, args)) from None
    except ArithmeticError as exc:
        raise UsageError(f"these inputs are out of the range the simulator can compute "
                         f"({given_flags(args) or 'the defaults'}): {type(exc).__name__}: "
                         f"{_one_line(exc)}") from None

