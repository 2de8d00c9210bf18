"""Time-domain simulation and static equilibrium: the public physics entry points.

* :func:`static_equilibrium` — the static state under the mean loads (current, mean wind).
* :func:`simulate` — the coupled tendon-hull response to a sea state, as a :class:`Response`.
"""

from __future__ import annotations

import json
import math
import time as _time
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..base.progress import Progress
from ..base.validation import check_real
from ..params.config import TLPConfig
from ..physics import layout as lay
from ..physics.quantities import INDEX, QUANTITIES, RESPONSE
from ..physics.statics import EquilibriumError
from ..sea import SeaState, current_variation
from .build import build_model
from .model import Model

__all__ = [
    "MAX_OUTPUT_BYTES",
    "MAX_TIME_STEPS",
    "Response",
    "StaticResult",
    "TendonSlackWarning",
    "check_run_size",
    "simulate",
    "static_equilibrium",
    "summary_statistics",
]

MAX_OUTPUT_BYTES = 4 * 2**30
"""Largest output of one :func:`simulate` run [bytes] (4 GiB: a fixed bound, independent
of the machine, that leaves room in a workstation's memory for the copies an analysis of
the response makes; split longer runs or raise ``output_dt``)."""

MAX_TIME_STEPS = 2_000_000_000
"""Most time steps of one :func:`simulate` run (about 1.5 hours of one core at the measured
~400,000 steps per second; a smaller ``numerics.dt`` or a longer run is refused up front
rather than left to run for days)."""


class TendonSlackWarning(RuntimeWarning):
    """The tendon lost tension (compression or slack) somewhere during a simulation."""


@dataclass(frozen=True)
class StaticResult:
    """Static equilibrium under the mean loads.

    Attributes
    ----------
    surge : float
        Hull surge (lateral displacement of the keel pin) [m], along +y.
    setdown : float
        Set-down ``l - L`` [m], > 0 when the hull is lowered.
    pitch : float
        Hull pitch [rad], positive towards +y.
    tension_top, tension_bottom : float
        Axial tendon tension at the pin and at the anchor [N].
    x : ndarray
        Node heights above the anchor [m].
    tendon : ndarray
        Lateral displacement of each node [m] (anchor first).
    min_tension : float
        Smallest vertical tension along the tendon [N] (<= 0: slack).
    keel_depth : float
        Depth of the keel below the still water level [m] (<= 0: the keel is dry).
    freeboard : float
        Height of the deck above the still water level [m] (<= 0: the deck is under water).
    """

    surge: float
    setdown: float
    pitch: float
    tension_top: float
    tension_bottom: float
    x: np.ndarray
    tendon: np.ndarray
    min_tension: float = math.inf
    keel_depth: float = math.inf
    freeboard: float = math.inf

    def broken_limit(self) -> str:
        """What of the model's limits the equilibrium already breaks, in words (``""``:
        none): a slack tendon, a dry keel or a deck under water, each of which stops a run
        (the hull's buoyancy model holds only with the waterline on the column)."""
        if self.min_tension <= 0.0:
            return f"slackens the tendon (smallest tension {self.min_tension / 1e6:.3g} MN)"
        if self.keel_depth <= 0.0:
            return f"lifts the keel out of the water ({-self.keel_depth:.3g} m above it)"
        if self.freeboard <= 0.0:
            return (f"puts the deck {-self.freeboard:.3g} m under water (set-down "
                    f"{self.setdown:.3g} m)")
        return ""

    def surge_at(self, height: float) -> float:
        """Lateral displacement [m] of the tendon at ``height`` [m] above the anchor."""
        return float(np.interp(height, self.x, self.tendon))


def static_equilibrium(cfg: TLPConfig, sea: SeaState | None = None, *,
                       tendon_loads: Any = "all") -> StaticResult:
    """Static equilibrium of the platform under current and mean wind (waves ignored).

    Parameters
    ----------
    cfg : TLPConfig
        The platform.
    sea : SeaState, optional
        Supplies current and wind (default: still water).
    tendon_loads : {"all", "hull"} or int
        Load case (which tendon nodes carry current drag).

    Returns
    -------
    StaticResult
    """
    sea = SeaState() if sea is None else sea
    still = sea.replace(hs=0.0) if sea.has_waves else sea
    return _static_result(build_model(cfg, still, tendon_loads=tendon_loads))


