"""The ``[[vary]]`` tables of a campaign spec: grid axes and sampled distributions.

Every grid value is checked with the rest of the spec, before any run: its kind must be
the kind of the field it sets (a number for ``hydro.cd``, an integer for
``numerics.n_nodes``, a string for ``sea.spectrum``, a preset's name for ``preset``, a load
case for ``tendon_loads``), so ``values = [1.0, "x", true]`` names ``vary[0].values[1]``
at once. Whether a value of the right kind is one the model accepts (``hydro.cd = -1``) is
a property of the sample: that run fails with ``"invalid sample: ..."``.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any

from ..params import presets
from ..sea import SeaState
from . import sampling
from .sampling import Distribution, GridAxis
from .schema import parse_vary_item, tendon_loads_value
from .tables import SpecError

__all__ = ["SIM_VARIABLE", "check_tendon_loads", "parse_vary"]

#: Simulation settings (not configuration fields) that a grid may vary.
SIM_VARIABLE = ("preset", "tendon_loads")


def check_tendon_loads(value: Any, key: str, source: str | None) -> Any:
    """:func:`~.schema.tendon_loads_value` of a grid value, its error a :class:`SpecError`
    naming ``key``."""
    try:
        return tendon_loads_value(value)
    except ValueError as exc:
        raise SpecError(key, str(exc), source) from None



def _kind(value: Any) -> str:
    """"bool", "int", "number", "string" or "other" (None: an optional number)."""
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float) or value is None:
        return "number"
    return "string" if isinstance(value, str) else "other"


_ACCEPTS = {"bool": ("bool",), "int": ("int",), "number": ("int", "number"),
            "string": ("string",)}
_NAMES = {"bool": "true or false", "int": "an integer", "number": "a number",
          "string": "a string"}


def _field_kind(path: str, presets_used: list[str]) -> str | None:
    """The kind of the field a path sets (None: not known here, e.g. a bad path, which is
    reported elsewhere)."""
    if path.startswith("sea."):
        field = next((f for f in dataclasses.fields(SeaState) if f.name == path[4:]), None)
        if field is None:
            return None
        default = field.default if field.default is not dataclasses.MISSING else None
        return _kind(default)
    for p in presets_used:
        try:
            return _kind(presets.by_name(p).get(path))
        except (ValueError, KeyError, AttributeError):
            return None
    return None


def _check_value_kinds(key: str, path: str, values: list[Any], presets_used: list[str],
                       source: str | None) -> None:
    kind = _field_kind(path, presets_used)
    if kind not in _ACCEPTS:
        return
    for j, v in enumerate(values):
        if _kind(v) not in _ACCEPTS[kind]:
            raise SpecError(f"{key}.values[{j}]", f"must be {_NAMES[kind]} (the kind of "
                                                  f"{path}), got {v!r}", source)


def parse_vary(items: Any, source: str | None, sea_fields: frozenset[str],
               preset: str) -> tuple[list[GridAxis], list[Distribution], list[str]]:
    """Grid axes, sampled distributions and all paths in the order of the spec (``preset``:
    the spec's base preset, for the kinds of the fields; a grid of presets checks them all).
    Each item's keys, types and distribution parameters are declared by
    :class:`~.schema.VaryItem`; what depends on the path is checked here."""
    paths: list[str] = []
    grid: list[GridAxis] = []
    sampled: list[Distribution] = []
    for i, raw in enumerate(items):
        item = parse_vary_item(raw, i, source)
        key = f"vary[{i}]"
        path = item.path
        if path in paths:
            raise SpecError(f"{key}.path", f"{path!r} is varied twice", source)
        paths.append(path)
        group, dot, name = path.partition(".")
        if path in SIM_VARIABLE:
            pass
        elif group == "sea" and dot:
            if name not in sea_fields:
                raise SpecError(f"{key}.path", f"SeaState has no field {name!r}; fields: "
                                               f"{sorted(sea_fields)}", source)
        elif not dot:
            raise SpecError(f"{key}.path", "must be a dotted TLPConfig path ('hydro.cd'), "
                                           f"'sea.FIELD' or one of {list(SIM_VARIABLE)}, "
                                           f"got {path!r}", source)
        if item.values is not None:
            values = item.values
            if not values:
                raise SpecError(f"{key}.values", "must be a non-empty list, got []", source)
            for j, v in enumerate(values):
                if isinstance(v, (dict, list)):
                    raise SpecError(f"{key}.values[{j}]", f"must be a number or string, got "
                                                          f"{v!r}", source)
                if path == "preset" and v not in presets.NAMES:
                    raise SpecError(f"{key}.values[{j}]", f"unknown preset {v!r}; one of "
                                                          f"{presets.NAMES}", source)
                if path == "tendon_loads":
                    check_tendon_loads(v, f"{key}.values[{j}]", source)
            if path not in SIM_VARIABLE:
                _check_value_kinds(key, path, values, list(axes_presets(items, preset)),
                                   source)
            if len({json.dumps(v) for v in values}) != len(values):
                raise SpecError(f"{key}.values", f"has duplicate entries: {values!r}", source)
            grid.append(GridAxis(path, tuple(values)))
        else:
            if path in SIM_VARIABLE:
                raise SpecError(f"{key}.distribution", f"{path} can only take grid values",
                                source)
            assert item.distribution is not None  # (VaryItem: values or a distribution)
            a_key, b_key = sampling.DISTRIBUTIONS[item.distribution]
            sampled.append(Distribution(path, item.distribution, getattr(item, a_key),
                                        getattr(item, b_key)))
    return grid, sampled, paths


def axes_presets(items: Any, preset: str) -> tuple[str, ...]:
    """The presets the runs use: a valid grid of presets, else ``preset``."""
    for item in items if isinstance(items, list) else ():
        if isinstance(item, dict) and item.get("path") == "preset":
            values = item.get("values")
            if isinstance(values, list) and values and all(
                    isinstance(v, str) and v in presets.NAMES for v in values):
                return tuple(values)
    return (preset,)
