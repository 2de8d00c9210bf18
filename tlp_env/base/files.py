"""The one way this project writes a file (standard library only).

Every command and library writer goes through these functions, so that no write follows a
link planted at an output path, no temporary name is predictable or collides with an input,
a result never appears half-written under its final name, and a full disk ends in one line.

===============================  ============================================================
:func:`atomic_write`             a whole file: written to an exclusive temporary file in the
                                 target's directory, flushed and fsynced, then
                                 ``os.replace``\\ d onto the name (a link there is replaced,
                                 never written through); mode from the umask
:func:`atomic_path`              the same for libraries that write by path (NetCDF, rerun,
                                 matplotlib, SB3): yields a fresh temporary path to write to
:func:`open_stream`              a streamed file that must survive SIGKILL (a recording): the
                                 final name opened ``O_CREAT | O_EXCL | O_NOFOLLOW``, so a
                                 planted link is refused and of two writers one fails
:func:`same_file`                whether two paths name one file (also through links)
:func:`refuse_input_as_output`   refuse an output that is one of a command's inputs
:func:`write_error_message`      one line for an ``OSError`` of a write (ENOSPC, EFBIG, ...)
:func:`library_write_error`      the same for a library that hides the errno (NetCDF's
                                 ``RuntimeError: NetCDF: HDF error``)
===============================  ============================================================

A failed write raises :class:`WriteError`, an :class:`OSError` whose message is one line
naming the path and the reason; the temporary file is removed and nothing is left under the
result's name.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from .validation import ValidationError

__all__ = ["WriteError", "atomic_path", "atomic_write", "library_write_error", "open_stream",
           "refuse_input_as_output", "same_file", "umask_mode", "write_error_message"]

PathLike = str | os.PathLike[str]

_REASONS = {errno.ENOSPC: "no space left on the device",
            errno.EFBIG: "the file is larger than the file-size limit allows",
            errno.EROFS: "the file system is read-only",
            errno.EACCES: "permission denied",
            errno.EPERM: "operation not permitted",
            errno.EIO: "input/output error"}
if hasattr(errno, "EDQUOT"):
    _REASONS[errno.EDQUOT] = "the disk quota is exceeded"


class WriteError(OSError):
    """A write that failed (full disk, file-size limit, read-only, quota, a link refused).

    ``str(exc)`` is one line naming the path and the reason; ``exc.errno`` and
    ``exc.filename`` are those of the underlying error.
    """

    def __init__(self, path: PathLike, reason: str, err: int | None = None) -> None:
        super().__init__(err, reason, str(path))
        self.path = str(path)
        self.reason = reason

    def __str__(self) -> str:
        return f"cannot write {self.path!r}: {self.reason}"


def write_error_message(exc: BaseException, path: PathLike | None = None) -> str:
    """One line for a failed write: the path and the reason (``strerror``, no traceback)."""
    if isinstance(exc, WriteError):
        return str(exc)
    where = path if path is not None else getattr(exc, "filename", None) or "?"
    err = getattr(exc, "errno", None)
    reason = _REASONS.get(err) if err is not None else None
    reason = reason or getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
    return f"cannot write {str(where)!r}: {reason}"


def _as_write_error(exc: OSError, path: PathLike) -> WriteError:
    return WriteError(path, write_error_message(exc, path).split(": ", 1)[1], exc.errno)


def umask_mode(base: int = 0o666) -> int:
    """``base`` less the process's umask (the mode a plain ``open`` would give)."""
    mask = os.umask(0)
    os.umask(mask)
    return base & ~mask


def _check_target(path: Path) -> None:
    """Refuse a directory (or anything not a regular file or a link) at the result's name."""
    with contextlib.suppress(FileNotFoundError):
        st = os.lstat(path)
        if stat.S_ISDIR(st.st_mode):
            raise WriteError(path, "it is a directory", errno.EISDIR)
        if not (stat.S_ISREG(st.st_mode) or stat.S_ISLNK(st.st_mode)):
            raise WriteError(path, "it is not a regular file", errno.EEXIST)