def _static_result(model: Model) -> StaticResult:
    """The :class:`StaticResult` of a built model (its static equilibrium)."""
    cfg, info, z = model.cfg, model.static_info, model.z_static
    return StaticResult(
        surge=float(z[model.n - 1]),
        setdown=info["setdown"],
        pitch=float(z[model.n]),
        tension_top=info["T_top"],
        tension_bottom=info["T_bottom"],
        x=model.x_ref.copy(),
        tendon=np.concatenate([[0.0], z[: model.n]]),
        min_tension=info["V_min"],
        keel_depth=cfg.site.depth - info["L"],
        freeboard=cfg.hull.length * math.cos(float(z[model.n])) - (cfg.site.depth - info["L"]),
    )


#: The series of :meth:`Response.summary`.
_SUMMARY_SERIES = ("time", "surge", "setdown", "tension_top", "tension_bottom", "pitch")


def summary_statistics(columns: Mapping[str, np.ndarray], ramp: float) -> dict[str, float]:
    """The response statistics of time series (:meth:`Response.summary`, and of an episode's
    telemetry: :func:`tlp_env.env.episode.telemetry_statistics`).

    Parameters
    ----------
    columns : mapping of str to numpy.ndarray
        Series (SI units): ``time`` [s] and any of ``surge``, ``setdown``, ``pitch`` [m, m,
        rad], ``tension_top``, ``tension_bottom``, ``tension_min`` [N], ``stroke`` [m],
        ``reward``, ``cost`` [-] (a recording's ``telemetry``, or
        :meth:`tlp_env.env.episode.TelemetryColumns.arrays`).
    ramp : float
        Wave ramp [s]: statistics use the samples at ``time >= ramp`` (all if none is).

    Returns
    -------
    dict
        ``surge_mean``, ``surge_std``, ``surge_max_abs``, ``setdown_mean``, ``setdown_max``,
        ``tension_top_min/max``, ``tension_bottom_min/max``, ``pitch_std``, ``pitch_max_abs``
        (after the ramp) for the columns given; the minimum tension over all samples [N]
        (``min_tension``), the slack episodes (``slack_events``, counted where the smallest
        tension falls to zero or below), the largest stroke [m] (``stroke_max_abs``), the
        total reward and cost [-] (``reward_total``, ``cost_total``).
    """
    t = columns["time"]
    s = t >= ramp
    if not np.any(s):
        s = np.ones_like(t, dtype=bool)
    out: dict[str, float] = {}

    def add(key: str, column: str, fn: Any) -> None:
        if column in columns:
            out[key] = float(fn(columns[column][s]))

    add("surge_mean", "surge", np.mean)
    add("surge_std", "surge", np.std)
    add("surge_max_abs", "surge", lambda a: np.max(np.abs(a)))
    add("setdown_mean", "setdown", np.mean)
    add("setdown_max", "setdown", np.max)
    add("tension_top_min", "tension_top", np.min)
    add("tension_top_max", "tension_top", np.max)
    add("tension_bottom_min", "tension_bottom", np.min)
    add("tension_bottom_max", "tension_bottom", np.max)
    add("pitch_std", "pitch", np.std)
    add("pitch_max_abs", "pitch", lambda a: np.max(np.abs(a)))
    if "tension_min" in columns:
        slack = columns["tension_min"] <= 0.0
        out["min_tension"] = float(np.min(columns["tension_min"]))
        out["slack_events"] = float(np.sum(slack[1:] & ~slack[:-1]) + bool(slack[:1].any()))
    if "stroke" in columns:
        out["stroke_max_abs"] = float(np.max(np.abs(columns["stroke"])))
    if "reward" in columns:
        out["reward_total"] = float(np.sum(columns["reward"]))
    if "cost" in columns:
        out["cost_total"] = float(np.sum(columns["cost"]))
    return out


def _quantity_table(quantities: tuple[Any, ...]) -> str:
    return "\n".join(f"    {q.name} : ndarray (n,)\n        {q.description} [{q.unit}]."
                     for q in quantities)


