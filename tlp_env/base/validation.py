"""Number and choice checks with one wording of every error (standard library only).

Every configuration, sea state, environment setting, simulation argument, agent setting and
campaign spec checks its inputs with these functions, so that a bad value always gives a
:class:`ValueError` of the same shape: the name of the field, the allowed range with its
unit, and the value received::

    tendon.length must be > 0 m, got -1.0
    SeaState.n_components must be an int in [1, 10000], got 2.5 of type float
    control_dt must be in (0, 60] s, got 0

Booleans are never numbers here (``True`` is not ``1``); numpy scalars are accepted
(``numpy.float64``, ``numpy.int64``); strings, ``None``, complex numbers and containers
are refused.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable
from typing import Any

__all__ = [
    "ValidationError",
    "check_bool",
    "check_choice",
    "check_int",
    "check_name",
    "check_nesting",
    "check_real",
    "describe_range",
    "is_integer",
    "is_real",
    "parse_value",
]


class ValidationError(ValueError):
    """A value outside its allowed range or of the wrong type (a ``ValueError``).

    Attributes
    ----------
    field : str
        The name of the offending field or argument, as written in the message.
    """

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field = field


def is_real(value: Any) -> bool:
    """True for a real number (Python or numpy, ``int`` or ``float``), False for ``bool``,
    strings, ``None``, complex numbers and everything else."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and \
        type(value).__name__ != "bool_"


