"""Reading the tables of a campaign spec: every key consumed, every value checked.

:class:`Table` wraps one TOML table (``[simulation]``, ``[[vary]]`` item, ...): each getter
marks its key as used and checks the value with :mod:`tlp_env.base.validation` (one wording of
every range), and :meth:`Table.finish` turns the keys nobody asked for into errors. Every
error is a :class:`SpecError` naming the full key, e.g. ``vary[0].high``.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..base.paths import describe_kind
from ..base.validation import (
    MAX_NESTING,
    ValidationError,
    check_choice,
    check_int,
    check_name,
    check_nesting,
    check_real,
)

__all__ = ["MAX_SPEC_BYTES", "SpecError", "SpecFileNotFoundError", "Table", "read_spec_file"]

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

    @classmethod
    def from_validation(cls, key: str, exc: ValidationError, source: str | None
                        ) -> SpecError:
        """The :class:`SpecError` of a failed :mod:`tlp_env.base.validation` check of ``key``
        (its message without the leading field name: ``"must be > 0 s, got -1"``)."""
        text = str(exc)
        prefix = f"{exc.field} "
        return cls(key, text[len(prefix):] if text.startswith(prefix) else text, source)


class SpecFileNotFoundError(SpecError, FileNotFoundError):
    """The spec file does not exist (both a :class:`SpecError`, key ``"<file>"``, and a
    ``FileNotFoundError``)."""

    def __init__(self, path: str) -> None:
        SpecError.__init__(self, "<file>", "the file does not exist", path)
        self.filename = path
        self.args = (f"campaign spec file {path!r} does not exist",)

    def __str__(self) -> str:
        return str(self.args[0])


class Table:
    """A TOML table being read: every key must be consumed, leftovers are errors.

    Parameters
    ----------
    data : mapping or None
        The table (``None``: an absent table, read as empty).
    name : str
        Its key in the spec (``"simulation"``, ``"vary[0]"``; ``""`` for the top level).
    source : str, optional
        The spec file, for the messages.
    """

    def __init__(self, data: Any, name: str, source: str | None) -> None:
        self.name = name
        self.source = source
        if data is None:
            data = {}
        if not isinstance(data, Mapping):
            raise SpecError(name, f"must be a table, got {type(data).__name__}", source)
        self.data = dict(data)
        self.used: set[str] = set()

    def key(self, k: str) -> str:
        """The full key of ``k`` (``"simulation.duration"``)."""
        return f"{self.name}.{k}" if self.name else k

    def error(self, k: str, message: str) -> SpecError:
        """A :class:`SpecError` about key ``k`` of this table."""
        return SpecError(self.key(k), message, self.source)

    def has(self, k: str) -> bool:
        """Whether the table has key ``k``."""
        return k in self.data

    def get(self, k: str, default: Any = None) -> Any:
        """The raw value of ``k`` (``default`` if absent), marked as used."""
        self.used.add(k)
        return self.data.get(k, default)

    def require(self, k: str) -> Any:
        """The raw value of ``k``; an error if absent."""
        if k not in self.data:
            raise self.error(k, "is required")
        return self.get(k)

    def number(self, k: str, default: Any = None, *, required: bool = False,
               positive: bool = False, minimum: float | None = None,
               unit: str = "") -> float | None:
        """A finite real number (``None`` if absent without a default), in ``unit``."""
        v = self.require(k) if required else self.get(k, default)
        if v is None:
            return None
        try:
            return check_real(self.key(k), v, gt=0.0 if positive else None, ge=minimum,
                              unit=unit)
        except ValidationError as exc:
            raise SpecError.from_validation(self.key(k), exc, self.source) from None

    def integer(self, k: str, default: Any = None, *, minimum: int = 0,
                maximum: int | None = None) -> int:
        """An integer in ``[minimum, maximum]``."""
        v = self.get(k, default)
        try:
            result = check_int(self.key(k), v, lo=minimum, hi=maximum)
        except ValidationError as exc:
            raise SpecError.from_validation(self.key(k), exc, self.source) from None
        assert result is not None
        return result

    def string(self, k: str, default: Any = None, choices: tuple[str, ...] | None = None) -> str:
        """A string, one of ``choices`` if given."""
        v = self.get(k, default)
        if not isinstance(v, str):
            raise self.error(k, f"must be a string, got {v!r}")
        if choices is not None:
            try:
                check_choice(self.key(k), v, choices)
            except ValidationError as exc:
                raise SpecError.from_validation(self.key(k), exc, self.source) from None
        return v

    def plain_name(self, k: str, default: str) -> str:
        """A name printed on a terminal and used as a directory
        (:func:`~tlp_env.base.validation.check_name`: no control character, at most 255 bytes;
        and no ``/`` or ``\\``, no leading ``.``)."""
        v = self.string(k, default)
        try:
            check_name(self.key(k), v)
        except ValidationError as exc:
            raise SpecError.from_validation(self.key(k), exc, self.source) from None
        if any(c in v for c in "/\\") or v.startswith("."):
            raise self.error(k, f"must be a plain name (used as a directory), got {v!r}")
        return v

    def boolean(self, k: str, default: bool) -> bool:
        """``true`` or ``false``."""
        v = self.get(k, default)
        if not isinstance(v, bool):
            raise self.error(k, f"must be true or false, got {v!r}")
        return v

    def strings(self, k: str, default: tuple[str, ...], choices: Any = None) -> tuple[str, ...]:
        """A list of distinct strings, each one of ``choices`` if given."""
        v = self.get(k, list(default))
        if isinstance(v, str) or not isinstance(v, (list, tuple)) or not all(
                isinstance(s, str) for s in v):
            raise self.error(k, f"must be a list of strings, got {v!r}")
        if choices is not None:
            for s in v:
                if s not in choices:
                    raise self.error(k, f"unknown entry {s!r}; allowed: {sorted(choices)}")
        if len(set(v)) != len(v):
            raise self.error(k, f"has duplicate entries: {v!r}")
        return tuple(v)

    def numbers(self, k: str, default: tuple[float, ...] = ()) -> tuple[float, ...]:
        """A list of finite real numbers."""
        v = self.get(k, list(default))
        if not isinstance(v, (list, tuple)):
            raise self.error(k, f"must be a list of finite numbers, got {v!r}")
        try:
            return tuple(float(check_real(f"{self.key(k)}[{j}]", x))  # type: ignore[arg-type]
                         for j, x in enumerate(v))
        except ValidationError:
            raise self.error(k, f"must be a list of finite numbers, got {v!r}") from None

    def finish(self) -> None:
        """Raise for the first key that was never read."""
        extra = sorted(set(self.data) - self.used)
        if extra:
            raise self.error(extra[0], f"unknown key (known: {sorted(self.used)})")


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
