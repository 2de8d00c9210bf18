"""Campaign specifications: TOML parsing, validation and the runs they define.

A spec is a TOML file (or the equivalent dict); ``docs/campaigns.md`` documents every key.
Example::

    [campaign]
    name = "cd_monte_carlo"
    seed = 15
    wave_seeds = "common"          # "per_run" (default), "per_sample" or "common"

    [simulation]
    preset = "tall_tlp"
    duration = 1200.0              # [s], includes the wave ramp
    start = "static"               # or "rest"
    tendon_loads = "all"           # "all", "hull" or an int k

    [sea]                          # SeaState fields (SI)
    hs = 15.0
    current_tidal = -1.0

    [fixed]                        # dotted TLPConfig paths
    "hydro.cm" = 2.0

    [[vary]]                       # a sampled parameter
    path = "hydro.cd"
    distribution = "uniform"
    low = 0.6
    high = 2.0

    [sampling]
    method = "random"              # or "lhs"
    count = 20

    [outputs]
    series = ["pitch", "surge", "setdown", "tension_top"]
    tendon_heights = [825.0]       # tendon surge at these heights above the anchor [m]

Every key is checked: an unknown or invalid key raises :class:`SpecError` naming it (e.g.
``vary[0].high``). The values of varied parameters are *samples*: a value the model rejects
(``hydro.cd = -1``) makes that run fail with ``"invalid sample: ..."``, not the spec.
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
from ..physics.quantities import RESPONSE
from ..sea import SeaState
from . import limits, sampling
from .sampling import Distribution, GridAxis
from .tables import SpecError, SpecFileNotFoundError, Table, read_spec_file
from .vary import SIM_VARIABLE, check_tendon_loads, parse_vary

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

SERIES: dict[str, tuple[str, str, str]] = {
    q.name: (q.name, q.unit, q.description) for q in RESPONSE if q.name != "time"
}
"""Time-series outputs: name -> (``Response`` attribute, unit, description); every quantity
of a simulation's response (:data:`tlp_env.physics.quantities.RESPONSE`)."""

#: Statistics of every output, computed after the wave ramp (see :mod:`.stats`).
STATISTICS = ("mean", "std", "min", "max", "highest_third", "peak_frequency")

#: Plot kinds (see :mod:`.plots`); ``"auto"`` picks by the number of runs.
PLOTS = ("overlay", "band", "range", "profiles", "psd", "scatter")

