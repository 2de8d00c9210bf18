"""Checks of the inputs of ``tlp train`` and ``tlp evaluate``, run before anything is created.

Each raises a :class:`ValueError` (:class:`tlp_env.base.validation.ValidationError`) whose one-line
message names the flag and what it accepts; the command line calls them right after parsing
and before any output directory, model or environment exists:

==========================  ==================================================================
:func:`parse_algo_kwargs`   ``--algo-kwarg KEY=VALUE`` items -> checked dict of SB3 keywords
:func:`check_train_out`     ``--out`` of training: not a file, not a used directory (or force)
:func:`parse_env_kwargs`    ``--env-kwargs JSON`` -> dict of ``TLPEnv`` keyword arguments
:func:`check_env_kwargs`    the same check of a dict (e.g. merged with the model's run.json)
:func:`env_settings`        that check, returning the env's settings (no env is built)
:func:`check_output_file`   ``--json FILE``: a file that can be written (:mod:`tlp_env.base.paths`)
:func:`check_output_dir`    ``--record DIR`` / ``--plots DIR``: a directory that exists or
                            can be created (:mod:`tlp_env.base.paths`)
:func:`check_residual`      ``--residual NAME``: a deployable controller
==========================  ==================================================================

This module imports the standard library and :mod:`tlp_env` (the env's signature).
"""

from __future__ import annotations

import inspect
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from tlp_env.base.paths import check_output_dir, check_output_file
from tlp_env.base.validation import ValidationError, parse_value
from tlp_env.env import TLPEnv

from .env_ids import DEFAULT_ENV_ID

__all__ = [
    "ENV_KWARGS",
    "check_env_kwarg_names",
    "check_env_kwargs",
    "check_output_dir",
    "check_output_file",
    "check_residual",
    "check_train_out",
    "env_settings",
    "parse_algo_kwargs",
    "parse_env_kwargs",
    "parse_value",
]

# The keyword arguments of TLPEnv that --env-kwargs may set: its signature, less those the
# evaluation sets itself (``actuation``: the two ids lock or free the tensioner;
# ``render_mode``: it does not render) and ``config`` (a TLPConfig object, not JSON).
ENV_KWARGS: tuple[str, ...] = tuple(
    name for name, par in inspect.signature(TLPEnv.__init__).parameters.items()
    if par.kind is inspect.Parameter.KEYWORD_ONLY
    and name not in ("actuation", "render_mode", "config"))
"""Names ``--env-kwargs`` accepts (from ``tlp_env.env.TLPEnv.__init__``)."""


def parse_algo_kwargs(items: Sequence[str] | None, algo: str, *,
                      flag: str = "--algo-kwarg") -> dict[str, Any]:
    """``["learning_rate=1e-3", "batch_size=64"]`` -> ``{"learning_rate": 0.001, ...}``,
    checked against the constructor keywords of ``algo`` and their types and ranges.

    :param items: the ``KEY=VALUE`` strings (None: none).
    :param algo: ``"sac"``, ``"td3"`` or ``"ppo"`` (the algorithm being trained).
    :param flag: the flag's name in messages.
    :raises ValueError: one line naming ``flag``: an item without ``=`` or key, a key
        ``algo`` does not take, a value of the wrong type or range (``learning_rate=abc``).
    """
    from .config import check_algo_kwargs  # (pydantic: training only)

    out: dict[str, Any] = {}
    for item in items or ():
        key, sep, value = str(item).partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValidationError(flag, f"{flag} expects KEY=VALUE (e.g. learning_rate=1e-3), "
                                        f"got {item!r}")
        out[key] = parse_value(value.strip())
    check_algo_kwargs(algo, out, name=flag)
    return out