@contextlib.contextmanager
def atomic_path(path: PathLike, suffix: str = "") -> Iterator[Path]:
    """Yield a fresh temporary path next to ``path``; on success move it onto ``path``.

    For libraries that write by file name. The temporary file is created exclusively
    (``mkstemp``, an unpredictable name starting with ``.``) in ``path``'s directory, so the
    rename cannot cross file systems; ``suffix`` keeps an extension a library looks at. On
    an exception the temporary file is removed and ``path`` is left as it was; an
    ``OSError`` becomes a :class:`WriteError`.
    """
    target = Path(path)
    _check_target(target)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=f".tmp{suffix}",
                                        dir=target.parent)
    except OSError as exc:
        raise _as_write_error(exc, target) from None
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, umask_mode())
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except OSError as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, WriteError):
            raise
        raise _as_write_error(exc, target) from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_write(path: PathLike, mode: str = "wb", **open_kwargs: Any) -> Iterator[IO[Any]]:
    """Yield a file open for writing; on success it replaces ``path`` whole.

    ``mode`` is ``"wb"`` or ``"w"`` (``open_kwargs`` such as ``encoding`` go to ``open``).
    The data is flushed and fsynced before the rename; the file gets the mode the umask
    gives. A link at ``path`` is replaced, never written through.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_write mode must be 'w' or 'wb', got {mode!r}")
    with atomic_path(path) as tmp, open(tmp, mode, **open_kwargs) as f:
        yield f
        f.flush()


def open_stream(path: PathLike, *, force: bool = False) -> IO[bytes]:
    """Open ``path`` for a streamed write that must survive a crash (binary, unbuffered
    writes reach the file as they are made).

    The final name is created with ``O_CREAT | O_EXCL | O_NOFOLLOW``: an existing file is an
    error unless ``force`` (then it is unlinked first: a link there is removed, its target
    untouched), and of two writers racing for one name exactly one succeeds.
    """
    target = Path(path)
    _check_target(target)
    if force:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(target)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | \
        getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(target, flags, 0o666)  # the umask applies, as for open()
    except FileExistsError:
        raise WriteError(target, "it already exists (another writer, or give --force)",
                         errno.EEXIST) from None
    except OSError as exc:
        raise _as_write_error(exc, target) from None
    return os.fdopen(fd, "wb")


def same_file(a: PathLike, b: PathLike) -> bool:
    """True if ``a`` and ``b`` name one file: the same inode when both exist (also through
    links and hard links), else the same resolved path."""
    pa, pb = Path(a), Path(b)
    with contextlib.suppress(OSError):
        return os.path.samefile(pa, pb)
    return os.path.realpath(pa) == os.path.realpath(pb)


def refuse_input_as_output(output: PathLike, inputs: dict[str, PathLike],
                           flag: str = "--out") -> None:
    """Raise a :class:`ValidationError` naming ``flag`` if ``output`` is one of ``inputs``
    (``{flag: path}``), also through a link, so that no command overwrites what it reads."""
    for in_flag, path in inputs.items():
        if same_file(output, path):
            raise ValidationError(flag, f"{flag} {str(output)!r} is the same file as "
                                        f"{in_flag} {str(path)!r}: choose another output")


#: Free bytes below which a failed write is put down to a full disk.
_NEARLY_FULL = 1024 * 1024


def library_write_error(path: PathLike, tmp: PathLike, exc: BaseException) -> WriteError:
    """The :class:`WriteError` of a library's failed write of ``tmp`` (to become ``path``).

    Some writers lose the ``errno`` (netCDF4/HDF5 raise ``RuntimeError: NetCDF: HDF
    error`` for a full disk or a file-size limit). An ``OSError`` keeps its reason;
    otherwise the reason is found from the state of the disk: less than 1 MiB free is
    ENOSPC, ``tmp`` at the process's file-size limit (``RLIMIT_FSIZE``, ``ulimit -f``) is
    EFBIG; else the library's one-line message.
    """
    if isinstance(exc, WriteError):
        return exc
    if isinstance(exc, OSError) and exc.errno is not None:
        return _as_write_error(exc, path)
    with contextlib.suppress(OSError):
        import shutil

        if shutil.disk_usage(Path(tmp).parent).free < _NEARLY_FULL:
            return WriteError(path, _REASONS[errno.ENOSPC], errno.ENOSPC)
    with contextlib.suppress(ImportError, OSError, ValueError):
        import resource

        soft = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
        if soft != resource.RLIM_INFINITY and os.stat(tmp).st_size >= soft - _NEARLY_FULL:
            return WriteError(path, _REASONS[errno.EFBIG], errno.EFBIG)
    text = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
    return WriteError(path, f"the writer failed ({type(exc).__name__}: {text})")
