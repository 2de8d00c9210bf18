"""The forward scan of :func:`logging_tools.recover`: the records of an MCAP file one at a
time, parsed with ``mcap``'s record parsers (``mcap.records``, and
``mcap.stream_reader.breakup_chunk`` with the chunk CRC checked), and the look-ahead that
*resynchronises* after a damaged record (which ``mcap.stream_reader.StreamReader`` cannot).

:class:`Scanner` reads a record's body only after its length was checked against the end
of the file and :data:`~logging_tools.mcap_format.MAX_RECORD_BYTES`, and looks ahead in
blocks of 1 MiB, so memory stays bounded whatever the file. What is taken after damage:
``docs/telemetry.md``, "Crash behaviour" ("Damaged bytes").
"""

from __future__ import annotations

import io
import json
import os
import re
import struct
from typing import IO, Any, Protocol

from .mcap_format import MAGIC, MAX_RECORD_BYTES, RECORD_PREFIX

__all__ = ["DamagedChunkError", "DamagedError", "Notes", "Scanner"]

_OPCODES = range(0x01, 0x10)  # every opcode of the specification
CHUNK, METADATA, DATA_END, FOOTER, CHUNK_INDEX = 0x06, 0x0C, 0x0F, 0x02, 0x08
#: Records the resynchronising scan can verify: chunk, metadata, schema, channel, ends.
_VERIFIABLE = (CHUNK, METADATA, 0x03, 0x04, DATA_END, FOOTER)
_CANDIDATE = re.compile(b"[" + re.escape(bytes(_VERIFIABLE)) + b"]")
_BLOCK = 1 << 20  # bytes read at a time by the look-ahead
_PREFIX = struct.Struct("<BQ")
_U32 = struct.Struct("<I")


class Notes(Protocol):
    """What the scan reports to (a :class:`~logging_tools.salvage.RecoveryReport`)."""

    chunks_dropped: int
    metadata_damaged: list[str]

    def note(self, where: list[str], text: str) -> None:
        """Add ``text`` to the list ``where``."""


class DamagedError(Exception):
    """A record that cannot be used (the message says why)."""


class DamagedChunkError(DamagedError):
    """A chunk whose frame is intact (it fills its record) but whose content is not (its
    CRC fails): the scan resumes at its end, so its records are never read unverified."""

    def __init__(self, message: str, end: int = 0) -> None:
        super().__init__(message)
        self.end = end



def _metadata(body: bytes, report: Notes, pos: int) -> Any:
    """A Metadata record parsed entry by entry (``mcap``'s parser drops a whole record for
    one undecodable value): its structure must fill ``body`` exactly; entries of
    ``tlp_env.*`` records whose value is not UTF-8 JSON are reported and left out."""
    from mcap.records import Metadata

    def length(at: int) -> int:
        if at + 4 > len(body):
            raise DamagedError("a metadata length runs past its record")
        return _U32.unpack_from(body, at)[0]

    def text(at: int) -> tuple[bytes, int]:
        n = length(at)
        if at + 4 + n > len(body):
            raise DamagedError("a metadata string runs past its record")
        return body[at + 4: at + 4 + n], at + 4 + n

    raw_name, at = text(0)
    if at + 4 + length(at) != len(body):
        raise DamagedError("the metadata map does not fill its record")
    at += 4
    try:
        name = raw_name.decode()
    except UnicodeDecodeError:
        raise DamagedError("the metadata name is not UTF-8") from None
    entries: dict[str, str] = {}
    while at < len(body):
        raw_key, at = text(at)
        raw_value, at = text(at)
        try:
            key, value = raw_key.decode(), raw_value.decode()
            if name.startswith("tlp_env."):
                json.loads(value)
        except (ValueError, RecursionError):  # (UnicodeDecodeError, JSONDecodeError)
            report.note(report.metadata_damaged, f"{name} {raw_key.decode(errors='replace')!r}"
                                                 f" at byte {pos} (not UTF-8 JSON)")
            continue
        entries[key] = value
    return Metadata(name=name, metadata=entries)


