"""Reading recordings back: :func:`read_recording` -> :class:`Recording`, per-topic numpy
arrays and the metadata.

Opening a file reads its header, summary and metadata only; a topic's messages are
decoded the first time it is asked for (``rec.telemetry``, ``rec["/tlp/tendon"]``) or for a
time window (:meth:`Recording.read` decompresses only the chunks that overlap it), so
large files are read lazily. Truncated, corrupt and non-MCAP files raise
:class:`TruncatedRecordingError`, :class:`CorruptRecordingError` and
:class:`NotMcapError` (all :class:`RecordingError`, a ``ValueError``), whose messages say
what to do.
"""

from __future__ import annotations

import io
import json
import os
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from tlp_env.base.validation import check_nesting, check_real

from . import schemas
from .mcap_format import (
    CorruptRecordingError,
    NotMcapError,
    RecordingError,
    TruncatedRecordingError,
    check_file,
    recover_hint,
)
from .salvage import recover_bytes
from .topics import (
    METADATA_EPISODE,
    METADATA_EPISODE_END,
    METADATA_RECOVERY,
    TOPIC_SCENE,
    TOPIC_TELEMETRY,
    TOPIC_TENDON,
    TOPIC_TRANSFORM,
    TOPICS,
)

__all__ = [
    "Columns",
    "CorruptRecordingError",
    "NotMcapError",
    "Recording",
    "RecordingError",
    "TruncatedRecordingError",
    "read_recording",
]

#: Metadata values nested deeper than this are kept as their JSON text [levels].
MAX_METADATA_DEPTH = 64


def _json_values(data: Mapping[str, str]) -> dict[str, Any]:
    """JSON values of a metadata record; a value that is not JSON, or is nested deeper than
    :data:`MAX_METADATA_DEPTH` (:func:`~tlp_env.base.validation.check_nesting`), stays its
    text (readers of a field then say it is not what they expect)."""
    out: dict[str, Any] = {}
    for key, text in data.items():
        try:
            out[key] = check_nesting(key, json.loads(text), MAX_METADATA_DEPTH)
        except (TypeError, ValueError, RecursionError):  # (not JSON, or nested too deep)
            out[key] = text
    return out


# ============================================================================ decoding
class Columns:
    """Accumulates decoded protobuf messages of one schema into per-field lists:
    :meth:`add` a message, :meth:`arrays` gives field -> numpy array (as
    :meth:`Recording.read`)."""

    def __init__(self, descriptor: Any) -> None:
        from google.protobuf.descriptor import FieldDescriptor

        self.scalars: list[str] = []
        self.repeated: list[str] = []
        self.maps: list[str] = []
        self.nested: list[tuple[str, list[str]]] = []
        for fd in descriptor.fields:
            is_repeated = (fd.is_repeated if hasattr(fd, "is_repeated")
                           else fd.label == FieldDescriptor.LABEL_REPEATED)
            if fd.message_type is not None and fd.message_type.GetOptions().map_entry:
                self.maps.append(fd.name)
            elif fd.message_type is not None:
                if not is_repeated:  # one level of nesting (Vector3, Timestamp, ...)
                    subs = [s.name for s in fd.message_type.fields if s.message_type is None]
                    self.nested.append((fd.name, subs))
            elif is_repeated:
                self.repeated.append(fd.name)
            else:
                self.scalars.append(fd.name)
        self.data: dict[str, list[Any]] = {name: [] for name in self.scalars + self.repeated}
        self.data.update({f"{name}.{sub}": [] for name, subs in self.nested for sub in subs})
        self.map_data: dict[str, list[dict[str, float]]] = {name: [] for name in self.maps}
        self.n = 0

    def add(self, msg: Any) -> None:
        data = self.data
        for name in self.scalars:
            data[name].append(getattr(msg, name))
        for name in self.repeated:
            data[name].append(list(getattr(msg, name)))
        for name in self.maps:
            self.map_data[name].append(dict(getattr(msg, name)))
        for name, subs in self.nested:
            sub_msg = getattr(msg, name)
            for sub in subs:
                data[f"{name}.{sub}"].append(getattr(sub_msg, sub))
        self.n += 1

    def arrays(self) -> dict[str, np.ndarray]:
        out = {key: _stack(values) if key in self.repeated else _array(values)
               for key, values in self.data.items()}
        for name, rows in self.map_data.items():
            keys = sorted({k for row in rows for k in row})
            for key in keys:
                col = key if key not in out else f"{name}.{key}"
                out[col] = np.array([row.get(key, np.nan) for row in rows], dtype=float)
        return out


