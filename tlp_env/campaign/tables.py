"""A campaign spec's file and its errors: :func:`read_spec_file` (bounded before it is
parsed) and :class:`SpecError`, which names the full key (e.g. ``vary[0].high``). The
tables' schema is :mod:`.schema`."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from ..base.paths import describe_kind
from ..base.validation import (
    MAX_NESTING,
    ValidationError,
    check_nesting,
)

__all__ = ["MAX_SPEC_BYTES", "SpecError", "SpecFileNotFoundError", "read_spec_file"]

#: Largest spec file read [bytes]: 1 MiB (the largest spec in campaigns/ is some 2 kB; a
#: grid of 100,000 values fits).
MAX_SPEC_BYTES = 1024 * 1024


class SpecError(ValidationError):
    """An invalid campaign spec; ``key`` names the offending key (e.g. ``"vary[0].high"``).

    A :class:`~tlp_env.base.validation.ValidationError` (so a ``ValueError``) whose ``field`` is
    ``key``; ``source`` is the spec file, if any.
    """

    def __init__(self, key: str, message: str, source: str | None = None) -> None:
        self.key = key
        self.source = source
        where = f"{source}: " if source else ""
        super().__init__(key, f"{where}campaign spec key '{key}': {message}")


class SpecFileNotFoundError(SpecError, FileNotFoundError):
    """The spec file does not exist (both a :class:`SpecError`, key ``"<file>"``, and a
    ``FileNotFoundError``)."""

    def __init__(self, path: str) -> None:
        SpecError.__init__(self, "<file>", "the file does not exist", path)
        self.filename = path
        self.args = (f"campaign spec file {path!r} does not exist",)

    def __str__(self) -> str:
        return str(self.args[0])


def read_spec_file(path: str | Path) -> tuple[dict[str, Any], str]:
    """The table and the text of a TOML spec file, bounded before it is parsed.

    Raises
    ------
    SpecFileNotFoundError
        If the file does not exist.
    SpecError
        Key ``"<file>"``: not a regular file, larger than :data:`MAX_SPEC_BYTES`,
        unreadable or not UTF-8; key ``"<toml>"``: not TOML, or nesting deeper than
        :data:`~tlp_env.base.validation.MAX_NESTING` levels.
    """
    p = Path(path)
    try:
        if not p.is_file():
            if not p.exists():
                raise SpecFileNotFoundError(str(p))
            raise SpecError("<file>", f"cannot read the file: it is {describe_kind(p)}, not a "
                                      "regular file", str(p))
        size = p.stat().st_size
        if size > MAX_SPEC_BYTES:
            raise SpecError("<file>", f"{size} bytes; a spec has at most {MAX_SPEC_BYTES}",
                            str(p))
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpecFileNotFoundError(str(p)) from None
    except OSError as exc:
        raise SpecError("<file>", f"cannot read the file: {exc.strerror}", str(p)) from None
    except UnicodeDecodeError as exc:
        raise SpecError("<file>", f"not UTF-8 text ({exc.reason} at byte {exc.start})",
                        str(p)) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError("<toml>", str(exc), str(p)) from None
    except RecursionError:
        raise SpecError("<toml>", f"tables or arrays nest more than {MAX_NESTING} levels "
                                  "deep; no valid spec does", str(p)) from None
    try:
        check_nesting("the spec", data)
    except ValidationError:
        raise SpecError("<toml>", f"tables or arrays nest more than {MAX_NESTING} levels "
                                  "deep; no valid spec does", str(p)) from None
    return data, text
