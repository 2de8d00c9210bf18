"""Recording every step of an environment to MCAP: :class:`McapRecorder`.

One file per episode (per sub-environment in a vector env): the file opens at ``reset()``
and is finished when the episode terminates or is truncated, at the next ``reset()``, at
``close()``, when ``step()`` raises, on SIGTERM and at interpreter exit. A process killed
with SIGKILL leaves a file whose last ``flush_interval`` simulated seconds are missing at
most; ``tlp recover`` salvages it (:mod:`logging_tools.recover`).

See ``docs/telemetry.md`` for the topics, schemas and metadata.
"""

from __future__ import annotations

import atexit
import datetime as _dt
import itertools
import json
import math
import os
import platform
import re
import signal
import sys
import threading
import time
import weakref
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numba.core.errors import NumbaError

from . import geometry, schemas, wire
from .fastpath import CRC_AT, HEAD, STATE_KEYS, FastFrames
from .mcap_writer import ChunkWriter
from .topics import (
    ANCHOR_FRAME,
    FILE_FORMAT_VERSION,
    HULL_FRAME,
    METADATA_EPISODE,
    METADATA_EPISODE_END,
    PROFILE,
    TOPIC_SCENE,
    TOPIC_TELEMETRY,
    TOPIC_TENDON,
    TOPIC_TRANSFORM,
    TOPICS,
)

__all__ = ["McapRecorder", "json_safe", "make_recording_vec_env", "package_versions",
           "step_fields"]

#: Telemetry keys that map one-to-one onto ``Step`` fields.
_TELEMETRY_SCALARS = tuple(
    s.name for s in schemas.STEP_FIELDS
    if 4 <= s.number <= 20 or s.name in ("cost",)
)
#: Telemetry keys consumed elsewhere (not copied into ``extra``).
_TELEMETRY_OTHER = frozenset({"time", "action", "failure", "sea_state", "tendon_x", "tendon_y",
                              "tendon_velocity", "tendon_tension"})
_COMPRESSION = ("zstd", "lz4", "none")
_instance_counter = itertools.count()


# ============================================================================ helpers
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


def _dumps(obj: Any) -> str:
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


def _flat(value: Any, space: gym.Space | None = None) -> list[float]:
    """An action or observation as a flat list of floats."""
    if value is None:
        return []
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        if space is None:
            raise ValueError(f"cannot record {type(value).__name__} values as numbers; give "
                             "the space so that gymnasium.spaces.flatten can be used") from None
        arr = np.asarray(gym.spaces.flatten(space, value), dtype=float)
    return arr.ravel().tolist()


def _is_number(value: Any) -> bool:
    return isinstance(value, (bool, int, float, np.bool_, np.integer, np.floating))


def _ns(t: float) -> int:
    """Simulated time [s] -> MCAP log time [ns] (clipped at 0)."""
    return max(0, round(t * 1e9))


# the protobuf wire format of the hot messages (names kept for the tests and old imports)
_len_field = wire.len_field
_timestamp = wire.timestamp
_points3 = wire.points3


def _doubles(value: Any, space: gym.Space | None = None) -> bytes:
    """An action or observation as raw little-endian doubles (``_flat``, packed)."""
    if value is None:
        return b""
    try:
        return np.asarray(value, dtype="<f8").tobytes()  # C order: as ravel()
    except (TypeError, ValueError):
        return np.asarray(_flat(value, space), dtype="<f8").tobytes()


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
        "action": _flat(action, action_space),
        "observation": _flat(observation, observation_space),
    }
    for key in _TELEMETRY_SCALARS:
        if key in tel:
            value = tel[key]
            fields[key] = bool(value) if key in ("keel_dry", "deck_wet") else float(value)
    applied = tel.get("action")
    if applied is not None:
        a = np.asarray(applied, dtype=float).ravel()
        if a.size == 1:
            fields["action_applied"] = float(a[0])
    terms: dict[str, float] = {}
    extra: dict[str, float] = {}
    for key, value in tel.items():
        if key in _TELEMETRY_OTHER or key in fields or not _is_number(value):
            continue
        if key.startswith("reward_"):
            terms[key] = float(value)
        else:
            extra[key] = float(value)
    if info:  # info entries that the telemetry does not already hold with the same value
        for key, value in info.items():
            if not _is_number(value):
                continue
            value = float(value)
            known = tel.get(key)
            if _is_number(known) and (float(known) == value or value != value == known):
                continue
            extra[f"info.{key}"] = value
    fields["reward_terms"] = terms
    fields["extra"] = extra
    return fields


