"""The on-disk campaign directory: finished runs, resumption, the combined result file.

``DIR`` holds ``campaign.json`` (the normalised spec and its hash, written first),
``spec.toml``, ``runs/run_00012.npz`` (one file per finished run: its JSON metadata and
arrays, written by :mod:`tlp_env.base.files` as it finishes), ``campaign.nc`` (all runs,
xarray/NetCDF), ``figures/*.png`` and ``report.md``. A run file counts as done only when it
reads back whole and matches the spec (:func:`verify_run`); anything else is run again. A
directory whose spec hash differs refuses to resume (``restart=True`` discards its runs).
Details: ``docs/campaigns.md``, "Resuming, failures and tendon slack". Run files need only
numpy; :func:`assemble` needs xarray, writing it netCDF4.
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import shutil
import stat
import sys
import tempfile
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from ..base.files import atomic_path, atomic_write, library_write_error
from ..base.version import __version__
from ..params import presets
from .runfiles import (
    RUNS,
    DamagedRunError,
    ResumeError,
    expected_shapes,
    read_run,
    run_path,
    verify_run,
    write_run,
)
from .spec import SERIES, STATISTICS, CampaignSpec

__all__ = [
    "ENTRIES",
    "MANIFEST",
    "RESULT",
    "RUNS",
    "DamagedRunError",
    "OutputDirError",
    "ResumeError",
    "assemble",
    "check_entries",
    "check_output_dir",
    "expected_shapes",
    "finished_runs",
    "open_result",
    "prepare",
    "read_run",
    "run_path",
    "verify_run",
    "versions",
    "write_dataset",
    "write_run",
]

MANIFEST = "campaign.json"
RESULT = "campaign.nc"


class OutputDirError(ValueError):
    """The output directory (``--out``) cannot be used: an existing file, or not writable."""


def check_output_dir(path: str | Path) -> Path:
    """Make sure the campaign directory ``path`` can be written, before any run starts.

    Creates ``path`` (and its parents) if missing, then writes and removes a probe file in
    it (so that also a read-only file system or a directory the user cannot write is found,
    whatever the permission bits say). Nothing is written outside ``path``.

    Parameters
    ----------
    path : path
        The campaign directory (``--out``).

    Returns
    -------
    Path
        ``path``, now an existing writable directory.

    Raises
    ------
    OutputDirError
        If ``path`` is an existing file (or has one as a parent), cannot be created or is
        not writable; the message names ``--out`` and the path.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise OutputDirError(f"--out {str(out)!r} is an existing file, not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputDirError(f"--out {str(out)!r}: cannot create the directory "
                             f"({exc.strerror or exc})") from None
    try:
        fd, probe = tempfile.mkstemp(prefix=".write_test.", dir=out)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputDirError(f"--out {str(out)!r}: the directory is not writable "
                             f"({exc.strerror or exc})") from None
    return out


def versions() -> dict[str, str]:
    """Versions of the package and of the libraries that produce the numbers."""
    out = {"tlp_env": __version__, "python": sys.version.split()[0],
           "platform": platform.platform()}
    for mod in ("numpy", "scipy", "numba", "xarray", "netCDF4", "dask", "distributed"):
        m = sys.modules.get(mod)
        if m is None:
            with contextlib.suppress(ImportError):
                m = __import__(mod)
        if m is not None:
            out[mod] = str(getattr(m, "__version__", "?"))
    return out


#: Entries of a campaign directory and what each must be (or be absent).
ENTRIES = {RUNS: "directory", "figures": "directory", MANIFEST: "file", RESULT: "file",
            "spec.toml": "file", "report.md": "file"}


