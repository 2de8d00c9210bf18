"""Re-running a recorded episode from its metadata and logged actions
(``tlp replay --resimulate rec.mcap``): :func:`resimulate`.

The environment is rebuilt from the metadata (:func:`make_env_from_metadata`: the class
named by ``env_entry_point``, e.g. ``tlp_env.env:TLPEnv``, from its ``config`` and
``env_kwargs``), reset with the recorded seed
and sea state, ``reset(seed=seed, options={"sea_state": sea_state})``, and stepped with the
recorded actions. Every recorded field is compared with the new run; for the deterministic
physics of tlp-env the largest deviation is exactly zero.
"""

from __future__ import annotations

import importlib
import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from . import schemas
from .reader import _Columns, read_recording
from .recorder import step_fields

__all__ = ["ResimulationReport", "make_env_from_metadata", "resimulate"]

_SKIP = frozenset({"episode", "step"})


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
    """

    path: str
    steps: int
    recorded_steps: int
    deviations: dict[str, float] = field(default_factory=dict)
    max_deviation: float = 0.0
    worst: str = ""
    notes: list[str] = field(default_factory=list)

    @property
    def identical(self) -> bool:
        """Every recorded value was reproduced exactly, over the whole episode."""
        return self.max_deviation == 0.0 and not self.notes

    def summary(self) -> str:
        """Human-readable lines: the verdict and the largest deviations."""
        verdict = "identical" if self.identical else "DIFFERENT"
        lines = [f"re-simulated {self.steps} of {self.recorded_steps} steps of {self.path}: "
                 f"{verdict}; largest deviation {self.max_deviation:.6g}"
                 + (f" ({self.worst})" if self.worst else "")]
        worst = sorted(self.deviations.items(), key=lambda kv: -kv[1])[:8]
        lines += [f"  {name:<24} {dev:.6g}" for name, dev in worst if dev > 0.0]
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)


def make_env_from_metadata(metadata: Mapping[str, Any]) -> gym.Env:
    """The recorded environment, unwrapped: ``EnvClass.from_episode_metadata(metadata)`` if
    the class named by ``env_entry_point`` has it (``TLPEnv`` does: it restores the
    configuration), else ``EnvClass(**env_kwargs)``; falling back on
    ``gymnasium.make(env_id, **env_kwargs).unwrapped``."""
    kwargs = dict(metadata.get("env_kwargs") or {})
    entry = metadata.get("env_entry_point")
    problems = []
    if entry and ":" in entry:
        module, _, qualname = entry.partition(":")
        try:
            obj: Any = importlib.import_module(module)
            for part in qualname.split("."):
                obj = getattr(obj, part)
        except (ImportError, AttributeError) as exc:
            problems.append(f"its class {entry} cannot be imported ({exc})")
        else:
            rebuild = getattr(obj, "from_episode_metadata", None)
            return rebuild(metadata) if callable(rebuild) else obj(**kwargs)
    env_id = metadata.get("env_id")
    if env_id:
        importlib.import_module("tlp_env")  # registers the tlp_env/... ids
        try:
            return gym.make(env_id, **kwargs).unwrapped
        except gym.error.Error as exc:
            problems.append(f"its id {env_id!r} is not registered ({exc})")
    else:
        problems.append("it names no env id")
    raise ValueError("cannot rebuild the recorded environment: " + "; ".join(problems)
                     + " (from Python, pass resimulate(path, env_factory=...))")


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


def resimulate(path: str | os.PathLike[str], *,
               env_factory: Callable[[Mapping[str, Any]], gym.Env] | None = None
               ) -> ResimulationReport:
    """Re-run a recorded episode and compare it with the recording.

    Parameters
    ----------
    path : str or Path
        A recording (finished or recovered).
    env_factory : callable, optional
        ``metadata -> env`` (default :func:`make_env_from_metadata`).

    Returns
    -------
    ResimulationReport
    """
    rec = read_recording(path)
    meta = rec.metadata
    if "seed" not in meta:
        raise ValueError(f"{path} has no episode metadata (seed, sea state): cannot re-simulate")
    env = (env_factory or make_env_from_metadata)(meta)
    tel = rec.telemetry
    tendon = rec.tendon if "/tlp/tendon" in rec else {}
    n_rows = tel["time"].shape[0]
    options = {"sea_state": meta["sea_state"]} if meta.get("sea_state") is not None else None
    base = env.unwrapped
    try:
        obs, info = env.reset(seed=meta.get("seed"), options=options)
        rows = [step_fields(base.telemetry(), step=0, episode=int(tel["episode"][0]),
                            observation=obs, info=info,
                            observation_space=env.observation_space)]
        tendons = [base.telemetry()]
        notes: list[str] = []
        for i in range(1, n_rows):
            action = _action(tel["action"][i], meta, env.action_space)
            obs, reward, terminated, truncated, info = env.step(action)
            t = base.telemetry()
            rows.append(step_fields(t, step=i, episode=int(tel["episode"][i]), action=action,
                                    observation=obs, reward=reward, terminated=terminated,
                                    truncated=truncated, info=info,
                                    action_space=env.action_space,
                                    observation_space=env.observation_space))
            tendons.append(t)
            if (terminated or truncated) and i < n_rows - 1:
                notes.append(f"the new run ended at step {i}, the recording at {n_rows - 1}")
                break
    finally:
        env.close()
    cols = _Columns(schemas.Step.DESCRIPTOR)
    for fields in rows:
        cols.add(schemas.Step(**fields))
    new = cols.arrays()
    m = len(rows)
    report = ResimulationReport(path=str(Path(path)), steps=m - 1, recorded_steps=n_rows - 1,
                                notes=notes)
    for key, arr in tel.items():
        if key in _SKIP:
            continue
        if key not in new:
            report.notes.append(f"field {key!r} is recorded but not produced by the new run")
            continue
        report.deviations[key] = _deviation(arr[:m], new[key])
    for key, src in (("x", "tendon_x"), ("y", "tendon_y"), ("velocity", "tendon_velocity")):
        if key in tendon and tendon[key].size:
            new_arr = np.array([np.asarray(t[src], dtype=float) for t in tendons])
            report.deviations[f"tendon.{key}"] = _deviation(tendon[key][:m], new_arr)
    if report.deviations:
        report.worst, report.max_deviation = max(report.deviations.items(),
                                                 key=lambda kv: kv[1])
        if report.max_deviation == 0.0:
            report.worst = ""
    return report
