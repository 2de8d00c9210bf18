"""The declared schema of a campaign spec (pydantic models), and its errors as one line.

Each TOML table of a spec is one frozen model that forbids unknown keys: a key's type,
range and choices are declared once, on its field, with its unit. What depends on more
than one key or on the model (the wave ramp, the tendon's length, a dotted configuration
path, the size of the design) is checked by :mod:`.spec` and :mod:`.vary` on the parsed
tables. :func:`parse_tables` turns pydantic's first error into a
:class:`~.tables.SpecError` that names the full key (``vary[0].high``,
``outputs.tendon_heights[1]``) and the allowed range, e.g.
``campaign spec key 'simulation.duration': must be > 0 s, got -1``.

``CampaignFile.model_json_schema()`` is the spec's JSON Schema (for editors).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    StrictInt,
    StrictStr,
    ValidationError,
    field_validator,
    model_validator,
)

from ..base.validation import check_name
from ..params import presets
from ..physics.quantities import RESPONSE
from . import sampling
from .tables import SpecError

__all__ = ["PLOTS", "SERIES", "STATISTICS", "CampaignFile", "VaryItem", "parse_tables"]

SERIES: dict[str, tuple[str, str, str]] = {
    q.name: (q.name, q.unit, q.description) for q in RESPONSE if q.name != "time"
}
"""Time-series outputs: name -> (``Response`` attribute, unit, description); every quantity
of a simulation's response (:data:`tlp_env.physics.quantities.RESPONSE`)."""
STATISTICS = ("mean", "std", "min", "max", "highest_third", "peak_frequency")
"""Statistics of every output, computed after the wave ramp (see :mod:`.stats`)."""
PLOTS = ("overlay", "band", "range", "profiles", "psd", "scatter")
"""Plot kinds (see :mod:`.plots`); ``"auto"`` picks by the number of runs."""
DEFAULT_SERIES = ("pitch", "surge", "setdown", "tension_top", "tension_bottom")
"""``outputs.series`` when not given."""


def _real(unit: str = "", **bounds: float) -> Any:
    """A finite real number (an integer is accepted) with optional bounds, in ``unit``."""
    return Annotated[float, Field(strict=True, allow_inf_nan=False,
                                  json_schema_extra={"unit": unit} if unit else None,
                                  **bounds)]


def _distinct(values: tuple[Any, ...]) -> tuple[Any, ...]:
    if len(set(values)) != len(values):
        raise ValueError(f"has duplicate entries: {list(values)!r}")
    return values


def _choices(names: tuple[str, ...]) -> Any:
    """A list of distinct strings, each one of ``names``."""
    return Annotated[tuple[Literal[names], ...], AfterValidator(_distinct)]  # type: ignore[valid-type]


def tendon_loads_value(value: Any) -> Any:
    """A load case of ``simulation.tendon_loads`` or of a grid of it: ``"all"``, ``"hull"``
    or an integer node index ``k >= 0``; a ``ValueError`` otherwise."""
    if isinstance(value, str) and value in ("all", "hull"):
        return value
    if isinstance(value, int) and not isinstance(value, bool) and value >= 0:
        return int(value)
    raise ValueError(f"must be 'all', 'hull' or an integer k >= 0, got {value!r}")