def check_train_out(out: str | os.PathLike[str], *, force: bool = False,
                    flag: str = "--out") -> Path:
    """Check the run directory of training before anything is written to it.

    :param out: the directory (created later by :func:`agents.training.train`).
    :param force: accept a directory that already holds files (the outputs of a previous
        run there are then replaced).
    :param flag: the flag's name in messages.
    :return: ``out`` as a :class:`~pathlib.Path`.
    :raises ValueError: ``out`` is a file; a non-empty directory without ``force``;
        not writable, or cannot be created.
    """
    p = check_output_dir(out, flag)
    if p.is_dir() and not force and any(p.iterdir()):
        raise ValidationError(flag, f"{flag} {str(p)!r} already holds files (a previous run?); "
                                    "choose a new directory or pass --force to replace it")
    return p


def check_env_kwargs(kwargs: Mapping[str, Any], *, flag: str = "--env-kwargs",
                     env_id: str = DEFAULT_ENV_ID) -> dict[str, Any]:
    """Check keyword arguments of the environment: known names and values the env accepts.

    :param kwargs: names of :data:`ENV_KWARGS` -> values (as decoded from JSON).
    :param flag: the flag's name in messages.
    :param env_id: the id they are for (its defaults complete them).
    :return: a copy as a dict.
    :raises ValueError: one line naming ``flag``: not a mapping, an unknown name, or a
        value the env refuses (:func:`env_settings`).
    """
    env_settings(env_id, kwargs, flag=flag)
    return dict(kwargs)


def check_env_kwarg_names(kwargs: Any, *, flag: str = "--env-kwargs") -> dict[str, Any]:
    """``kwargs`` as a dict if it is a mapping of names of :data:`ENV_KWARGS` (the values
    are checked by :func:`env_settings`, once, with the rest of the env's arguments).

    :raises ValueError: one line naming ``flag``: not a mapping, or an unknown name.
    """
    if not isinstance(kwargs, Mapping):
        raise ValidationError(flag, f"{flag} must be a JSON object of the env's keyword "
                                    f"arguments {list(ENV_KWARGS)}, got {type(kwargs).__name__}")
    unknown = sorted(set(kwargs) - set(ENV_KWARGS))
    if unknown:
        raise ValidationError(flag, f"{flag} has unknown key(s) {unknown}; the env's keyword "
                                    f"arguments are {list(ENV_KWARGS)}")
    return dict(kwargs)


def env_settings(env_id: str, kwargs: Mapping[str, Any], *, flag: str = "--env-kwargs") -> Any:
    """The settings of ``gymnasium.make(env_id, **kwargs)`` (:func:`tlp_env.env.settings_of`:
    the values checked, no environment built), after :func:`check_env_kwarg_names`.

    :raises ValueError: one line naming ``flag`` and the value the env refuses.
    """
    from tlp_env.env import settings_of

    kwargs = check_env_kwarg_names(kwargs, flag=flag)
    try:
        return settings_of(env_id, kwargs)
    except (TypeError, ValueError) as exc:
        raise ValidationError(flag, f"{flag}: {str(exc).splitlines()[0]}") from None


def parse_env_kwargs(text: str | None, *, flag: str = "--env-kwargs",
                     values: bool = True) -> dict[str, Any]:
    """``'{"episode_seconds": 60}'`` -> ``{"episode_seconds": 60}``, checked
    (:func:`check_env_kwargs`; ``values=False``: the names only, for a caller that checks
    the values with the rest of the env's arguments); None or ``""`` -> ``{}``.

    :raises ValueError: one line naming ``flag``: invalid JSON, not an object
        (``'[1, 2]'``), unknown keys (``'{"foo": 1}'``) or values the env refuses.
    """
    if text is None or not str(text).strip():
        return {}
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValidationError(flag, f"{flag} must be a JSON object such as "
                                    f"'{{\"episode_seconds\": 60}}': {exc}") from None
    return check_env_kwargs(data, flag=flag) if values else check_env_kwarg_names(data,
                                                                                   flag=flag)


def check_residual(name: str, *, flag: str = "--residual") -> str:
    """``name`` if it names a deployable controller (:func:`agents.policy_sets.controller_names`).

    :raises ValueError: one line naming ``flag`` and the names.
    """
    from .policy_sets import controller_names

    names = controller_names()
    if name not in names:
        raise ValidationError(flag, f"{flag} must be one of {list(names)}, got {name!r}")
    return name
