"""One campaign at a time per directory: an exclusive lock on ``DIR/.campaign.lock``.

:func:`campaign_lock` holds an exclusive ``fcntl.flock`` for the whole campaign and writes
the holder (pid, host, start time) into the file; a second campaign on ``DIR`` fails at once
with :class:`CampaignLockedError` naming the holder. The kernel drops the lock when its
holder dies, so a killed campaign's lock file is taken over. The file is opened
close-on-exec and ``O_NOFOLLOW`` and must be a regular file with one link (else
:class:`LockFileError`, never truncated or written through); without ``fcntl`` (Windows)
there is no lock. Why not the ``filelock`` package: ``docs/campaigns.md``, "Resuming".
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import socket
import stat
import sys
import time
from collections.abc import Iterator
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from .store import ResumeError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: campaigns are not locked
    fcntl = None  # type: ignore[assignment]

__all__ = ["LOCK", "CampaignLockedError", "LockFileError", "campaign_lock", "lock_holder"]

#: Name of the lock file in the campaign directory.
LOCK = ".campaign.lock"


class CampaignLockedError(ResumeError):
    """Another campaign is running on the same directory.

    Attributes
    ----------
    holder : dict
        What the lock file says of the holder: ``pid``, ``host``, ``started`` (ISO 8601,
        UTC) and ``argv`` (empty if it could not be read).
    """

    def __init__(self, message: str, holder: dict[str, Any]) -> None:
        super().__init__(message)
        self.holder = holder


class LockFileError(ResumeError):
    """``DIR/.campaign.lock`` is a link or not a regular file: refused, never followed."""


#: Bytes of the lock file read for its holder (a record is some 200 bytes).
_HOLDER_BYTES = 64 * 1024


def lock_holder(out_dir: str | Path) -> dict[str, Any]:
    """The holder recorded in ``DIR/.campaign.lock`` (``{}`` if none or unreadable)."""
    try:
        fd = os.open(Path(out_dir) / LOCK, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0)
                     | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
        try:
            text = os.read(fd, _HOLDER_BYTES).decode("utf-8")
        finally:
            os.close(fd)
        doc = json.loads(text) if text.strip() else {}
    except (OSError, ValueError, RecursionError):
        return {}
    return doc if isinstance(doc, dict) else {}


def _describe(holder: dict[str, Any]) -> str:
    if not holder:
        return "another process (it has not written its pid yet)"
    pid, host = holder.get("pid", "?"), holder.get("host", "?")
    text = f"pid {pid} on {host}, started {holder.get('started', '?')}"
    if host == socket.gethostname() and isinstance(pid, int):
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            text += " (that process is gone: a child of it still holds the lock)"
        except PermissionError:
            pass
    return text


def _open_lock_file(path: Path) -> int:
    """Open (creating) the lock file without following a link; refuse anything but a
    regular file with one link (a hard link's other name would be truncated too)."""
    refuse = (f"{path} is a link or not a regular file; a campaign never writes through "
              "it: remove it (or use another --out)")
    flags = (os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0)
             | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    try:
        fd = os.open(path, flags, 0o666)  # the umask applies
    except OSError as exc:
        if exc.errno in (errno.ELOOP, errno.EISDIR) or os.path.islink(path):
            raise LockFileError(refuse) from None
        raise LockFileError(f"{path}: cannot open the lock file ({exc.strerror or exc})"
                            ) from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode) or st.st_nlink != 1:
        os.close(fd)
        raise LockFileError(refuse)
    return fd


@contextlib.contextmanager
def campaign_lock(out_dir: str | Path) -> Iterator[dict[str, Any]]:
    """Hold the exclusive lock of the campaign directory ``out_dir`` (which must exist).

    Yields
    ------
    dict
        What was written into the lock file: ``pid``, ``host``, ``started``, ``argv``.

    Raises
    ------
    CampaignLockedError
        If another process holds the lock; the message names it (pid, host, start time).
    LockFileError
        If ``DIR/.campaign.lock`` is a link (or a FIFO, a directory, a hard link).
    """
    path = Path(out_dir) / LOCK
    me = {"pid": os.getpid(), "host": socket.gethostname(),
          "started": datetime.now(UTC).isoformat(timespec="seconds"),
          "argv": list(sys.argv)}
    if fcntl is None:  # pragma: no cover - not POSIX
        yield me
        return
    fd = _open_lock_file(path)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder: dict[str, Any] = {}
            for _ in range(20):  # the holder writes its record just after locking
                holder = lock_holder(out_dir)
                if holder:
                    break
                time.sleep(0.05)
            raise CampaignLockedError(
                f"{out_dir} is in use by another campaign: {_describe(holder)}; wait for it "
                "to finish or use another output directory (--out)", holder) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, (json.dumps(me) + "\n").encode(), 0)
        os.fsync(fd)
        try:
            yield me
        finally:
            os.ftruncate(fd, 0)  # an unlocked, empty file: nobody holds it
    finally:
        os.close(fd)  # releases the flock