class _Table(BaseModel):
    """A TOML table: unknown keys are errors; parsed values cannot change."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class CampaignTable(_Table):
    """``[campaign]``: identification and the seed of every random draw."""

    name: StrictStr | None = Field(None, description="output directory name (default: the "
                                                     "spec file's stem)")
    title: StrictStr | None = Field(None, description="one line (default: name)")
    description: StrictStr = ""
    seed: Annotated[StrictInt, Field(ge=0)] = Field(0, description="root of the campaign's "
                                                                   "SeedSequence")
    wave_seeds: Literal[sampling.WAVE_SEED_MODES] = "per_run"  # type: ignore[valid-type]

    @field_validator("name")
    @classmethod
    def _plain_name(cls, v: str | None) -> str | None:
        if v is not None:
            check_name("name", v)
            if any(c in v for c in "/\\") or v.startswith("."):
                raise ValueError(f"must be a plain name (used as a directory), got {v!r}")
        return v

    @field_validator("title")
    @classmethod
    def _one_line(cls, v: str | None) -> str | None:
        if v is not None and any(ord(c) < 32 or ord(c) == 127 for c in v):
            raise ValueError(f"must be one line without control characters, got {v!r}")
        return v


class SimulationTable(_Table):
    """``[simulation]``: the platform, the duration and the start of every run."""

    preset: Literal[presets.NAMES] = "quarter_issc"  # type: ignore[valid-type]
    duration: _real("s", gt=0.0) = Field(description="simulated time of a run [s], the "  # type: ignore[valid-type]
                                                     "wave ramp included")
    start: Literal["static", "rest"] = "static"
    tendon_loads: Annotated[Any, AfterValidator(tendon_loads_value)] = "all"
    output_dt: _real("s", gt=0.0) | None = None  # type: ignore[valid-type]


class SamplingTable(_Table):
    """``[sampling]``: how many sampled points, drawn how."""

    count: Annotated[StrictInt, Field(ge=1)] | None = None
    method: Literal[sampling.METHODS] = "random"  # type: ignore[valid-type]


class OutputsTable(_Table):
    """``[outputs]``: the series and tendon heights kept per run."""

    series: _choices(tuple(SERIES)) = DEFAULT_SERIES  # type: ignore[valid-type]
    tendon_heights: Annotated[tuple[_real("m"), ...],  # type: ignore[valid-type]
                              AfterValidator(_distinct)] = ()
    profile_times: tuple[_real("s"), ...] | None = None  # type: ignore[valid-type]
    keep_timeseries: StrictBool = True


class ReportTable(_Table):
    """``[report]``: figures and the statistics table."""

    plots: _choices((*PLOTS, "auto")) = ("auto",)  # type: ignore[valid-type]
    outputs: Annotated[tuple[StrictStr, ...], AfterValidator(_distinct)] | None = None
    statistics: _choices(STATISTICS) = ("mean", "std", "min", "max")  # type: ignore[valid-type]
    dpi: Annotated[StrictInt, Field(ge=20)] = 100

    @field_validator("plots")
    @classmethod
    def _auto_alone(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        if "auto" in v and len(v) > 1:
            raise ValueError("'auto' cannot be combined with other plot kinds")
        return v


_PARAMETERS = sorted({k for keys in sampling.DISTRIBUTIONS.values() for k in keys})


class VaryItem(_Table):
    """One ``[[vary]]`` table: a grid axis (``values``) or a sampled ``distribution`` with
    its two parameters (:data:`~.sampling.DISTRIBUTIONS`)."""

    path: StrictStr
    values: list[Any] | None = None
    distribution: Literal[tuple(sampling.DISTRIBUTIONS)] | None = None  # type: ignore[valid-type]
    low: _real() | None = None  # type: ignore[valid-type]
    high: _real() | None = None  # type: ignore[valid-type]
    mean: _real() | None = None  # type: ignore[valid-type]
    std: _real() | None = None  # type: ignore[valid-type]
    mu: _real() | None = None  # type: ignore[valid-type]
    sigma: _real() | None = None  # type: ignore[valid-type]

    @model_validator(mode="after")
    def _one_kind(self) -> VaryItem:
        given = [k for k in _PARAMETERS if getattr(self, k) is not None]
        if self.values is not None:
            if self.distribution is not None:
                raise _KeyError("values", "give either values (a grid) or a distribution")
            if given:
                raise _KeyError(given[0], "a grid (values) takes no distribution parameter")
            return self
        if self.distribution is None:
            raise _KeyError("values", "give values = [...] (a grid) or distribution = "
                                      f"{list(sampling.DISTRIBUTIONS)}")
        a_key, b_key = sampling.DISTRIBUTIONS[self.distribution]
        for k in given:
            if k not in (a_key, b_key):
                raise _KeyError(k, f"is not a parameter of the {self.distribution} "
                                   f"distribution ({a_key}, {b_key})")
        for k in (a_key, b_key):
            if getattr(self, k) is None:
                raise _KeyError(k, "is required")
        a, b = getattr(self, a_key), getattr(self, b_key)
        if self.distribution == "uniform" and not a < b:
            raise _KeyError(b_key, f"must be > {a_key} ({a:g}), got {b:g}")
        if self.distribution != "uniform" and b <= 0:
            raise _KeyError(b_key, f"must be > 0, got {b:g}")
        return self


class CampaignFile(_Table):
    """A whole spec: its tables (``[sea]`` and ``[fixed]`` are checked against
    :class:`~tlp_env.SeaState` and the preset's configuration by :mod:`.spec`)."""

    campaign: CampaignTable = CampaignTable()
    simulation: SimulationTable
    sea: dict[str, Any] = {}
    fixed: dict[str, Any] = {}
    vary: list[dict[str, Any]] = []
    sampling: SamplingTable = SamplingTable()
    outputs: OutputsTable = OutputsTable()
    report: ReportTable = ReportTable()


class _KeyError(ValueError):
    """A model check that names a key of its table other than the one being validated."""

    def __init__(self, key: str, message: str) -> None:
        super().__init__(message)
        self.key = key


def _key(loc: tuple[Any, ...]) -> str:
    """``("vary", 0, "high")`` -> ``vary[0].high``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def _model_at(model: type[BaseModel], loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The table model that holds the key at ``loc``."""
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        info = model.model_fields.get(part)
        sub = getattr(info, "annotation", None)
        if not (isinstance(sub, type) and issubclass(sub, BaseModel)):
            return None
        model = sub
    return model


def _unit(model: type[BaseModel] | None, name: Any) -> str:
    info = model.model_fields.get(name) if model is not None else None
    for meta in getattr(info, "metadata", ()) if info is not None else ():
        extra = getattr(meta, "json_schema_extra", None)
        if isinstance(extra, dict) and extra.get("unit"):
            return f" {extra['unit']}"
    extra = getattr(info, "json_schema_extra", None)
    return f" {extra['unit']}" if isinstance(extra, dict) and extra.get("unit") else ""


_BOUNDS = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="),
           "less_than": ("lt", "<"), "less_than_equal": ("le", "<=")}


