"""What the reader and the salvager need of the MCAP file format (https://mcap.dev/spec)
beyond the ``mcap`` package: the magic bytes, the footer's size, the limits of what is
read, the errors of a file that is not a readable recording, and :func:`check_file` (is a
file a complete MCAP file, before ``mcap``'s reader opens it). Standard library only.

A record is an opcode (1 byte), a length (``uint64`` little endian) and that many bytes.
"""

from __future__ import annotations

import os
import stat
import struct
import zlib
from pathlib import Path
from typing import Any

__all__ = [
    "FOOTER_RECORD",
    "MAGIC",
    "MAX_RECORDING_BYTES",
    "MAX_RECORD_BYTES",
    "RECORD_PREFIX",
    "CorruptRecordingError",
    "NotMcapError",
    "RecordingError",
    "TruncatedRecordingError",
    "check_file",
    "recover_hint",
]

#: The 8 bytes at both ends of an MCAP file.
MAGIC = b"\x89MCAP0\r\n"
#: Opcode and length before every record's content [bytes].
RECORD_PREFIX = 1 + 8
#: The footer record: prefix, summary start, summary offset start, summary CRC [bytes].
FOOTER_RECORD = RECORD_PREFIX + 8 + 8 + 4

#: The largest recording the salvager reads [bytes] (64 GiB: hours of the largest episodes
#: this project writes), so that a mistaken argument cannot make it walk a disk image.
MAX_RECORDING_BYTES = 64 << 30
#: The largest single record the salvager reads into memory [bytes]: the recorder's chunks
#: are at most ``chunk_size`` (256 KiB by default) plus one step; a longer length is
#: treated as damage, so that a damaged length costs no memory.
MAX_RECORD_BYTES = 256 << 20


class RecordingError(ValueError):
    """A file that cannot be read as a tlp-env recording."""


class NotMcapError(RecordingError):
    """The file is not MCAP at all (wrong magic bytes, empty)."""


class TruncatedRecordingError(RecordingError):
    """The file starts as MCAP but ends before its footer: the recorder did not finish it
    (the process was killed). ``tlp recover`` salvages it."""


class CorruptRecordingError(RecordingError):
    """The file is damaged inside (bad CRC, undecodable chunk or record)."""


#: How far from the end the reader looks for a footer followed by other bytes [bytes].
_TRAILING_SEARCH = 1 << 20
_FOOTER_HEAD = b"\x02" + struct.pack("<Q", FOOTER_RECORD - 9)


def recover_hint(path: Path) -> str:
    return f"salvage it with `tlp recover {path} -o {path.with_suffix('')}-recovered.mcap`"


def _footer_before(fh: Any, size: int) -> int | None:
    """The end of a footer and closing magic inside the last bytes of the file (junk
    appended to a finished recording), or None."""
    start = max(0, size - _TRAILING_SEARCH)
    fh.seek(start)
    tail = fh.read()
    at = tail.rfind(MAGIC)
    while at >= FOOTER_RECORD:
        if tail[at - FOOTER_RECORD: at - FOOTER_RECORD + 9] == _FOOTER_HEAD:
            return start + at + len(MAGIC)
        at = tail.rfind(MAGIC, 0, at)
    return None


def check_file(path: str | os.PathLike[str]) -> Path:
    """Check that ``path`` exists and is a complete MCAP file (magic at both ends, a footer);
    raise the matching :class:`RecordingError` otherwise."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no such recording: {path}")
    if path.is_dir():
        raise RecordingError(f"{path} is a directory, not an MCAP recording")
    if not stat.S_ISREG(path.stat().st_mode):  # a FIFO or a device: never opened
        raise RecordingError(f"{path} is not a regular file (a pipe or a device), not an "
                             "MCAP recording")
    size = path.stat().st_size
    with open(path, "rb") as fh:
        head = fh.read(len(MAGIC))
        if head != MAGIC:
            what = "is empty" if size == 0 else f"starts with {head[:8]!r}"
            raise NotMcapError(f"{path} is not an MCAP file: it {what}, not the MCAP magic "
                               f"{MAGIC!r}")
        if size < 2 * len(MAGIC) + FOOTER_RECORD:
            raise TruncatedRecordingError(
                f"{path} is truncated ({size} bytes, no footer): the recording was not "
                f"finished; {recover_hint(path)}")
        fh.seek(size - len(MAGIC) - FOOTER_RECORD)
        tail = fh.read()
        if tail[-len(MAGIC):] != MAGIC or tail[:9] != _FOOTER_HEAD:
            end = _footer_before(fh, size)
            if end is not None:
                raise CorruptRecordingError(
                    f"{path} has {size - end} trailing bytes after the footer (appended to "
                    f"a finished recording); {recover_hint(path)} (it leaves them out)")
            raise TruncatedRecordingError(
                f"{path} ends without an MCAP footer: the recording was not finished (was "
                f"the process killed?); {recover_hint(path)}")
    _, summary_start, offset_start, crc = struct.unpack("<QQQI", tail[1:FOOTER_RECORD])
    if summary_start > size or offset_start > size:
        raise CorruptRecordingError(f"{path} has an invalid MCAP footer; {recover_hint(path)}")
    if crc:
        summary = b""
        if summary_start:
            with open(path, "rb") as fh:
                fh.seek(summary_start)
                summary = fh.read(size - len(MAGIC) - FOOTER_RECORD - summary_start)
        if zlib.crc32(tail[: FOOTER_RECORD - 4], zlib.crc32(summary)) != crc:
            raise CorruptRecordingError(
                f"{path}: the CRC of the MCAP summary does not match (the file is damaged); "
                f"{recover_hint(path)}")
    return path
