"""The compiled frame writer of the recorder's fast path (:mod:`logging_tools.fastpath`):
the operations of a *program* and the numba function :func:`write_frame` that runs one.

The program knows nothing of the schemas. Its operations: constant bytes, runs of
fields (a key, then a double or a bool from the source vector), a varint, a packed array
of doubles, a list of ``foxglove.Point3``, the length of a sub-message, a ``Timestamp``,
an MCAP message record (its length patched at its end), the message index records; and
the chunk header (when the frame is the whole chunk; the caller adds the CRC). It reads
the physics state itself (``OP_STATE``: the formulas of ``TLPEnv.telemetry_scalars()``).
The MCAP record layouts come from :mod:`logging_tools.mcap_format`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from tlp_env.physics.quantities import INDEX, SOURCES, TELEMETRY, read_state

from .mcap_format import CHUNK_CRC_AT, CHUNK_HEAD
from .mcap_format import OP_CHUNK as MCAP_CHUNK
from .mcap_format import OP_MESSAGE as MCAP_MESSAGE
from .mcap_format import OP_MESSAGE_INDEX as MCAP_MESSAGE_INDEX

__all__ = ["CRC_AT", "HEAD", "MAX_MESSAGES", "N_INTS", "POINT_BYTES", "STATE_KEYS",
           "STATE_SOURCES",
           "precompile", "water_surface", "write_frame"]

#: The telemetry keys that :data:`OP_STATE` reads from the physics state of ``TLPEnv``
#: (the quantities :data:`tlp_env.physics.quantities.TELEMETRY`, the first entries of
#: ``TLPEnv.TELEMETRY_SCALARS``, as ``telemetry_scalars()``).
STATE_KEYS = tuple(q.name for q in TELEMETRY)
#: Their rows of the quantity table, for :func:`~tlp_env.physics.quantities.read_state`.
STATE_SOURCES = np.ascontiguousarray(SOURCES[[INDEX[k] for k in STATE_KEYS]])
STATE_SOURCES.setflags(write=False)  # as SOURCES: one compiled read_state for both
_I_SETDOWN = STATE_KEYS.index("setdown")
_I_PITCH = STATE_KEYS.index("pitch")
# the source vector: the state values, the transform, a constant, then Python's values
S_TF_Z = len(STATE_KEYS)  # tendon length - setdown
S_QY = S_TF_Z + 1  # sin(pitch / 2)
S_QW = S_TF_Z + 2  # cos(pitch / 2)
S_LENGTH = S_TF_Z + 3  # tendon length [m] (constant)
S_PYTHON = S_TF_Z + 4  # the values set from Python each step start here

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
OP_STATE = 14  # src[:S_TF_Z] from the physics state (as TLPEnv.telemetry_scalars())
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
MAX_MESSAGES = 8
POINT_BYTES = 20  # bytes of a points entry: key, length 18, x (key, double), z (key, double)

#: Bytes before the records in the output buffer: the chunk header (compression "none":
#: opcode, length, start, end, uncompressed size, CRC, empty compression string,
#: compressed size).
HEAD = CHUNK_HEAD
#: Offset of the CRC in the chunk header.
CRC_AT = CHUNK_CRC_AT


@njit(cache=True, inline="always")
def _uint(out: np.ndarray, pos: int, value: int, nbytes: int) -> int:
    for i in range(nbytes):
        out[pos + i] = (value >> (8 * i)) & 0xFF
    return pos + nbytes


@njit(cache=True, inline="always")
def _f8(out: np.ndarray, pos: int, value: float, scratch: np.ndarray,
        bits: np.ndarray) -> int:
    """A little-endian double (``bits`` is ``scratch`` viewed as uint64)."""
    scratch[0] = value
    word = bits[0]
    for i in range(8):
        out[pos + i] = (word >> np.uint64(8 * i)) & np.uint64(0xFF)
    return pos + 8


@njit(cache=True, inline="always")
def _varint(out: np.ndarray, pos: int, value: int) -> int:
    while value >= 0x80:
        out[pos] = (value & 0x7F) | 0x80
        value >>= 7
        pos += 1
    out[pos] = value
    return pos + 1


@njit(cache=True)
def write_frame(out, ops, consts, src, ints, raw, action, observation, heights, positions,
                velocities, dg, st, fp, sources, water):
    """Run the program ``ops`` into ``out``: the records from ``out[HEAD]``; returns
    ``(records_end, end)``, the end of the message records and of the index records that
    follow them. Sets ``ints[N_INTS + 2 m : N_INTS + 2 m + 2]`` to the channel id and
    offset (from ``HEAD``) of message ``m``; if ``ints[P_CHUNK]``, writes the chunk header
    (compression "none") into ``out[:HEAD]``, but for the CRC of the records (at
    :data:`CRC_AT`: zlib's is faster).

    ``src`` holds the doubles and bools; ``ints`` the ints (``P_*``); ``raw`` the bytes of
    ``OP_BYTES``; the arrays those of ``OP_PACKED`` and ``OP_POINTS``; ``positions``,
    ``velocities``, ``dg``, ``st`` and ``fp`` the physics state that ``OP_STATE`` reads
    with :func:`~tlp_env.physics.quantities.read_state` (rows ``sources``).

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
        elif kind == OP_STATE:  # as TLPEnv.telemetry_scalars(): the quantity table
            read_state(positions, velocities, st, dg, fp, n, sources, src, np.int64(0))
            src[S_TF_Z] = src[S_LENGTH] - src[_I_SETDOWN]
            src[S_QY] = math.sin(0.5 * src[_I_PITCH])
            src[S_QW] = math.cos(0.5 * src[_I_PITCH])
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
            out[pos] = MCAP_MESSAGE  # (its length follows at OP_END); the length follows at OP_END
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
                out[pos] = MCAP_MESSAGE_INDEX
                pos = _uint(out, pos + 1, 2 + 4 + 16, 8)
                pos = _uint(out, pos, ints[N_INTS + 2 * m], 2)
                pos = _uint(out, pos, 16, 4)
                pos = _uint(out, pos, ns, 8)
                pos = _uint(out, pos, ints[N_INTS + 2 * m + 1], 8)
    if ints[P_CHUNK]:
        size = records_end - HEAD
        out[0] = MCAP_CHUNK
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


def precompile() -> None:
    """Compile :func:`write_frame` and :func:`water_surface` for the argument types of the
    recorder (:mod:`logging_tools.fastpath`) into numba's cache: ``tlp run`` runs this in a
    subprocess while it compiles the simulator (two cores: the two compile in parallel)."""
    f8, u8, i8 = types.float64[::1], types.uint8[::1], types.int64[::1]
    f8_2 = types.float64[:, ::1]
    ro_f8 = types.Array(types.float64, 1, "C", readonly=True)
    ro_i8_2 = types.Array(types.int64, 2, "C", readonly=True)
    write_frame.compile((u8, types.int64[:, ::1], u8, f8, i8, u8, f8, f8, f8, f8, f8, f8, f8,
                         f8, ro_i8_2, f8_2))
    water_surface.compile((f8_2, f8_2, f8_2, ro_f8, ro_f8, types.float64, types.float64,
                           types.float64))