def _array(values: list[Any]) -> np.ndarray:
    if values and isinstance(values[0], str):
        return np.array(values, dtype=object)
    if values and isinstance(values[0], bool):
        return np.array(values, dtype=bool)
    if values and isinstance(values[0], int):
        return np.array(values, dtype=np.int64)
    return np.array(values, dtype=float)


def _stack(rows: list[list[float]]) -> np.ndarray:
    """Rows of varying length -> a 2D float array padded with NaN."""
    width = max((len(r) for r in rows), default=0)
    out = np.full((len(rows), width), np.nan)
    for i, r in enumerate(rows):
        if r:
            out[i, : len(r)] = r
    return out


def _fill_info(arrays: dict[str, np.ndarray]) -> None:
    """``info.KEY`` columns are recorded only where the info value differs from the
    telemetry's ``KEY``: fill the other rows from ``KEY`` so that they read as the info."""
    for col in [c for c in arrays if c.startswith("info.")]:
        key = col[5:]
        if key in arrays and arrays[key].dtype.kind in "fib":
            gaps = np.isnan(arrays[col])
            arrays[col][gaps] = arrays[key][gaps]


def _schema_fields(schema: Any) -> set[str] | None:
    """The field names of an MCAP protobuf schema's message (None if it cannot be read)."""
    from google.protobuf import descriptor_pb2

    try:
        fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
    except Exception:  # a damaged schema: let the decoder decide
        return None
    package, _, name = schema.name.rpartition(".")
    for fdp in fds.file:
        if fdp.package == package:
            for msg in fdp.message_type:
                if msg.name == name:
                    return {f.name for f in msg.field}
    return None


def _class_for(schema: Any, cache: dict[int, Any]) -> Any:
    """The message class of an MCAP schema (ours by name, else built from its data)."""
    if schema.id in cache:
        return cache[schema.id]
    cls = None
    for topic, spec in TOPICS.items():
        if spec.schema == schema.name:
            cls = schemas.message_class(topic)
    fields = _schema_fields(schema) if cls is not None else None
    if fields is not None and fields != {f.name for f in cls.DESCRIPTOR.fields}:
        cls = None  # an older version of our schema: decode with the file's own (no new
        # fields appear with protobuf's default values)
    if cls is None and schema.encoding == "protobuf":
        from mcap_protobuf.decoder import DecoderFactory

        decode = DecoderFactory().decoder_for("protobuf", schema)
        cls = type(decode(b"")) if decode is not None else None
    cache[schema.id] = cls
    return cls