@dataclass
class Response:
    """Time histories of one simulation (SI units; sampled every ``output_dt``).

    Every quantity of :data:`tlp_env.physics.quantities.QUANTITIES` is an attribute (an
    array over the output samples, ``time`` [s] from the start; the waves ramp in over
    ``ramp_duration``), e.g. ``res.surge``, ``res.tension_top``; ``series`` holds them all
    by name.

    Attributes
    ----------
    series : dict of str -> ndarray (n,)
        Every quantity's time history (also available as attributes, listed below).
    x : ndarray (n_nodes,)
        Node heights above the anchor at the static equilibrium [m].
    tendon : ndarray (n, n_nodes)
        Lateral displacement of every node [m] (anchor first, keel pin last).
    events : list of dict
        Every episode of tendon slack/compression (``kind="slack"``), keel out of the water
        or deck under water, with its start time [s] (the first 4096 of each kind);
        ``event_counts`` the number of episodes of each kind (never capped) and
        ``event_durations`` their total time [s].
    min_tension : float
        Smallest vertical tension anywhere along the tendon over the run [N], and
        ``min_tension_time`` [s] when it occurred.
    status : str
        ``"ok"``, or why the integration stopped early (``"non-finite state"``,
        ``"geometry"``); the arrays then end at the last good sample.

    Quantities (attributes)
    -----------------------
{table}
    """

    series: dict[str, np.ndarray]
    x: np.ndarray
    tendon: np.ndarray
    events: list = field(default_factory=list)
    event_durations: dict = field(default_factory=dict)
    event_counts: dict = field(default_factory=dict)
    min_tension: float = math.nan
    min_tension_time: float = math.nan
    status: str = "ok"
    dt: float = math.nan
    ramp_duration: float = 0.0
    tendon_loads: Any = "all"
    config: dict = field(default_factory=dict)
    sea_state: dict = field(default_factory=dict)
    wall_time: float = math.nan

    def __getattr__(self, name: str) -> np.ndarray:
        series = self.__dict__.get("series")
        if series is not None and name in series:
            return series[name]
        raise AttributeError(f"Response has no attribute {name!r}")

    def surge_at(self, height: float) -> np.ndarray:
        """Lateral displacement history [m] of the tendon at ``height`` [m] above the anchor
        (linear interpolation between nodes; ``height`` within ``[0, x[-1]]``)."""
        height = float(height)
        if not 0.0 <= height <= self.x[-1] + 1e-9:
            raise ValueError(f"height must be in [0, {self.x[-1]:.6g}] m, got {height}")
        j = int(np.clip(np.searchsorted(self.x, height) - 1, 0, self.x.shape[0] - 2))
        w = (height - self.x[j]) / (self.x[j + 1] - self.x[j])
        return (1.0 - w) * self.tendon[:, j] + w * self.tendon[:, j + 1]

    def steady(self) -> np.ndarray:
        """Boolean mask of samples after the wave ramp (for statistics)."""
        return self.time >= self.ramp_duration

    def summary(self) -> dict[str, float]:
        """Statistics after the ramp (:func:`summary_statistics`): mean, std, max |surge| [m],
        set-down, tensions, pitch; then the run's smallest tension [N] (``min_tension``, at
        every time step) and its slack episodes (``slack_events``)."""
        out = summary_statistics({k: self.series[k] for k in _SUMMARY_SERIES}, self.ramp_duration)
        out["min_tension"] = float(self.min_tension)
        out["slack_events"] = float(self.event_counts.get(
            "slack", sum(1 for e in self.events if e["kind"] == "slack")))
        return out

    def to_xarray(self) -> Any:
        """The response as an :class:`xarray.Dataset` (needs the ``xarray`` extra), with units
        and the configuration and sea state as JSON attributes."""
        try:
            import xarray as xr
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("Response.to_xarray needs xarray: pip install 'tlp-env[io]'") from exc

        data = {q.name: ("time", self.series[q.name],
                         {"units": q.unit, "long_name": q.description})
                for q in RESPONSE if q.name != "time"}
        data["tendon"] = (("time", "x"), self.tendon, {"units": "m",
                                                         "long_name": "lateral displacement"})
        ds = xr.Dataset(
            data,
            coords={"time": ("time", self.series["time"], {"units": "s"}),
                    "x": ("x", self.x, {"units": "m", "long_name": "height above anchor"})},
            attrs={
                "config": json.dumps(self.config), "sea_state": json.dumps(self.sea_state),
                "status": self.status, "dt": self.dt, "ramp_duration": self.ramp_duration,
                "tendon_loads": str(self.tendon_loads), "min_tension": self.min_tension,
                "events": json.dumps(self.events),
            },
        )
        return ds