# ============================================================================ signals
_ACTIVE: weakref.WeakSet[McapRecorder] = weakref.WeakSet()
_PREVIOUS_HANDLERS: dict[int, Any] = {}
_critical_depth = 0
_pending_signals: list[int] = []


def _finish_all(closed_by: str) -> None:
    for rec in list(_ACTIVE):
        try:
            rec._finish(closed_by=closed_by)
        except Exception as exc:  # pragma: no cover - best effort at exit
            print(f"logging_tools: could not finish {rec.current_path}: {exc}", file=sys.stderr)


def _on_signal(signum: int, frame: Any) -> None:
    if _critical_depth > 0:  # a recorder is writing: finish once it is done
        _pending_signals.append(signum)
        return
    _terminate(signum, frame)


def _terminate(signum: int, frame: Any) -> None:
    _finish_all(closed_by=f"signal {signal.Signals(signum).name}")
    previous = _PREVIOUS_HANDLERS.pop(signum, signal.SIG_DFL)
    signal.signal(signum, previous if previous is not None else signal.SIG_DFL)
    if callable(previous):
        previous(signum, frame)
    else:  # default action: die of the same signal
        os.kill(os.getpid(), signum)


def _install_signal_handler() -> None:
    if threading.current_thread() is not threading.main_thread():
        return
    current = signal.getsignal(signal.SIGTERM)
    if current is _on_signal or current == signal.SIG_IGN:
        return
    _PREVIOUS_HANDLERS[signal.SIGTERM] = current
    signal.signal(signal.SIGTERM, _on_signal)


def _enter_critical() -> None:
    global _critical_depth
    _critical_depth += 1


def _leave_critical() -> None:
    global _critical_depth
    _critical_depth -= 1
    if _critical_depth == 0 and _pending_signals:
        _terminate(_pending_signals.pop(0), None)


@contextmanager
def _critical() -> Iterator[None]:
    """Defer SIGTERM while a file is being written (``McapRecorder.step`` does the same
    inline: cheaper)."""
    _enter_critical()
    try:
        yield
    finally:
        _leave_critical()


atexit.register(_finish_all, "atexit")


