"""One run of a campaign: build the sample, simulate, reduce to statistics.

:func:`execute` is what every backend (in-process, process pool, Dask worker) calls; it is a
pure function of its :class:`~.spec.RunTask`, so every backend gives bit-identical numbers. It
never raises for a bad run: an invalid sample, a diverged integration or any other error is
returned as ``status = "failed"`` with the reason. It needs only the core package (numpy,
scipy, numba): a Dask worker does not need xarray or matplotlib.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
import traceback
import warnings
from typing import Any

import numpy as np

from ..model.simulate import simulate
from ..params import presets
from ..sea import SeaState
from . import stats as _stats
from .limits import n_samples
from .spec import SERIES, STATISTICS, RunTask, tendon_output_name

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: warm up without the lock
    fcntl = None  # type: ignore[assignment]

__all__ = ["execute", "time_grid", "warm_up"]


def time_grid(duration: float, output_dt: float) -> np.ndarray:
    """Output times [s] of a run of ``duration`` sampled every ``output_dt`` (as
    :func:`tlp_env.simulate` produces them)."""
    return np.arange(n_samples(duration, output_dt)) * output_dt


def warm_up() -> float:
    """Load (or compile) numba's kernels in this process with a tiny simulation; returns the
    seconds it took.

    Worker processes call it when they start. A lock file in the temporary directory lets
    one process at a time do it: with a cold cache the first compiles (about 10 s) and
    writes numba's cache, the others then load it (< 1 s) instead of all compiling at once on
    the same cores.
    """
    t0 = time.perf_counter()
    lock_path = os.path.join(tempfile.gettempdir(), "tlp_env_numba_warm_up.lock")
    try:  # never through a link planted in the shared temporary directory
        fd = os.open(lock_path, os.O_RDONLY | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0)
                     | getattr(os, "O_CLOEXEC", 0), 0o666)
    except OSError:  # a link or another user's file there: warm up unlocked
        fd = os.open(os.devnull, os.O_RDONLY)
    with os.fdopen(fd, "rb") as lock:
        if fcntl is not None:
            try:
                fcntl.flock(lock, fcntl.LOCK_EX)
            except OSError:  # pragma: no cover - no flock here: warm up unlocked
                pass
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            simulate(presets.quarter_issc(n_nodes=10),
                     SeaState(hs=9.0, current_tidal=-1.0, n_components=5), 1.0)
    return time.perf_counter() - t0


def _build(task: RunTask) -> tuple[Any, Any, Any]:
    params = task.params
    preset = params.get("preset", task.preset)
    loads = params.get("tendon_loads", task.tendon_loads)
    cfg_changes = dict(task.fixed)
    sea_fields = dict(task.sea)
    sea_fields["seed"] = task.wave_seed
    for path, value in params.items():
        if path in ("preset", "tendon_loads"):
            continue
        if path.startswith("sea."):
            sea_fields[path[4:]] = value
        else:
            cfg_changes[path] = value
    cfg = presets.by_name(preset)
    if cfg_changes:
        cfg = cfg.replace(**cfg_changes)
    return cfg, SeaState(**sea_fields), loads


def execute(task: RunTask) -> dict[str, Any]:
    """Run one simulation of a campaign.

    Parameters
    ----------
    task : RunTask
        The run (see :meth:`CampaignSpec.tasks`).

    Returns
    -------
    dict
        ``{"meta": {...}, "arrays": {...}}``. ``meta`` (JSON-safe): index, cell, sample,
        params, wave_seed, spec_hash, status (``"ok"`` or ``"failed"``), reason, warnings,
        slack_episodes, slack_duration [s], keel_out_episodes, deck_under_episodes,
        min_tension [N], min_tension_time [s], dt [s], wall_time [s], n_nodes.
        ``arrays``: ``stats`` (outputs x statistics), ``psd`` (outputs x frequencies) and
        ``omega`` [rad/s], ``profiles`` (snapshots x nodes) [m], ``x`` node heights [m],
        ``snapshot_time`` [s] and, if kept, ``series`` (outputs x time).
    """
    t0 = time.perf_counter()
    outputs = task.series + tuple(tendon_output_name(h) for h in task.tendon_heights)
    meta: dict[str, Any] = {
        "index": task.index, "cell": task.cell, "sample": task.sample,
        "params": task.params, "wave_seed": task.wave_seed, "spec_hash": task.spec_hash,
        "status": "ok", "reason": "", "warnings": [], "slack_episodes": 0,
        "slack_duration": 0.0, "keel_out_episodes": 0, "deck_under_episodes": 0,
        "min_tension": math.nan, "min_tension_time": math.nan, "dt": math.nan,
        "wall_time": math.nan, "n_nodes": 0,
    }

    def finish(status: str, reason: str, arrays: dict[str, np.ndarray]) -> dict[str, Any]:
        meta["status"] = status
        meta["reason"] = reason
        meta["wall_time"] = time.perf_counter() - t0
        return {"meta": meta, "arrays": arrays}

    output_dt = task.output_dt
    t_full = time_grid(task.duration, output_dt)
    steady = t_full >= task.ramp_duration
    nperseg = _stats.welch_segment(int(np.count_nonzero(steady)))
    n_freq = nperseg // 2 + 1
    idx = [min(round(t / output_dt), t_full.size - 1) for t in task.profile_times]
    nan_arrays = {
        "stats": np.full((len(outputs), len(STATISTICS)), np.nan),
        "psd": np.full((len(outputs), n_freq), np.nan),
        "omega": 2.0 * np.pi * np.arange(n_freq) / (nperseg * output_dt),
        "profiles": np.full((len(idx), 0), np.nan),
        "x": np.zeros(0),
        "snapshot_time": t_full[idx] if idx else np.zeros(0),
    }
    if task.keep_timeseries:
        nan_arrays["series"] = np.full((len(outputs), t_full.size), np.nan)
    try:
        cfg, sea, loads = _build(task)
    except (ValueError, TypeError) as exc:
        return finish("failed", f"invalid sample: {exc}", nan_arrays)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            res = simulate(cfg, sea, task.duration, tendon_loads=loads, start=task.start,
                           output_dt=output_dt)
    except ValueError as exc:
        return finish("failed", f"invalid sample: {exc}", nan_arrays)
    except Exception as exc:  # the campaign goes on; the reason is recorded
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        return finish("failed", f"error: {last}", nan_arrays)
    meta["warnings"] = sorted({str(w.message) for w in caught})
    meta["slack_episodes"] = sum(1 for e in res.events if e["kind"] == "slack")
    meta["keel_out_episodes"] = sum(1 for e in res.events if e["kind"] == "keel_out_of_water")
    meta["deck_under_episodes"] = sum(1 for e in res.events if e["kind"] == "deck_under_water")
    meta["slack_duration"] = float(res.event_durations.get("slack", 0.0))
    meta["min_tension"] = float(res.min_tension)
    meta["min_tension_time"] = float(res.min_tension_time)
    meta["dt"] = float(res.dt)
    meta["n_nodes"] = int(res.x.shape[0])

    n = res.time.shape[0]
    raw = []
    for name in outputs:
        if name in SERIES:
            y = getattr(res, SERIES[name][0])
        else:
            y = res.surge_at(float(name[len("tendon_surge_"):-1]))
        full = np.full(t_full.size, np.nan)
        full[:n] = y[: t_full.size]
        raw.append(full)
    series = np.array(raw)
    profiles = np.full((len(idx), res.x.shape[0]), np.nan)
    for k, i in enumerate(idx):
        if i < n:
            profiles[k] = res.tendon[i]
    arrays = dict(nan_arrays)
    arrays["profiles"] = profiles
    arrays["x"] = res.x.astype(float)
    if task.keep_timeseries:
        arrays["series"] = series
    if res.status != "ok":
        last_t = float(res.time[-1]) if n else 0.0
        return finish("failed", f"diverged: {res.status} (integration stopped at t = "
                                f"{last_t:.2f} s)", arrays)
    stats = np.empty((len(outputs), len(STATISTICS)))
    psds = np.empty_like(arrays["psd"])
    for j in range(len(outputs)):
        values, _, s = _stats.series_statistics(series[j, steady], output_dt, nperseg)
        stats[j] = [values[k] for k in STATISTICS]
        psds[j] = s
    arrays["stats"] = stats
    arrays["psd"] = psds
    return finish("ok", "", arrays)