def check_entries(out_dir: str | Path) -> None:
    """Refuse a campaign directory whose entries are of the wrong kind, before any run.

    ``runs`` and ``figures`` must be real directories (a link there would put the results
    outside ``DIR``); ``campaign.json``, ``campaign.nc``, ``spec.toml`` and ``report.md``
    regular files or links (a link is replaced, never followed).

    Raises
    ------
    OutputDirError
        Naming the entry and what it is.
    """
    out = Path(out_dir)
    for name, kind in ENTRIES.items():
        try:
            st = os.lstat(out / name)
        except FileNotFoundError:
            continue
        except OSError as exc:
            raise OutputDirError(f"--out {str(out)!r}: cannot inspect {name} "
                                 f"({exc.strerror or exc})") from None
        if kind == "directory" and stat.S_ISLNK(st.st_mode):
            raise OutputDirError(f"--out {str(out)!r}: {name} is a link; results stay in the "
                                 "campaign directory: remove it or use another --out")
        if kind == "directory" and not stat.S_ISDIR(st.st_mode):
            raise OutputDirError(f"--out {str(out)!r}: {name} is a file, not a directory: "
                                 "remove it or use another --out")
        if kind == "file" and stat.S_ISDIR(st.st_mode):
            raise OutputDirError(f"--out {str(out)!r}: {name} is a directory, not a file: "
                                 "remove it or use another --out")
        if kind == "file" and not (stat.S_ISREG(st.st_mode) or stat.S_ISLNK(st.st_mode)):
            raise OutputDirError(f"--out {str(out)!r}: {name} is not a regular file: remove "
                                 "it or use another --out")


def prepare(out_dir: str | Path, spec: CampaignSpec, *, restart: bool = False) -> Path:
    """Create (or check, to resume) the campaign directory ``out_dir``.

    Raises
    ------
    ResumeError
        If ``out_dir`` holds runs of a spec with another hash and ``restart`` is false.
    """
    out = Path(out_dir)
    manifest = out / MANIFEST
    check_entries(out)
    if manifest.exists() and not restart:
        try:
            old = json.loads(manifest.read_text(encoding="utf-8"))
            old_hash = old["spec_hash"]
        except (OSError, ValueError, KeyError, TypeError, RecursionError) as exc:
            raise ResumeError(f"{manifest} is not a campaign manifest ({exc}); use another "
                              "output directory") from None
        if old_hash != spec.hash:
            n = len(list((out / RUNS).glob("run_*.npz")))
            raise ResumeError(
                f"{out} holds campaign {old.get('name')!r} with a different spec (hash "
                f"{old_hash} != {spec.hash}); its {n} finished run(s) would be mixed with "
                "new ones: use another output directory or restart (--restart) to discard them")
    elif out.exists() and not manifest.exists() and (out / RUNS).exists():
        raise ResumeError(f"{out}/{RUNS} exists but {MANIFEST} is missing; use another "
                          "output directory")
    if restart and (out / RUNS).exists():
        shutil.rmtree(out / RUNS)
    (out / RUNS).mkdir(parents=True, exist_ok=True)
    for stale in (out / RUNS).glob(".run_*.tmp"):  # left by a killed campaign
        with contextlib.suppress(OSError):
            stale.unlink()
    doc = {"name": spec.name, "spec_hash": spec.hash, "n_runs": spec.n_runs,
           "spec": spec.to_dict(), "versions": versions()}
    text = json.dumps(doc, indent=2, sort_keys=True, allow_nan=True) + "\n"
    with atomic_write(manifest, "w", encoding="utf-8") as f:
        f.write(text)
    if spec.text is not None:
        with atomic_write(out / "spec.toml", "w", encoding="utf-8") as f:
            f.write(spec.text)
    return out


def finished_runs(out_dir: str | Path, spec: CampaignSpec) -> dict[int, Path]:
    """The runs of ``spec`` already on disk and whole, by index.

    Every file is read whole and checked (:func:`verify_run`); one that is not (truncated,
    empty, a flipped bit, another shape) is left out, so it will be run again and its file
    replaced. A whole run file of another spec is a :class:`ResumeError`.
    """
    found: dict[int, Path] = {}
    for path in sorted((Path(out_dir) / RUNS).glob("run_*.npz")):
        try:
            run = verify_run(read_run(path), spec, path)
        except DamagedRunError:
            continue
        index = run["meta"]["index"]
        if path.name == run_path(out_dir, index).name:
            found[index] = path
    return found