_DEFAULT_SERIES = ("pitch", "surge", "setdown", "tension_top", "tension_bottom")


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
    top = Table(data, "", source)
    campaign_table = Table(top.get("campaign"), "campaign", source)
    simulation_table = Table(top.get("simulation"), "simulation", source)
    sea_table = Table(top.get("sea"), "sea", source)
    fixed_table = Table(top.get("fixed"), "fixed", source)
    sampling_table = Table(top.get("sampling"), "sampling", source)
    outputs_table = Table(top.get("outputs"), "outputs", source)
    report_table = Table(top.get("report"), "report", source)
    vary = top.get("vary")
    top.finish()

    default_name = Path(source).stem if source else "campaign"
    name = campaign_table.plain_name("name", default_name)
    title = campaign_table.string("title", name)
    if any(ord(c) < 32 or ord(c) == 127 for c in title):
        raise campaign_table.error("title", "must be one line without control characters, "
                                            f"got {title!r}")
    description = campaign_table.string("description", "")
    seed = campaign_table.integer("seed", 0)
    wave_seeds = campaign_table.string("wave_seeds", "per_run", sampling.WAVE_SEED_MODES)
    campaign_table.finish()

    preset = simulation_table.string("preset", "quarter_issc", PRESETS)
    duration = simulation_table.number("duration", required=True, positive=True, unit="s")
    start = simulation_table.string("start", "static", ("static", "rest"))
    tendon_loads = check_tendon_loads(simulation_table.get("tendon_loads", "all"),
                                       "simulation.tendon_loads", source)
    output_dt = simulation_table.number("output_dt", None, positive=True, unit="s")
    simulation_table.finish()

    sea_fields = frozenset(f.name for f in dataclasses.fields(SeaState))
    sea = dict(sea_table.data)
    for k in sea:
        sea_table.used.add(k)
        if k not in sea_fields:
            raise sea_table.error(k, f"SeaState has no field {k!r}; fields: {sorted(sea_fields)}")
        if k == "seed":
            raise sea_table.error(k, "wave seeds come from campaign.seed and "
                                     "campaign.wave_seeds; vary 'sea.seed' in a grid to set "
                                     "them explicitly")
    try:
        SeaState(**sea)
    except ValueError as exc:
        bad = next((k for k in sea if f"SeaState.{k} " in str(exc)), None)
        raise SpecError(f"sea.{bad}" if bad else "sea", str(exc), source) from None

    fixed = dict(fixed_table.data)
    fixed_table.used.update(fixed)
    for k in fixed:
        if k.startswith("sea."):
            raise SpecError(f'fixed."{k}"', "put SeaState fields in the [sea] table", source)
    cfg = _base_config(preset, fixed, source)
    ramp = cfg.numerics.ramp_duration
    if duration <= ramp:
        raise SpecError("simulation.duration", f"must exceed numerics.ramp_duration "
                                               f"({ramp:g} s): statistics leave the ramp out",
                        source)

    grid, sampled, paths = parse_vary(vary, source, sea_fields, preset)
    presets_used = [preset]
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

    if sampling_table.has("count"):
        count = sampling_table.integer("count", minimum=1)
    elif sampled:
        raise sampling_table.error("count", "is required when a parameter is sampled")
    else:
        count = 1
    method = sampling_table.string("method", "random", sampling.METHODS)
    sampling_table.finish()

    series = outputs_table.strings("series", _DEFAULT_SERIES, SERIES)
    heights = outputs_table.numbers("tendon_heights", ())
    for j, h in enumerate(heights):
        if not 0.0 <= h <= cfg.tendon.length:
            raise outputs_table.error(f"tendon_heights[{j}]", "must be in [0, tendon.length = "
                                      f"{cfg.tendon.length:g}] m, got {h:g}")
    if len(set(heights)) != len(heights):
        raise outputs_table.error("tendon_heights", f"has duplicate entries: {list(heights)}")
    if not series and not heights:
        raise outputs_table.error("series", "no outputs: give series or tendon_heights")
    default_profiles = tuple(float(t) for t in
                             [round(ramp + (duration - ramp) * (k / 5), 6) for k in range(6)])
    profile_times = outputs_table.numbers("profile_times",
                                          default_profiles if duration > ramp else ())
    for j, t in enumerate(profile_times):
        if not 0.0 <= t <= duration:
            raise outputs_table.error(f"profile_times[{j}]",
                                      f"must be in [0, duration = {duration:g}] s, got {t:g}")
    keep = outputs_table.boolean("keep_timeseries", True)
    outputs_table.finish()

    outputs = series + tuple(tendon_output_name(h) for h in heights)
    sample_dt = output_dt if output_dt is not None else cfg.numerics.output_dt
    nodes = _node_counts(presets_used, fixed, grid, source)
    _check_load_cases(tendon_loads, grid, paths, nodes, source)
    limits.check_spec_size(
        duration=duration, sample_dt=sample_dt, ramp=ramp, cfg=cfg, preset=preset,
        output_dt_given=output_dt is not None, fixed=fixed, grid=grid, count=count,
        n_nodes=max(n for _, n in nodes), n_outputs=len(outputs),
        n_statistics=len(STATISTICS), n_snapshots=len(profile_times), keep=keep,
        source=source)
    plots = report_table.strings("plots", ("auto",), (*PLOTS, "auto"))
    if "auto" in plots and len(plots) > 1:
        raise report_table.error("plots", "'auto' cannot be combined with other plot kinds")
    default_plot = tuple(o for o in outputs if o == "pitch" or o == "surge"
                         or o.startswith("tendon_surge_")) or outputs[:3]
    plot_outputs = report_table.strings("outputs", default_plot, outputs)
    table = report_table.strings("statistics", ("mean", "std", "min", "max"), STATISTICS)
    dpi = report_table.integer("dpi", 100, minimum=20)
    report_table.finish()

    return CampaignSpec(
        name=name, title=title, description=description, seed=seed, wave_seeds=wave_seeds,
        preset=preset, duration=duration, start=start, tendon_loads=tendon_loads,
        output_dt=output_dt, sea=sea, fixed=fixed, grid=tuple(grid), sampled=tuple(sampled),
        count=count, method=method, series=series, tendon_heights=heights,
        profile_times=profile_times, keep_timeseries=keep,
        sample_dt=sample_dt,
        ramp_duration=ramp, plots=plots,
        plot_outputs=plot_outputs, table_statistics=table, dpi=dpi, text=text, source=source,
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
