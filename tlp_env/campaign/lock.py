"""One campaign at a time per directory: an exclusive lock on ``DIR/.campaign.lock``.

:func:`campaign_lock` holds a non-blocking ``filelock.FileLock`` (``flock`` on POSIX,
``LockFileEx`` on Windows) for the whole campaign; a second campaign on ``DIR`` fails at
once with :class:`CampaignLockedError` naming the holder. The system drops the lock when
its holder dies, so a killed campaign's lock file is taken over. filelock >= 4.2.1 opens
the file ``O_NOFOLLOW`` and never truncates it (``docs/campaigns.md``, "Resuming"); its
``on_acquired`` hook gets the lock's own descriptor, which must be a regular file with one
link (else :class:`LockFileError`, never written through) before the holder (pid, host,
start time, command line) is written into it.
"""

from __future__ import annotations

import contextlib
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

from ..base.files import WriteError
from .store import ResumeError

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


def lock_holder(out_dir: str | Path) -> dict[str, Any]:
    """The holder recorded in ``DIR/.campaign.lock`` (``{}`` if none or unreadable)."""
    try:  # never through a link, never waiting on a FIFO; a record is some 200 bytes
        with os.fdopen(os.open(Path(out_dir) / LOCK, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0)
                               | getattr(os, "O_NONBLOCK", 0)), "rb", buffering=0) as file:
            text = (file.read(64 * 1024) or b"").decode("utf-8")  # None: a FIFO, no data
        doc = json.loads(text) if text.strip() else {}
    except (OSError, ValueError, RecursionError):
        return {}
    return doc if isinstance(doc, dict) else {}


def _describe(holder: dict[str, Any]) -> str:
    if not holder:
        return "another process (it has not written its pid yet)"
    pid, host = holder.get("pid", "?"), holder.get("host", "?")
    text = f"pid {pid} on {host}, started {holder.get('started', '?')}"
    if os.name == "posix" and host == socket.gethostname() and isinstance(pid, int):
        try:  # (not on Windows: there os.kill(pid, 0) would end the process)
            os.kill(pid, 0)
        except ProcessLookupError:
            text += " (that process is gone: a child of it still holds the lock)"
        except PermissionError:
            pass
    return text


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
        If ``DIR/.campaign.lock`` is a link (or a FIFO, a directory, a hard link), or the
        lock cannot be taken there (the reason named).
    """
    import filelock  # optional extra: campaign

    path = Path(out_dir) / LOCK
    me = {"pid": os.getpid(), "host": socket.gethostname(),
          "started": datetime.now(UTC).isoformat(timespec="seconds"),
          "argv": list(sys.argv)}
    refuse = (f"{path} is a link or not a regular file; a campaign never writes through "
              "it: remove it (or use another --out)")
    held: list[int] = []  # our duplicate of the lock's descriptor, to empty it on release

    def record(fd: int) -> None:  # filelock's on_acquired: the lock is held on fd
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or st.st_nlink != 1:  # a hard link's other name
            raise LockFileError(refuse)  # would be written too; raising releases the lock
        try:
            os.ftruncate(fd, 0)
            os.lseek(fd, 0, os.SEEK_SET)
            os.write(fd, (json.dumps(me) + "\n").encode())
            os.fsync(fd)
        except OSError as exc:  # a full disk, a quota: exit status 4 on the command line
            raise WriteError(path, exc.strerror or str(exc), exc.errno) from None
        held.append(os.dup(fd))

    lock = filelock.FileLock(path, timeout=0, on_acquired=record)
    try:
        lock.acquire()
    except filelock.Timeout:
        holder: dict[str, Any] = {}
        for _ in range(20):  # the holder writes its record just after locking
            holder = lock_holder(out_dir)
            if holder:
                break
            time.sleep(0.05)
        raise CampaignLockedError(
            f"{out_dir} is in use by another campaign: {_describe(holder)}; wait for it "
            "to finish or use another output directory (--out)", holder) from None
    except WriteError:
        raise
    except OSError as exc:  # a symbolic link: ELOOP; a directory: EISDIR
        if os.path.islink(path) or isinstance(exc, IsADirectoryError):
            raise LockFileError(refuse) from None
        raise LockFileError(f"{path}: cannot lock ({exc.strerror or exc})") from None
    try:
        yield me
    finally:
        try:
            os.ftruncate(held[0], 0)  # an unlocked, empty file: nobody holds it
        finally:
            os.close(held[0])
            lock.release()
