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
from .tables import SpecError, Table

__all__ = ["SIM_VARIABLE", "check_tendon_loads", "parse_vary"]

#: Simulation settings (not configuration fields) that a grid may vary.
SIM_VARIABLE = ("preset", "tendon_loads")


def check_tendon_loads(value: Any, key: str, source: str | None) -> Any:
    if isinstance(value, str) and value in ("all", "hull"):
        return value
    if isinstance(value, int) and not isinstance(value, bool) and value >= 0:
        return int(value)
    raise SpecError(key, f"must be 'all', 'hull' or an integer k >= 0, got {value!r}", source)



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


def _check_value_kinds(t: Table, path: str, values: list[Any], presets_used: list[str]
                       ) -> None:
    kind = _field_kind(path, presets_used)
    if kind not in _ACCEPTS:
        return
    for j, v in enumerate(values):
        if _kind(v) not in _ACCEPTS[kind]:
            raise t.error(f"values[{j}]", f"must be {_NAMES[kind]} (the kind of {path}), "
                                          f"got {v!r}")


def parse_vary(items: Any, source: str | None, sea_fields: frozenset[str],
               preset: str) -> tuple[list[GridAxis], list[Distribution], list[str]]:
    """Grid axes, sampled distributions and all paths in the order of the spec (``preset``:
    the spec's base preset, for the kinds of the fields; a grid of presets checks them all)."""
    if items is None:
        items = []
    if not isinstance(items, list):
        raise SpecError("vary", "must be an array of tables ([[vary]])", source)
    paths: list[str] = []
    grid: list[GridAxis] = []
    sampled: list[Distribution] = []
    seen: set[str] = set()
    for i, item in enumerate(items):
        t = Table(item, f"vary[{i}]", source)
        if not t.has("path"):
            raise t.error("path", "is required")
        path = t.string("path")
        if path in seen:
            raise t.error("path", f"{path!r} is varied twice")
        seen.add(path)
        paths.append(path)
        group, dot, name = path.partition(".")
        if path in SIM_VARIABLE:
            pass
        elif group == "sea" and dot:
            if name not in sea_fields:
                raise t.error("path", f"SeaState has no field {name!r}; fields: "
                                      f"{sorted(sea_fields)}")
        elif not dot:
            raise t.error("path", f"must be a dotted TLPConfig path ('hydro.cd'), 'sea.FIELD' "
                                  f"or one of {list(SIM_VARIABLE)}, got {path!r}")
        if t.has("values"):
            if t.has("distribution"):
                raise t.error("values", "give either values (a grid) or a distribution")
            values = t.get("values")
            if not isinstance(values, list) or not values:
                raise t.error("values", f"must be a non-empty list, got {values!r}")
            for j, v in enumerate(values):
                if isinstance(v, (dict, list)):
                    raise t.error(f"values[{j}]", f"must be a number or string, got {v!r}")
                if path == "preset" and v not in presets.NAMES:
                    raise t.error(f"values[{j}]", f"unknown preset {v!r}; one of "
                                                  f"{presets.NAMES}")
                if path == "tendon_loads":
                    check_tendon_loads(v, t.key(f"values[{j}]"), source)
            if path not in SIM_VARIABLE:
                _check_value_kinds(t, path, values, list(axes_presets(items, preset)))
            if len({json.dumps(v) for v in values}) != len(values):
                raise t.error("values", f"has duplicate entries: {values!r}")
            grid.append(GridAxis(path, tuple(values)))
        elif t.has("distribution"):
            kind = t.string("distribution", None, tuple(sampling.DISTRIBUTIONS))
            if path in SIM_VARIABLE:
                raise t.error("distribution", f"{path} can only take grid values")
            a_key, b_key = sampling.DISTRIBUTIONS[kind]
            a = t.number(a_key, required=True)
            b = t.number(b_key, required=True)
            if kind == "uniform" and not a < b:
                raise t.error(b_key, f"must be > {a_key} ({a:g}), got {b:g}")
            if kind != "uniform" and b <= 0:
                raise t.error(b_key, f"must be > 0, got {b:g}")
            sampled.append(Distribution(path, kind, a, b))
        else:
            raise t.error("values", "give values = [...] (a grid) or distribution = "
                                    f"{list(sampling.DISTRIBUTIONS)}")
        t.finish()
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