# ============================================================================ recording
class Recording:
    """A recording opened by :func:`read_recording`.

    Attributes
    ----------
    path : Path
        The file.
    metadata : dict
        The episode metadata (``tlp_env.episode``): ``config``, ``sea_state``, ``seed``,
        ``env_id``, ``env_kwargs``, ``versions``, ... (JSON values decoded).
    end : dict or None
        The ``tlp_env.episode_end`` record (``steps``, ``closed_by``, ``reward_total``,
        ...); ``None`` in a file salvaged from a killed process.
    recovery : dict or None
        What ``tlp recover`` salvaged, if the file was recovered.
    message_counts : dict
        Topic -> number of messages.
    """

    def __init__(self, path: Path, source: Path | bytes) -> None:
        from mcap.reader import make_reader

        self.path = path
        self._source = source
        self._cache: dict[str, dict[str, np.ndarray]] = {}
        self._classes: dict[int, Any] = {}
        try:
            with self._open() as fh:
                reader = make_reader(fh)
                summary = reader.get_summary()
                self.metadata: dict[str, Any] = {}
                self.end: dict[str, Any] | None = None
                self.recovery: dict[str, Any] | None = None
                self.extra_metadata: dict[str, dict[str, Any]] = {}
                for record in reader.iter_metadata():
                    values = _json_values(record.metadata)
                    if record.name == METADATA_EPISODE:
                        self.metadata = values
                    elif record.name == METADATA_EPISODE_END:
                        self.end = values
                    elif record.name == METADATA_RECOVERY:
                        self.recovery = values
                    else:
                        self.extra_metadata[record.name] = values
        except RecordingError:
            raise
        except Exception as exc:
            raise CorruptRecordingError(
                f"{path}: cannot read the MCAP summary or metadata ({type(exc).__name__}: "
                f"{exc}); {recover_hint(path)}") from exc
        self.message_counts: dict[str, int] = {}
        if summary is not None:
            counts = summary.statistics.channel_message_counts if summary.statistics else {}
            for cid, channel in summary.channels.items():
                self.message_counts[channel.topic] = int(counts.get(cid, 0))

    def _open(self) -> Any:
        if isinstance(self._source, bytes):
            return io.BytesIO(self._source)
        return open(self._source, "rb")

    # ------------------------------------------------------------------ access
    @property
    def topics(self) -> list[str]:
        """Topics in the file."""
        return sorted(self.message_counts)

    @property
    def n_steps(self) -> int:
        """Steps recorded after the reset state (telemetry messages - 1)."""
        return max(0, self.message_counts.get(TOPIC_TELEMETRY, 0) - 1)

    @property
    def finished(self) -> bool:
        """True if the recorder finished the file (it has an ``episode_end`` record)."""
        return self.end is not None

    @property
    def telemetry(self) -> dict[str, np.ndarray]:
        """``/tlp/telemetry`` as arrays: ``time`` [s], ``step``, ``surge`` [m], ...,
        ``action`` (steps, action size; NaN after reset), the ``reward_*`` terms, ``cost``,
        ``failure`` (object array of str), other telemetry numbers by name and the step
        ``info`` entries as ``info.KEY`` (where the telemetry has no equal ``KEY``)."""
        return self[TOPIC_TELEMETRY]

    @property
    def tendon(self) -> dict[str, np.ndarray]:
        """``/tlp/tendon`` as arrays: ``time`` (n,), ``x``, ``y``, ``velocity``
        (n, nodes) [m, m, m/s]."""
        return self[TOPIC_TENDON]

    @property
    def transform(self) -> dict[str, np.ndarray]:
        """``/tlp/hull/transform`` as arrays: ``time``, ``translation.x`` ... ``rotation.w``."""
        return self[TOPIC_TRANSFORM]

    def __getitem__(self, topic: str) -> dict[str, np.ndarray]:
        if topic not in self._cache:
            self.load([topic])
        return self._cache[topic]

    def __contains__(self, topic: object) -> bool:
        return topic in self.message_counts

    def load(self, topics: Iterable[str]) -> None:
        """Decode several topics in one pass over the file (cached)."""
        wanted = [t for t in self._topic_list(topics) or () if t not in self._cache]
        if not wanted:
            return
        unknown = [t for t in wanted if t not in self.message_counts]
        if unknown:
            raise KeyError(f"{self.path} has no topic(s) {unknown}; topics are {self.topics}")
        self._cache.update(self.read(wanted))

    def read(self, topics: Iterable[str] | None = None, *, start: float | None = None,
             end: float | None = None) -> dict[str, dict[str, np.ndarray]]:
        """Decode topics into arrays, optionally only ``start <= time < end`` [s] (only the
        chunks overlapping that window are decompressed).

        Returns
        -------
        dict
            Topic -> field -> array (the SceneUpdate topic gives ``time`` and the raw
            ``messages``).
        """
        given = self._topic_list(topics)
        topics = list(self.message_counts) if given is None else given
        columns: dict[str, Columns] = {}
        times: dict[str, list[float]] = {t: [] for t in topics}
        raw: dict[str, list[Any]] = {}
        for topic, t, msg in self.iter_messages(topics, start=start, end=end):
            if topic == TOPIC_SCENE or msg is None:
                raw.setdefault(topic, []).append(msg)
            else:
                col = columns.get(topic)
                if col is None:
                    col = columns[topic] = Columns(msg.DESCRIPTOR)
                col.add(msg)
            times[topic].append(t)
        out: dict[str, dict[str, np.ndarray]] = {}
        for topic in topics:
            arrays = columns[topic].arrays() if topic in columns else {}
            arrays.setdefault("time", np.array(times[topic], dtype=float))
            if topic == TOPIC_TELEMETRY:
                _fill_info(arrays)
            if topic == TOPIC_TRANSFORM and "timestamp.seconds" in arrays:
                arrays["time"] = arrays["timestamp.seconds"] + 1e-9 * arrays["timestamp.nanos"]
            if topic in raw:
                arrays["messages"] = np.array(raw[topic] + [None], dtype=object)[:-1]
            out[topic] = arrays
        return out

    def iter_messages(self, topics: Iterable[str] | None = None, *, start: float | None = None,
                      end: float | None = None) -> Iterator[tuple[str, float, Any]]:
        """Yield ``(topic, log time [s], decoded message)`` in file order."""
        from mcap.reader import make_reader

        topic_list = self._topic_list(topics)
        starting_at = _nanoseconds("start", start)
        ending_before = _nanoseconds("end", end)
        if starting_at is not None and ending_before is not None and starting_at > ending_before:
            raise ValueError(f"read: start ({start:g} s) must not be after end ({end:g} s)")
        try:
            with self._open() as fh:
                reader = make_reader(fh, validate_crcs=True)
                for schema, channel, message in reader.iter_messages(
                        topic_list, log_time_order=False, starting_at=starting_at,
                        ending_before=ending_before):
                    cls = _class_for(schema, self._classes) if schema is not None else None
                    msg = cls.FromString(message.data) if cls is not None else None
                    yield channel.topic, message.log_time * 1e-9, msg
        except RecordingError:
            raise
        except Exception as exc:
            raise CorruptRecordingError(
                f"{self.path}: a chunk or message cannot be decoded ({type(exc).__name__}: "
                f"{exc}); the file is damaged; {recover_hint(self.path)} (it skips "
                f"damaged chunks)") from exc

    @staticmethod
    def _topic_list(topics: Iterable[str] | str | None) -> list[str] | None:
        """``topics`` as a list (one topic may be given as a string)."""
        if topics is None:
            return None
        if isinstance(topics, str):
            return [topics]
        out = list(topics)
        bad = next((t for t in out if not isinstance(t, str)), None)
        if bad is not None:
            raise ValueError(f"topics must be topic names (str), got {bad!r}")
        return out

    # ------------------------------------------------------------------ conversions
    def to_xarray(self) -> Any:
        """Telemetry and tendon as an :class:`xarray.Dataset` over ``time`` (and ``node``),
        with units, and the metadata as JSON attributes (needs the ``io`` extra)."""
        try:
            import xarray as xr
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("Recording.to_xarray needs xarray: pip install 'tlp-env[io]'") \
                from exc
        tel = self.telemetry
        units = schemas.units(TOPIC_TELEMETRY)
        data: dict[str, Any] = {}
        for key, arr in tel.items():
            if key == "time":
                continue
            attrs = {"units": units[key]} if key in units and units[key] != "-" else {}
            if arr.ndim == 1:
                data[key] = ("time", arr, attrs)
            elif arr.ndim == 2:
                data[key] = (("time", f"{key}_dim"), arr, attrs)
        if TOPIC_TENDON in self.message_counts:
            td = self.tendon
            if td["time"].shape == tel["time"].shape:
                for key, unit in schemas.units(TOPIC_TENDON).items():  # (the schema's)
                    if key not in ("time", "step") and key in td and td[key].size:
                        data[f"tendon_{key}"] = (("time", "node"), td[key], {"units": unit})
        attrs = {k: json.dumps(v) for k, v in self.metadata.items()}
        return xr.Dataset(data, coords={"time": ("time", tel["time"], {"units": "s"})},
                          attrs=attrs)

    def __repr__(self) -> str:
        state = "finished" if self.finished else "not finished"
        if self.recovery is not None:
            state = "recovered"
        return (f"Recording({str(self.path)!r}, {self.n_steps} steps, {state}, "
                f"topics={self.topics})")


def _nanoseconds(name: str, seconds: float | None) -> int | None:
    """A time window's bound [s] as MCAP nanoseconds (clipped at 0), checked."""
    if seconds is None:
        return None
    return max(0, round(check_real(f"read: {name}", seconds, unit="s") * 1e9))


def read_recording(path: str | os.PathLike[str], *, recover: bool = False) -> Recording:
    """Open a recording.

    Parameters
    ----------
    path : str or Path
        An ``.mcap`` file written by :class:`~logging_tools.McapRecorder`.
    recover : bool
        Read a truncated file (killed recorder) by salvaging it in memory, as
        ``tlp recover`` would, instead of raising :class:`TruncatedRecordingError`.

    Returns
    -------
    Recording
        Metadata now, topics on demand: ``rec.telemetry["surge"]``, ``rec.tendon["y"]``.

    Raises
    ------
    FileNotFoundError
        No such file.
    NotMcapError, TruncatedRecordingError, CorruptRecordingError
        Not MCAP; cut short (run ``tlp recover``); damaged.
    """
    path = Path(path)
    try:
        check_file(path)
    except TruncatedRecordingError:
        if not recover:
            raise
        data, _report = recover_bytes(path)
        return Recording(path, data)
    return Recording(path, path)
