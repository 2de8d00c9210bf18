"""Salvaging recordings that were not finished (``tlp recover in.mcap -o out.mcap``).

A recorder killed with SIGKILL leaves an MCAP file without its summary and footer, possibly
cut inside a record. :func:`recover` scans the file front to back, record by record, keeps
every complete chunk whose CRC checks (and every schema, channel, message, metadata and
attachment record in it or between chunks), skips damaged chunks, stops at the first
incomplete or unreadable record, and writes a complete, indexed file with a
``tlp_env.recovery`` metadata record saying what was kept.
"""

from __future__ import annotations

import io
import json
import mmap
import os
import struct
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import IO, Any

from .reader import MAGIC, NotMcapError
from .topics import METADATA_RECOVERY, PROFILE, TOPIC_TELEMETRY

__all__ = ["RecoveryReport", "recover", "recover_bytes"]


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
        Chunks kept and chunks skipped as damaged (bad CRC or undecodable).
    bytes_read, bytes_dropped : int
        Bytes of the source and bytes at its end that could not be used.
    stopped : str
        Why the scan ended.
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
    stopped: str = ""

    def summary(self) -> str:
        """A few human-readable lines."""
        if not self.complete:
            state = "not finished"
        elif self.chunks_dropped:
            state = "finished but damaged"
        else:
            state = "finished and intact (nothing was missing)"
        t = "-" if self.time_end is None else f"{self.time_end:.3f} s"
        lines = [
            f"source {self.source}: {state}; scan stopped: {self.stopped}",
            f"kept {self.messages} messages ({self.steps} steps after reset, up to t = {t}) "
            f"in {self.chunks} chunks; dropped {self.chunks_dropped} damaged chunk(s) and "
            f"{self.bytes_dropped} trailing byte(s) of {self.bytes_read}",
        ]
        lines += [f"  {topic}: {n}" for topic, n in sorted(self.messages_by_topic.items())]
        if self.output:
            lines.append(f"wrote {self.output}")
        return "\n".join(lines)


class _Salvager:
    """Copies the readable records of a damaged file into a new MCAP writer."""

    def __init__(self, out: IO[bytes], report: RecoveryReport) -> None:
        from mcap.writer import CompressionType, Writer

        self.writer = Writer(out, chunk_size=1024 * 1024, compression=CompressionType.ZSTD)
        self.report = report
        self.started = False
        self.schemas: dict[int, Any] = {}
        self.schema_map: dict[int, int] = {}
        self.channels: dict[int, Any] = {}
        self.channel_map: dict[int, int] = {}
        self.header: tuple[str, str] = (PROFILE, "")

    def start(self) -> None:
        if not self.started:
            self.started = True
            profile, library = self.header
            self.writer.start(profile=profile,
                              library=(library + " tlp-env-recover").strip())

    def record(self, rec: Any) -> None:
        from mcap.records import Attachment, Channel, Header, Message, Metadata, Schema

        if isinstance(rec, Header):
            self.header = (rec.profile, rec.library)
            return
        self.start()
        if isinstance(rec, Schema):
            if rec.id not in self.schema_map:
                self.schemas[rec.id] = rec
                self.schema_map[rec.id] = self.writer.register_schema(
                    name=rec.name, encoding=rec.encoding, data=rec.data)
        elif isinstance(rec, Channel):
            if rec.id not in self.channel_map:
                schema_id = self.schema_map.get(rec.schema_id, 0)
                self.channels[rec.id] = rec
                self.channel_map[rec.id] = self.writer.register_channel(
                    topic=rec.topic, message_encoding=rec.message_encoding,
                    schema_id=schema_id, metadata=dict(rec.metadata))
        elif isinstance(rec, Message):
            cid = self.channel_map.get(rec.channel_id)
            if cid is None:  # its channel was in a lost chunk
                return
            self.writer.add_message(channel_id=cid, log_time=rec.log_time, data=rec.data,
                                    publish_time=rec.publish_time, sequence=rec.sequence)
            topic = self.channels[rec.channel_id].topic
            counts = self.report.messages_by_topic
            counts[topic] = counts.get(topic, 0) + 1
            self.report.messages += 1
            t = rec.log_time * 1e-9
            self.report.time_end = t if self.report.time_end is None else max(
                t, self.report.time_end)
        elif isinstance(rec, Metadata):
            self.writer.add_metadata(rec.name, dict(rec.metadata))
        elif isinstance(rec, Attachment):
            self.writer.add_attachment(create_time=rec.create_time, log_time=rec.log_time,
                                       name=rec.name, media_type=rec.media_type, data=rec.data)

    def finish(self) -> None:
        self.start()
        r = self.report
        r.steps = max(0, r.messages_by_topic.get(TOPIC_TELEMETRY, 0) - 1)
        info = asdict(r)
        self.writer.add_metadata(METADATA_RECOVERY,
                                 {k: json.dumps(v, sort_keys=True) for k, v in info.items()})
        self.writer.finish()


