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
field order) and the numba function :func:`write_frame` runs it. It reads the physics
state itself (``OP_STATE``: the formulas of ``TLPEnv.telemetry_scalars()``, checked bit
for bit at every episode start by :meth:`FastFrames.check`); Python passes
``TLPEnv.telemetry_controls()``, the action, observation and ``info`` values, and writes
the result.

The program knows nothing of the schemas. Its operations: constant bytes, runs of
fields (a key, then a double or a bool from the source vector), a varint, a packed array
of doubles, a list of ``foxglove.Point3``, the length of a sub-message, a ``Timestamp``,
an MCAP message record (its length patched at its end), the message index records; and
the chunk header (when the frame is the whole chunk; the caller adds the CRC).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from operator import itemgetter
from typing import Any

import numpy as np
from numba import njit

from tlp_env.physics.layout import (
    DG_DECK_WET,
    DG_ETA,
    DG_F_HULL,
    DG_KEEL_DRY,
    DG_L,
    DG_T_BOTTOM,
    DG_T_TOP,
    DG_U_HULL,
    DG_V_MIN,
    ST_STROKE,
    ST_STROKE_CMD,
    ST_STROKE_RATE,
    ST_TIME,
)

from . import wire

__all__ = ["CRC_AT", "HEAD", "STATE_KEYS", "FastFrames", "write_frame"]

#: The telemetry keys that :data:`OP_STATE` reads from the physics state of ``TLPEnv``
#: (the first entries of ``TLPEnv.TELEMETRY_SCALARS``, as ``telemetry_scalars()``).
STATE_KEYS = ("time", "surge", "surge_velocity", "pitch", "pitch_rate", "setdown",
              "tension_top", "tension_bottom", "tension_min", "wave_elevation",
              "current_hull", "flow_hull", "hull_force", "stroke", "stroke_command",
              "stroke_rate", "keel_dry", "deck_wet")
# the source vector: the state values, the transform, two constants, then Python's values
S_TF_Z = len(STATE_KEYS)  # tendon length - setdown
S_QY = S_TF_Z + 1  # sin(pitch / 2)
S_QW = S_TF_Z + 2  # cos(pitch / 2)
S_LENGTH = S_TF_Z + 3  # tendon length [m] (constant)
S_CURRENT = S_TF_Z + 4  # current at the hull [m/s] (constant)
S_PYTHON = S_TF_Z + 5  # the values set from Python each step start here

# operations: rows (kind, a, b, c) of an int64 array
OP_CONST = 0  # the constant bytes consts[a : a + b]
OP_F8 = 1  # a little-endian double: src[a]
OP_BOOL = 2  # a bool (varint 0 or 1): src[a] != 0
OP_VARINT = 3  # a varint: ints[a]
OP_BYTES = 4  # the bytes of the ``raw`` argument (may be empty)
OP_PACKED = 5  # key consts[a : a + b], byte length, the doubles of array c (none: nothing)
OP_INFO = 6  # info map entries: the rows ops[a : a + b] (see write_frame)
OP_MESSAGE = 7  # an MCAP message record on channel a (its length is set at OP_END)
OP_END = 8  # end of the message record
OP_STAMP = 9  # the length and bytes of a google.protobuf.Timestamp of ints[P_NS]
OP_LENGTH = 10  # a varint: a + b * (the byte length of OP_STAMP)
OP_POINTS = 11  # repeated foxglove.Point3 (field 5) of points c (POINTS_*)
OP_SKIP = 12  # skip the next a operations unless ints[b]
OP_INDEX = 13  # the message index records of the messages so far (the records end here)
OP_STATE = 14  # src[:S_LENGTH] from the physics state (as TLPEnv.telemetry_scalars())
OP_FIELDS = 15  # fields: the rows ops[a : a + b] (see write_frame)
OP_STOP = 16  # the end of the program (rows of OP_FIELDS and OP_INFO follow)

