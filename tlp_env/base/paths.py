"""Checks of the paths a user names, made before any work: nothing is created by them.

One definition for every command and API that takes a path (``tlp`` and its flags,
``agents``' ``--json`` / ``--record`` / ``--plots``, the MCAP recorder's file name, the rerun
export): each raises :class:`~tlp_env.base.validation.ValidationError` (a ``ValueError``) whose
one-line message starts with ``flag`` (the flag or parameter that named the path) and says
what is wrong and what is expected. The command line prints it as ``tlp: error: ...`` with
exit status 2.

===============================  ============================================================
:func:`check_file_name`          a plain file name (no directory part, no ``..``, not empty)
:func:`check_input_file`         an existing file (not a directory)
:func:`check_output_file`        a file that can be written (its directory exists and is
                                 writable; optionally not overwritten without ``--force``)
:func:`check_output_dir`         a directory that exists and is writable, or can be created
:func:`nearest_existing`         the path itself or its nearest existing ancestor
===============================  ============================================================
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from .validation import MAX_NAME_BYTES as NAME_MAX  # one path component [bytes]
from .validation import ValidationError

__all__ = ["NAME_MAX", "check_file_name", "check_input_file", "check_output_dir",
           "check_output_file", "describe_kind", "nearest_existing"]

PathLike = str | os.PathLike[str]


def _given(path: PathLike, flag: str) -> Path:
    """``path`` as a Path; an empty string (which Path would read as ".") is refused."""
    if isinstance(path, str) and not path.strip():
        raise ValidationError(flag, f"{flag} must name a path, got {path!r}")
    return Path(path)


def _check_name_lengths(p: Path, flag: str) -> None:
    """Refuse a component longer than :data:`NAME_MAX` bytes (the OS would refuse it at the
    first write, after the work)."""
    for part in p.parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise ValidationError(flag, f"{flag}: the name {part[:40]!r}... is "
                                        f"{len(os.fsencode(part))} bytes long; a file or "
                                        f"directory name has at most {NAME_MAX}")


def describe_kind(path: PathLike) -> str:
    """What ``path`` is, for a message: "a directory", "a FIFO", "a character device"
    (``/dev/zero``), "a block device", "a socket", "a file" (or "missing")."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return "missing"
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "a file"


def nearest_existing(path: PathLike) -> Path:
    """``path`` itself if it exists, else its nearest existing ancestor (absolute)."""
    p = Path(path).absolute()
    for candidate in (p, *p.parents):
        if candidate.exists():
            return candidate
    return Path(p.anchor or os.sep)  # pragma: no cover - the root always exists


def check_file_name(name: str, flag: str = "name") -> str:
    """``name`` if it is a plain file name, for a file placed in a directory given apart.

    Refused: not a string, empty, ``.`` or ``..``, a directory separator, an absolute path,
    a NUL character, leading or trailing white space (a path escape or a typo).
    """
    if (not isinstance(name, str) or not name or name in (".", "..") or "\0" in name
            or "/" in name or (os.sep != "/" and os.sep in name)
            or (os.altsep is not None and os.altsep in name) or os.path.isabs(name)
            or name != name.strip()):
        raise ValidationError(flag, f"{flag} must be a file name without directories or '..' "
                                    f"(not empty, no surrounding spaces; the directory is "
                                    f"given apart), got {name!r}")
    return name


def check_input_file(path: PathLike, flag: str) -> Path:
    """``path`` if it is an existing file (``flag`` names it: a flag, or "the recording")."""
    p = _given(path, flag)
    if not p.exists():
        raise ValidationError(flag, f"{flag} {str(p)!r} does not exist")
    if not p.is_file():
        raise ValidationError(flag, f"{flag} {str(p)!r} is {describe_kind(p)}, not a "
                                    "regular file")
    return p


def check_output_file(path: PathLike, flag: str = "--out", *,
                      force: bool | None = None) -> Path:
    """Check that a file can be written at ``path`` (replaced if it exists).

    :param path: the file to write.
    :param flag: the flag that named it (for the message).
    :param force: if given, an existing file is refused unless ``force`` is True
        (``--force``).
    :raises ValidationError: ``path`` is a directory; its directory does not exist, is a
        file, or is not writable; it exists and cannot be written, or ``force`` is False.
    """
    p = _given(path, flag)
    _check_name_lengths(p, flag)
    if p.is_dir():
        raise ValidationError(flag, f"{flag} {str(p)!r} is a directory; give a file name")
    if p.exists() and not p.is_file():
        raise ValidationError(flag, f"{flag} {str(p)!r} is {describe_kind(p)}, not a regular "
                                    "file; give a file name")
    parent = p.absolute().parent
    if not parent.is_dir():
        what = "is a file, not a directory" if parent.exists() else "does not exist"
        raise ValidationError(flag, f"{flag} {str(p)!r}: the directory {str(parent)!r} {what}")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValidationError(flag, f"{flag} {str(p)!r}: the directory {str(parent)!r} is not "
                                    "writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise ValidationError(flag, f"{flag} {str(p)!r} exists and is not writable")
    if force is False and p.exists():
        raise ValidationError(flag, f"{flag} {str(p)!r} exists; give another name or --force "
                                    "to overwrite it")
    return p


def check_output_dir(path: PathLike, flag: str = "--out") -> Path:
    """Check that ``path`` is a writable directory or can be created as one (it is not).

    :raises ValidationError: ``path`` is a file or not writable; or it does not exist and
        its nearest existing ancestor is a file or not writable.
    """
    p = _given(path, flag)
    _check_name_lengths(p, flag)
    if p.exists():
        if not p.is_dir():
            raise ValidationError(flag, f"{flag} {str(p)!r} is {describe_kind(p)}, not a "
                                        "directory")
        if not os.access(p, os.W_OK | os.X_OK):
            raise ValidationError(flag, f"{flag} {str(p)!r} is not writable")
        return p
    base = nearest_existing(p)
    if not base.is_dir():
        raise ValidationError(flag, f"{flag} {str(p)!r} cannot be created: {str(base)!r} is "
                                    f"{describe_kind(base)}, not a directory")
    if not os.access(base, os.W_OK | os.X_OK):
        raise ValidationError(flag, f"{flag} {str(p)!r} cannot be created: {str(base)!r} is "
                                    "not writable")
    return p