def is_integer(value: Any) -> bool:
    """True for an integer (Python or numpy), False for ``bool`` and everything else."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool) and \
        type(value).__name__ != "bool_"


def _fmt(x: float) -> str:
    return f"{x:g}"


def describe_range(*, gt: float | None = None, ge: float | None = None,
                   lt: float | None = None, le: float | None = None, unit: str = "") -> str:
    """The allowed range in words: ``"> 0 m"``, ``"in [1, 10]"``, ``"in (0, 60] s"``,
    ``"a finite number"``."""
    u = f" {unit}" if unit else ""
    lo = (f"({_fmt(gt)}" if gt is not None else f"[{_fmt(ge)}" if ge is not None else None)
    hi = (f"{_fmt(lt)})" if lt is not None else f"{_fmt(le)}]" if le is not None else None)
    if lo is not None and hi is not None:
        return f"in {lo}, {hi}{u}"
    if gt is not None:
        return f"> {_fmt(gt)}{u}"
    if ge is not None:
        return f">= {_fmt(ge)}{u}"
    if lt is not None:
        return f"< {_fmt(lt)}{u}"
    if le is not None:
        return f"<= {_fmt(le)}{u}"
    return f"a finite number{(' [' + unit + ']') if unit else ''}"


def _type_note(value: Any) -> str:
    return "" if is_real(value) else f" of type {type(value).__name__}"


def check_real(name: str, value: Any, *, gt: float | None = None, ge: float | None = None,
               lt: float | None = None, le: float | None = None, unit: str = "",
               allow_none: bool = False, rule: str | None = None) -> float | None:
    """Return ``value`` as a ``float`` if it is a finite real number in the range.

    Parameters
    ----------
    name : str
        Field name for the message (e.g. ``"tendon.length"``).
    value : Any
        The value to check.
    gt, ge, lt, le : float, optional
        Bounds: greater than, at least, less than, at most.
    unit : str
        SI unit for the message.
    allow_none : bool
        Accept ``None`` (returned as is).
    rule : str, optional
        The allowed range in words, replacing the one made from the bounds.

    Raises
    ------
    ValidationError
        ``"{name} must be {range}, got {value!r}"``.
    """
    if value is None and allow_none:
        return None
    words = rule or describe_range(gt=gt, ge=ge, lt=lt, le=le, unit=unit)
    if allow_none and rule is None:
        words += " or None"
    ok = is_real(value)
    v = float(value) if ok else math.nan
    if ok and math.isfinite(v):
        ok = ((gt is None or v > gt) and (ge is None or v >= ge)
              and (lt is None or v < lt) and (le is None or v <= le))
    else:
        ok = False
    if not ok:
        raise ValidationError(name, f"{name} must be {words}, got {value!r}{_type_note(value)}")
    return v


def check_int(name: str, value: Any, *, lo: int | None = None, hi: int | None = None,
              allow_none: bool = False) -> int | None:
    """Return ``value`` as an ``int`` if it is an integer in ``[lo, hi]``.

    Raises
    ------
    ValidationError
        ``"{name} must be an int in [lo, hi], got {value!r}"``.
    """
    if value is None and allow_none:
        return None
    if lo is not None and hi is not None:
        words = f"an int in [{lo}, {hi}]"
    elif lo is not None:
        words = f"an int >= {lo}"
    elif hi is not None:
        words = f"an int <= {hi}"
    else:
        words = "an int"
    if allow_none:
        words += " or None"
    if not (is_integer(value) and (lo is None or int(value) >= lo)
            and (hi is None or int(value) <= hi)):
        note = "" if is_integer(value) else f" of type {type(value).__name__}"
        raise ValidationError(name, f"{name} must be {words}, got {value!r}{note}")
    return int(value)


def check_bool(name: str, value: Any) -> bool:
    """Return ``value`` if it is ``True`` or ``False`` (numpy booleans too)."""
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return bool(value)
    raise ValidationError(name, f"{name} must be True or False, got {value!r}")


def check_choice(name: str, value: Any, choices: Iterable[Any]) -> Any:
    """Return ``value`` if it is one of ``choices``.

    Raises
    ------
    ValidationError
        ``"{name} must be one of [...], got {value!r}"``.
    """
    options = list(choices)
    try:
        ok = value in options and not isinstance(value, bool)
    except TypeError:  # unhashable or incomparable
        ok = False
    if not ok:
        raise ValidationError(name, f"{name} must be one of {options}, got {value!r}")
    return value


def parse_value(text: str) -> Any:
    """The value of a ``KEY=VALUE`` item (``--set``, ``--algo-kwarg``): ``"true"`` /
    ``"false"`` -> bool, ``"none"`` / ``"null"`` -> None, then int, float, or the text."""
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    if low in ("none", "null"):
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def fields_from_dict(cls: Any, d: Any, name: str) -> dict[str, Any]:
    """The keyword arguments of the dataclass ``cls`` from the dict ``d`` of its fields
    (lists become tuples), for the ``from_dict`` of frozen dataclasses.

    Raises
    ------
    ValidationError
        ``d`` is not a mapping, or has keys that are not fields of ``cls`` (named).
    """
    import dataclasses
    from collections.abc import Mapping

    if not isinstance(d, Mapping):
        raise ValidationError(name, f"{name}.from_dict expects a mapping, got "
                                    f"{type(d).__name__}")
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(d) - known)
    if unknown:
        raise ValidationError(name, f"{name} has no field(s) {unknown}; fields are "
                                    f"{sorted(known)}")
    return {k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}


#: Deepest nesting of a configuration or spec file (tables in tables, lists in lists): a
#: campaign spec needs 4 levels (``vary[0].values[1]``), a training config 3. Python's own
#: parsers fail with ``RecursionError`` some 1000 levels down.
MAX_NESTING = 16


def check_nesting(name: str, data: Any, limit: int = MAX_NESTING) -> Any:
    """``data`` if its dicts and lists nest at most ``limit`` levels (walked without
    recursion).

    Raises
    ------
    ValidationError
        Naming ``name`` (the file) and the limit.
    """
    stack = [(data, 0)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            children: Iterable[Any] = item.values()
        elif isinstance(item, (list, tuple)):
            children = item
        else:
            continue
        if depth >= limit:
            raise ValidationError(name, f"{name} nests tables or lists more than {limit} "
                                        "levels deep; no valid file does")
        stack.extend((child, depth + 1) for child in children)
    return data


#: Longest name [bytes] (a directory name: POSIX NAME_MAX).
MAX_NAME_BYTES = 255


def check_name(name: str, value: Any) -> str:
    """``value`` if it is a string usable as a name shown on a terminal and as a file name:
    not empty, at most :data:`MAX_NAME_BYTES` bytes of UTF-8, no control or format
    character (NUL, newline, escape, a bidirectional override...).

    Raises
    ------
    ValidationError
        Naming ``name`` and the first offending character (escaped).
    """
    import unicodedata

    if not isinstance(value, str) or not value:
        raise ValidationError(name, f"{name} must be a non-empty string, got {value!r}")
    for c in value:
        if unicodedata.category(c) in ("Cc", "Cf", "Cs", "Zl", "Zp"):
            raise ValidationError(name, f"{name} must not contain control characters, got "
                                        f"{c!r} in {value!r}")
    size = len(value.encode("utf-8"))
    if size > MAX_NAME_BYTES:
        raise ValidationError(name, f"{name} is {size} bytes long; at most "
                                    f"{MAX_NAME_BYTES}")
    return value
