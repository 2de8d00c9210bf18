"""One open episode file of :class:`~logging_tools.McapRecorder`: ``mcap``'s writer on a
file opened by :func:`tlp_env.base.files.open_stream`, its schemas and channels, the per-step
messages (protobuf classes), the flush clock (a chunk reaches the operating system every
``flush_interval`` simulated seconds) and the scene clock (a ``foxglove.SceneUpdate`` of
:class:`~logging_tools.scene.SceneGeometry` every ``scene_interval`` simulated seconds).

A failed write (full disk, file-size limit) raises :class:`~tlp_env.base.files.WriteError`
whose one line names the file and says that ``tlp recover`` salvages what was written; the
file is then closed as it is (never finished half-way).
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from tlp_env.base.files import WriteError, open_stream, write_error_message

from . import schemas
from .scene import SceneGeometry, log_time
from .topics import (
    ANCHOR_FRAME,
    HULL_FRAME,
    PROFILE,
    TOPIC_SCENE,
    TOPIC_TELEMETRY,
    TOPIC_TENDON,
    TOPIC_TRANSFORM,
    TOPICS,
)

__all__ = ["EpisodeFile", "salvage_hint"]

def _floats(values: Any) -> list[float]:
    """An array of numbers as a list of floats (``ndarray.tolist()``: the fastest way into a
    protobuf repeated field); None: an empty list."""
    if type(values) is np.ndarray and values.dtype == np.float64 and values.ndim == 1:
        return values.tolist()
    if values is None:
        return []
    return np.asarray(values, dtype=float).ravel().tolist()


def salvage_hint(path: Path) -> str:
    """The command that salvages an unfinished recording ``path``."""
    return f"`tlp recover {path} -o {path.with_suffix('')}-recovered.mcap` salvages it"


class EpisodeFile:
    """One open MCAP file: channels, the per-step messages, the flush and scene clocks.

    Parameters
    ----------
    path : Path
        The file, created exclusively (:func:`~tlp_env.base.files.open_stream`: a link or an
        existing file there is refused, unless ``overwrite``, which unlinks it first).
    compression : {"none", "lz4", "zstd"}
        Chunk compression.
    chunk_size : int
        Largest uncompressed chunk [bytes] between flushes.
    flush_interval : float
        Simulated time [s] between flushes.
    fsync : bool
        ``os.fsync`` after each flush.
    scene_interval : float
        Simulated time [s] between scenes.
    config, sea_state : Mapping or None
        ``TLPConfig.to_dict()`` and ``SeaState.to_dict()`` of the episode (the scene).
    water_points : int
        Points of the scene's water line.
    water_half_width : float
        Half-length [m] of the water line.
    overwrite : bool
        Replace an existing file of that name.
    """

    def __init__(self, path: Path, *, compression: str, chunk_size: int,
                 flush_interval: float, fsync: bool, scene_interval: float,
                 config: Mapping[str, Any] | None, sea_state: Mapping[str, Any] | None,
                 water_points: int, water_half_width: float, overwrite: bool = False) -> None:
        from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
        from mcap.writer import CompressionType, Writer

        from tlp_env import __version__ as tlp_version

        #: The platform and its water line, for the transform and the scene.
        self.geometry = SceneGeometry(config, sea_state, water_points, water_half_width)
        self.tendon_length = self.geometry.tendon_length
        self.path = path
        self.flush_interval = flush_interval
        self.fsync = fsync
        self.scene_interval = scene_interval
        self.next_scene = -math.inf  # simulated time of the next scene (a little before)
        self.last_scene_step = -1
        self.last_shape: tuple[Any, ...] | None = None  # (t, x, y) of the last step
        self.sequence = 0
        self.next_flush = -math.inf  # simulated time of the next flush (a little before)
        self.steps = 0
        self.finished = False
        self._transform = FrameTransform(parent_frame_id=ANCHOR_FRAME, child_frame_id=HULL_FRAME)
        self._tendon = schemas.TendonState()
        self._fh = open_stream(path, force=overwrite)  # buffered: one write() per flush
        with self.writing():
            self.writer = Writer(self._fh, chunk_size=chunk_size,
                                 compression=CompressionType[compression.upper()])
            self.writer.start(profile=PROFILE, library=f"tlp-env/{tlp_version}")
            self.channels: dict[str, int] = {}
            for topic, spec in TOPICS.items():
                cls = schemas.message_class(topic)
                schema_id = self.writer.register_schema(
                    name=spec.schema, encoding="protobuf",
                    data=schemas.file_descriptor_set(cls))
                self.channels[topic] = self.writer.register_channel(
                    topic=topic, message_encoding="protobuf", schema_id=schema_id,
                    metadata=schemas.channel_metadata(topic))
        self._add = self.writer.add_message
        self._ids = tuple(self.channels[t] for t in (TOPIC_TELEMETRY, TOPIC_TENDON,
                                                     TOPIC_TRANSFORM))

    # ------------------------------------------------------------------ errors
    @contextlib.contextmanager
    def writing(self) -> Iterator[None]:
        """Turn an ``OSError`` of a write into a :class:`WriteError` (one line: the file,
        the reason, how to salvage what was written) and close the file as it is."""
        try:
            yield
        except WriteError:
            raise
        except OSError as exc:
            self.abandon()
            reason = write_error_message(exc, self.path).split(": ", 1)[1]
            raise WriteError(self.path, f"{reason}; the recording so far stays in the file "
                             f"and {salvage_hint(self.path)}", exc.errno) from None

    def abandon(self) -> None:
        """Close the file without finishing it (after a failed write)."""
        self.finished = True
        with contextlib.suppress(OSError, ValueError):  # (the buffer it could not write)
            self._fh.close()  # closes the descriptor also when the last write fails

    # ------------------------------------------------------------------ messages
    def write_step(self, step: int, t: float, step_message: bytes, x: Any, y: Any,
                   velocity: Any, tension: Any, surge: float, setdown: float, pitch: float,
                   force_flush: bool) -> None:
        """Write one step: its ``Step`` message (serialized), the tendon shape (node heights
        ``x`` and lateral displacements ``y`` [m], lateral velocities [m/s], tensions [N];
        each None if the environment has none), the hull pose (surge, set-down [m], pitch
        [rad]); the scene and a flush when due."""
        ns = log_time(t)
        seq = self.sequence
        xs, ys = _floats(x), _floats(y)
        msg = self._tendon  # one message, its fields set (faster than a new one)
        msg.time, msg.step = t, step
        msg.x[:], msg.y[:], msg.velocity[:] = xs, ys, _floats(velocity)
        if tension is not None or msg.tension:
            msg.tension[:] = _floats(tension)
        tendon_bytes = msg.SerializeToString()
        tf = self._transform
        tf.timestamp.seconds, tf.timestamp.nanos = divmod(ns, 1_000_000_000)
        tf.translation.x = surge
        tf.translation.z = self.tendon_length - setdown
        tf.rotation.y = math.sin(0.5 * pitch)
        tf.rotation.w = math.cos(0.5 * pitch)
        add, (c_step, c_tendon, c_transform) = self._add, self._ids
        try:  # (as ``with self.writing():``, inline: this runs every step)
            add(c_step, ns, step_message, ns, seq)
            add(c_tendon, ns, tendon_bytes, ns, seq)
            add(c_transform, ns, tf.SerializeToString(), ns, seq)
            if step == 0 or t >= self.next_scene:
                self.write_scene(step, t, xs, ys, seq)
            if force_flush or t >= self.next_flush:
                self.writer.flush()
                if self.fsync:
                    os.fsync(self._fh.fileno())
                self.next_flush = t + self.flush_interval - 1e-9
        except OSError as exc:
            with self.writing():
                raise exc from None
        self.last_shape = (t, xs, ys)
        self.sequence = seq + 1
        self.steps = step

    def write_scene(self, step: int, t: float, x: Any, y: Any, sequence: int) -> None:
        """A SceneUpdate at ``t`` [s] (:meth:`SceneGeometry.scene`)."""
        ns = log_time(t)
        self.writer.add_message(self.channels[TOPIC_SCENE], ns, self.geometry.scene(t, x, y),
                                ns, sequence)
        self.next_scene = t + self.scene_interval - 1e-9
        self.last_scene_step = step

    def end_scene(self, last_time: float | None,
                  current: Callable[[], tuple[Any, ...] | None]) -> None:
        """The scene of the last step recorded (at ``last_time``), if it has none yet (the
        episode end)."""
        if self.last_scene_step == self.steps or self.sequence == 0 or last_time is None:
            return
        shape = self.last_shape or current()
        if shape is None or shape[0] != last_time:
            return
        t, x, y = shape
        with self.writing():
            self.write_scene(self.steps, t, x, y, self.sequence - 1)

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """A metadata record (written at once)."""
        with self.writing():
            self.writer.add_metadata(name, dict(data))

    def finish(self) -> None:
        """Write the summary and footer and close the file (once)."""
        if self.finished:
            return
        with self.writing():
            self.writer.finish()
            self._fh.flush()
            if self.fsync:
                os.fsync(self._fh.fileno())
        self.finished = True
        self._fh.close()
