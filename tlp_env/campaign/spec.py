"""Campaign specifications: TOML parsing, validation and the runs they define.

A spec is a TOML file (or the equivalent dict); ``docs/campaigns.md`` ("The spec") documents
every key with an example. Every key is checked: an unknown or invalid key raises
:class:`SpecError` naming it (e.g. ``vary[0].high``). The values of varied parameters are
*samples*: a value the model rejects (``hydro.cd = -1``) makes that run fail with
``"invalid sample: ..."``, not the spec.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..base.validation import MAX_NESTING, check_nesting
from ..model.model import parse_tendon_loads
from ..params import presets
from ..sea import SeaState
from . import limits, sampling
from .sampling import Distribution, GridAxis
from .schema import PLOTS, SERIES, STATISTICS, parse_tables
from .tables import SpecError, SpecFileNotFoundError, read_spec_file
from .vary import SIM_VARIABLE, parse_vary

__all__ = [
    "PLOTS",
    "PRESETS",
    "SERIES",
    "STATISTICS",
    "CampaignSpec",
    "RunTask",
    "SpecError",
    "SpecFileNotFoundError",
    "load_spec",
    "tendon_output_name",
]

#: Preset names (the one list lives in :mod:`tlp_env.params.presets`).
PRESETS = presets.NAMES

def tendon_output_name(height: float) -> str:
    """Output name of the tendon surge at ``height`` [m] above the anchor, e.g.
    ``"tendon_surge_825m"``."""
    return f"tendon_surge_{height:g}m"


@dataclass(frozen=True)
class RunTask:
    """Everything a worker needs to run one simulation of a campaign (picklable)."""

    index: int
    cell: int
    sample: int
    params: dict[str, Any]
    wave_seed: int
    preset: str
    fixed: dict[str, Any]
    sea: dict[str, Any]
    duration: float
    start: str
    tendon_loads: Any
    output_dt: float
    ramp_duration: float
    series: tuple[str, ...]
    tendon_heights: tuple[float, ...]
    profile_times: tuple[float, ...]
    keep_timeseries: bool
    spec_hash: str


@dataclass(frozen=True)
class CampaignSpec:
    """A validated campaign spec (build it with :func:`load_spec`).

    Attributes
    ----------
    name, title, description : str
        Identification (``name`` names the output directory of multi-spec runs).
    seed : int
        Root of the campaign's ``numpy.random.SeedSequence``.
    wave_seeds : {"per_run", "per_sample", "common"}
        Wave realisation per run, per sampled point, or one for all runs.
    preset : str
        Base preset (a function of :mod:`tlp_env.params.presets`).
    duration : float
        Simulated time per run [s] (the first ``numerics.ramp_duration`` is left out of the
        statistics).
    start : {"static", "rest"}
        Initial state of every run.
    tendon_loads : {"all", "hull"} or int
        Load case (the paper's Fig. 9).
    output_dt : float or None
        Output sampling interval [s] as given (``None``: ``numerics.output_dt``);
        ``sample_dt`` is the value used and ``ramp_duration`` [s] the wave ramp left out of
        the statistics (both from the base configuration, the same for every run).
    sea : dict
        Base :class:`~tlp_env.sea.SeaState` fields (the seed comes from ``seed``).
    fixed : dict
        Fixed dotted :class:`~tlp_env.params.config.TLPConfig` overrides.
    grid, sampled : tuple
        Varied parameters (:class:`~.sampling.GridAxis`, :class:`~.sampling.Distribution`).
    count : int
        Points per grid cell; ``method`` draws sampled points ("random" or "lhs").
    series, tendon_heights, profile_times : tuple
        Outputs: time series, tendon-surge heights [m], tendon-profile snapshot times [s].
    keep_timeseries : bool
        Keep the time series in the result file (statistics and PSDs are always kept).
    plots : tuple of str
        Figures of the report (:data:`PLOTS`), or ``("auto",)``.
    plot_outputs : tuple of str
        Outputs drawn in the time-series figures (default: pitch, surge, tendon surges).
    table_statistics : tuple of str
        Statistics listed in the report's run table.
    dpi : int
        PNG resolution.
    text : str or None
        The TOML source, when read from a file.
    """

    name: str
    title: str
    description: str
    seed: int
    wave_seeds: str
    preset: str
    duration: float
    start: str
    tendon_loads: Any
    output_dt: float | None
    sea: dict[str, Any]
    fixed: dict[str, Any]
    grid: tuple[GridAxis, ...]
    sampled: tuple[Distribution, ...]
    count: int
    method: str
    series: tuple[str, ...]
    tendon_heights: tuple[float, ...]
    profile_times: tuple[float, ...]
    keep_timeseries: bool
    sample_dt: float
    ramp_duration: float
    plots: tuple[str, ...] = ("auto",)
    plot_outputs: tuple[str, ...] = ()
    table_statistics: tuple[str, ...] = ("mean", "std", "min", "max")
    dpi: int = 100
    text: str | None = field(default=None, compare=False)
    source: str | None = field(default=None, compare=False)

    # ------------------------------------------------------------------ derived
    @property
    def outputs(self) -> tuple[str, ...]:
        """All output names: the series, then the tendon surges."""
        return self.series + tuple(tendon_output_name(h) for h in self.tendon_heights)

    @property
    def varied(self) -> tuple[str, ...]:
        """Paths of the varied parameters (grid first, then sampled)."""
        return tuple(a.path for a in self.grid) + tuple(d.path for d in self.sampled)

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        return sampling.n_runs(self.grid, self.count)

    def physics_dict(self) -> dict[str, Any]:
        """Everything that determines the numbers of the runs (JSON-safe)."""
        return {
            "seed": self.seed, "wave_seeds": self.wave_seeds, "preset": self.preset,
            "duration": self.duration, "start": self.start, "tendon_loads": self.tendon_loads,
            "output_dt": self.output_dt, "sea": self.sea, "fixed": self.fixed,
            "grid": [{"path": a.path, "values": list(a.values)} for a in self.grid],
            "sampled": [dataclasses.asdict(d) for d in self.sampled],
            "count": self.count, "method": self.method, "series": list(self.series),
            "tendon_heights": list(self.tendon_heights),
            "profile_times": list(self.profile_times), "keep_timeseries": self.keep_timeseries,
        }

    def to_dict(self) -> dict[str, Any]:
        """The whole normalised spec (JSON-safe)."""
        d = self.physics_dict()
        d.update(name=self.name, title=self.title, description=self.description,
                 plots=list(self.plots), plot_outputs=list(self.plot_outputs),
                 table_statistics=list(self.table_statistics), dpi=self.dpi)
        return d

    @property
    def hash(self) -> str:
        """SHA-256 (hex, 16 characters) of :meth:`physics_dict`: equal hashes, equal runs."""
        text = json.dumps(self.physics_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def runs(self) -> list[dict[str, Any]]:
        """The design: ``{"index", "cell", "sample", "params", "wave_seed"}`` per run."""
        runs = sampling.design(self.seed, self.grid, self.sampled, self.count, self.method)
        for r in runs:
            r["wave_seed"] = sampling.wave_seed(self.seed, self.wave_seeds, r["index"],
                                                r["sample"])
        return runs

    def tasks(self) -> list[RunTask]:
        """One :class:`RunTask` per run, in run order."""
        h = self.hash
        return [
            RunTask(index=r["index"], cell=r["cell"], sample=r["sample"], params=r["params"],
                    wave_seed=r["wave_seed"], preset=self.preset, fixed=dict(self.fixed),
                    sea=dict(self.sea), duration=self.duration, start=self.start,
                    tendon_loads=self.tendon_loads, output_dt=self.sample_dt,
                    ramp_duration=self.ramp_duration, series=self.series,
                    tendon_heights=self.tendon_heights,
                    profile_times=self.profile_times, keep_timeseries=self.keep_timeseries,
                    spec_hash=h)
            for r in self.runs()
        ]


# ---------------------------------------------------------------------------- parsing
def _base_config(preset: str, fixed: dict[str, Any], source: str | None) -> Any:
    cfg = presets.by_name(preset)
    try:
        return cfg.replace(**fixed) if fixed else cfg
    except (ValueError, TypeError) as exc:
        bad = next((k for k in fixed if k in str(exc)), None)
        raise SpecError(f'fixed."{bad}"' if bad else "fixed", str(exc), source) from None


def _node_counts(presets_used: list[str], fixed: dict[str, Any], grid: list[GridAxis],
                 source: str | None) -> list[tuple[str, int]]:
    """``(preset, numerics.n_nodes)`` of every preset and grid value of n_nodes the runs use
    (sampled or non-integer n_nodes are invalid samples, found when the run is built)."""
    axis = next((a for a in grid if a.path == "numerics.n_nodes"), None)
    out = []
    for p in presets_used:
        if axis is not None:
            out += [(p, int(v)) for v in axis.values if isinstance(v, int)
                    and not isinstance(v, bool)]
        else:
            out.append((p, _base_config(p, fixed, source).numerics.n_nodes))
    return out or [(presets_used[0], _base_config(presets_used[0], fixed,
                                                  source).numerics.n_nodes)]


def _check_load_cases(tendon_loads: Any, grid: list[GridAxis], paths: list[str],
                      nodes: list[tuple[str, int]], source: str | None) -> None:
    """Every load case the runs use must fit the tendon of every preset / n_nodes."""
    if "tendon_loads" in paths:
        i = paths.index("tendon_loads")
        axis = next(a for a in grid if a.path == "tendon_loads")
        cases = [(f"vary[{i}].values[{j}]", v) for j, v in enumerate(axis.values)]
    else:
        cases = [("simulation.tendon_loads", tendon_loads)]
    for key, value in cases:
        for p, n in nodes:
            try:
                parse_tendon_loads(value, n - 1)
            except ValueError as exc:
                raise SpecError(key, f"{exc} (preset {p!r} with numerics.n_nodes = {n})",
                                source) from None


def spec_from_dict(data: Mapping[str, Any], *, source: str | None = None,
                   text: str | None = None) -> CampaignSpec:
    """Validate a spec given as a (TOML-like) mapping; see :func:`load_spec`."""
    tables = parse_tables(data, source)  # every key's type, range and choices
    camp, sim, out, rep = tables.campaign, tables.simulation, tables.outputs, tables.report
    name = camp.name if camp.name is not None else \
        (Path(source).stem if source else "campaign")

    sea_fields = frozenset(f.name for f in dataclasses.fields(SeaState))
    sea = dict(tables.sea)
    for k in sea:
        if k not in sea_fields:
            raise SpecError(f"sea.{k}", f"SeaState has no field {k!r}; fields: "
                                        f"{sorted(sea_fields)}", source)
        if k == "seed":
            raise SpecError("sea.seed", "wave seeds come from campaign.seed and "
                                        "campaign.wave_seeds; vary 'sea.seed' in a grid to "
                                        "set them explicitly", source)
    try:
        SeaState(**sea)
    except ValueError as exc:
        bad = next((k for k in sea if f"SeaState.{k} " in str(exc)), None)
        raise SpecError(f"sea.{bad}" if bad else "sea", str(exc), source) from None

    fixed = dict(tables.fixed)
    for k in fixed:
        if k.startswith("sea."):
            raise SpecError(f'fixed."{k}"', "put SeaState fields in the [sea] table", source)
    cfg = _base_config(sim.preset, fixed, source)
    ramp = cfg.numerics.ramp_duration
    duration = sim.duration
    if duration <= ramp:
        raise SpecError("simulation.duration", f"must exceed numerics.ramp_duration "
                                               f"({ramp:g} s): statistics leave the ramp out",
                        source)

    grid, sampled, paths = parse_vary(tables.vary, source, sea_fields, sim.preset)
    presets_used = [sim.preset]
    for axis in grid:
        if axis.path == "preset":
            presets_used = list(axis.values)
    for i, path in enumerate(paths):
        if path in SIM_VARIABLE or path.startswith("sea."):
            continue
        if path in fixed:
            raise SpecError(f"vary[{i}].path", f"{path!r} is also in [fixed]", source)
        if path in ("numerics.output_dt", "numerics.ramp_duration"):
            raise SpecError(f"vary[{i}].path", f"{path!r} cannot vary: all runs share one "
                                               "time grid and statistics window", source)
        for p in presets_used:
            try:
                presets.by_name(p).get(path)
            except ValueError as exc:
                raise SpecError(f"vary[{i}].path", str(exc), source) from None
    for i, path in enumerate(paths):
        if path.startswith("sea.") and path[4:] in sea:
            raise SpecError(f"vary[{i}].path", f"{path!r} is also in [sea]", source)

    count = tables.sampling.count
    if count is None:
        if sampled:
            raise SpecError("sampling.count", "is required when a parameter is sampled",
                            source)
        count = 1

    heights = out.tendon_heights
    for j, h in enumerate(heights):
        if not 0.0 <= h <= cfg.tendon.length:
            raise SpecError(f"outputs.tendon_heights[{j}]", f"must be in [0, tendon.length = "
                                                            f"{cfg.tendon.length:g}] m, got "
                                                            f"{h:g}", source)
    if not out.series and not heights:
        raise SpecError("outputs.series", "no outputs: give series or tendon_heights", source)
    profile_times = out.profile_times
    if profile_times is None:  # six, evenly from the end of the ramp to the end
        profile_times = tuple(float(round(ramp + (duration - ramp) * (k / 5), 6))
                              for k in range(6))
    for j, t in enumerate(profile_times):
        if not 0.0 <= t <= duration:
            raise SpecError(f"outputs.profile_times[{j}]", f"must be in [0, duration = "
                                                           f"{duration:g}] s, got {t:g}",
                            source)

    outputs = out.series + tuple(tendon_output_name(h) for h in heights)
    sample_dt = sim.output_dt if sim.output_dt is not None else cfg.numerics.output_dt
    nodes = _node_counts(presets_used, fixed, grid, source)
    _check_load_cases(sim.tendon_loads, grid, paths, nodes, source)
    limits.check_spec_size(
        duration=duration, sample_dt=sample_dt, ramp=ramp, cfg=cfg, preset=sim.preset,
        output_dt_given=sim.output_dt is not None, fixed=fixed, grid=grid, count=count,
        n_nodes=max(n for _, n in nodes), n_outputs=len(outputs),
        n_statistics=len(STATISTICS), n_snapshots=len(profile_times),
        keep=out.keep_timeseries, source=source)
    default_plot = tuple(o for o in outputs if o == "pitch" or o == "surge"
                         or o.startswith("tendon_surge_")) or outputs[:3]
    plot_outputs = rep.outputs if rep.outputs is not None else default_plot
    for j, o in enumerate(plot_outputs):
        if o not in outputs:
            raise SpecError(f"report.outputs[{j}]", f"unknown output {o!r}; the spec's "
                                                    f"outputs: {list(outputs)}", source)

    return CampaignSpec(
        name=name, title=camp.title if camp.title is not None else name,
        description=camp.description, seed=camp.seed, wave_seeds=camp.wave_seeds,
        preset=sim.preset, duration=duration, start=sim.start, tendon_loads=sim.tendon_loads,
        output_dt=sim.output_dt, sea=sea, fixed=fixed, grid=tuple(grid),
        sampled=tuple(sampled), count=count, method=tables.sampling.method,
        series=out.series, tendon_heights=heights, profile_times=profile_times,
        keep_timeseries=out.keep_timeseries, sample_dt=sample_dt, ramp_duration=ramp,
        plots=rep.plots, plot_outputs=tuple(plot_outputs), table_statistics=rep.statistics,
        dpi=rep.dpi, text=text, source=source,
    )


def load_spec(spec: str | Path | Mapping[str, Any] | CampaignSpec) -> CampaignSpec:
    """Read and validate a campaign spec.

    Parameters
    ----------
    spec : path, mapping or CampaignSpec
        A TOML file, the equivalent nested dict, or an already validated spec (returned as is).

    Returns
    -------
    CampaignSpec

    Raises
    ------
    SpecFileNotFoundError
        If the file does not exist (a ``FileNotFoundError`` and a :class:`SpecError`).
    SpecError
        Naming the first invalid key (also for TOML syntax errors, key ``"<toml>"``, and an
        unreadable file, key ``"<file>"``), or a campaign beyond the limits of
        :mod:`.limits` (memory, time steps, runs, samples after the ramp).
    """
    if isinstance(spec, CampaignSpec):
        return spec
    if isinstance(spec, Mapping):
        try:
            check_nesting("the spec", spec)
        except ValueError:
            raise SpecError("<dict>", f"tables or lists nest more than {MAX_NESTING} levels "
                                      "deep; no valid spec does") from None
        return spec_from_dict(spec)
    data, text = read_spec_file(spec)
    return spec_from_dict(data, source=str(spec), text=text)