Response.__doc__ = (Response.__doc__ or "").replace("{table}", _quantity_table(QUANTITIES))


_STATUS = {lay.STATUS_OK: "ok", lay.STATUS_NONFINITE: "non-finite state",
           lay.STATUS_GEOMETRY: "geometry (a tendon segment turned horizontal)"}


def check_run_size(cfg: TLPConfig, duration: float, output_dt: float) -> int:
    """Refuse up front a run whose output would not fit in :data:`MAX_OUTPUT_BYTES`.

    Returns the number of output samples. Raises ``ValueError`` saying how much memory the
    run would need.
    """
    n_out = math.floor(duration / output_dt + 1e-9) + 1
    width = len(QUANTITIES) + cfg.numerics.n_nodes
    need = 8.0 * n_out * width
    if need > MAX_OUTPUT_BYTES:
        raise ValueError(
            f"duration {duration:g} s at output_dt {output_dt:g} s needs {n_out:.3g} output "
            f"samples, {need / 2**30:.3g} GiB of memory; the limit is "
            f"{MAX_OUTPUT_BYTES / 2**30:g} GiB: shorten the run or raise output_dt")
    return n_out


def simulate(cfg: TLPConfig, sea: SeaState | None = None, duration: float = 600.0, *,
             tendon_loads: Any = "all", start: str = "static", initial_surge: float = 0.0,
             output_dt: float | None = None, progress: bool = False) -> Response:
    """Simulate the coupled tendon-hull response.

    Parameters
    ----------
    cfg : TLPConfig
        The platform.
    sea : SeaState, optional
        Waves, current and wind (default: still water).
    duration : float
        Simulated time [s], > 0.
    tendon_loads : {"all", "hull"} or int
        The paper's load cases (Fig. 9): fluid loads on the whole tendon, on the hull only
        (plus the tendon's top node), or on the hull and the top ``k`` tendon nodes.
    start : {"static", "rest"}
        ``"static"`` starts at the static equilibrium under current and wind (no start-up
        transient); ``"rest"`` starts straight and at rest, displaced by ``initial_surge``.
    initial_surge : float
        Initial hull surge [m] (a straight-line displacement of the tendon).
    output_dt : float, optional
        Output interval [s] (default ``cfg.numerics.output_dt``); the time step divides it.
    progress : bool
        Print progress to stderr (on long runs).

    Returns
    -------
    Response
        Tendon compression or slack never stops the run: ``Response.events`` lists every
        episode, ``Response.min_tension`` the smallest tension, and one
        :class:`TendonSlackWarning` is issued. A non-finite state stops the integration
        with a ``RuntimeWarning``; the response keeps everything up to it.
    """
    if not isinstance(cfg, TLPConfig):
        raise ValueError(f"cfg must be a TLPConfig, got {type(cfg).__name__}")
    duration = check_real("duration", duration, gt=0.0, unit="s")
    if output_dt is None:
        output_dt = cfg.numerics.output_dt
    output_dt = check_real("output_dt", output_dt, gt=0.0, unit="s")
    check_run_size(cfg, duration, output_dt)
    if sea is not None and not isinstance(sea, SeaState):
        raise ValueError(f"sea must be a SeaState or None (still water), got "
                         f"{type(sea).__name__} (SeaState.from_dict makes one of a dict)")
    if sea is not None:
        current_variation.check_ramp_within(sea, duration)
    t0 = _time.perf_counter()
    model = build_model(cfg, sea, tendon_loads=tendon_loads, sync_dt=output_dt)
    broken = _static_result(model).broken_limit()
    if broken:  # the mean loads alone leave the model's validity: refused, not run
        raise EquilibriumError(f"the static equilibrium {broken}, beyond what the model "
                               "holds (a tendon in tension, the waterline on the column)")
    steps = duration / model.dt
    if steps > MAX_TIME_STEPS:
        if cfg.numerics.dt is None:  # the inputs made the stability limit tiny
            raise ValueError(
                f"the stable time step of these inputs is {model.dt:.3g} s (numerics.dt "
                f"unset: the explicit stability limit, which large drag coefficients "
                f"hydro.cd shorten): duration {duration:g} s would be {steps:.3g} time "
                f"steps; the limit is {MAX_TIME_STEPS:.3g}")
        raise ValueError(
            f"duration {duration:g} s at the time step {model.dt:.3g} s is {steps:.3g} time "
            f"steps; the limit is {MAX_TIME_STEPS:.3g} (numerics.dt or the run too long)")
    state = model.new_state(start, initial_surge)
    return run_model(model, state, duration, output_dt, progress=progress, t0=t0)


