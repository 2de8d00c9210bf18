"""One run's file in ``DIR/runs``: written whole, trusted only when it reads back whole.

``DIR/runs/run_00012.npz`` holds the run's JSON metadata (``meta``) and its arrays
(statistics, PSDs, tendon profiles, time series). :func:`write_run` writes it through
:func:`tlp_env.base.files.atomic_write`; :func:`read_run` reads it back (every array, so the
zip's CRC-32 is checked) and :func:`verify_run` checks it against the spec (metadata keys
and types, the spec hash, every array's shape). A file that fails either is damaged
(:class:`DamagedRunError`) and the campaign runs it again.

Needs only numpy.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from ..base.files import atomic_write
from . import stats as _stats
from .limits import n_samples, n_steady_samples
from .spec import STATISTICS, CampaignSpec

__all__ = ["RUNS", "DamagedRunError", "ResumeError", "expected_shapes", "read_run",
           "run_path", "verify_run", "write_run"]

RUNS = "runs"


class ResumeError(ValueError):
    """``DIR`` holds runs of a different spec (or is not a campaign directory)."""


def run_path(out_dir: str | Path, index: int) -> Path:
    """Path of the file of run ``index``."""
    return Path(out_dir) / RUNS / f"run_{index:05d}.npz"


def write_run(out_dir: str | Path, result: dict[str, Any]) -> Path:
    """Write one run's result (from :func:`~.worker.execute`) atomically; returns the path."""
    meta = json.dumps(result["meta"], sort_keys=True, allow_nan=True)
    arrays = {k: np.asarray(v) for k, v in result["arrays"].items()}
    path = run_path(out_dir, int(result["meta"]["index"]))
    with atomic_write(path) as f:
        np.savez(f, meta=np.array(meta), **arrays)
    return path


#: What a run file can fail with when it is damaged (truncated, empty, a flipped bit, not a
#: zip, a missing array or key, JSON that is not an object or nests too deep).
_DAMAGE = (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile,
           RecursionError)


class DamagedRunError(ValueError):
    """A run file that cannot be read whole or does not match its spec."""


def read_run(path: str | Path, *, meta_only: bool = False) -> dict[str, Any]:
    """Read a run file: ``{"meta": dict, "arrays": dict}`` (arrays omitted if ``meta_only``).

    Raises
    ------
    DamagedRunError
        If the file cannot be read whole (truncated, empty, a bad CRC, not a zip, its
        metadata not a JSON object); the message names the file and the reason.
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            arrays = {} if meta_only else {k: z[k] for k in z.files if k != "meta"}
    except _DAMAGE as exc:
        raise DamagedRunError(f"{path}: {type(exc).__name__}: {exc}".splitlines()[0]
                              ) from None
    if not isinstance(meta, dict):
        raise DamagedRunError(f"{path}: its metadata is not a JSON object")
    return {"meta": meta, "arrays": arrays}


#: Metadata of a run file and the types :func:`assemble` needs.
_META_TYPES: dict[str, Any] = {
    "index": int, "cell": int, "sample": int, "params": dict, "wave_seed": int,
    "spec_hash": str, "status": str, "reason": str, "warnings": list,
    "slack_episodes": int, "slack_duration": (int, float), "keel_out_episodes": int,
    "deck_under_episodes": int, "min_tension": (int, float),
    "min_tension_time": (int, float), "dt": (int, float), "wall_time": (int, float),
}


def expected_shapes(spec: CampaignSpec) -> dict[str, tuple[int | None, ...]]:
    """The array shapes of every run file of ``spec`` (None: the tendon's nodes, which a
    varied ``numerics.n_nodes`` or a failed run changes)."""
    n_out = len(spec.outputs)
    n_time = n_samples(spec.duration, spec.sample_dt)
    steady = n_steady_samples(spec.duration, spec.sample_dt, spec.ramp_duration)
    n_freq = _stats.welch_segment(steady) // 2 + 1
    n_snap = len(spec.profile_times)
    shapes: dict[str, tuple[int | None, ...]] = {
        "stats": (n_out, len(STATISTICS)), "psd": (n_out, n_freq), "omega": (n_freq,),
        "profiles": (n_snap, None), "x": (None,), "snapshot_time": (n_snap,)}
    if spec.keep_timeseries:
        shapes["series"] = (n_out, n_time)
    return shapes


def verify_run(run: dict[str, Any], spec: CampaignSpec, path: str | Path = "run file"
               ) -> dict[str, Any]:
    """``run`` (from :func:`read_run`) if it is a whole run of ``spec``.

    Checks the metadata keys and types, the spec hash (a run of another spec is a
    :class:`ResumeError`: it is not damage), the index, and every array's shape
    (:func:`expected_shapes`; the profile's nodes equal the node heights').

    Raises
    ------
    DamagedRunError
        Naming the file and what is wrong.
    ResumeError
        If the file belongs to another spec.
    """
    meta, arrays = run["meta"], run["arrays"]
    for key, kind in _META_TYPES.items():
        if not isinstance(meta.get(key), kind) or isinstance(meta.get(key), bool):
            raise DamagedRunError(f"{path}: metadata {key!r} is missing or of the wrong type")
    if meta["spec_hash"] != spec.hash:
        raise ResumeError(f"{path} belongs to another spec (hash {meta['spec_hash']} != "
                          f"{spec.hash})")
    if not 0 <= meta["index"] < spec.n_runs:
        raise DamagedRunError(f"{path}: run index {meta['index']} is not in [0, "
                              f"{spec.n_runs})")
    if set(meta["params"]) != set(spec.varied):
        raise DamagedRunError(f"{path}: its parameters are not those the spec varies")
    if not arrays:
        return run
    for name, shape in expected_shapes(spec).items():
        a = arrays.get(name)
        if a is None:
            raise DamagedRunError(f"{path}: array {name!r} is missing")
        if a.ndim != len(shape) or any(s is not None and s != n
                                       for s, n in zip(shape, a.shape, strict=True)):
            raise DamagedRunError(f"{path}: array {name!r} has shape {a.shape}, the spec "
                                  f"gives {tuple('n_nodes' if s is None else s for s in shape)}")
        if a.dtype.kind != "f":
            raise DamagedRunError(f"{path}: array {name!r} is not floating point")
    if arrays["profiles"].shape[1] != arrays["x"].shape[0]:
        raise DamagedRunError(f"{path}: tendon profiles and node heights disagree")
    return run
