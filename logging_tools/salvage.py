"""Salvaging recordings that were not finished or are damaged (``tlp recover in.mcap -o
out.mcap``).

:func:`recover` reads the data section front to back with ``mcap``'s record parsers
(:mod:`~logging_tools.scan`, which resynchronises after a damaged record) and writes a
complete, indexed file with ``mcap``'s writer and a ``tlp_env.recovery`` metadata record
saying what was kept and what was damaged; schemas and channels of this project's topics
that were damaged or lost are rebuilt from :mod:`~logging_tools.schemas`. What is kept and
why: ``docs/telemetry.md``, "Crash behaviour". The source is only read; nothing in it is
imported or executed.
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import IO, Any

from tlp_env.base.files import atomic_path, refuse_input_as_output

from . import schemas
from .mcap_format import MAGIC, MAX_RECORDING_BYTES, NotMcapError
from .scan import DamagedError, Scanner
from .topics import METADATA_RECOVERY, PROFILE, TOPIC_TELEMETRY, TOPICS

__all__ = ["RecoveryReport", "recover", "recover_bytes"]

#: Entries kept in each list of :class:`RecoveryReport` (the counts are complete).
MAX_NOTES = 100
#: The recorder registers the topics in this order: channel and schema ids 1, 2, ...
_RECORDER_TOPICS = tuple(TOPICS)


@dataclass
class RecoveryReport:
    """What :func:`recover` kept.

    Attributes
    ----------
    source : str
        The damaged file.
    output : str or None
        The salvaged file (``None`` when recovered in memory).
    complete : bool
        The scan reached the end of the source's data section (the recorder finished it).
    messages : int
        Messages kept, and ``messages_by_topic``.
    steps : int
        Environment steps kept (telemetry messages after the reset state).
    time_end : float or None
        Simulated time [s] of the last message kept.
    chunks, chunks_dropped : int
        Chunks kept and chunks dropped (damaged, cut short, or indexed in the summary but
        not found intact).
    bytes_read, bytes_dropped : int
        Bytes of the source, and bytes of its data section that could not be used
        (damaged records and a cut-off end) [bytes].
    trailing_bytes : int
        Bytes after the footer's closing magic (appended to a finished file).
    stopped : str
        Why the scan ended.
    damaged : list of str
        Each damaged region: where it starts, why, and where the scan resumed (at most
        :data:`MAX_NOTES` entries).
    schemas_rebuilt : list of str
        Schemas and channels that were damaged or lost and rebuilt from this project's
        definitions.
    metadata_damaged : list of str
        Metadata entries left out because their value was not valid UTF-8 JSON.
    """

    source: str
    output: str | None
    complete: bool = False
    messages: int = 0
    messages_by_topic: dict[str, int] = field(default_factory=dict)
    steps: int = 0
    time_end: float | None = None
    chunks: int = 0
    chunks_dropped: int = 0
    bytes_read: int = 0
    bytes_dropped: int = 0
    trailing_bytes: int = 0
    stopped: str = ""
    damaged: list[str] = field(default_factory=list)
    schemas_rebuilt: list[str] = field(default_factory=list)
    metadata_damaged: list[str] = field(default_factory=list)

    def note(self, where: list[str], text: str) -> None:
        """Add ``text`` to one of the lists (up to :data:`MAX_NOTES` entries)."""
        if len(where) < MAX_NOTES:
            where.append(text)

    def summary(self) -> str:
        """A few human-readable lines."""
        damaged = self.chunks_dropped or self.damaged or self.schemas_rebuilt or \
            self.metadata_damaged
        if not self.complete:
            state = "not finished" + (" and damaged" if damaged else "")
        elif damaged:
            state = "finished but damaged"
        else:
            state = "finished and intact (nothing was missing)"
        t = "-" if self.time_end is None else f"{self.time_end:.3f} s"
        lines = [
            f"source {self.source}: {state}; scan stopped: {self.stopped}",
            f"kept {self.messages} messages ({self.steps} steps after reset, up to t = {t}) "
            f"in {self.chunks} chunks; dropped {self.chunks_dropped} damaged chunk(s) and "
            f"{self.bytes_dropped} byte(s) of {self.bytes_read}",
        ]
        if self.trailing_bytes:
            lines.append(f"  {self.trailing_bytes} trailing byte(s) after the footer (not "
                         "MCAP; left out)")
        lines += [f"  {topic}: {n}" for topic, n in sorted(self.messages_by_topic.items())]
        lines += [f"  damaged: {text}" for text in self.damaged[:10]]
        if len(self.damaged) > 10:
            lines.append(f"  ... {len(self.damaged) - 10} more damaged region(s)")
        lines += [f"  schema rebuilt: {text}" for text in self.schemas_rebuilt]
        lines += [f"  metadata entry dropped: {text}" for text in self.metadata_damaged]
        if self.output:
            lines.append(f"wrote {self.output}")
        return "\n".join(lines)


# ============================================================================ schemas
def _message_fields(data: bytes) -> dict[str, set[tuple[str, int, int, int]]]:
    """Full message name -> its fields ``(name, number, type, label)`` of a serialized
    ``FileDescriptorSet`` (raises ``DamagedError`` if it does not parse)."""
    from google.protobuf import descriptor_pb2

    try:
        fds = descriptor_pb2.FileDescriptorSet.FromString(data)
    except Exception as exc:  # (DecodeError and friends)
        raise DamagedError(f"not a FileDescriptorSet ({exc})") from None
    out: dict[str, set[tuple[str, int, int, int]]] = {}

    def walk(prefix: str, messages: Any) -> None:
        for msg in messages:
            name = f"{prefix}.{msg.name}" if prefix else msg.name
            out[name] = {(f.name, f.number, f.type, f.label) for f in msg.field}
            walk(name, msg.nested_type)

    for file in fds.file:
        walk(file.package, file.message_type)
    return out


def _schema_problem(name: str, data: bytes, topic: str) -> str | None:
    """Why the recorded schema ``name``/``data`` of our ``topic`` cannot be used, or None:
    it must be our message and describe a subset of our fields (an older file of the same
    schema version may lack later fields)."""
    ours = schemas.file_descriptor_set(schemas.message_class(topic))
    if name != TOPICS[topic].schema:
        return f"its name {name!r} is not {TOPICS[topic].schema!r}"
    if data == ours:
        return None
    try:
        got = _message_fields(data)
    except DamagedError as exc:
        return str(exc)
    mine = _message_fields(ours)
    if name not in got:
        return f"it does not define {name}"
    for message, fields in got.items():
        if message not in mine or not fields <= mine[message]:
            return f"its message {message} differs from this project's definition"
    return None


# ============================================================================ the output
class _Salvager:
    """Copies the usable records of a damaged file into ``mcap``'s writer."""

    def __init__(self, out: IO[bytes], report: RecoveryReport) -> None:
        from mcap.writer import CompressionType, Writer

        self.writer = Writer(out, chunk_size=1024 * 1024, compression=CompressionType.ZSTD)
        self.report = report
        self.started = False
        self.schemas: dict[int, Any] = {}  # recorded schema id -> Schema record
        self.registered: dict[tuple[str, str, bytes], int] = {}  # -> output schema id
        self.topics: dict[int, str] = {}  # recorded channel id -> topic
        self.channel_map: dict[int, int] = {}  # recorded channel id -> output channel id
        self.header: tuple[str, str] = (PROFILE, "")

    def start(self) -> None:
        if not self.started:
            self.started = True
            profile, library = self.header
            self.writer.start(profile=profile, library=(library + " tlp-env-recover").strip())

    def _schema_id(self, name: str, encoding: str, data: bytes) -> int:
        key = (name, encoding, data)
        if key not in self.registered:
            self.registered[key] = self.writer.register_schema(name, encoding, data)
        return self.registered[key]

    def _channel(self, cid: int, topic: str, encoding: str, schema_id: int,
                 metadata: dict[str, str]) -> None:
        """Register the recorded channel ``cid``; our topics' schemas are checked (and
        rebuilt from this project's definition when damaged or lost)."""
        schema = self.schemas.get(schema_id)
        if topic in TOPICS:
            problem = (f"schema id {schema_id} is missing (in a damaged chunk)" if schema is None
                       else _schema_problem(schema.name, schema.data, topic))
            if problem is not None:
                self.report.note(self.report.schemas_rebuilt,
                                 f"{TOPICS[topic].schema} of {topic}: {problem}")
                from mcap.records import Schema

                schema = Schema(id=0, name=TOPICS[topic].schema, encoding="protobuf",
                                data=schemas.file_descriptor_set(schemas.message_class(topic)))
        out_schema = 0 if schema is None else self._schema_id(schema.name, schema.encoding,
                                                              schema.data)
        self.topics[cid] = topic
        self.channel_map[cid] = self.writer.register_channel(topic, encoding, out_schema,
                                                             metadata)

    def record(self, rec: Any) -> None:
        from mcap.records import Attachment, Channel, Header, Message, Metadata, Schema

        if isinstance(rec, Header):
            self.header = (rec.profile, rec.library)
            return
        self.start()
        if isinstance(rec, Schema):
            self.schemas.setdefault(rec.id, rec)
        elif isinstance(rec, Channel):
            if rec.id not in self.channel_map:
                self._channel(rec.id, rec.topic, rec.message_encoding, rec.schema_id,
                              dict(rec.metadata))
        elif isinstance(rec, Message):
            cid = rec.channel_id
            if cid not in self.channel_map:  # its channel was in a lost chunk
                if not (self.header[1].startswith("tlp-env/")
                        and 1 <= cid <= len(_RECORDER_TOPICS)):
                    return
                topic = _RECORDER_TOPICS[cid - 1]  # our recorder's fixed layout
                self.report.note(self.report.schemas_rebuilt,
                                 f"channel {cid} ({topic}): in a damaged chunk; rebuilt "
                                 "from the recorder's layout")
                self._channel(cid, topic, "protobuf", cid, schemas.channel_metadata(topic))
            self.writer.add_message(self.channel_map[cid], rec.log_time, rec.data,
                                    rec.publish_time, rec.sequence)
            counts = self.report.messages_by_topic
            topic = self.topics[cid]
            counts[topic] = counts.get(topic, 0) + 1
            self.report.messages += 1
            t = rec.log_time * 1e-9
            end = self.report.time_end
            self.report.time_end = t if end is None else max(t, end)
        elif isinstance(rec, Metadata):
            self.writer.add_metadata(rec.name, dict(rec.metadata))
        elif isinstance(rec, Attachment):
            self.writer.add_attachment(rec.create_time, rec.log_time, rec.name,
                                       rec.media_type, rec.data)

    def finish(self) -> None:
        self.start()
        r = self.report
        r.steps = max(0, r.messages_by_topic.get(TOPIC_TELEMETRY, 0) - 1)
        self.writer.add_metadata(METADATA_RECOVERY, {k: json.dumps(v, sort_keys=True)
                                                     for k, v in asdict(r).items()})
        self.writer.finish()