def _scan(data: Any, salvager: _Salvager, report: RecoveryReport) -> None:
    """Walk the records of ``data`` (bytes-like), feeding the readable ones to ``salvager``."""
    from mcap.data_stream import ReadDataStream
    from mcap.opcode import Opcode
    from mcap.records import Attachment, Channel, Chunk, Header, Message, Metadata, Schema
    from mcap.stream_reader import breakup_chunk

    readers = {
        Opcode.HEADER: Header.read, Opcode.SCHEMA: Schema.read, Opcode.CHANNEL: Channel.read,
        Opcode.METADATA: Metadata.read, Opcode.ATTACHMENT: Attachment.read,
    }
    valid = {int(op) for op in Opcode}
    size = len(data)
    pos = len(MAGIC)
    report.stopped = "end of file"
    while True:
        if pos == size:
            report.stopped = "end of file (no footer)"
            break
        if pos + 9 > size:
            report.stopped = f"incomplete record header at byte {pos}"
            break
        opcode = data[pos]
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        if opcode not in valid:
            report.stopped = f"unknown record opcode 0x{opcode:02x} at byte {pos}"
            break
        end = pos + 9 + length
        if end > size:
            report.stopped = (f"record 0x{opcode:02x} at byte {pos} is cut short "
                              f"({size - pos - 9} of {length} bytes)")
            break
        body = ReadDataStream(io.BytesIO(bytes(data[pos + 9:end])))
        try:
            if opcode == Opcode.CHUNK:
                chunk = Chunk.read(body)
                try:
                    records = breakup_chunk(chunk, validate_crc=True)
                except Exception:
                    report.chunks_dropped += 1
                    records = []
                else:
                    report.chunks += 1
                for rec in records:
                    salvager.record(rec)
            elif opcode == Opcode.MESSAGE:
                salvager.record(Message.read(body, length))
            elif opcode in readers:
                salvager.record(readers[opcode](body))
            elif opcode == Opcode.DATA_END:
                report.complete = True
                report.stopped = "data end (the summary is rebuilt)"
                pos = end
                break
            elif opcode == Opcode.FOOTER:
                report.complete = True
                report.stopped = "footer"
                pos = end
                break
        except Exception as exc:
            report.stopped = (f"unreadable record 0x{opcode:02x} at byte {pos} "
                              f"({type(exc).__name__}: {exc})")
            break
        pos = end
    report.bytes_read = size
    if report.complete:
        report.bytes_dropped = 0
    else:
        report.bytes_dropped = size - pos


def _recover_into(source: Path, out: IO[bytes], output_name: str | None) -> RecoveryReport:
    source = Path(source)
    if not source.exists():
        raise FileNotFoundError(f"no such recording: {source}")
    report = RecoveryReport(source=str(source), output=output_name)
    with open(source, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size
        if size < len(MAGIC) or fh.read(len(MAGIC)) != MAGIC:
            raise NotMcapError(f"{source} is not an MCAP file (no MCAP magic at its start): "
                               "there is nothing to recover")
        salvager = _Salvager(out, report)
        with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as data:
            _scan(data, salvager, report)
        salvager.finish()
    return report


def recover(source: str | os.PathLike[str], output: str | os.PathLike[str]) -> RecoveryReport:
    """Salvage ``source`` into a complete MCAP file ``output``.

    Parameters
    ----------
    source : str or Path
        A recording that was not finished (or is damaged). It is only read.
    output : str or Path
        Where to write the salvaged recording (must differ from ``source``).

    Returns
    -------
    RecoveryReport
        Also stored in ``output`` as the ``tlp_env.recovery`` metadata record.

    Raises
    ------
    NotMcapError
        ``source`` is not an MCAP file.
    """
    source, output = Path(source), Path(output)
    if source.resolve() == output.resolve():
        raise ValueError("tlp recover: the output must be a different file than the input")
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_name(output.name + ".part")
    try:
        with open(tmp, "wb") as out:
            report = _recover_into(source, out, str(output))
        os.replace(tmp, output)
    finally:
        if tmp.exists():
            tmp.unlink()
    return report


def recover_bytes(source: str | os.PathLike[str]) -> tuple[bytes, RecoveryReport]:
    """Salvage ``source`` in memory: ``(the MCAP bytes, the report)``."""
    buf = io.BytesIO()
    report = _recover_into(Path(source), buf, None)
    return buf.getvalue(), report
