"""Re-running a recorded episode from its metadata and logged actions
(``tlp replay --resimulate rec.mcap``): :func:`resimulate`.

The environment is rebuilt from the metadata by :func:`make_env_from_metadata`, which
builds only the environments of tlp_env (``TLPEnv.from_episode_metadata`` for the entry
point ``tlp_env.env:TLPEnv``, or a ``tlp_env/...`` Gymnasium id) in the recorded time limit:
a recording is data, and nothing it names is imported or called. The environment is reset
with the recorded seed and sea state, ``reset(seed=seed, options={"sea_state":
sea_state})``, and stepped with the recorded actions. Every recorded field is compared with
the new run; for the deterministic physics of tlp-env the largest deviation is exactly
zero. Other environments: ``resimulate(path, env_factory=...)``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from tlp_env import TLPConfig, TLPEnv
from tlp_env.base.validation import check_int, is_integer

from . import schemas
from .fields import step_fields
from .reader import Columns, read_recording

__all__ = ["REPRODUCE_RTOL", "TRUSTED_ENTRY_POINTS", "TRUSTED_ID_PREFIX", "ResimulationReport",
           "make_env_from_metadata", "resimulate"]

_SKIP = frozenset({"episode", "step"})

#: Largest deviation of a re-simulation from its recording, relative to the largest
#: magnitude of the field in the recording, that still counts as reproduced. On the machine
#: that recorded it a re-simulation is bit for bit identical; on another x86-64 CPU numba's
#: code generation for the host and numpy's SIMD transcendental functions may round the last
#: bit differently, and the dynamics carry such differences along: measured 4e-15 after 200
#: steps with another CPU target emulated (``NUMBA_CPU_NAME=generic`` and
#: ``NPY_DISABLE_CPU_FEATURES``), 3e-12 over a 600-s episode on another machine. 1e-8 leaves
#: three orders of magnitude above that, and a physical change (a parameter changed in its
#: eighth digit) is still reported as DIFFERENT.
REPRODUCE_RTOL = 1e-8


@dataclass
class ResimulationReport:
    """How a re-simulation compares with its recording.

    Attributes
    ----------
    path : str
        The recording.
    steps : int
        Steps re-simulated (the recorded number unless the new run ended earlier).
    recorded_steps : int
        Steps in the recording.
    deviations : dict
        Field -> largest absolute difference (telemetry fields by name, tendon fields as
        ``tendon.x`` ...; booleans and strings count 1.0 for any mismatch).
    max_deviation : float
        The largest of ``deviations`` (0.0: identical).
    worst : str
        The field of ``max_deviation``.
    notes : list of str
        Anything else that differed (episode length, missing fields).
    relative : dict
        Field -> ``deviations[field]`` over the field's largest recorded magnitude (1 for
        booleans and strings that differ).
    max_relative : float
        The largest of ``relative``.
    gap : str
        The first gap of a salvaged recording with missing steps ("" if none): the
        comparison stops there.
    """

    path: str
    steps: int
    recorded_steps: int
    deviations: dict[str, float] = field(default_factory=dict)
    max_deviation: float = 0.0
    worst: str = ""
    notes: list[str] = field(default_factory=list)
    relative: dict[str, float] = field(default_factory=dict)
    max_relative: float = 0.0
    gap: str = ""

    @property
    def identical(self) -> bool:
        """Every recorded value compared was reproduced exactly (over the whole episode, or
        up to the first gap of a salvaged recording: see ``gap``)."""
        return self.max_deviation == 0.0 and not self.notes

    @property
    def reproduced(self) -> bool:
        """Identical, or within :data:`REPRODUCE_RTOL` of every field (another CPU's
        rounding), over the part compared."""
        return self.identical or (not self.notes and self.max_relative <= REPRODUCE_RTOL)

    def summary(self) -> str:
        """Human-readable lines: the verdict and the largest deviations."""
        if self.identical:
            verdict = "identical"
        elif self.reproduced:
            verdict = (f"reproduced within the tolerance (largest relative deviation "
                       f"{self.max_relative:.3g} <= {REPRODUCE_RTOL:g}: floating-point "
                       "rounding of another CPU)")
        else:
            verdict = "DIFFERENT"
        part = " (up to the first gap)" if self.gap else ""
        lines = [f"re-simulated {self.steps} of {self.recorded_steps} steps of {self.path}"
                 f"{part}: {verdict}; largest deviation {self.max_deviation:.6g}"
                 + (f" ({self.worst})" if self.worst else "")]
        worst = sorted(self.deviations.items(), key=lambda kv: -kv[1])[:8]
        lines += [f"  {name:<24} {dev:.6g}" for name, dev in worst if dev > 0.0]
        lines += [f"  note: {n}" for n in self.notes]
        if self.gap:
            lines.append(f"  gap: {self.gap}")
        return "\n".join(lines)


#: ``env_entry_point`` values that re-simulation accepts (the recorder writes
#: ``module:qualname`` of the unwrapped environment); each maps to a class imported here,
#: never to anything named by the file.
TRUSTED_ENTRY_POINTS = ("tlp_env.env:TLPEnv", f"{TLPEnv.__module__}:{TLPEnv.__qualname__}")
#: The prefix of the Gymnasium ids that re-simulation accepts.
TRUSTED_ID_PREFIX = "tlp_env/"


def _refuse(field: str, value: Any, why: str) -> ValueError:
    return ValueError(f"cannot rebuild the recorded environment: the recording's {field} "
                      f"{value!r} {why}; re-simulation builds only environments of tlp_env "
                      f"(env_entry_point one of {list(TRUSTED_ENTRY_POINTS)}, or a registered "
                      f"env_id starting with {TRUSTED_ID_PREFIX!r}); from Python, pass "
                      "resimulate(path, env_factory=...)")


def _trusted_id(env_id: Any) -> str:
    """``env_id`` if it is a Gymnasium id registered by tlp_env (its entry point inside the
    ``tlp_env`` package), else a ValueError."""
    if not isinstance(env_id, str) or not env_id.startswith(TRUSTED_ID_PREFIX):
        raise _refuse("env_id", env_id, f"does not start with {TRUSTED_ID_PREFIX!r}")
    spec = gym.registry.get(env_id)
    if spec is None:
        raise _refuse("env_id", env_id, "is not registered")
    entry = spec.entry_point
    where = entry if isinstance(entry, str) else getattr(entry, "__module__", "") or ""
    if not (where == "tlp_env" or where.startswith(("tlp_env.", "tlp_env:"))):
        raise _refuse("env_id", env_id, f"is registered with an entry point outside tlp_env "
                      f"({entry!r})")
    return env_id


def _time_limit(metadata: Mapping[str, Any], base: gym.Env) -> int | None:
    """The recorded time limit [steps]: ``max_episode_steps`` of the metadata (None: the
    recorded environment had none); without that entry, the environment's own limit
    (``round(episode_seconds / control_dt)`` for ``TLPEnv``) if it was made by
    ``gymnasium.make`` (it has an ``env_id``), else none."""
    if "max_episode_steps" in metadata:
        steps = metadata["max_episode_steps"]
        return None if steps is None else check_int("max_episode_steps", steps, lo=1)
    own = getattr(base, "max_episode_steps", None)
    if metadata.get("env_id") is None or not is_integer(own) or own < 1:
        return None
    return int(own)


def make_env_from_metadata(metadata: Mapping[str, Any]) -> gym.Env:
    """The recorded environment, rebuilt from the episode metadata, in its recorded time limit.

    Recordings are data: no metadata field is ever imported or called. Only the
    environments of tlp_env are built: ``env_entry_point`` one of
    :data:`TRUSTED_ENTRY_POINTS` (``TLPEnv`` with the recorded configuration), or, without
    one, a Gymnasium ``env_id`` registered by tlp_env (:func:`_trusted_id`). The time limit
    is :func:`_time_limit`'s, so that the last step is truncated as it was.

    Parameters
    ----------
    metadata : Mapping
        ``Recording.metadata`` (the ``tlp_env.episode`` record).

    Returns
    -------
    gymnasium.Env
        ``TimeLimit(env)`` (the bare environment if the recorded one had no time limit),
        rendering off.

    Raises
    ------
    ValueError
        The metadata names another environment (the message names the field and value),
        or its ``env_kwargs``/``config``/``max_episode_steps`` are invalid.
    """
    kwargs = metadata.get("env_kwargs") or {}
    if not isinstance(kwargs, Mapping) or not all(isinstance(k, str) for k in kwargs):
        raise ValueError(f"cannot rebuild the recorded environment: env_kwargs must be a "
                         f"mapping of names, got {type(kwargs).__name__}")
    kwargs = {**kwargs, "render_mode": None}
    entry = metadata.get("env_entry_point")
    if entry is not None:
        if entry not in TRUSTED_ENTRY_POINTS:
            raise _refuse("env_entry_point", entry, "is not an environment of tlp_env")
        config = metadata.get("config")
        if not isinstance(config, Mapping):
            what = "no config" if config is None else f"a config that is not a JSON object " \
                f"({type(config).__name__}; damaged, or nested too deep)"
            raise ValueError(f"cannot rebuild the recorded environment: its metadata has "
                             f"{what}: the metadata field 'config' must be a mapping of "
                             "TLPConfig.to_dict()")
        try:
            cfg = TLPConfig.from_dict(dict(config))
        except (ValueError, TypeError, KeyError, AttributeError) as exc:
            raise _metadata_error("config", exc) from None
        try:
            base: gym.Env = TLPEnv(config=cfg, **kwargs)
        except TypeError as exc:  # unknown keyword arguments
            raise ValueError(f"cannot rebuild the recorded environment: env_kwargs are not "
                             f"those of TLPEnv ({exc})") from exc
        except ValueError as exc:
            raise _metadata_error("env_kwargs", exc) from None
    else:
        env_id = _trusted_id(metadata.get("env_id"))
        try:
            base = gym.make(env_id, **kwargs).unwrapped
        except TypeError as exc:
            raise ValueError(f"cannot rebuild the recorded environment: env_kwargs are not "
                             f"those of {env_id} ({exc})") from exc
    steps = _time_limit(metadata, base)
    return gym.wrappers.TimeLimit(base, max_episode_steps=steps) if steps else base


def _action(row: np.ndarray, metadata: Mapping[str, Any], space: gym.Space) -> Any:
    flat = row[~np.isnan(row)] if row.size else row
    if isinstance(space, gym.spaces.Box):
        shape = tuple(metadata.get("action_shape") or space.shape)
        dtype = np.dtype(metadata.get("action_dtype") or space.dtype)
        return flat.reshape(shape).astype(dtype)
    if isinstance(space, gym.spaces.Discrete):
        return int(flat[0])
    return gym.spaces.unflatten(space, flat)


def _deviation(a: np.ndarray, b: np.ndarray) -> float:
    if a.shape != b.shape:
        return math.inf
    if a.dtype == object or b.dtype == object or a.dtype == bool:
        return float(np.any(a != b))
    a = a.astype(float)
    b = b.astype(float)
    both_nan = np.isnan(a) & np.isnan(b)
    diff = np.where(both_nan, 0.0, np.abs(a - b))
    return float(np.max(diff)) if diff.size else 0.0


def _metadata_error(field: str, exc: Exception) -> ValueError:
    """A value read from the recording, blamed on its metadata field (not on a flag)."""
    text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return ValueError(f"cannot rebuild the recorded environment: the recording's metadata "
                      f"field {field!r} is invalid: {text}")


def _contiguous(steps: np.ndarray) -> tuple[int, str]:
    """The last step ``s`` such that every step ``1 .. s`` is recorded (the actions that
    re-simulation can replay), and a note naming the first gap ("" if none)."""
    present = set(steps.tolist())
    last = 0
    while last + 1 in present:
        last += 1
    later = steps[steps > last]
    if later.size == 0:
        return last, ""
    resume = int(later.min())
    missing = f"step {last + 1}" if resume == last + 2 else f"steps {last + 1} to {resume - 1}"
    return last, (f"{missing} missing from the recording (a dropped chunk): verified steps "
                  f"up to {last}, the first gap; {int(steps.max()) - last} later recorded "
                  "step(s) cannot be replayed without the missing actions")


def resimulate(path: str | os.PathLike[str], *,
               env_factory: Callable[[Mapping[str, Any]], gym.Env] | None = None
               ) -> ResimulationReport:
    """Re-run a recorded episode and compare it with the recording.

    A salvaged recording may lack steps (chunks dropped as damaged): the episode is then
    re-run and compared from its start up to the first missing step, and the report names
    the gap (``gap``); the verdict is that of the part compared.

    Parameters
    ----------
    path : str or Path
        A recording (finished or recovered).
    env_factory : callable, optional
        ``metadata -> env`` (default :func:`make_env_from_metadata`).

    Returns
    -------
    ResimulationReport

    Raises
    ------
    ValueError
        The recording holds no steps or no episode metadata, or a metadata field is
        invalid (the message names the field).
    """
    rec = read_recording(path)
    meta = rec.metadata
    if "seed" not in meta:
        raise ValueError(f"{path} has no episode metadata (seed, sea state): cannot re-simulate")
    if rec.message_counts.get("/tlp/telemetry", 0) == 0:
        raise ValueError(f"{path} holds no steps (an empty salvaged recording): nothing to "
                         "re-simulate")
    sea_state = meta.get("sea_state")
    if sea_state is not None and not isinstance(sea_state, Mapping):
        raise _metadata_error("sea_state", TypeError(f"not a JSON object but "
                                                     f"{type(sea_state).__name__}"))
    env = (env_factory or make_env_from_metadata)(meta)
    tel = rec.telemetry
    tendon = rec.tendon if "/tlp/tendon" in rec else {}
    recorded = tel["step"].astype(np.int64)
    last, gap = _contiguous(recorded)
    row_of = {int(s): i for i, s in enumerate(recorded)}
    options = {"sea_state": dict(sea_state)} if sea_state is not None else None
    base = env.unwrapped
    notes: list[str] = []
    try:
        try:
            obs, info = env.reset(seed=meta.get("seed"), options=options)
        except (ValueError, TypeError) as exc:
            raise _metadata_error("sea_state", exc) from None
        episode = int(tel["episode"][0])
        rows = [step_fields(base.telemetry(), step=0, episode=episode, observation=obs,
                            info=info, observation_space=env.observation_space)]
        tendons = [base.telemetry()]
        for i in range(1, last + 1):
            action = _action(tel["action"][row_of[i]], meta, env.action_space)
            obs, reward, terminated, truncated, info = env.step(action)
            t = base.telemetry()
            rows.append(step_fields(t, step=i, episode=episode, action=action,
                                    observation=obs, reward=reward, terminated=terminated,
                                    truncated=truncated, info=info,
                                    action_space=env.action_space,
                                    observation_space=env.observation_space))
            tendons.append(t)
            if (terminated or truncated) and i < last:
                notes.append(f"the new run ended at step {i}, the recording at {last}")
                break
    finally:
        env.close()
    cols = Columns(schemas.Step.DESCRIPTOR)
    for fields in rows:
        cols.add(schemas.Step(**fields))
    new = cols.arrays()
    m = len(rows)
    mine = np.flatnonzero(recorded < m)  # the recorded rows compared ...
    theirs = recorded[mine]  # ... with these rows of the new run
    report = ResimulationReport(path=str(Path(path)), steps=m - 1,
                                recorded_steps=int(recorded.max()), notes=notes, gap=gap)
    for key, arr in tel.items():
        if key in _SKIP:
            continue
        if key.startswith("info.") and key[5:] in tel and key[5:] in new:
            # an info entry is written only when it differs from the telemetry value of
            # the same name: compare what the step's info held
            name = key[5:]
            arr = np.where(np.isnan(arr), tel[name], arr)
            own = new.get(key, np.full(new[name].shape, np.nan))
            new = {**new, key: np.where(np.isnan(own), new[name], own)}
        if key not in new:
            report.notes.append(f"field {key!r} is recorded but not produced by the new run")
            continue
        report.deviations[key] = _deviation(arr[mine], new[key][theirs])
        report.relative[key] = _relative(report.deviations[key], arr[mine])
    for key, src in (("x", "tendon_x"), ("y", "tendon_y"), ("velocity", "tendon_velocity")):
        if key in tendon and tendon[key].size:
            rows_t = np.flatnonzero(tendon["step"].astype(np.int64) < m)
            new_arr = np.array([np.asarray(tendons[s][src], dtype=float)
                                for s in tendon["step"][rows_t].astype(np.int64)])
            name = f"tendon.{key}"
            report.deviations[name] = _deviation(tendon[key][rows_t], new_arr)
            report.relative[name] = _relative(report.deviations[name], tendon[key][rows_t])
    if report.deviations:
        report.worst, report.max_deviation = max(report.deviations.items(),
                                                 key=lambda kv: kv[1])
        if report.max_deviation == 0.0:
            report.worst = ""
        report.max_relative = max(report.relative.values(), default=0.0)
    return report


def _relative(deviation: float, recorded: np.ndarray) -> float:
    """``deviation`` over the largest recorded magnitude of the field (1 for a differing
    boolean or string field; absolute for a field that is 0 throughout)."""
    if deviation == 0.0:
        return 0.0
    if recorded.dtype == object or recorded.dtype == bool or not np.isfinite(deviation):
        return 1.0 if deviation else 0.0
    values = np.abs(recorded.astype(float))
    scale = float(np.nanmax(values)) if values.size and np.any(np.isfinite(values)) else 0.0
    return deviation / scale if scale > 0.0 else deviation