def _recover_into(source: Path, out: IO[bytes], output_name: str | None) -> RecoveryReport:
    if not source.exists():
        raise FileNotFoundError(f"no such recording: {source}")
    if source.is_dir():
        raise ValueError(f"recover: the input {source} is a directory, not an MCAP recording")
    report = RecoveryReport(source=str(source), output=output_name)
    with open(source, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size
        if size > MAX_RECORDING_BYTES:
            raise ValueError(f"recover: the input {source} has {size} bytes, more than the "
                             f"{MAX_RECORDING_BYTES} bytes this tool reads")
        if size < len(MAGIC) or fh.read(len(MAGIC)) != MAGIC:
            raise NotMcapError(f"{source} is not an MCAP file (no MCAP magic at its start): "
                               "there is nothing to recover")
        salvager = _Salvager(out, report)
        scanner = Scanner(fh, size, report)
        try:
            scanner.run(salvager)
        finally:
            scanner.close()
        salvager.finish()
    return report


def recover(source: str | os.PathLike[str], output: str | os.PathLike[str]) -> RecoveryReport:
    """Salvage ``source`` into a complete MCAP file ``output``.

    Parameters
    ----------
    source : str or Path
        A recording that was not finished (or is damaged). It is only read.
    output : str or Path
        Where to write the salvaged recording: a file (not a directory, not ``source``, also
        not through a link) in an existing or creatable directory. It is written to a
        temporary file of an unpredictable name beside it and renamed at the end
        (:func:`tlp_env.base.files.atomic_path`); an existing ``output`` is replaced.

    Returns
    -------
    RecoveryReport
        Also stored in ``output`` as the ``tlp_env.recovery`` metadata record.

    Raises
    ------
    FileNotFoundError
        No file ``source``.
    NotMcapError
        ``source`` is not an MCAP file (a :class:`~logging_tools.RecordingError`, a
        ``ValueError``).
    ValueError
        ``source`` or ``output`` is a directory, ``output`` is ``source``, or ``source`` is
        larger than :data:`~logging_tools.mcap_format.MAX_RECORDING_BYTES`.
    tlp_env.base.files.WriteError
        ``output`` could not be written (full disk, file-size limit); nothing is left
        under its name.
    """
    source, output = Path(source), Path(output)
    if source.is_dir():
        raise ValueError(f"recover: the input {source} is a directory, not an MCAP recording")
    if output.is_dir():
        raise ValueError(f"recover: the output {output} is a directory; name a file, e.g. "
                         f"{output / (source.stem + '-recovered.mcap')}")
    try:
        refuse_input_as_output(output, {"input": source}, "output")
    except ValueError as exc:
        raise ValueError(f"recover: {exc} (the output must be a different file than the "
                         "input)") from None
    output.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(output) as tmp, open(tmp, "wb") as out:
        return _recover_into(source, out, str(output))


def recover_bytes(source: str | os.PathLike[str]) -> tuple[bytes, RecoveryReport]:
    """Salvage ``source`` in memory: ``(the MCAP bytes, the report)``."""
    buf = io.BytesIO()
    report = _recover_into(Path(source), buf, None)
    return buf.getvalue(), report
