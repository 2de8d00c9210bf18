"""One step of any environment as the fields of a ``tlp_env.telemetry.Step``
(:func:`step_fields`: what the recorder writes and what re-simulation compares), and the
JSON-safe values of the episode metadata (:func:`json_safe`, :func:`package_versions`).
"""

from __future__ import annotations

import json
import platform
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from . import schemas

__all__ = ["OTHER_KEYS", "SCALAR_KEYS", "dumps_json", "flat_numbers", "is_number", "json_safe",
           "package_versions", "step_fields", "step_message"]

#: Telemetry keys with their own scalar ``Step`` field (in field order).
SCALAR_KEYS = (*(s.name for s in schemas.QUANTITY_FIELDS), "cost")
#: Telemetry keys that are not copied into ``extra`` (arrays, the sea state).
OTHER_KEYS = frozenset({"time", "action", "failure", "sea_state", "tendon_x", "tendon_y",
                        "tendon_velocity", "tendon_tension"})
_SCALARS = frozenset(SCALAR_KEYS)
_FLAGS = frozenset({"keel_dry", "deck_wet"})
#: Keys that never go to ``extra``: the above and the fields filled from ``step()``.
_NOT_EXTRA = OTHER_KEYS | {"step", "episode", "reward", "terminated", "truncated",
                           "observation", "action_applied"}
_NUMBERS = (bool, int, float, np.bool_, np.integer, np.floating)
#: Telemetry key tuple -> (scalar fields, flags, reward terms, candidates for ``extra``).
_PLANS: dict[tuple[str, ...], tuple[tuple[str, ...], ...]] = {}


def _plan(keys: tuple[str, ...]) -> tuple[tuple[str, ...], ...]:
    """Where each telemetry key goes in a ``Step`` (computed once per key set)."""
    scalars = tuple(k for k in keys if k in _SCALARS and k not in _FLAGS)
    flags = tuple(k for k in keys if k in _FLAGS)
    rest = [k for k in keys if k not in _SCALARS and k not in _NOT_EXTRA]
    plan = (scalars, flags, tuple(k for k in rest if k.startswith("reward_")),
            tuple(k for k in rest if not k.startswith("reward_")))
    if len(_PLANS) < 64:  # (a few environments per process)
        _PLANS[keys] = plan
    return plan


def json_safe(obj: Any) -> Any:
    """``obj`` with numpy values, tuples, paths and dataclass-like objects (``to_dict``)
    turned into plain JSON types; anything else becomes its ``repr``."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, Mapping):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, set, frozenset)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    to_dict = getattr(obj, "to_dict", None)
    if callable(to_dict):
        return json_safe(to_dict())
    return repr(obj)


def dumps_json(obj: Any) -> str:
    """``obj`` as sorted JSON text (:func:`json_safe` first; NaN allowed)."""
    return json.dumps(json_safe(obj), sort_keys=True, allow_nan=True)


def package_versions() -> dict[str, str]:
    """Versions of Python, the platform and the packages that shape a recording."""
    from importlib import metadata

    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in ("tlp-env", "numpy", "scipy", "numba", "gymnasium", "mcap",
                 "mcap-protobuf-support", "protobuf", "foxglove-schemas-protobuf"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def flat_numbers(value: Any, space: gym.Space | None = None) -> list[float]:
    """An action or observation as a flat list of floats."""
    if value is None:
        return []
    if type(value) is np.ndarray and value.dtype.kind == "f":  # (the common case, fast)
        return value.ravel().tolist()
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        if space is None:
            raise ValueError(f"cannot record {type(value).__name__} values as numbers; give "
                             "the space so that gymnasium.spaces.flatten can be used") from None
        arr = np.asarray(gym.spaces.flatten(space, value), dtype=float)
    return arr.ravel().tolist()


def is_number(value: Any) -> bool:
    """A Python or numpy bool, int or float."""
    return isinstance(value, (bool, int, float, np.bool_, np.integer, np.floating))


def step_fields(telemetry: Mapping[str, Any], *, step: int, episode: int,
                action: Any = None, observation: Any = None, reward: float = 0.0,
                terminated: bool = False, truncated: bool = False,
                info: Mapping[str, Any] | None = None,
                action_space: gym.Space | None = None,
                observation_space: gym.Space | None = None) -> dict[str, Any]:
    """The ``tlp_env.telemetry.Step`` fields of one step (keyword arguments of
    :data:`logging_tools.schemas.Step`).

    Parameters
    ----------
    telemetry : Mapping
        ``env.unwrapped.telemetry()`` after the step (or the reset).
    step, episode : int
        Step index in the episode (0 after reset) and episode index.
    action, observation : optional
        The action given to ``step()`` and the observation it returned.
    reward, terminated, truncated, info :
        The rest of what ``step()`` returned.
    action_space, observation_space : gymnasium.Space, optional
        Used to flatten non-array actions and observations.
    """
    tel = telemetry
    fields: dict[str, Any] = {
        "time": float(tel["time"]),
        "step": int(step),
        "episode": int(episode),
        "reward": float(reward),
        "terminated": bool(terminated),
        "truncated": bool(truncated),
        "failure": str(tel.get("failure") or ""),
        "action": flat_numbers(action, action_space),
        "observation": flat_numbers(observation, observation_space),
    }
    keys = tuple(tel)
    plan = _PLANS.get(keys) or _plan(keys)
    for key in plan[0]:
        fields[key] = float(tel[key])
    for key in plan[1]:
        fields[key] = bool(tel[key])
    terms = {key: float(v) for key in plan[2] if isinstance(v := tel[key], _NUMBERS)}
    extra = {key: float(v) for key in plan[3] if isinstance(v := tel[key], _NUMBERS)}
    applied = tel.get("action")
    if isinstance(applied, _NUMBERS):
        fields["action_applied"] = float(applied)
    elif applied is not None:
        a = np.asarray(applied, dtype=float).ravel()
        if a.size == 1:
            fields["action_applied"] = float(a[0])
    if info:  # info entries that the telemetry does not already hold with the same value
        get = tel.get
        for key, value in info.items():
            if type(value) is not float:
                if not isinstance(value, _NUMBERS):
                    continue
                value = float(value)
            known = get(key)
            if known is not None and isinstance(known, _NUMBERS):
                known = float(known)
                if known == value or (value != value and known != known):
                    continue  # (equal, or both NaN)
            extra["info." + key] = value
    fields["reward_terms"] = terms
    fields["extra"] = extra
    return fields


def step_message(fields: Mapping[str, Any]) -> Any:
    """A ``tlp_env.telemetry.Step`` of :func:`step_fields` (the maps filled entry by entry:
    protobuf's map keyword arguments go through a slow generic ``update``)."""
    kwargs = dict(fields)
    terms, extra = kwargs.pop("reward_terms", {}), kwargs.pop("extra", {})
    msg = schemas.Step(**kwargs)
    for target, entries in ((msg.reward_terms, terms), (msg.extra, extra)):
        for key, value in entries.items():
            target[key] = value
    return msg