# the arrays of OP_PACKED
ARRAY_ACTION = 0  # ``action`` (any numbers)
ARRAY_OBSERVATION = 1  # ``observation``
ARRAY_HEIGHTS = 2  # node heights [0, cumsum(heights[1:])]
ARRAY_POSITIONS = 3  # [0, positions[:n]]
ARRAY_VELOCITIES = 4  # [0, velocities[:n]]
# the points of OP_POINTS
POINTS_TENDON = 0  # (x, 0, z) = (node lateral position, 0, node height)
POINTS_WATER = 1  # (water[0, i], 0, water[1, i])

# the ints (then the messages: channel id, offset from HEAD)
P_STEP = 0
P_NS = 1  # log time [ns]
P_SEQUENCE = 2
P_SCENE = 3  # 1: write the scene (OP_SKIP)
P_CHUNK = 4  # 1: the frame is the chunk: write its header into out[:HEAD]
N_INTS = 5
_MAX_MESSAGES = 8
_POINT = 20  # bytes of a points entry: key, length 18, x (key, double), z (key, double)

#: Bytes before the records in the output buffer: the chunk header (compression "none":
#: opcode, length, start, end, uncompressed size, CRC, empty compression string,
#: compressed size).
HEAD = 1 + 8 + 8 + 8 + 8 + 4 + 4 + 8
#: Offset of the CRC in the chunk header.
CRC_AT = 1 + 8 + 8 + 8 + 8


@njit(cache=True)
def _uint(out: np.ndarray, pos: int, value: int, nbytes: int) -> int:
    for i in range(nbytes):
        out[pos + i] = (value >> (8 * i)) & 0xFF
    return pos + nbytes


@njit(cache=True)
def _f8(out: np.ndarray, pos: int, value: float, scratch: np.ndarray,
        bits: np.ndarray) -> int:
    """A little-endian double (``bits`` is ``scratch`` viewed as uint64)."""
    scratch[0] = value
    word = bits[0]
    for i in range(8):
        out[pos + i] = (word >> np.uint64(8 * i)) & np.uint64(0xFF)
    return pos + 8


@njit(cache=True)
def _varint(out: np.ndarray, pos: int, value: int) -> int:
    while value >= 0x80:
        out[pos] = (value & 0x7F) | 0x80
        value >>= 7
        pos += 1
    out[pos] = value
    return pos + 1