# ============================================================================ the file
class _EpisodeFile:
    """One open MCAP file: channels, the flush clock and the Foxglove geometry."""

    def __init__(self, path: Path, *, compression: str, chunk_size: int,
                 flush_interval: float, fsync: bool, scene_interval: float,
                 config: Mapping[str, Any] | None, sea_state: Mapping[str, Any] | None,
                 water_points: int, water_half_width: float) -> None:
        from tlp_env import __version__ as tlp_version

        self.path = path
        self.flush_interval = flush_interval
        self.fsync = fsync
        self.scene_interval = scene_interval
        self.next_scene = -math.inf  # simulated time of the next scene (a little before)
        self.last_scene_step = -1
        self.last_shape: tuple[Any, ...] | None = None  # (t, x, y) of the last step
        # unbuffered: each flush (one chunk) is one write() to the operating system
        self._fh = open(path, "wb", buffering=0)  # closed in finish()
        self.writer = ChunkWriter(self._fh, compression=compression, chunk_size=chunk_size,
                                  profile=PROFILE, library=f"tlp-env/{tlp_version}")
        self.channels: dict[str, int] = {}
        for topic, spec in TOPICS.items():
            cls = schemas.message_class(topic)
            schema_id = self.writer.register_schema(
                name=spec.schema, encoding="protobuf", data=schemas.file_descriptor_set(cls))
            meta = {"schema_version": str(spec.version)}
            unit = schemas.units(topic)
            if unit:
                meta["units"] = json.dumps(unit, sort_keys=True)
            self.channels[topic] = self.writer.register_channel(
                topic=topic, message_encoding="protobuf", schema_id=schema_id, metadata=meta)
        self.frames = wire.frame_ids(ANCHOR_FRAME, HULL_FRAME)
        self.cid_telemetry = self.channels[TOPIC_TELEMETRY]
        self.cid_tendon = self.channels[TOPIC_TENDON]
        self.cid_transform = self.channels[TOPIC_TRANSFORM]
        self.cid_scene = self.channels[TOPIC_SCENE]
        self.sequence = 0
        self.next_flush = -math.inf  # simulated time of the next flush (a little before)
        self.steps = 0
        self.finished = False
        # geometry of the platform, for the transform and the scene
        cfg = config or {}
        self.tendon_length = float(cfg.get("tendon", {}).get("length", 0.0))
        self.tendon_diameter = float(cfg.get("tendon", {}).get("outer_diameter", 1.0))
        self.hull_length = float(cfg.get("hull", {}).get("length", 0.0))
        self.hull_diameter = float(cfg.get("hull", {}).get("outer_diameter", 0.0))
        self.depth = float(cfg.get("site", {}).get("depth", 0.0))
        self._water: tuple[Any, np.ndarray, np.ndarray, float] | None = None
        if sea_state and cfg and water_points >= 2:
            self._setup_water(sea_state, cfg, water_points, water_half_width)

    def _setup_water(self, sea_state: Mapping[str, Any], cfg: Mapping[str, Any],
                     points: int, half_width: float) -> None:
        from tlp_env import waves

        sea = waves.SeaState.from_dict(dict(sea_state))
        ys = np.linspace(-half_width, half_width, points)
        ramp = float(cfg.get("numerics", {}).get("ramp_duration", 0.0))
        if not sea.has_waves:
            self._water = (None, ys, None, ramp)
            return
        comps = waves.wave_components(sea, self.depth, float(cfg["site"].get("gravity", 9.81)))
        # cos(k y + eps - w t) = cos(k y + eps) cos(w t) + sin(k y + eps) sin(w t)
        phase = comps.k[None, :] * ys[:, None] + comps.phase[None, :]
        self._water = (comps, ys, (np.cos(phase), np.sin(phase)), ramp)

    def water_line(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(y [m], surface height above the anchor [m]) of the water line at time ``t``."""
        assert self._water is not None
        comps, ys, tables, ramp = self._water
        if comps is None:
            return ys, np.full(ys.shape, self.depth)
        wt = comps.omega * t
        eta = tables[0] @ (comps.amplitude * np.cos(wt)) + tables[1] @ (
            comps.amplitude * np.sin(wt))
        return ys, self.depth + float(geometry.ramp(t, ramp)) * eta

    def _static_scene(self) -> None:
        """Pre-serialized parts of the SceneUpdate that do not change."""
        from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
        from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity

        def line(thickness: float, scale_invariant: bool, rgba: tuple[float, ...]) -> bytes:
            msg = LinePrimitive(type=LinePrimitive.LINE_STRIP, thickness=thickness,
                                scale_invariant=scale_invariant)
            msg.pose.orientation.w = 1.0
            msg.color.r, msg.color.g, msg.color.b, msg.color.a = rgba
            return msg.SerializeToString()

        self._tendon_entity = SceneEntity(frame_id=ANCHOR_FRAME, id="tendon").SerializeToString()
        self._tendon_line = line(self.tendon_diameter, False, (0.85, 0.35, 0.1, 1.0))
        self._water_entity = SceneEntity(frame_id=ANCHOR_FRAME, id="water").SerializeToString()
        self._water_line = line(2.0, True, (0.1, 0.4, 0.9, 1.0))
        hull = SceneEntity(frame_id=HULL_FRAME, id="hull", frame_locked=True)
        if self.hull_length > 0.0:  # the column, keel at the frame origin
            cyl = hull.cylinders.add(bottom_scale=1.0, top_scale=1.0)
            cyl.pose.position.z = 0.5 * self.hull_length
            cyl.pose.orientation.w = 1.0
            cyl.size.x = cyl.size.y = self.hull_diameter
            cyl.size.z = self.hull_length
            cyl.color.r, cyl.color.g, cyl.color.b, cyl.color.a = 0.8, 0.8, 0.85, 1.0
        self._hull_entity = hull.SerializeToString()

    def scene_parts(self) -> dict[str, Any]:
        """The constant parts of the SceneUpdate and the water line's tables (for the
        compiled fast path, which writes the same message)."""
        if not hasattr(self, "_hull_entity"):
            self._static_scene()
        water = None
        if self._water is not None:
            comps, ys, tables, ramp = self._water
            water = (ys, self.depth, tables, comps, ramp)
        return {"tendon_entity": self._tendon_entity, "tendon_line": self._tendon_line,
                "hull_entity": self._hull_entity, "water_entity": self._water_entity,
                "water_line": self._water_line, "water": water}

    def scene(self, t: float, x: np.ndarray, y: np.ndarray) -> bytes:
        """A serialized ``foxglove.SceneUpdate``: tendon and water lines in the anchor frame,
        the hull column locked to the hull frame (assembled from protobuf fields: the points
        are encoded with numpy, 50 times faster than message by message)."""
        if not hasattr(self, "_hull_entity"):
            self._static_scene()
        ns = _ns(t)
        stamp = _len_field(1, _timestamp(ns))
        tendon = _len_field(11, self._tendon_line + _points3(y, x))
        parts = [_len_field(2, stamp + self._tendon_entity + tendon),
                 _len_field(2, stamp + self._hull_entity)]
        if self._water is not None:
            ys, zs = self.water_line(t)
            water = _len_field(11, self._water_line + _points3(ys, zs))
            parts.append(_len_field(2, stamp + self._water_entity + water))
        return b"".join(parts)

    def write(self, topic: str, t: float, data: bytes, sequence: int | None = None) -> None:
        self.writer.add_message(self.channels[topic], _ns(t), data,
                                self.sequence if sequence is None else sequence)

    def scene_written(self, step: int, t: float) -> None:
        self.next_scene = t + self.scene_interval - 1e-9
        self.last_scene_step = step

    def write_scene(self, step: int, t: float, x: np.ndarray, y: np.ndarray,
                    sequence: int) -> None:
        self.write(TOPIC_SCENE, t, self.scene(t, x, y), sequence)
        self.scene_written(step, t)

    def end_scene(self, last_time: float | None,
                  current: Callable[[], tuple[Any, ...] | None]) -> None:
        """The scene of the last step recorded (at ``last_time``), if it has none yet (the
        episode end); ``current()`` gives ``(t, x, y)`` of the environment now, used when
        the step did not keep its shape (the fast path) and the environment is still at
        that step."""
        if self.last_scene_step == self.steps or self.sequence == 0 or last_time is None:
            return
        shape = self.last_shape
        if shape is None:
            shape = current()
            if shape is None or shape[0] != last_time:
                return  # the environment has moved on (an exception inside step())
        t, x, y = shape
        self.write_scene(self.steps, t, x, y, self.sequence - 1)

    def flushed(self, t: float) -> None:
        """After the writer ended a chunk (its bytes are the operating system's)."""
        if self.fsync:
            os.fsync(self._fh.fileno())
        self.next_flush = t + self.flush_interval - 1e-9

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        self.writer.add_metadata(name, dict(data))

    def finish(self) -> None:
        if self.finished:
            return
        self.finished = True
        try:
            self.writer.finish()
        finally:
            self._fh.close()


# ============================================================================ the wrapper
class McapRecorder(gym.Wrapper):
    """Record every step of an environment to MCAP, one file per episode.

    Each file holds the state after ``reset()`` (step 0) and after every ``step()``: the
    scalars of ``env.unwrapped.telemetry()`` with the action, observation, reward, reward
    terms, cost and termination (topic ``/tlp/telemetry``), the tendon shape
    (``/tlp/tendon``), the hull pose as a ``foxglove.FrameTransform``
    (``/tlp/hull/transform``), and every ``scene_interval`` simulated seconds a
    ``foxglove.SceneUpdate`` of tendon, hull and water surface (``/tlp/scene``); and
    metadata enough to re-simulate the episode (``TLPConfig.to_dict()``, sea state, seed,
    env id and kwargs, package versions). A ``TLPEnv`` is written by a compiled fast path
    (:mod:`logging_tools.fastpath`), any other environment through ``telemetry()``.

    Wrap the environment directly (inside any wrapper that changes actions), so that the
    recorded actions are the ones the environment receives.

    Parameters
    ----------
    env : gymnasium.Env
        The environment; ``env.unwrapped`` should provide ``telemetry()`` and
        ``episode_metadata()`` (as ``tlp_env.env.TLPEnv`` does).
    path : str or Path
        A directory (created if needed; one file per episode, named
        ``{name}-ep{episode:05d}.mcap``) or a ``.mcap`` file (the first episode; later
        episodes go to ``{stem}-ep{episode:05d}.mcap`` beside it).
    flush_interval : float
        Simulated time [s] between flushes (each ends an MCAP chunk and hands the bytes
        to the operating system): a SIGKILL loses at most this much; ``0`` flushes every
        step.
    compression : {"none", "lz4", "zstd"}
        Chunk compression. ``none`` (default): the fast path writes a chunk per step in one
        call (the doubles of a step barely compress: ``lz4`` makes files about 12 %
        smaller at about 5 us per flush, ``zstd`` about 15 % at about 20 us).
    chunk_size : int
        Largest uncompressed chunk [bytes] between flushes.
    scene_interval : float
        Simulated time [s] between ``SceneUpdate`` messages (geometry for Foxglove's 3D
        panel; the transform and the tendon topics have every step): one after reset,
        then every ``scene_interval`` seconds and one of the last step when the file is
        finished (default 10 s). ``0`` writes one every step (a SceneUpdate is about as
        big as the other three messages together).
    water_points : int
        Points of the water-surface line in the scene (``0``: no water line).
    water_half_width : float
        Half-length [m] of the water-surface line, centred on the anchor.
    fsync : bool
        ``os.fsync`` after each flush (also survives a power cut; slower).
    name : str, optional
        File-name prefix in a directory (default: env id, UTC time, process and recorder
        number).
    sub_env : int, optional
        Index of this environment in a vector environment (metadata and file names).
    handle_sigterm : bool
        Finish open files on SIGTERM, then die of it as before (main thread only).
    fast_path : bool
        Write the steps of a ``TLPEnv`` with the compiled fast path
        (:mod:`logging_tools.fastpath`; the same messages); ``False``: through
        ``telemetry()`` and the protobuf classes, as for any other environment.
    """

    def __init__(self, env: gym.Env, path: str | os.PathLike[str], *,
                 flush_interval: float = 1.0, compression: str = "none",
                 chunk_size: int = 256 * 1024, scene_interval: float = 10.0,
                 water_points: int = 41,
                 water_half_width: float = 200.0, fsync: bool = False,
                 name: str | None = None, sub_env: int | None = None,
                 handle_sigterm: bool = True, fast_path: bool = True) -> None:
        super().__init__(env)
        if compression not in _COMPRESSION:
            raise ValueError(f"compression must be one of {_COMPRESSION}, got {compression!r}")
        if not (isinstance(flush_interval, (int, float)) and flush_interval >= 0.0):
            raise ValueError(f"flush_interval must be >= 0 s, got {flush_interval!r}")
        if not (isinstance(chunk_size, int) and chunk_size > 0):
            raise ValueError(f"chunk_size must be a positive number of bytes, got {chunk_size!r}")
        if not (isinstance(scene_interval, (int, float)) and scene_interval >= 0.0):
            raise ValueError(f"scene_interval must be >= 0 s, got {scene_interval!r}")
        self._options = {
            "flush_interval": float(flush_interval), "compression": compression,
            "chunk_size": chunk_size, "scene_interval": float(scene_interval),
            "water_points": int(water_points), "water_half_width": float(water_half_width),
            "fsync": bool(fsync), "fast_path": bool(fast_path),
        }
        self._target = Path(path)
        self._single_file = self._target.suffix == ".mcap"
        instance = next(_instance_counter)
        self.sub_env = sub_env
        if name is None:
            env_id = getattr(getattr(env, "spec", None), "id", None) or type(env.unwrapped).__name__
            slug = re.sub(r"[^A-Za-z0-9._-]+", "_", env_id).strip("_")
            stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%S")
            who = f"env{sub_env}" if sub_env is not None else f"r{instance}"
            name = f"{slug}-{stamp}-p{os.getpid()}-{who}"
        self._name = name
        self._handle_sigterm = handle_sigterm
        self._file: _EpisodeFile | None = None
        self._episode = -1
        self._step = 0
        self._episode_reward = 0.0
        self._episode_cost = 0.0
        self._last: tuple[Any, ...] = (None, False, False, "")  # time, end flags, failure
        self._base: Any = env.unwrapped
        self._fast: FastFrames | None = None
        self._fast_state: Any = None
        self._action_space = env.action_space
        self._observation_space = env.observation_space
        self._wall_start = 0.0
        self._warned_no_file = False
        #: Paths of every file this recorder has opened, in order.
        self.paths: list[Path] = []

    # ------------------------------------------------------------------ public
    @property
    def current_path(self) -> Path | None:
        """The file being written, or ``None`` between episodes."""
        return self._file.path if self._file is not None else None

    @property
    def episode(self) -> int:
        """Index of the current (or last) episode, -1 before the first reset."""
        return self._episode

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Reset the environment, finish the previous file and start the next one."""
        self._finish(closed_by="reset")
        obs, info = self.env.reset(seed=seed, options=options)
        self._episode += 1
        self._step = 0
        self._episode_reward = 0.0
        self._episode_cost = 0.0
        self._wall_start = time.perf_counter()
        with _critical():
            self._open(seed, options)
            self._write_step(None, obs, 0.0, False, False, info, force_flush=True)
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Step the environment and record the step; finish the file at the episode end."""
        if self._file is None:
            if not self._warned_no_file:
                self._warned_no_file = True
                gym.logger.warn("McapRecorder: step() outside an episode (call reset() first); "
                                "the step is not recorded")
            return self.env.step(action)
        try:
            obs, reward, terminated, truncated, info = self.env.step(action)
        except BaseException as exc:
            self._finish(closed_by=f"exception in step(): {type(exc).__name__}: {exc}")
            raise
        self._step += 1
        self._episode_reward += float(reward)
        global _critical_depth
        _critical_depth += 1  # _enter_critical() and _leave_critical(), inline (every step)
        try:
            fast = self._fast  # the compiled fast path, else the generic one
            if fast is None or self._base.sim_state is not self._fast_state or \
                    not self._record_fast(self._file, fast, action, obs, reward, terminated,
                                          truncated, info, False):
                self._record(action, obs, reward, terminated, truncated, info)
            if terminated or truncated:
                self._finish(closed_by="terminated" if terminated else "truncated")
        finally:
            _critical_depth -= 1
            if not _critical_depth and _pending_signals:
                _terminate(_pending_signals.pop(0), None)
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        """Finish the open file, then close the environment."""
        self._finish(closed_by="close")
        super().close()

    # ------------------------------------------------------------------ internals
    def _next_path(self) -> Path:
        if self._single_file:
            self._target.parent.mkdir(parents=True, exist_ok=True)
            if self._episode == 0:
                return self._target
            return self._target.with_name(f"{self._target.stem}-ep{self._episode:05d}.mcap")
        self._target.mkdir(parents=True, exist_ok=True)
        return self._target / f"{self._name}-ep{self._episode:05d}.mcap"

    def _episode_metadata(self, seed: int | None, options: Any) -> dict[str, Any]:
        base = self.env.unwrapped
        getter: Callable[[], dict[str, Any]] | None = getattr(base, "episode_metadata", None)
        meta: dict[str, Any] = dict(getter()) if callable(getter) else {}
        spec = getattr(self.env, "spec", None) or getattr(base, "spec", None)
        if spec is not None:
            meta.setdefault("env_id", spec.id)
            meta.setdefault("env_kwargs", dict(spec.kwargs))
            meta.setdefault("max_episode_steps", spec.max_episode_steps)
        meta.setdefault("env_id", None)
        meta.setdefault("env_kwargs", {})
        meta.setdefault("seed", seed)
        meta["env_entry_point"] = f"{type(base).__module__}:{type(base).__qualname__}"
        meta["reset_seed"] = seed
        meta["reset_options"] = options
        meta["episode"] = self._episode
        meta["sub_env"] = self.sub_env
        meta["action_space"] = repr(self.env.action_space)
        meta["observation_space"] = repr(self.env.observation_space)
        space = self.env.action_space
        if isinstance(space, gym.spaces.Box):
            meta["action_shape"] = list(space.shape)
            meta["action_dtype"] = str(space.dtype)
        meta["file_format_version"] = FILE_FORMAT_VERSION
        meta["versions"] = package_versions()
        meta["recorder"] = self._options
        meta["created_utc"] = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
        return meta

    def _open(self, seed: int | None, options: Any) -> None:
        meta = self._episode_metadata(seed, options)
        path = self._next_path()
        o = self._options
        self._file = _EpisodeFile(
            path, compression=o["compression"], chunk_size=o["chunk_size"],
            flush_interval=o["flush_interval"], fsync=o["fsync"],
            scene_interval=o["scene_interval"], config=meta.get("config"),
            sea_state=meta.get("sea_state"), water_points=o["water_points"],
            water_half_width=o["water_half_width"])
        self._file.add_metadata(METADATA_EPISODE, {k: _dumps(v) for k, v in meta.items()})
        weakref.finalize(self, self._file.finish)  # a recorder dropped without close()
        self.paths.append(path)
        self._last = (None, False, False, "")
        self._setup_fast_path()
        if self._handle_sigterm:
            _install_signal_handler()
        _ACTIVE.add(self)

    def _setup_fast_path(self) -> None:
        """Use the compiled fast path (:mod:`logging_tools.fastpath`) for a ``TLPEnv``
        (its physics state, ``TELEMETRY_SCALARS``, ``telemetry_scalars()``,
        ``telemetry_controls()``, ``tendon_sources()``), once a frame of the reset state
        matches the environment's own telemetry bit for bit; otherwise every step goes
        through ``telemetry()`` (any environment)."""
        base = self._base = self.env.unwrapped
        self._action_space = self.env.action_space
        self._observation_space = self.env.observation_space
        self._fast = None
        f = self._file
        if not self._options["fast_path"]:
            return
        keys = getattr(base, "TELEMETRY_SCALARS", None)
        state = getattr(base, "sim_state", None)
        if f is None or keys is None or state is None or not all(
                callable(getattr(base, name, None)) for name in (
                    "telemetry_scalars", "telemetry_controls", "tendon_sources",
                    "tendon_arrays")):
            return
        try:
            keys = tuple(keys)
            values = base.telemetry_scalars()
            layout = wire.StepLayout(keys, values, self._episode)
            arrays = (state.z, state.zv, state.dg, state.st, base.tendon_sources()[0])
            if any(not isinstance(a, np.ndarray) or a.dtype != np.float64 or a.ndim != 1
                   for a in arrays):
                return
            fast = FastFrames(layout, (f.cid_telemetry, f.cid_tendon, f.cid_transform,
                                       f.cid_scene), f.frames, f.tendon_length,
                              float(values[keys.index("current_hull")]), arrays,
                              f.scene_parts())
            controls = base.telemetry_controls()
            k = len(keys) - len(controls)
            if k != len(STATE_KEYS) or tuple(values[k:]) != tuple(controls) or \
                    not fast.check(values, base.tendon_arrays()):
                return
        except (TypeError, ValueError, AttributeError, KeyError):
            return
        self._fast = fast
        self._fast_state = state

    def _write_step(self, action: Any, obs: Any, reward: Any, terminated: Any,
                    truncated: Any, info: dict[str, Any], force_flush: bool = False) -> None:
        """Record one step (and flush when due): the fast path if it can, else the generic
        one (``step()`` does the same inline)."""
        fast = self._fast
        if fast is None or self._base.sim_state is not self._fast_state or \
                not self._record_fast(self._file, fast, action, obs, reward, terminated,
                                      truncated, info, force_flush):
            self._record(action, obs, reward, terminated, truncated, info, force_flush)

    def _record(self, action: Any, obs: Any, reward: Any, terminated: Any, truncated: Any,
                info: dict[str, Any], force_flush: bool = False) -> None:
        """Write the messages of one step (and flush when due) the generic way: any
        environment, from its telemetry dict, ``step_fields`` and the protobuf classes."""
        f = self._file
        assert f is not None
        step = self._step
        t, failure, cost, surge, setdown, pitch, x, y, arrays, data = self._generic(
            action, obs, reward, terminated, truncated, info)
        ns = _ns(t)
        add, seq = f.writer.add_message, f.sequence
        add(f.cid_telemetry, ns, data, seq)
        add(f.cid_tendon, ns, wire.tendon_state(t, step, arrays), seq)
        add(f.cid_transform, ns, wire.frame_transform(
            ns, f.frames, surge, f.tendon_length - setdown, pitch), seq)
        if step == 0 or t >= f.next_scene:
            f.write_scene(step, t, x, y, seq)
        flush = force_flush or t >= f.next_flush
        if flush:
            f.writer.flush()
        self._episode_cost += cost
        f.last_shape = (t, x, y)
        f.sequence += 1
        f.steps = step
        self._last = (t, terminated, truncated, failure)
        if flush:
            f.flushed(t)

    def _record_fast(self, f: _EpisodeFile, fast: FastFrames, action: Any, obs: Any,
                     reward: Any, terminated: Any, truncated: Any, info: dict[str, Any],
                     force_flush: bool) -> bool:
        """``_record`` by the compiled fast path (the kernel reads the physics state,
        Python the controls and ``info``); False if this step cannot take it."""
        controls = self._base.telemetry_controls()
        cost, failure = fast.pick(controls)
        t = float(fast.st[0])
        step = self._step
        ns = round(t * 1e9) if t > 0.0 else 0
        scene = t >= f.next_scene or step == 0
        flush = force_flush or t >= f.next_flush
        writer = f.writer
        chunk = flush and writer.takes_chunk and not writer.pending
        try:
            ends = fast.write(controls, step, ns, f.sequence, action, obs, reward, terminated,
                              truncated, info, t, failure, scene, chunk)
        except (TypeError, ValueError, NumbaError):  # (types the kernel cannot take)
            return False
        if ends is None:
            return False
        offsets = fast.index_offsets_scene if scene else fast.index_offsets
        if chunk:  # one chunk per step, made by the kernel: one write()
            writer.add_chunk(fast.view, ends[0], ends[1], ns, offsets, CRC_AT)
        else:
            writer.add_frame(fast.view, HEAD, ends[0], ends[1], lambda: fast.entries(scene),
                             offsets, ns, flush)
        if scene:
            f.scene_written(step, t)
        if flush:
            f.next_flush = t + f.flush_interval - 1e-9
            if f.fsync:
                os.fsync(writer.fileno())
        self._episode_cost += cost
        f.last_shape = None  # (the scene at the end asks the environment)
        f.sequence += 1
        f.steps = step
        self._last = (t, terminated, truncated, failure)
        return True

    def _generic(self, action: Any, obs: Any, reward: Any, terminated: Any, truncated: Any,
                 info: dict[str, Any]) -> tuple[Any, ...]:
        """One step from ``telemetry()`` (any environment): the values ``_record`` uses."""
        tel = self._base.telemetry()
        fields = step_fields(tel, step=self._step, episode=self._episode, action=action,
                             observation=obs, reward=reward, terminated=terminated,
                             truncated=truncated, info=info, action_space=self._action_space,
                             observation_space=self._observation_space)
        x = np.asarray(tel.get("tendon_x", ()), dtype="<f8")
        y = np.asarray(tel.get("tendon_y", ()), dtype="<f8")
        arrays = (_doubles(x), _doubles(y), _doubles(tel.get("tendon_velocity")),
                  _doubles(tel.get("tendon_tension")))
        return (fields["time"], fields["failure"], fields.get("cost", 0.0),
                float(tel.get("surge", 0.0)), float(tel.get("setdown", 0.0)),
                float(tel.get("pitch", 0.0)), x, y, arrays,
                schemas.Step(**fields).SerializeToString())

    def _current_shape(self) -> tuple[Any, ...] | None:
        """``(t, tendon x, tendon y)`` of the environment now (for the scene at the end)."""
        try:
            if self._fast is not None:
                x, y, _ = self._base.tendon_arrays()
                return float(self._fast.st[0]), x, y
            tel = self._base.telemetry()
            return (float(tel["time"]), np.asarray(tel.get("tendon_x", ()), dtype="<f8"),
                    np.asarray(tel.get("tendon_y", ()), dtype="<f8"))
        except Exception:  # no scene rather than no file
            return None

    def _finish(self, *, closed_by: str) -> None:
        f = self._file
        if f is None:
            return
        self._file = None
        _ACTIVE.discard(self)
        try:
            time_end, terminated, truncated, failure = self._last
            end = {
                "steps": f.steps, "time_end": time_end, "terminated": bool(terminated),
                "truncated": bool(truncated), "failure": failure,
                "reward_total": self._episode_reward, "cost_total": self._episode_cost,
                "closed_by": closed_by, "wall_time": time.perf_counter() - self._wall_start,
            }
            f.end_scene(time_end, self._current_shape)
            f.add_metadata(METADATA_EPISODE_END, {k: _dumps(v) for k, v in end.items()})
        finally:
            f.finish()


# ============================================================================ vector envs
def make_recording_vec_env(env_id: str, num_envs: int, path: str | os.PathLike[str], *,
                           vectorization_mode: str = "sync",
                           recorder_kwargs: dict[str, Any] | None = None,
                           vector_kwargs: dict[str, Any] | None = None,
                           **env_kwargs: Any) -> gym.vector.VectorEnv:
    """A Gymnasium vector environment whose every sub-environment records its episodes.

    Each sub-environment is wrapped in a :class:`McapRecorder` writing to the directory
    ``path`` with ``sub_env`` set to its index: one file per sub-environment and episode,
    ``{env_id}-{time}-p{pid}-env{i}-ep{k:05d}.mcap``. (With stable-baselines3, the same is
    ``make_vec_env(env_id, n_envs, wrapper_class=McapRecorder,
    wrapper_kwargs={"path": path})``.)

    Parameters
    ----------
    env_id : str
        Registered environment id, e.g. ``"tlp_env/StationKeeping-v0"``.
    num_envs : int
        Number of sub-environments.
    path : str or Path
        Directory of the recordings.
    vectorization_mode : {"sync", "async"}
        ``SyncVectorEnv`` or ``AsyncVectorEnv`` (sub-processes).
    recorder_kwargs : dict, optional
        Keyword arguments of :class:`McapRecorder`.
    vector_kwargs : dict, optional
        Keyword arguments of the vector environment class.
    **env_kwargs
        Passed to ``gymnasium.make``.
    """
    if vectorization_mode not in ("sync", "async"):
        raise ValueError(f"vectorization_mode must be 'sync' or 'async', got "
                         f"{vectorization_mode!r}")
    rkw = dict(recorder_kwargs or {})
    directory = Path(path)
    if directory.suffix == ".mcap":
        raise ValueError("make_recording_vec_env needs a directory, not a .mcap file")

    def factory(index: int) -> Callable[[], gym.Env]:
        def make() -> gym.Env:
            return McapRecorder(gym.make(env_id, **env_kwargs), directory, sub_env=index,
                                **rkw)
        return make

    fns = [factory(i) for i in range(num_envs)]
    cls = gym.vector.SyncVectorEnv if vectorization_mode == "sync" else gym.vector.AsyncVectorEnv
    return cls(fns, **(vector_kwargs or {}))