def run_model(model: Model, state: Any, duration: float, output_dt: float, *,
              progress: bool = False, t0: float | None = None) -> Response:
    """Integrate a built model from ``state`` and collect a :class:`Response` (internal)."""
    t0 = _time.perf_counter() if t0 is None else t0
    out_every = max(1, round(output_dt / model.dt))
    n_out = math.floor(duration / output_dt + 1e-9) + 1
    total_steps = (n_out - 1) * out_every
    out_sc = np.full((n_out, len(QUANTITIES)), np.nan)
    out_shape = np.full((n_out, model.n + 1), np.nan)
    state.record(0, out_sc, out_shape)
    rows = 1
    done = 0
    chunk = max(out_every, out_every * max(1, int(200.0 / output_dt)))
    status = lay.STATUS_OK
    with Progress("simulating", round(duration), "s", enabled=progress) as bar:
        while done < total_steps:
            n = min(chunk, total_steps - done)
            status, wrote, did = state.step(n, out_every, out_sc, out_shape, rows, True)
            rows += wrote
            done += did
            if status != lay.STATUS_OK:
                break
            # simulated seconds done (the bar counts whole seconds of the duration)
            bar.update(round(duration * done / max(total_steps, 1)) - bar.done)
    out_sc = out_sc[:rows]
    out_shape = out_shape[:rows]
    events = []
    for k, name in enumerate(lay.EV_NAMES):
        count = int(state.ev_count[k])
        times = state.ev_times[k, : min(count, state.ev_times.shape[1])]
        events.extend({"kind": name, "time": float(t)} for t in times)
    events.sort(key=lambda e: e["time"])
    durations = {name: float(state.ev_duration[k]) for k, name in enumerate(lay.EV_NAMES)}
    counts = {name: int(state.ev_count[k]) for k, name in enumerate(lay.EV_NAMES)}
    min_tension = float(state.extremes[lay.EX_V_MIN])  # least vertical tension [N]
    min_tension_time = float(state.extremes[lay.EX_V_MIN_TIME])  # its time [s]
    if state.ev_count[lay.EV_SLACK] > 0:
        warnings.warn(
            f"tendon compression/slack: {int(state.ev_count[lay.EV_SLACK])} episode(s), "
            f"{durations['slack']:.3g} s in all, minimum vertical tension "
            f"{min_tension / 1e6:.4g} MN at t = {min_tension_time:.1f} s",
            TendonSlackWarning, stacklevel=3,
        )
    if status != lay.STATUS_OK:
        warnings.warn(f"integration stopped at t = {state.time:.2f} s: {_STATUS[status]}; "
                      "the response ends at the last good sample", RuntimeWarning, stacklevel=3)
    col = out_sc.T
    return Response(
        series={q.name: col[INDEX[q.name]].copy() for q in QUANTITIES},
        x=model.x_ref.copy(), tendon=out_shape.copy(), events=events,
        event_durations=durations, event_counts=counts, min_tension=min_tension,
        min_tension_time=min_tension_time, status=_STATUS[status], dt=model.dt,
        ramp_duration=model.cfg.numerics.ramp_duration, tendon_loads=model.tendon_loads,
        config=model.cfg.to_dict(), sea_state=model.sea.to_dict(),
        wall_time=_time.perf_counter() - t0,
    )