@njit(cache=True)
def write_frame(out, ops, consts, src, ints, raw, action, observation, heights, positions,
                velocities, dg, st, water):
    """Run the program ``ops`` into ``out``: the records from ``out[HEAD]``; returns
    ``(records_end, end)``, the end of the message records and of the index records that
    follow them. Sets ``ints[N_INTS + 2 m : N_INTS + 2 m + 2]`` to the channel id and
    offset (from ``HEAD``) of message ``m``; if ``ints[P_CHUNK]``, writes the chunk header
    (compression "none") into ``out[:HEAD]``, but for the CRC of the records (at
    :data:`CRC_AT`: zlib's is faster).

    ``src`` holds the doubles and bools; ``ints`` the ints (``P_*``); ``raw`` the bytes of
    ``OP_BYTES``; the arrays those of ``OP_PACKED`` and ``OP_POINTS``; ``positions``,
    ``velocities``, ``dg`` and ``st`` the physics state of ``OP_STATE``.

    ``OP_FIELDS`` and ``OP_INFO`` name rows after ``OP_STOP`` (a run of fields in one
    operation: fewer, more predictable branches). A field row ``(prefix offset, prefix
    length, k, is_bool)`` writes the prefix (the key) then ``src[k]``; an info row
    ``(prefix offset, prefix length, k, i)`` writes the prefix and ``src[k]`` unless
    ``i >= 0`` and ``src[i] == src[k]`` (the telemetry holds the same value)."""
    scratch = np.zeros(1)
    bits = scratch.view(np.uint64)
    stamp = np.zeros(24, dtype=np.uint8)
    ns = ints[P_NS]
    sec = ns // 1_000_000_000
    nanos = ns - sec * 1_000_000_000
    stamp_len = 1
    if sec:
        stamp[stamp_len] = 0x08
        stamp_len = _varint(stamp, stamp_len + 1, sec)
    if nanos:
        stamp[stamp_len] = 0x10
        stamp_len = _varint(stamp, stamp_len + 1, nanos)
    stamp[0] = stamp_len - 1
    n = heights.shape[0] - 1
    pos = HEAD
    start = HEAD
    count = 0
    records_end = pos
    r = 0
    while r < ops.shape[0]:
        kind = ops[r, 0]
        a = ops[r, 1]
        b = ops[r, 2]
        r += 1
        if kind == OP_FIELDS:
            for j in range(a, a + b):
                off = ops[j, 0]
                for i in range(ops[j, 1]):
                    out[pos + i] = consts[off + i]
                pos += ops[j, 1]
                if ops[j, 3]:
                    out[pos] = 1 if src[ops[j, 2]] != 0.0 else 0
                    pos += 1
                else:
                    pos = _f8(out, pos, src[ops[j, 2]], scratch, bits)
        elif kind == OP_CONST:
            for i in range(b):
                out[pos + i] = consts[a + i]
            pos += b
        elif kind == OP_STOP:
            break
        elif kind == OP_STATE:  # the formulas of TLPEnv.telemetry_scalars()
            src[0] = st[ST_TIME]
            src[1] = positions[n - 1]
            src[2] = velocities[n - 1]
            src[3] = positions[n]
            src[4] = velocities[n]
            src[5] = src[S_LENGTH] - dg[DG_L]
            src[6] = dg[DG_T_TOP]
            src[7] = dg[DG_T_BOTTOM]
            src[8] = dg[DG_V_MIN]
            src[9] = dg[DG_ETA]
            src[10] = src[S_CURRENT]
            src[11] = dg[DG_U_HULL]
            src[12] = dg[DG_F_HULL]
            src[13] = st[ST_STROKE]
            src[14] = st[ST_STROKE_CMD]
            src[15] = st[ST_STROKE_RATE]
            src[16] = 1.0 if dg[DG_KEEL_DRY] > 0.5 else 0.0
            src[17] = 1.0 if dg[DG_DECK_WET] > 0.5 else 0.0
            src[S_TF_Z] = src[S_LENGTH] - src[5]
            src[S_QY] = math.sin(0.5 * src[3])
            src[S_QW] = math.cos(0.5 * src[3])
        elif kind == OP_F8:
            pos = _f8(out, pos, src[a], scratch, bits)
        elif kind == OP_BOOL:
            out[pos] = 1 if src[a] != 0.0 else 0
            pos += 1
        elif kind == OP_VARINT:
            pos = _varint(out, pos, ints[a])
        elif kind == OP_BYTES:
            for i in range(raw.shape[0]):
                out[pos + i] = raw[i]
            pos += raw.shape[0]
        elif kind == OP_PACKED:
            c = ops[r - 1, 3]
            if c == ARRAY_ACTION:
                size = action.shape[0]
            elif c == ARRAY_OBSERVATION:
                size = observation.shape[0]
            else:
                size = n + 1
            if size == 0:
                continue
            for i in range(b):
                out[pos + i] = consts[a + i]
            pos = _varint(out, pos + b, 8 * size)
            if c == ARRAY_ACTION:
                for i in range(size):
                    pos = _f8(out, pos, action[i], scratch, bits)
            elif c == ARRAY_OBSERVATION:
                for i in range(size):
                    pos = _f8(out, pos, observation[i], scratch, bits)
            elif c == ARRAY_HEIGHTS:  # node heights: the sums of the segment heights
                pos = _f8(out, pos, 0.0, scratch, bits)
                acc = 0.0
                for i in range(1, n + 1):
                    acc += heights[i]
                    pos = _f8(out, pos, acc, scratch, bits)
            elif c == ARRAY_POSITIONS:
                pos = _f8(out, pos, 0.0, scratch, bits)
                for i in range(n):
                    pos = _f8(out, pos, positions[i], scratch, bits)
            else:
                pos = _f8(out, pos, 0.0, scratch, bits)
                for i in range(n):
                    pos = _f8(out, pos, velocities[i], scratch, bits)
        elif kind == OP_INFO:
            for j in range(a, a + b):
                k = ops[j, 2]
                i = ops[j, 3]  # the telemetry value to compare with (< 0: none)
                if i < 0 or src[k] != src[i]:
                    off = ops[j, 0]
                    for m in range(ops[j, 1]):
                        out[pos + m] = consts[off + m]
                    pos = _f8(out, pos + ops[j, 1], src[k], scratch, bits)
        elif kind == OP_MESSAGE:
            ints[N_INTS + 2 * count] = a
            ints[N_INTS + 2 * count + 1] = pos - HEAD
            count += 1
            start = pos
            out[pos] = 5  # opcode Message; the length follows at OP_END
            pos = _uint(out, pos + 9, a, 2)
            pos = _uint(out, pos, ints[P_SEQUENCE], 4)
            pos = _uint(out, pos, ns, 8)  # log time
            pos = _uint(out, pos, ns, 8)  # publish time
        elif kind == OP_END:
            _uint(out, start + 1, pos - start - 9, 8)
        elif kind == OP_STAMP:
            for i in range(stamp_len):
                out[pos + i] = stamp[i]
            pos += stamp_len
        elif kind == OP_LENGTH:
            pos = _varint(out, pos, a + b * stamp_len)
        elif kind == OP_POINTS:
            c = ops[r - 1, 3]
            size = n + 1 if c == POINTS_TENDON else water.shape[1]
            acc = 0.0
            for i in range(size):
                out[pos] = 0x2A  # points (5), a Point3 of 18 bytes: x (1), z (3)
                out[pos + 1] = 18
                out[pos + 2] = 0x09
                if c == POINTS_TENDON:
                    if i > 0:
                        acc += heights[i]
                    x = positions[i - 1] if i > 0 else 0.0
                    z = acc
                else:
                    x = water[0, i]
                    z = water[1, i]
                pos = _f8(out, pos + 3, x, scratch, bits)
                out[pos] = 0x19
                pos = _f8(out, pos + 1, z, scratch, bits)
        elif kind == OP_SKIP:
            if not ints[b]:
                r += a
        elif kind == OP_INDEX:
            records_end = pos
            for m in range(count):
                out[pos] = 7  # opcode MessageIndex
                pos = _uint(out, pos + 1, 2 + 4 + 16, 8)
                pos = _uint(out, pos, ints[N_INTS + 2 * m], 2)
                pos = _uint(out, pos, 16, 4)
                pos = _uint(out, pos, ns, 8)
                pos = _uint(out, pos, ints[N_INTS + 2 * m + 1], 8)
    if ints[P_CHUNK]:
        size = records_end - HEAD
        out[0] = 6  # opcode Chunk
        at = _uint(out, 1, HEAD - 9 + size, 8)
        at = _uint(out, at, ns, 8)  # message start and end time
        at = _uint(out, at, ns, 8)
        at = _uint(out, at, size, 8)  # uncompressed size
        at = _uint(out, at, 0, 4)  # the CRC of the records: set by the caller (zlib)
        at = _uint(out, at, 0, 4)  # compression "" (none)
        _uint(out, at, size, 8)  # records length
    return records_end, pos


