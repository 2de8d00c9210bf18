"""Replaying a recording in rerun (``tlp replay rec.mcap [--save out.rrd]``): the only
module that imports rerun, and only when called.

:func:`to_rerun` reads the recording and sends whole columns (``rr.send_columns``) on the
timelines ``sim_time`` [s] and ``step``: ``world/*`` in 3D (metres, ``Z`` up from the anchor,
``X`` along the waves), ``side/*`` (2D side view, lateral displacements magnified, depth
down) and ``plots/*`` time series; the entities are listed in ``docs/telemetry.md``
("rerun"). The layout (:func:`blueprint`) is declared apart from the data.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from tlp_env.base.files import atomic_write
from tlp_env.base.paths import check_output_file

from . import geometry
from .reader import Recording, read_recording
from .topics import TOPIC_TELEMETRY, TOPIC_TENDON

__all__ = ["APPLICATION_ID", "blueprint", "to_rerun"]

APPLICATION_ID = "tlp_env"

#: Time-series panels: entity -> (telemetry key, scale, series name).
_SERIES: dict[str, tuple[str, float, str]] = {
    "plots/motion/surge": ("surge", 1.0, "surge [m]"),
    "plots/motion/setdown": ("setdown", 1.0, "set-down [m]"),
    "plots/motion/pitch": ("pitch", 180.0 / math.pi, "pitch [deg]"),
    "plots/tension/top": ("tension_top", 1e-6, "top tension [MN]"),
    "plots/tension/bottom": ("tension_bottom", 1e-6, "bottom tension [MN]"),
    "plots/tension/min": ("tension_min", 1e-6, "min tension along tendon [MN]"),
    "plots/waves/elevation": ("wave_elevation", 1.0, "wave elevation at hull [m]"),
    "plots/waves/flow": ("flow_hull", 1.0, "flow at hull mid-draft [m/s]"),
    "plots/control/stroke": ("stroke", 1.0, "stroke [m]"),
    "plots/control/stroke_command": ("stroke_command", 1.0, "stroke command [m]"),
    "plots/control/action": ("action_applied", 1.0, "action applied [-]"),
    "plots/reward/total": ("reward", 1.0, "reward [-]"),
    "plots/reward/cost": ("cost", 1.0, "cost [-]"),
}


def _rerun() -> Any:
    try:
        import rerun as rr
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("tlp replay needs rerun: pip install 'tlp-env[telemetry]'") from exc
    return rr


def _viewer_executable() -> str | None:
    """The ``rerun`` viewer: on PATH, or beside this Python (a venv that is not active)."""
    import shutil
    import sys

    if shutil.which("rerun"):
        return None
    return shutil.which("rerun", path=str(Path(sys.executable).parent))


def blueprint() -> Any:
    """The viewer layout: 3D and side views on the left, time series on the right."""
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(origin="world", name="tendon, hull and water (3D)"),
                rrb.Spatial2DView(origin="side", name="side view (lateral magnified)"),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="plots/motion", name="hull motion"),
                rrb.TimeSeriesView(origin="plots/tension", name="tendon tension"),
                rrb.TimeSeriesView(origin="plots/waves", name="waves and current"),
                rrb.TimeSeriesView(origin="plots/control", name="tensioner"),
                rrb.TimeSeriesView(origin="plots/reward", name="reward and cost"),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


def _send_scalars(rr: Any, rec: Any, entity: str, times: list[Any], values: np.ndarray,
                  name: str) -> None:
    rec.log(entity, rr.SeriesLines(names=name), static=True)
    rr.send_columns(entity, indexes=times, columns=rr.Scalars.columns(scalars=values),
                    recording=rec)


def to_rerun(path: str | os.PathLike[str] | Recording, *, save: str | os.PathLike[str] | None
             = None, spawn: bool = False, lateral_scale: float = 10.0, water_points: int = 81,
             water_half_width: float = 300.0, recording: Any = None) -> Any:
    """Send a recording to rerun.

    Parameters
    ----------
    path : str, Path or Recording
        The MCAP recording.
    save : str or Path, optional
        Write an ``.rrd`` file (with the blueprint) instead of, or as well as, spawning.
    spawn : bool
        Start the rerun viewer and stream to it.
    lateral_scale : float
        Magnification of lateral displacements in the 2D side view [-].
    water_points : int
        Points of the water-surface lines.
    water_half_width : float
        Half-length [m] of the water-surface lines.
    recording : rerun.RecordingStream, optional
        Send to this stream instead (``save`` and ``spawn`` are then ignored).

    Returns
    -------
    rerun.RecordingStream
        The stream, flushed (and disconnected when ``save`` was given).

    Raises
    ------
    ValueError
        ``save`` is in a directory that does not exist, or is a directory (checked before
        any work); the recording's ``config`` or ``sea_state`` metadata is not a JSON
        object (the message names the field).
    tlp_env.base.files.WriteError
        ``save`` could not be written (full disk, file-size limit): the ``.rrd`` is made in
        memory and written by :func:`tlp_env.base.files.atomic_write`, so nothing is left under
        its name.
    """
    if save is not None and recording is None:
        check_output_file(save, "save")
    if recording is None and save is None and not spawn:
        raise ValueError("to_rerun: give save=PATH, spawn=True or recording=STREAM")
    rr = _rerun()
    rec_file = path if isinstance(path, Recording) else read_recording(path)
    meta = rec_file.metadata
    cfg = meta.get("config") or {}
    sea = meta.get("sea_state")
    for name, value in (("config", cfg), ("sea_state", sea or {})):
        if not isinstance(value, dict) or not all(isinstance(v, dict) for v in (
                value.values() if name == "config" else ())):
            raise ValueError(f"{rec_file.path}: the recording's metadata field {name!r} is "
                             f"not a JSON object of {name} values (got "
                             f"{type(value).__name__}); the file is damaged or was not "
                             "written by tlp-env")
    if not rec_file.message_counts.get(TOPIC_TELEMETRY):
        raise ValueError(f"{rec_file.path} holds no steps (an empty salvaged recording): "
                         "nothing to replay")
    rec_file.load([t for t in (TOPIC_TELEMETRY, TOPIC_TENDON) if t in rec_file])
    tel = rec_file.telemetry
    times = tel["time"]
    n = times.shape[0]
    depth = float(cfg.get("site", {}).get("depth", 0.0))
    tendon_length = float(cfg.get("tendon", {}).get("length", 0.0))
    hull_length = float(cfg.get("hull", {}).get("length", 0.0))
    hull_diameter = float(cfg.get("hull", {}).get("outer_diameter", 0.0))

    stream = recording
    buffer = None
    if stream is None:
        stream = rr.RecordingStream(APPLICATION_ID,
                                    recording_id=f"{Path(rec_file.path).stem}")
        if save is not None:  # in memory, then one safe write (no writer thread's errors)
            buffer = stream.binary_stream()
            stream.send_blueprint(blueprint())
        else:
            rr.spawn(default_blueprint=blueprint(), executable_path=_viewer_executable(),
                     recording=stream)
    index = [rr.TimeColumn("sim_time", duration=times),
             rr.TimeColumn("step", sequence=tel["step"].astype(np.int64))]

    # ---- static scene
    stream.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    stream.log("world/seabed", rr.LineStrips3D([[[-water_half_width, 0.0, 0.0],
                                                  [water_half_width, 0.0, 0.0]]],
                                                colors=[[120, 100, 70]]), static=True)
    if hull_length > 0.0:
        stream.log("world/hull/column",
                   rr.Cylinders3D(lengths=[hull_length], radii=[0.5 * hull_diameter],
                                  centers=[[0.0, 0.0, 0.5 * hull_length]],
                                  colors=[[200, 200, 215]]), static=True)
    stream.log("side/seabed", rr.LineStrips2D([[[-water_half_width, depth],
                                                 [water_half_width, depth]]],
                                               colors=[[120, 100, 70]]), static=True)

    # ---- hull pose
    surge = tel.get("surge", np.zeros(n))
    setdown = tel.get("setdown", np.zeros(n))
    pitch = tel.get("pitch", np.zeros(n))
    translation = geometry.hull_translation(surge, setdown, tendon_length)
    rr.send_columns("world/hull", indexes=index,
                    columns=rr.Transform3D.columns(translation=translation,
                                                   quaternion=geometry.pitch_quaternion(pitch)),
                    recording=stream)
    keel = np.stack([surge * lateral_scale, depth - translation[:, 2]], axis=1)
    deck = keel + hull_length * np.stack([np.sin(pitch) * lateral_scale, -np.cos(pitch)],
                                         axis=1)
    rr.send_columns("side/hull", indexes=index,
                    columns=rr.LineStrips2D.columns(strips=np.stack([keel, deck], axis=1)),
                    recording=stream)
    stream.log("side/hull", rr.LineStrips2D.from_fields(colors=[[200, 200, 215]],
                                                        radii=[0.5]), static=True)

    # ---- tendon
    if TOPIC_TENDON in rec_file and rec_file.tendon["x"].size:
        td = rec_file.tendon
        points = geometry.tendon_points(td["x"], td["y"])
        t_index = [rr.TimeColumn("sim_time", duration=td["time"]),
                   rr.TimeColumn("step", sequence=td["step"].astype(np.int64))]
        rr.send_columns("world/tendon", indexes=t_index,
                        columns=rr.LineStrips3D.columns(strips=points), recording=stream)
        stream.log("world/tendon", rr.LineStrips3D.from_fields(colors=[[220, 90, 25]]),
                   static=True)
        side = np.stack([td["y"] * lateral_scale, depth - td["x"]], axis=-1)
        rr.send_columns("side/tendon", indexes=t_index,
                        columns=rr.LineStrips2D.columns(strips=side), recording=stream)
        stream.log("side/tendon", rr.LineStrips2D.from_fields(colors=[[220, 90, 25]],
                                                              radii=[0.4]), static=True)

    # ---- water surface
    if sea is not None and cfg and water_points >= 2:
        ys = np.linspace(-water_half_width, water_half_width, water_points)
        eta = geometry.water_profile(sea, cfg, times, ys)
        water3d = np.zeros((n, water_points, 3))
        water3d[..., 0] = ys
        water3d[..., 2] = depth + eta
        rr.send_columns("world/water", indexes=index,
                        columns=rr.LineStrips3D.columns(strips=water3d), recording=stream)
        stream.log("world/water", rr.LineStrips3D.from_fields(colors=[[30, 110, 230]]),
                   static=True)
        water2d = np.stack([np.broadcast_to(ys, eta.shape), -eta], axis=-1)
        rr.send_columns("side/water", indexes=index,
                        columns=rr.LineStrips2D.columns(strips=water2d), recording=stream)
        stream.log("side/water", rr.LineStrips2D.from_fields(colors=[[30, 110, 230]],
                                                             radii=[0.3]), static=True)

    # ---- time series
    for entity, (key, scale, name) in _SERIES.items():
        if key in tel and tel[key].dtype != object:
            _send_scalars(rr, stream, entity, index, tel[key].astype(float) * scale, name)
    for key in sorted(k for k in tel if k.startswith("reward_")):
        _send_scalars(rr, stream, f"plots/reward/{key.removeprefix('reward_')}", index,
                      tel[key].astype(float), f"{key} [-]")
    stream.flush()
    if buffer is not None:
        data = buffer.read() or b""
        stream.disconnect()
        with atomic_write(save) as fh:
            fh.write(data + (buffer.read() or b""))
        if spawn:  # pragma: no cover - needs a display
            viewer = rr.RecordingStream(APPLICATION_ID, recording_id=stream.get_recording_id())
            rr.spawn(executable_path=_viewer_executable(), recording=viewer)
            viewer.log_file_from_path(save)
    return stream