def _message(err: Mapping[str, Any], model: type[BaseModel]) -> tuple[tuple[Any, ...], str]:
    """The location and the one-line message of one pydantic error."""
    loc, kind, value = tuple(err["loc"]), err["type"], err.get("input")
    holder = _model_at(model, loc) if loc else model
    name = next((p for p in reversed(loc) if isinstance(p, str)), None)
    if kind == "missing":
        return loc, "is required"
    if kind == "extra_forbidden":
        known = sorted(holder.model_fields) if holder is not None else []
        return loc, f"unknown key (known: {known})"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return loc, f"must be a table, got {type(value).__name__}"
    if kind in ("list_type", "tuple_type"):
        return loc, f"must be a list, got {value!r}"
    if kind == "literal_error":
        return loc, f"must be {err['ctx']['expected']}, got {value!r}"
    if kind in _BOUNDS:
        key, op = _BOUNDS[kind]
        return loc, (f"must be {op} {err['ctx'][key]:g}{_unit(holder, name)}, "
                     f"got {value!r}")
    if kind == "value_error":
        cause = err.get("ctx", {}).get("error")
        if isinstance(cause, _KeyError):
            return (*loc, cause.key), str(cause)
        return loc, str(cause) if cause is not None else err["msg"]
    if kind == "bool_type":
        return loc, f"must be true or false, got {value!r}"
    return loc, f"{err['msg'].replace('Input should be', 'must be')}, got {value!r}"


def parse_tables(data: Any, source: str | None) -> CampaignFile:
    """The spec's tables, parsed and checked; the first error as a :class:`SpecError`."""
    if not isinstance(data, Mapping):
        raise SpecError("", f"must be a table, got {type(data).__name__}", source)
    try:
        return CampaignFile.model_validate(dict(data))
    except ValidationError as exc:
        loc, message = _message(exc.errors()[0], CampaignFile)
        raise SpecError(_key(loc), message, source) from None


def parse_vary_item(item: Any, i: int, source: str | None) -> VaryItem:
    """``vary[i]`` parsed and checked (:func:`parse_tables` leaves the items raw, so that
    the checks of the item that depend on the rest of the spec come in the item's order)."""
    try:
        return VaryItem.model_validate(item)
    except ValidationError as exc:
        loc, message = _message(exc.errors()[0], VaryItem)
        raise SpecError(_key(("vary", i, *loc)), message, source) from None