@njit(cache=True)
def water_surface(water, cos_table, sin_table, amplitude, omega, t, factor, depth):
    """``water[1, i] = depth + factor * sum_k a_k cos(k y_i + eps_k - w_k t)``, from the
    tables ``cos(k y_i + eps_k)`` and ``sin(...)`` (the recorder's water line)."""
    m = amplitude.shape[0]
    c = np.empty(m)
    s = np.empty(m)
    for k in range(m):
        c[k] = amplitude[k] * math.cos(omega[k] * t)
        s[k] = amplitude[k] * math.sin(omega[k] * t)
    for i in range(water.shape[1]):
        eta = 0.0
        for k in range(m):
            eta += cos_table[i, k] * c[k] + sin_table[i, k] * s[k]
        water[1, i] = depth + factor * eta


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


def _vector(value: Any) -> np.ndarray:
    """An action or observation as a 1-D array of numbers (the kernel converts them to
    doubles, as ``np.asarray(value, dtype=float)`` does)."""
    if type(value) is np.ndarray and value.ndim == 1 and value.dtype.kind in "fiub":
        return value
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
    current_hull : float
        The episode's steady current at the hull [m/s].
    state : (ndarray, ndarray, ndarray, ndarray, ndarray)
        ``z``, ``zv``, ``dg``, ``st`` of ``TLPEnv.sim_state`` and the segment heights
        (``TLPEnv.tendon_sources()[0]``): updated in place by the physics.
    scene : dict or None
        The scene's constant parts (``_EpisodeFile.scene_parts()``); None: no scene.
    """

    def __init__(self, layout: wire.StepLayout, channels: Sequence[int], frames: bytes,
                 tendon_length: float, current_hull: float, state: Sequence[np.ndarray],
                 scene: Mapping[str, Any] | None) -> None:
        if layout.keys[: len(STATE_KEYS)] != STATE_KEYS:
            raise ValueError("FastFrames: the telemetry does not start with STATE_KEYS")
        self.layout = layout
        self.positions, self.velocities, self.dg, self.st, self.heights = state
        k = len(STATE_KEYS)
        controls = [i for i in sorted(layout.numbers.values()) if i >= k]
        #: telemetry value index -> index in the source vector
        self.src_index = {i: i for i in range(k)}
        self.src_index.update({v: S_PYTHON + j for j, v in enumerate(controls)})
        #: ``telemetry_controls() -> its numbers``
        self.controls = wire._getter([i - k for i in controls])
        base = S_PYTHON + len(controls)
        self._extra = {name: base + j for j, name in enumerate(wire.STEP_SOURCES)}
        self._info_start = base + len(wire.STEP_SOURCES)
        self._constants = (tendon_length, current_hull)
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
        self.ints = np.zeros(N_INTS + 2 * _MAX_MESSAGES, dtype=np.int64)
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
        self._arrays = (3 * 8 + 2 * _POINT) * len(self.heights) + \
            _POINT * self.water.shape[1] + 1024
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
        prog.run(OP_FIELDS, [(self._frames + wire._TRANSLATION,
                              self.src_index[layout.keys.index("surge")], 0),
                             (wire._TRANSLATION_Z, S_TF_Z, 0), (wire._ROTATION, S_QY, 0),
                             (wire._ROTATION_W, S_QW, 0)])
        prog.op(OP_END)
        if self._scene is not None:
            self._scene_program(prog)
        prog.op(OP_INDEX)
        ops, consts = prog.arrays()
        src = np.zeros(self._info_start + n_info)
        src[S_LENGTH], src[S_CURRENT] = self._constants
        return _Episode(ops, consts, src, info)

    def _scene_program(self, prog: _Program) -> None:
        """The SceneUpdate (as ``_EpisodeFile.scene``), written when ``ints[P_SCENE]``."""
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
                tail = entity + wire.key(11, 2) + wire.varint(len(line) + _POINT * count) + line
            # entities (2): timestamp (1) with the stamp, then the rest
            prog.const(wire.key(2, 2))
            prog.op(OP_LENGTH, 1 + len(tail) + _POINT * count, 1)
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
            action.dtype.kind in "fiub" else _vector(action)
        obs = observation if type(observation) is np.ndarray and observation.ndim == 1 and \
            observation.dtype.kind in "fiub" else _vector(observation)
        if act.shape[0] + obs.shape[0] > self.max_numbers:
            return None
        if scene and self._wave is not None:
            cos_t, sin_t, amp, omega, ramp, depth = self._wave
            factor = 1.0 if ramp <= 0.0 or t >= ramp else \
                0.5 * (1.0 - math.cos(math.pi * max(t, 0.0) / ramp))
            water_surface(self.water, cos_t, sin_t, amp, omega, t, factor, depth)
        return write_frame(self.out, episode.ops, episode.consts, episode.src, self.ints, raw,
                           act, obs, self.heights, self.positions, self.velocities, self.dg,
                           self.st, self.water)

    def check(self, values: Sequence[Any], arrays: Sequence[np.ndarray]) -> bool:
        """Whether the kernel reads the state as the environment does: a frame of the
        current state, compared with ``telemetry_scalars()`` (``values``) and
        ``tendon_arrays()`` (``arrays``) bit for bit (run once per episode: a guard
        against a physics layout that changed)."""
        from .schemas import TendonState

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
