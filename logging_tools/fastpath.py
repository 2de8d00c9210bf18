"""The recorder's fast path for ``TLPEnv``: one compiled call writes the MCAP records of
a step.

A recorded step is three protobuf messages (``tlp_env.telemetry.Step``,
``tlp_env.telemetry.TendonState``, ``foxglove.FrameTransform``; every
``scene_interval`` a ``foxglove.SceneUpdate`` too) in MCAP message records, followed by
their message index records, and usually a chunk of its own: about 2.4 kB, mostly of
fixed layout. Written from Python, even with precomputed keys and one ``struct`` call per
message, that takes some hundred Python-level operations per step, each of which costs
more than its work once the physics step in between has evicted the caches: about half a
physics step in all. Here a *program* describes the bytes once per episode (built in
Python from :class:`~logging_tools.wire.StepLayout`: constant bytes and typed values in
field order) and the numba function
:func:`~logging_tools.frame_kernel.write_frame` runs it. It reads the physics
state itself (``OP_STATE``: the formulas of ``TLPEnv.telemetry_scalars()``, checked bit
for bit at every episode start by :meth:`FastFrames.check`); Python passes
``TLPEnv.telemetry_controls()``, the action, observation and ``info`` values, and writes
the result.

The operations of the program are described in :mod:`logging_tools.frame_kernel`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from operator import itemgetter
from typing import Any

import numpy as np

from tlp_env.physics.kinematics import ramp_factor

from . import wire
from .frame_kernel import (
    ARRAY_ACTION,
    ARRAY_HEIGHTS,
    ARRAY_OBSERVATION,
    ARRAY_POSITIONS,
    ARRAY_VELOCITIES,
    CRC_AT,
    HEAD,
    MAX_MESSAGES,
    N_INTS,
    OP_BYTES,
    OP_CONST,
    OP_END,
    OP_F8,
    OP_FIELDS,
    OP_INDEX,
    OP_INFO,
    OP_LENGTH,
    OP_MESSAGE,
    OP_PACKED,
    OP_POINTS,
    OP_SKIP,
    OP_STAMP,
    OP_STATE,
    OP_STOP,
    OP_VARINT,
    P_SCENE,
    P_STEP,
    POINT_BYTES,
    POINTS_TENDON,
    POINTS_WATER,
    S_LENGTH,
    S_PYTHON,
    S_QW,
    S_QY,
    S_TF_Z,
    STATE_KEYS,
    STATE_SOURCES,
    water_surface,
    write_frame,
)
from .schemas import TendonState

__all__ = ["CRC_AT", "HEAD", "STATE_KEYS", "FastFrames", "write_frame"]


class _Program:
    """Operations and their constant bytes, in order; the rows of runs of fields after
    them."""

    def __init__(self) -> None:
        self.ops: list[tuple[int, int, int, int]] = []
        self.rows: list[tuple[int, int, int, int]] = []
        self.consts = bytearray()

    def run(self, kind: int, rows: Sequence[tuple[bytes, int, int]]) -> None:
        """An OP_FIELDS or OP_INFO of ``rows`` ``(prefix, k, c)`` (``c``: is_bool or i)."""
        self.ops.append((kind, len(self.rows), len(rows), 0))
        for prefix, k, c in rows:
            self.rows.append((len(self.consts), len(prefix), k, c))
            self.consts += prefix

    def const(self, data: bytes) -> None:
        if data:
            self.ops.append((OP_CONST, len(self.consts), len(data), 0))
            self.consts += data

    def op(self, kind: int, a: int = 0, b: int = 0, c: int = 0) -> None:
        self.ops.append((kind, a, b, c))

    def keyed(self, kind: int, key: bytes, c: int) -> None:
        self.ops.append((kind, len(self.consts), len(key), c))
        self.consts += key

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        first = len(self.ops) + 1  # the rows follow OP_STOP
        ops = [(kind, a + first, b, c) if kind in (OP_FIELDS, OP_INFO) else (kind, a, b, c)
               for kind, a, b, c in self.ops]
        return (np.array([*ops, (OP_STOP, 0, 0, 0), *self.rows], dtype=np.int64).reshape(-1, 4),
                np.frombuffer(bytes(self.consts) or b"\0", dtype=np.uint8).copy())


_EMPTY_BYTES = np.zeros(0, dtype=np.uint8)
_EMPTY_F8 = np.zeros(0)


_F8 = np.dtype(np.float64)


def _vector(value: Any) -> np.ndarray:
    """An action or observation as a 1-D array of doubles, as ``np.asarray(value,
    dtype=float)`` converts it (one dtype: one compiled :func:`write_frame`, not one per
    dtype of the environment's spaces)."""
    if type(value) is np.ndarray and value.ndim == 1:
        if value.dtype == _F8:
            return value
        if value.dtype.kind in "fiub":
            return value.astype(np.float64)
    if value is None:
        return _EMPTY_F8
    return np.asarray(value, dtype=np.float64).ravel()


class _Episode:
    """A program (for one layout of ``info``) and its source vector."""

    def __init__(self, ops: np.ndarray, consts: np.ndarray, src: np.ndarray,
                 info: wire.InfoLayout | None) -> None:
        self.ops, self.consts, self.src, self.info = ops, consts, src, info


class FastFrames:
    """The fast path of one episode file (``TLPEnv``): :meth:`write` a step into
    :attr:`out`.

    Parameters
    ----------
    layout : logging_tools.wire.StepLayout
        Where the telemetry goes in a ``Step``; its keys start with :data:`STATE_KEYS`
        (read by the kernel from the state), the others come from
        ``TLPEnv.telemetry_controls()``.
    channels : (int, int, int, int)
        Channel ids of the telemetry, tendon, transform and scene topics.
    frames : bytes
        The encoded frame ids of the transform (:func:`logging_tools.wire.frame_ids`).
    tendon_length : float
        Tendon length [m] (set-down ``= tendon_length - L``; the hull frame is
        ``tendon_length - setdown`` above the anchor).
    state : (ndarray, ndarray, ndarray, ndarray, ndarray, ndarray)
        ``z``, ``zv``, ``dg``, ``st`` of ``TLPEnv.sim_state``, the segment heights
        (``TLPEnv.tendon_sources()[0]``) and the model's constants ``fp``: updated in place
        by the physics (the kernel reads the quantity table's rows from them).
    scene : dict or None
        The scene's constant parts (``SceneGeometry.scene_parts()`` of
        :mod:`logging_tools.scene`); None: no scene.
    """

    def __init__(self, layout: wire.StepLayout, channels: Sequence[int], frames: bytes,
                 tendon_length: float, state: Sequence[np.ndarray],
                 scene: Mapping[str, Any] | None) -> None:
        if layout.keys[: len(STATE_KEYS)] != STATE_KEYS:
            raise ValueError("FastFrames: the telemetry does not start with STATE_KEYS")
        self.layout = layout
        self.positions, self.velocities, self.dg, self.st, self.heights, self.fp = state
        k = len(STATE_KEYS)
        controls = [i for i in sorted(layout.numbers.values()) if i >= k]
        #: telemetry value index -> index in the source vector
        self.src_index = {i: i for i in range(k)}
        self.src_index.update({v: S_PYTHON + j for j, v in enumerate(controls)})
        #: ``telemetry_controls() -> its numbers``
        self.controls = wire.tuple_getter([i - k for i in controls])
        base = S_PYTHON + len(controls)
        self._extra = {name: base + j for j, name in enumerate(wire.STEP_SOURCES)}
        self._info_start = base + len(wire.STEP_SOURCES)
        self._tendon_length = tendon_length
        self.channels = tuple(channels[:3])
        self._cid_scene = channels[3]
        self._scene = scene
        self.water = np.zeros((2, 0))
        self._wave: tuple[Any, ...] | None = None
        if scene is not None and scene.get("water") is not None:
            ys, depth, tables, comps, ramp = scene["water"]
            self.water = np.zeros((2, len(ys)))
            self.water[0] = ys
            self.water[1] = depth
            if comps is not None:
                self._wave = (np.ascontiguousarray(tables[0]), np.ascontiguousarray(tables[1]),
                              np.ascontiguousarray(comps.amplitude),
                              np.ascontiguousarray(comps.omega), ramp, depth)
        self._frames = frames
        self.ints = np.zeros(N_INTS + 2 * MAX_MESSAGES, dtype=np.int64)
        #: (channel id, offset from the first index record) of the index records, without
        #: and with the scene.
        self.index_offsets = tuple((cid, 31 * m) for m, cid in enumerate(self.channels))
        self.index_offsets_scene = (*self.index_offsets, (self._cid_scene, 31 * 3))
        self._programs: dict[int, _Episode] = {}
        self._no_info = self._program(None)
        #: ``telemetry_controls() -> (cost, failure)``
        self.pick = itemgetter(layout.keys.index("cost") - k, layout.keys.index("failure") - k)
        # the largest frame: the program's constants, at most 40 bytes per operation (a
        # message header, a varint), the arrays, 1 kB of failure text, then the action and
        # observation
        self._arrays = (3 * 8 + 2 * POINT_BYTES) * len(self.heights) + \
            POINT_BYTES * self.water.shape[1] + 1024
        self.out = np.zeros(1 << 16, dtype=np.uint8)
        self.view = memoryview(self.out)
        self._grow(len(self._no_info.consts) + 40 * len(self._no_info.ops))

    # ------------------------------------------------------------------ programs
    def _program(self, info: wire.InfoLayout | None) -> _Episode:
        layout = self.layout
        prog = _Program()
        extra = self._extra
        cid_step, cid_tendon, cid_transform = self.channels
        prog.op(OP_STATE)
        # Step
        prog.op(OP_MESSAGE, cid_step)
        prog.run(OP_FIELDS, [
            (prefix, self.src_index[source] if isinstance(source, int) else extra[source],
             int(code == "?")) for prefix, code, source in layout.fields])
        prog.const(layout.step_key)
        prog.op(OP_VARINT, P_STEP)
        prog.const(layout.episode_field)
        prog.op(OP_BYTES)  # the failure field, if any
        prog.keyed(OP_PACKED, layout.action_key, ARRAY_ACTION)
        prog.keyed(OP_PACKED, layout.observation_key, ARRAY_OBSERVATION)
        n_info = 0
        if info is not None:
            known = [self.src_index[k] for k in info.known]
            known += [-1] * (len(info.prefixes) - len(known))
            prog.run(OP_INFO, [(prefix, self._info_start + j, known[j])
                               for j, prefix in enumerate(info.prefixes)])
            n_info = len(info.prefixes)
        prog.op(OP_END)
        # TendonState: time (1), step (2), x (3), y (4), velocity (5)
        prog.op(OP_MESSAGE, cid_tendon)
        prog.const(b"\x09")
        prog.op(OP_F8, self.src_index[layout.keys.index("time")])
        prog.const(b"\x10")
        prog.op(OP_VARINT, P_STEP)
        for number, array in ((3, ARRAY_HEIGHTS), (4, ARRAY_POSITIONS), (5, ARRAY_VELOCITIES)):
            prog.keyed(OP_PACKED, wire.key(number, 2), array)
        prog.op(OP_END)
        # FrameTransform: timestamp (1), frame ids (2, 3), translation (4), rotation (5)
        prog.op(OP_MESSAGE, cid_transform)
        prog.const(b"\x0a")
        prog.op(OP_STAMP)
        prog.run(OP_FIELDS, [(self._frames + wire.TRANSLATION_KEY,
                              self.src_index[layout.keys.index("surge")], 0),
                             (wire.TRANSLATION_Z_KEY, S_TF_Z, 0), (wire.ROTATION_KEY, S_QY, 0),
                             (wire.ROTATION_W_KEY, S_QW, 0)])
        prog.op(OP_END)
        if self._scene is not None:
            self._scene_program(prog)
        prog.op(OP_INDEX)
        ops, consts = prog.arrays()
        src = np.zeros(self._info_start + n_info)
        src[S_LENGTH] = self._tendon_length
        return _Episode(ops, consts, src, info)

    def _scene_program(self, prog: _Program) -> None:
        """The SceneUpdate (as ``SceneGeometry.scene``), written when ``ints[P_SCENE]``."""
        scene = self._scene
        assert scene is not None
        skip_at = len(prog.ops)
        prog.op(OP_SKIP, 0, P_SCENE)  # its length is set below
        prog.op(OP_MESSAGE, self._cid_scene)
        entities = [(scene["tendon_entity"], scene["tendon_line"], POINTS_TENDON,
                     len(self.heights)), (scene["hull_entity"], None, None, 0)]
        if scene.get("water") is not None:
            entities.append((scene["water_entity"], scene["water_line"], POINTS_WATER,
                             self.water.shape[1]))
        for entity, line, points, count in entities:
            tail = entity
            if line is not None:  # lines (11): the line's constant part and its points
                lines = wire.key(11, 2) + wire.varint(len(line) + POINT_BYTES * count)
                tail = entity + lines + line
            # entities (2): timestamp (1) with the stamp, then the rest
            prog.const(wire.key(2, 2))
            prog.op(OP_LENGTH, 1 + len(tail) + POINT_BYTES * count, 1)
            prog.const(b"\x0a")
            prog.op(OP_STAMP)
            prog.const(tail)
            if line is not None:
                prog.op(OP_POINTS, 0, 0, points)
        prog.op(OP_END)
        kind, _, b, c = prog.ops[skip_at]
        prog.ops[skip_at] = (kind, len(prog.ops) - skip_at - 1, b, c)

    def _episode_for(self, info: Mapping[str, Any]) -> tuple[_Episode, tuple[Any, ...]]:
        """The program of ``info`` and the values of its entries (programs are cached by
        the number of entries; other keys raise ``KeyError`` in the getter, other value
        types differ from the layout's: then a new program)."""
        episode = self._programs.get(len(info))
        if episode is not None:
            lay = episode.info
            try:
                every = lay.all_values(info)
            except KeyError:
                every = None
            if every is not None and tuple(map(type, every)) == lay.types:
                return episode, lay.values(every)
        lay = wire.InfoLayout(info, self.layout.numbers)
        episode = self._programs[len(info)] = self._program(lay)
        if len(episode.consts) + 40 * len(episode.ops) > self._room:
            self._grow(len(episode.consts) + 40 * len(episode.ops))
        return episode, lay.values(lay.all_values(info))

    def _grow(self, program: int) -> None:
        self._room = program
        size = HEAD + program + self._arrays
        if len(self.out) < 2 * size:
            self.out = np.zeros(2 * size, dtype=np.uint8)
            self.view = memoryview(self.out)
        self.max_numbers = (len(self.out) - size) // 8  # action + observation

    # ------------------------------------------------------------------ a step
    def write(self, controls: Sequence[Any], step: int, ns: int, sequence: int, action: Any,
              observation: Any, reward: Any, terminated: Any, truncated: Any,
              info: Mapping[str, Any] | None, t: float, failure: str, scene: bool,
              chunk: bool) -> tuple[int, int] | None:
        """Write the frame of one step into :attr:`out`; returns ``(records_end, end)``
        (the records start at :data:`HEAD`), or None if it does not fit (then use the
        generic path). ``controls`` is ``TLPEnv.telemetry_controls()``; ``scene``: with
        the SceneUpdate; ``chunk``: the frame is a chunk (its header is written into
        ``out[:HEAD]``)."""
        if info:
            episode, info_values = self._episode_for(info)
            # float(value) of everything, as step_fields
            episode.src[S_PYTHON:] = (*self.controls(controls), reward, terminated,
                                      truncated, *info_values)
        else:
            episode = self._no_info
            episode.src[S_PYTHON:] = (*self.controls(controls), reward, terminated,
                                      truncated)
        self.ints[:N_INTS] = (step, ns, sequence, scene, chunk)  # P_STEP ... P_CHUNK
        raw = _EMPTY_BYTES
        if failure:
            raw = np.frombuffer(wire.failure_field(failure), dtype=np.uint8)
            if len(raw) > 1024:
                return None
        act = action if type(action) is np.ndarray and action.ndim == 1 and \
            action.dtype is _F8 else _vector(action)
        obs = observation if type(observation) is np.ndarray and observation.ndim == 1 and \
            observation.dtype is _F8 else _vector(observation)
        if act.shape[0] + obs.shape[0] > self.max_numbers:
            return None
        if scene and self._wave is not None:
            cos_t, sin_t, amp, omega, ramp, depth = self._wave
            factor = ramp_factor(t, ramp)[0]  # the wave ramp of the physics
            water_surface(self.water, cos_t, sin_t, amp, omega, t, factor, depth)
        return write_frame(self.out, episode.ops, episode.consts, episode.src, self.ints, raw,
                           act, obs, self.heights, self.positions, self.velocities, self.dg,
                           self.st, self.fp, STATE_SOURCES, self.water)

    def check(self, values: Sequence[Any], arrays: Sequence[np.ndarray]) -> bool:
        """Whether the kernel reads the state as the environment does: a frame of the
        current state, compared with ``telemetry_scalars()`` (``values``) and
        ``tendon_arrays()`` (``arrays``) bit for bit (run once per episode: a guard
        against a physics layout that changed)."""
        k = len(STATE_KEYS)
        ends = self.write(values[k:], 0, 0, 0, None, None, 0.0, False, False, None,
                          float(values[0]), "", False, False)
        if ends is None:
            return False
        src = self._no_info.src[:k]
        if np.asarray(values[:k], dtype=np.float64).tobytes() != src.tobytes():
            return False
        _, offset = self.entries(False)[1]
        start = HEAD + offset
        length = int.from_bytes(bytes(self.out[start + 1: start + 9]), "little")
        msg = TendonState.FromString(bytes(self.out[start + 31: start + 9 + length]))
        got = (msg.x, msg.y, msg.velocity)
        return all(np.asarray(g, dtype=np.float64).tobytes() ==
                   np.asarray(a, dtype=np.float64).tobytes()
                   for g, a in zip(got, arrays, strict=True))

    def entries(self, scene: bool) -> tuple[tuple[int, int], ...]:
        """(channel id, offset from HEAD) of the messages of the last frame."""
        n = len(self.channels) + bool(scene)
        flat = self.ints[N_INTS: N_INTS + 2 * n].tolist()
        return tuple(zip(flat[0::2], flat[1::2], strict=True))