def _param_coord(values: list[Any]) -> np.ndarray:
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=np.int64)
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=float)
    return np.asarray([str(v) for v in values], dtype=object)


def assemble(out_dir: str | Path, spec: CampaignSpec) -> Any:
    """Combine all run files of ``spec`` in ``out_dir`` into one :class:`xarray.Dataset`.

    Dimensions ``run``, ``statistic``, ``time`` (with the time series), ``omega`` (PSDs),
    ``snapshot`` and ``node`` (tendon profiles). Each output ``o`` gives ``o`` (run,
    statistic), ``o_psd`` (run, omega) and, if kept, ``o_series`` (run, time). Varied
    parameters are coordinates along ``run`` named by their path (``"hydro.cd"``).
    """
    try:
        import xarray as xr  # optional extra: campaign (results only; workers need numpy)
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("campaign results need xarray: pip install 'tlp-env[campaign]'"
                          ) from exc

    paths = finished_runs(out_dir, spec)
    missing = sorted(set(range(spec.n_runs)) - set(paths))
    if missing:
        raise ResumeError(f"{len(missing)} run(s) missing in {out_dir}, e.g. {missing[:5]}")
    try:
        runs = [verify_run(read_run(paths[i]), spec, paths[i]) for i in range(spec.n_runs)]
    except DamagedRunError as exc:  # changed on disk since it was found whole
        raise ResumeError(f"{exc}; run the campaign again to redo that run") from None
    outputs = spec.outputs
    first = runs[0]["arrays"]
    omega = first["omega"]
    n = spec.n_runs
    max_nodes = max(r["arrays"]["x"].shape[0] for r in runs)
    n_snap = first["snapshot_time"].shape[0]
    coords: dict[str, Any] = {
        "run": ("run", np.arange(n)),
        "statistic": ("statistic", np.asarray(STATISTICS, dtype=object)),
        "omega": ("omega", omega, {"units": "rad/s", "long_name": "angular frequency"}),
        "snapshot_time": ("snapshot", first["snapshot_time"],
                          {"units": "s", "long_name": "time of the tendon-profile snapshot"}),
        "cell": ("run", np.asarray([r["meta"]["cell"] for r in runs]),
                 {"long_name": "grid cell"}),
        "sample": ("run", np.asarray([r["meta"]["sample"] for r in runs]),
                   {"long_name": "sample (point) number within the cell"}),
    }
    for path in spec.varied:
        coords[path] = ("run", _param_coord([r["meta"]["params"][path] for r in runs]),
                        {"long_name": f"varied parameter {path}"})
    if spec.keep_timeseries:
        t = np.arange(first["series"].shape[1]) * spec.sample_dt
        coords["time"] = ("time", t, {"units": "s"})
    data: dict[str, Any] = {}
    for j, name in enumerate(outputs):
        unit, long_name = ((SERIES[name][1], SERIES[name][2]) if name in SERIES else
                           ("m", f"tendon surge {name[len('tendon_surge_'):-1]} m above the "
                                 "anchor"))
        attrs = {"units": unit, "long_name": long_name}
        data[name] = (("run", "statistic"), np.stack([r["arrays"]["stats"][j] for r in runs]),
                      {**attrs, "note": "statistics after the wave ramp; peak_frequency in "
                                        "rad/s, the others in units"})
        data[f"{name}_psd"] = (("run", "omega"),
                               np.stack([r["arrays"]["psd"][j] for r in runs]),
                               {"units": f"({unit})^2 s/rad", "long_name": f"PSD of {name}"})
        if spec.keep_timeseries:
            data[f"{name}_series"] = (("run", "time"),
                                      np.stack([r["arrays"]["series"][j] for r in runs]), attrs)
    profiles = np.full((n, n_snap, max_nodes), np.nan)
    heights = np.full((n, max_nodes), np.nan)
    for i, r in enumerate(runs):
        k = r["arrays"]["x"].shape[0]
        if k:
            profiles[i, :, :k] = r["arrays"]["profiles"]
            heights[i, :k] = r["arrays"]["x"]
    data["tendon_profile"] = (("run", "snapshot", "node"), profiles,
                              {"units": "m", "long_name": "tendon lateral displacement"})
    data["node_height"] = (("run", "node"), heights,
                           {"units": "m", "long_name": "node height above the anchor "
                                                       "(static equilibrium)"})
    scalar = {
        "status": ("", "ok or failed", object), "reason": ("", "why the run failed", object),
        "wave_seed": ("", "wave-phase seed", np.int64),
        "slack_episodes": ("", "episodes of tendon slack or compression", np.int64),
        "slack_duration": ("s", "total time of tendon slack or compression", float),
        "keel_out_episodes": ("", "episodes of the keel out of the water", np.int64),
        "deck_under_episodes": ("", "episodes of the deck under water", np.int64),
        "min_tension": ("N", "smallest vertical tension along the tendon", float),
        "min_tension_time": ("s", "time of the smallest tension", float),
        "dt": ("s", "integration time step", float),
        "wall_time": ("s", "wall time of the run (not reproducible)", float),
    }
    for key, (unit, long_name, dtype) in scalar.items():
        values = np.asarray([r["meta"][key] for r in runs], dtype=dtype)
        data[key] = ("run", values, {"units": unit, "long_name": long_name} if unit
                     else {"long_name": long_name})
    data["warnings"] = ("run", np.asarray(["\n".join(r["meta"]["warnings"]) for r in runs],
                                          dtype=object), {"long_name": "warnings of the run"})
    base = presets.by_name(spec.preset)
    n_failed = sum(r["meta"]["status"] != "ok" for r in runs)
    attrs = {
        "title": spec.title, "name": spec.name, "description": spec.description,
        "spec": json.dumps(spec.to_dict(), sort_keys=True),
        "spec_toml": spec.text or "", "spec_hash": spec.hash,
        "versions": json.dumps(versions(), sort_keys=True),
        "base_config": (base.replace(**spec.fixed) if spec.fixed else base).to_json(),
        "ramp_duration": spec.ramp_duration, "output_dt": spec.sample_dt,
        "n_runs": n, "n_failed": int(n_failed),
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "Conventions": "CF-1.8",
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def write_dataset(ds: Any, path: str | Path) -> Path:
    """Write the combined dataset to NetCDF (zlib-compressed arrays), atomically
    (:func:`tlp_env.base.files.atomic_path`: nothing is left under ``path`` if it fails).

    Raises
    ------
    WriteError
        One line naming ``path`` and the reason (a full disk, a file-size limit: the NetCDF
        library's own ``RuntimeError: NetCDF: HDF error`` says neither).
    """
    path = Path(path)
    encoding = {name: {"zlib": True, "complevel": 4} for name, v in ds.data_vars.items()
                if v.dtype.kind == "f" and v.ndim >= 2}
    with atomic_path(path, suffix=".nc") as tmp:
        try:
            ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        except (OSError, RuntimeError) as exc:
            raise library_write_error(path, tmp, exc) from None
    return path


def open_result(out_dir: str | Path) -> Any:
    """Load ``DIR/campaign.nc`` into memory as an :class:`xarray.Dataset`."""
    import xarray as xr  # optional extra: campaign

    path = Path(out_dir) / RESULT
    if not path.exists():
        raise FileNotFoundError(f"{path} does not exist (run the campaign first)")
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()