class Scanner:
    """Reads the records of an open file one at a time (bounded memory)."""

    def __init__(self, fh: IO[bytes], size: int, report: Notes) -> None:
        self.fh, self.size, self.report = fh, size, report
        self._probe: int | None = None  # a descriptor of its own for SEEK_DATA

    def _next_data(self, at: int) -> int | None:
        """``at``, or the start of the data after a hole of a sparse file (None: only a
        hole is left)."""
        if not hasattr(os, "SEEK_DATA"):
            return at
        if self._probe is None:
            self._probe = os.open(self.fh.name, os.O_RDONLY)  # (fh's offset stays its own)
        try:
            return max(at, os.lseek(self._probe, at, os.SEEK_DATA))
        except OSError:  # ENXIO: no data after ``at``
            return None

    def close(self) -> None:
        if self._probe is not None:
            os.close(self._probe)

    def parse(self, pos: int, strict: bool) -> tuple[int, int, list[Any]]:
        """The record at ``pos``: ``(end, opcode, records)``. ``strict``: only records that
        can be verified (after damage). Raises ``DamagedError``."""
        from mcap.data_stream import ReadDataStream
        from mcap.records import Attachment, Channel, Chunk, Header, Message, Schema
        from mcap.stream_reader import breakup_chunk

        self.fh.seek(pos)
        head = self.fh.read(RECORD_PREFIX)
        if len(head) < RECORD_PREFIX:
            raise DamagedError(f"incomplete record header at byte {pos}")
        opcode, length = _PREFIX.unpack(head)
        if opcode not in _OPCODES:
            raise DamagedError(f"unknown record opcode 0x{opcode:02x} at byte {pos}")
        left = self.size - pos - RECORD_PREFIX
        if length > left or length > MAX_RECORD_BYTES:
            raise DamagedError(f"record 0x{opcode:02x} at byte {pos} is cut short or has an "
                           f"implausible length ({min(left, length)} of {length} bytes)")
        if strict and opcode not in _VERIFIABLE:
            raise DamagedError(f"record 0x{opcode:02x} at byte {pos} cannot be verified")
        end = pos + RECORD_PREFIX + length
        body = self.fh.read(length)
        stream = ReadDataStream(io.BytesIO(body))
        readers = {0x01: Header.read, 0x03: Schema.read, 0x04: Channel.read,
                   0x09: Attachment.read}
        try:
            if opcode == CHUNK:
                chunk = Chunk.read(stream)
                if stream.count != length or (strict and not chunk.uncompressed_crc):
                    raise DamagedError("a chunk that does not fill its record")
                try:
                    return end, opcode, breakup_chunk(chunk, validate_crc=True)
                except Exception as exc:  # (CRC, decompression, inner records)
                    raise DamagedChunkError(f"{type(exc).__name__}: {exc}", end) from None
            if opcode == METADATA:
                return end, opcode, [_metadata(body, self.report, pos)]
            if opcode in (DATA_END, FOOTER):
                if length != (4 if opcode == DATA_END else 20):
                    raise DamagedError("not a data end or footer")
                return end, opcode, []
            if opcode == 0x05:
                return end, opcode, [Message.read(stream, length)]
            if opcode in readers:
                rec = readers[opcode](stream)
                if stream.count != length and (strict or opcode != 0x01):
                    raise DamagedError("a record that does not fill its length")
                return end, opcode, [rec]
            return end, opcode, []  # indexes and statistics: rebuilt by the writer
        except DamagedChunkError as exc:
            raise DamagedChunkError(f"chunk at byte {pos}: {exc}", exc.end) from None
        except DamagedError as exc:
            raise DamagedError(f"record 0x{opcode:02x} at byte {pos}: {exc}") from None
        except Exception as exc:  # (mcap's EndOfFile, CRC, struct and UTF-8 errors)
            raise DamagedError(f"unreadable record 0x{opcode:02x} at byte {pos} "
                           f"({type(exc).__name__}: {exc})") from None

    def resync(self, start: int) -> int | None:
        """The first verifiable record at or after ``start``, read in blocks."""
        at = start
        while at < self.size:
            at = self._next_data(at)
            if at is None:
                return None
            self.fh.seek(at)
            block = self.fh.read(_BLOCK + RECORD_PREFIX)
            if not block.strip(b"\0"):  # zeros (opcode 0 is no record)
                at += _BLOCK
                continue
            for match in _CANDIDATE.finditer(block, 0, _BLOCK):
                i = match.start()
                pos = at + i
                if pos + RECORD_PREFIX > self.size:
                    return None
                (length,) = struct.unpack_from("<Q", block, i + 1)
                if length > min(self.size - pos - RECORD_PREFIX, MAX_RECORD_BYTES):
                    continue  # (most candidates end here)
                try:
                    self.parse(pos, strict=True)
                except DamagedChunkError:  # a chunk's frame, its content damaged
                    self.report.chunks_dropped += 1
                    continue
                except DamagedError:
                    continue
                return pos
            at += _BLOCK
        return None

    def summary_end(self, pos: int) -> tuple[int | None, int]:
        """Walk the summary after the data end at ``pos``: ``(end of the closing magic or
        None, chunk indexes seen)``."""
        indexes = 0
        while True:
            try:
                end, opcode, _ = self.parse(pos, strict=False)
            except DamagedError:
                return None, indexes
            indexes += opcode == CHUNK_INDEX
            if opcode == FOOTER:
                self.fh.seek(end)
                return (end + len(MAGIC) if self.fh.read(len(MAGIC)) == MAGIC else None,
                        indexes)
            pos = end

    def run(self, salvager: Any) -> None:
        report = self.report
        pos, used, data_end = len(MAGIC), 0, self.size
        strict = False  # after damage: only verifiable records until a chunk or metadata
        while pos < self.size:
            try:
                end, opcode, records = self.parse(pos, strict)
            except DamagedError as exc:
                self.fh.seek(pos)
                if self.fh.read(1) == bytes((CHUNK,)):
                    report.chunks_dropped += 1
                framed = isinstance(exc, DamagedChunkError)
                nxt = exc.end if framed else self.resync(pos + 1)
                if nxt is None:
                    report.stopped = str(exc)
                    break
                report.note(report.damaged, f"{exc}; resumed at byte {nxt}")
                pos, strict = nxt, not framed
                continue
            strict = strict and opcode not in (CHUNK, METADATA, DATA_END, FOOTER)
            used += end - pos
            for rec in records:
                salvager.record(rec)
            report.chunks += opcode == CHUNK
            if opcode in (DATA_END, FOOTER):
                report.complete = True
                report.stopped = ("data end (the summary is rebuilt)" if opcode == DATA_END
                                  else "footer")
                data_end = end
                closing, indexed = self.summary_end(pos)
                if closing is not None:
                    report.trailing_bytes = self.size - closing
                # a finished file indexes its chunks: those not kept were dropped
                report.chunks_dropped = max(report.chunks_dropped, indexed - report.chunks)
                break
            pos = end
        else:
            report.stopped = "end of file (no footer)"
        report.bytes_read = self.size
        report.bytes_dropped = max(0, data_end - len(MAGIC) - used)
