"""One step of any environment as the fields of a ``tlp_env.telemetry.Step``
(:func:`step_fields`: what the recorder writes and what re-simulation compares), and the
JSON-safe values of the episode metadata (:func:`json_safe`, :func:`package_versions`).
"""

from __future__ import annotations

import json
import operator
import platform
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from . import schemas

__all__ = [
    "OTHER_KEYS",
    "SCALAR_KEYS",
    "StepEncoder",
    "dumps_json",
    "flat_numbers",
    "is_number",
    "json_safe",
    "package_versions",
    "step_fields",
    "step_message",
]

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
    fields = _step_result(tel["time"], tel.get("failure"), step, episode, action, observation,
                          reward, terminated, truncated, action_space, observation_space)
    keys = tuple(tel)
    plan = _PLANS.get(keys) or _plan(keys)
    for key in plan[0]:
        fields[key] = float(tel[key])
    for key in plan[1]:
        fields[key] = bool(tel[key])
    terms = {key: float(v) for key in plan[2] if isinstance(v := tel[key], _NUMBERS)}
    extra = {key: float(v) for key in plan[3] if isinstance(v := tel[key], _NUMBERS)}
    _applied(fields, tel.get("action"))
    if info:
        _info_extra(info, map(tel.get, info), extra)
    fields["reward_terms"] = terms
    fields["extra"] = extra
    return fields


def _step_result(time: Any, failure: Any, step: int, episode: int, action: Any,
                 observation: Any, reward: float, terminated: bool, truncated: bool,
                 action_space: gym.Space | None, observation_space: gym.Space | None
                 ) -> dict[str, Any]:
    """The ``Step`` fields that come from ``step()`` and the episode, with the time [s] and
    the failure (None or "" for none) of the telemetry."""
    return {"time": float(time), "step": int(step), "episode": int(episode),
            "reward": float(reward), "terminated": bool(terminated),
            "truncated": bool(truncated), "failure": str(failure or ""),
            "action": flat_numbers(action, action_space),
            "observation": flat_numbers(observation, observation_space)}


def _message(fields: Mapping[str, Any], terms: Mapping[str, float],
             extra: Mapping[str, float]) -> Any:
    """A ``tlp_env.telemetry.Step`` of its scalar ``fields`` and its two maps (filled entry by
    entry: protobuf's map keyword arguments go through a slow generic ``update``)."""
    msg = schemas.Step(**fields)
    for target, entries in ((msg.reward_terms, terms), (msg.extra, extra)):
        for key, value in entries.items():
            target[key] = value
    return msg


def _applied(fields: dict[str, Any], applied: Any) -> None:
    """``action_applied``: the action the environment applied, if it is one number."""
    if isinstance(applied, _NUMBERS):
        fields["action_applied"] = float(applied)
    elif applied is not None:
        a = np.asarray(applied, dtype=float).ravel()
        if a.size == 1:
            fields["action_applied"] = float(a[0])


def _info_extra(info: Mapping[str, Any], known: Iterable[Any],
                extra: dict[str, float]) -> None:
    """Add to ``extra`` the number entries of ``info`` that the telemetry does not already
    hold with the same value (``known``: the telemetry's value of each key of ``info``, in
    its order; None where it has none)."""
    for (key, value), have in zip(info.items(), known, strict=True):
        if type(value) is not float:
            if not isinstance(value, _NUMBERS):
                continue
            value = float(value)
        if have is not None and isinstance(have, _NUMBERS):
            have = float(have)
            if have == value or (value != value and have != have):
                continue  # (equal, or both NaN)
        extra["info." + key] = value


def _getter(indices: list[int]) -> Callable[[tuple[Any, ...]], tuple[Any, ...]]:
    """``values -> tuple(values[i] for i in indices)`` (``operator.itemgetter``, which
    returns a bare item for one index)."""
    if len(indices) == 1:
        i = indices[0]
        return lambda values: (values[i],)
    return operator.itemgetter(*indices) if indices else (lambda values: ())


class StepEncoder:
    """Serialized ``Step`` messages straight from ``telemetry_scalars()`` (an environment
    whose telemetry scalars have the fixed keys ``keys``, as ``TLPEnv``'s
    ``TELEMETRY_SCALARS``): the bytes of ``step_message(step_fields(telemetry, ...))``
    without the two dicts in between, for a recorder's every step (``tests/test_telemetry.py``
    compares the two).

    Parameters
    ----------
    keys : tuple of str
        The keys of the values given to :meth:`encode`, in their order; they must
        include ``time``.
    array_keys : tuple of str
        Telemetry keys with array values that the values do not hold (the tendon arrays):
        an ``info`` entry of that name is never a duplicate.
    """

    def __init__(self, keys: tuple[str, ...], array_keys: tuple[str, ...] = ()) -> None:
        scalars, flags, terms, extra = _plan(tuple(keys) + tuple(array_keys))
        at = {key: i for i, key in enumerate(keys)}
        self._names = (scalars, flags, terms, extra)
        self._pick = tuple(_getter([at[k] for k in names]) for names in self._names)
        self._time, self._failure, self._action = at["time"], at.get("failure"), at.get("action")
        # an info key's telemetry value: values[at[key]]; then None (no such key) and, for an
        # array key, a value that is not a number (so never a duplicate)
        self._at = {**at, **{k: len(keys) + 1 for k in array_keys}}
        self._missing, self._tail = len(keys), (None, "array")
        self._info_getters: dict[tuple[str, ...], Callable[[tuple[Any, ...]], tuple[Any, ...]]] = {}

    def encode(self, values: tuple[Any, ...], *, step: int, episode: int, action: Any,
               observation: Any, reward: float, terminated: bool, truncated: bool,
               info: Mapping[str, Any] | None, action_space: gym.Space | None = None,
               observation_space: gym.Space | None = None) -> tuple[bytes, dict[str, Any]]:
        """The serialized ``Step`` of one step and its scalar fields (as
        :func:`step_fields`, without ``reward_terms`` and ``extra``); the arguments are
        those of :func:`step_fields`, with ``values`` in place of the telemetry."""
        scalars, flags, terms, extra = self._names
        p_scalars, p_flags, p_terms, p_extra = self._pick
        failure = values[self._failure] if self._failure is not None else None
        fields = _step_result(values[self._time], failure, step, episode, action, observation,
                              reward, terminated, truncated, action_space, observation_space)
        fields.update(zip(scalars, map(float, p_scalars(values)), strict=True))
        fields.update(zip(flags, map(bool, p_flags(values)), strict=True))
        term_map = {k: float(v) for k, v in zip(terms, p_terms(values), strict=True)
                    if isinstance(v, _NUMBERS)}
        extra_map = {k: float(v) for k, v in zip(extra, p_extra(values), strict=True)
                     if isinstance(v, _NUMBERS)}
        if self._action is not None:
            _applied(fields, values[self._action])
        if info:
            keys = tuple(info)
            getter = self._info_getters.get(keys)
            if getter is None:
                getter = _getter([self._at.get(k, self._missing) for k in keys])
                if len(self._info_getters) < 8:  # (one key set per environment, as a rule)
                    self._info_getters[keys] = getter
            _info_extra(info, getter(values + self._tail), extra_map)
        return _message(fields, term_map, extra_map).SerializeToString(), fields


def step_message(fields: Mapping[str, Any]) -> Any:
    """A ``tlp_env.telemetry.Step`` of :func:`step_fields`."""
    kwargs = dict(fields)
    terms, extra = kwargs.pop("reward_terms", {}), kwargs.pop("extra", {})
    return _message(kwargs, terms, extra)
