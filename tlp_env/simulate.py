"""Time-domain simulation and static equilibrium: the public physics entry points.

* :func:`static_equilibrium` — the static state under the mean loads (current, mean wind).
* :func:`simulate` — the coupled tendon-hull response to a sea state, as a :class:`Response`.
"""

from __future__ import annotations

import math
import sys
import time as _time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import waves
from .config import TLPConfig
from .physics import layout as lay
from .physics.model import Model, build_model

__all__ = ["Response", "StaticResult", "TendonSlackWarning", "simulate", "static_equilibrium"]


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
    """

    surge: float
    setdown: float
    pitch: float
    tension_top: float
    tension_bottom: float
    x: np.ndarray
    tendon: np.ndarray

    def surge_at(self, height: float) -> float:
        """Lateral displacement [m] of the tendon at ``height`` [m] above the anchor."""
        return float(np.interp(height, self.x, self.tendon))


def static_equilibrium(cfg: TLPConfig, sea: waves.SeaState | None = None, *,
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
    sea = waves.SeaState() if sea is None else sea
    still = sea.replace(hs=0.0) if sea.has_waves else sea
    model = build_model(cfg, still, tendon_loads=tendon_loads)
    info = model.static_info
    z = model.z_static
    return StaticResult(
        surge=float(z[model.n - 1]),
        setdown=info["setdown"],
        pitch=float(z[model.n]),
        tension_top=info["T_top"],
        tension_bottom=info["T_bottom"],
        x=model.x_ref.copy(),
        tendon=np.concatenate([[0.0], z[: model.n]]),
    )


@dataclass
class Response:
    """Time histories of one simulation (SI units; sampled every ``output_dt``).

    Attributes
    ----------
    time : ndarray (n,)
        Time [s] from the start (waves ramp in over ``ramp_duration``).
    surge, surge_velocity : ndarray (n,)
        Hull surge [m] (along +y) and its rate [m/s].
    pitch, pitch_rate : ndarray (n,)
        Hull pitch [rad] (towards +y) and its rate [rad/s].
    setdown : ndarray (n,)
        Set-down ``l - L`` [m] (hull lowered by that much; includes tensioner stroke).
    tension_top, tension_bottom : ndarray (n,)
        Axial tendon tension at the pin and the anchor [N].
    tension_min : ndarray (n,)
        Smallest vertical tension along the tendon [N] (<= 0: compression or slack).
    wave_elevation : ndarray (n,)
        Ramped wave elevation at the hull's mean position [m].
    energy : ndarray (n,)
        Mechanical energy about the still-water level [J] (conserved without drag/waves).
    hull_force : ndarray (n,)
        Horizontal fluid and wind force on the hull [N].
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
    """

    time: np.ndarray
    surge: np.ndarray
    surge_velocity: np.ndarray
    pitch: np.ndarray
    pitch_rate: np.ndarray
    setdown: np.ndarray
    tension_top: np.ndarray
    tension_bottom: np.ndarray
    tension_min: np.ndarray
    wave_elevation: np.ndarray
    energy: np.ndarray
    hull_force: np.ndarray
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
        """Statistics after the ramp: mean, std, max |surge| [m], set-down, tensions, pitch."""
        s = self.steady()
        if not np.any(s):
            s = np.ones_like(self.time, dtype=bool)
        return {
            "surge_mean": float(np.mean(self.surge[s])),
            "surge_std": float(np.std(self.surge[s])),
            "surge_max_abs": float(np.max(np.abs(self.surge[s]))),
            "setdown_mean": float(np.mean(self.setdown[s])),
            "setdown_max": float(np.max(self.setdown[s])),
            "tension_top_min": float(np.min(self.tension_top[s])),
            "tension_top_max": float(np.max(self.tension_top[s])),
            "tension_bottom_min": float(np.min(self.tension_bottom[s])),
            "tension_bottom_max": float(np.max(self.tension_bottom[s])),
            "pitch_std": float(np.std(self.pitch[s])),
            "pitch_max_abs": float(np.max(np.abs(self.pitch[s]))),
            "min_tension": float(self.min_tension),
            "slack_events": float(self.event_counts.get(
                "slack", sum(1 for e in self.events if e["kind"] == "slack"))),
        }

    def to_xarray(self) -> Any:
        """The response as an :class:`xarray.Dataset` (needs the ``xarray`` extra), with units
        and the configuration and sea state as JSON attributes."""
        try:
            import xarray as xr
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("Response.to_xarray needs xarray: pip install 'tlp-env[io]'") from exc
        import json

        units = {
            "surge": "m", "surge_velocity": "m/s", "pitch": "rad", "pitch_rate": "rad/s",
            "setdown": "m", "tension_top": "N", "tension_bottom": "N", "tension_min": "N",
            "wave_elevation": "m", "energy": "J", "hull_force": "N",
        }
        data = {k: ("time", getattr(self, k), {"units": u}) for k, u in units.items()}
        data["tendon"] = (("time", "x"), self.tendon, {"units": "m",
                                                         "long_name": "lateral displacement"})
        ds = xr.Dataset(
            data,
            coords={"time": ("time", self.time, {"units": "s"}),
                    "x": ("x", self.x, {"units": "m", "long_name": "height above anchor"})},
            attrs={
                "config": json.dumps(self.config), "sea_state": json.dumps(self.sea_state),
                "status": self.status, "dt": self.dt, "ramp_duration": self.ramp_duration,
                "tendon_loads": str(self.tendon_loads), "min_tension": self.min_tension,
                "events": json.dumps(self.events),
            },
        )
        return ds


_STATUS = {lay.STATUS_OK: "ok", lay.STATUS_NONFINITE: "non-finite state",
           lay.STATUS_GEOMETRY: "geometry (a tendon segment turned horizontal)"}


def _check_duration(duration: Any) -> float:
    if isinstance(duration, bool) or not isinstance(duration, (int, float)):
        raise ValueError(f"duration must be a number of seconds > 0, got {duration!r}")
    duration = float(duration)
    if not math.isfinite(duration) or duration <= 0.0:
        raise ValueError(f"duration must be > 0 s and finite, got {duration!r}")
    return duration


def simulate(cfg: TLPConfig, sea: waves.SeaState | None = None, duration: float = 600.0, *,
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
    duration = _check_duration(duration)
    if output_dt is None:
        output_dt = cfg.numerics.output_dt
    if isinstance(output_dt, bool) or not isinstance(output_dt, (int, float)) or not (
        math.isfinite(output_dt) and output_dt > 0.0
    ):
        raise ValueError(f"output_dt must be > 0 s, got {output_dt!r}")
    output_dt = float(output_dt)
    t0 = _time.perf_counter()
    model = build_model(cfg, sea, tendon_loads=tendon_loads, sync_dt=output_dt)
    state = model.new_state(start, initial_surge)
    return run_model(model, state, duration, output_dt, progress=progress, t0=t0)


def run_model(model: Model, state: Any, duration: float, output_dt: float, *,
              progress: bool = False, t0: float | None = None) -> Response:
    """Integrate a built model from ``state`` and collect a :class:`Response` (internal)."""
    t0 = _time.perf_counter() if t0 is None else t0
    out_every = max(1, round(output_dt / model.dt))
    n_out = math.floor(duration / output_dt + 1e-9) + 1
    total_steps = (n_out - 1) * out_every
    out_sc = np.full((n_out, lay.OUT_SIZE), np.nan)
    out_shape = np.full((n_out, model.n + 1), np.nan)
    state.record(0, out_sc, out_shape)
    rows = 1
    done = 0
    chunk = max(out_every, out_every * max(1, int(200.0 / output_dt)))
    status = lay.STATUS_OK
    last_print = 0.0
    while done < total_steps:
        n = min(chunk, total_steps - done)
        status, wrote, did = state.step(n, out_every, out_sc, out_shape, rows, True)
        rows += wrote
        done += did
        if status != lay.STATUS_OK:
            break
        if progress:
            now = _time.perf_counter()
            if now - last_print > 0.5 or done >= total_steps:
                last_print = now
                frac = done / max(total_steps, 1)
                sys.stderr.write(f"\rsimulating {state.time:9.1f} / {duration:.1f} s "
                                 f"[{'#' * int(30 * frac):<30}] {100 * frac:5.1f} %")
                sys.stderr.flush()
    if progress:
        sys.stderr.write("\n")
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
    if state.ev_count[lay.EV_SLACK] > 0:
        warnings.warn(
            f"tendon compression/slack: {int(state.ev_count[lay.EV_SLACK])} episode(s), "
            f"{durations['slack']:.3g} s in all, minimum vertical tension "
            f"{state.extremes[0] / 1e6:.4g} MN at t = {state.extremes[1]:.1f} s",
            TendonSlackWarning, stacklevel=3,
        )
    if status != lay.STATUS_OK:
        warnings.warn(f"integration stopped at t = {state.time:.2f} s: {_STATUS[status]}; "
                      "the response ends at the last good sample", RuntimeWarning, stacklevel=3)
    col = out_sc.T
    return Response(
        time=col[lay.OUT_TIME].copy(), surge=col[lay.OUT_SURGE].copy(),
        surge_velocity=col[lay.OUT_SURGE_VEL].copy(), pitch=col[lay.OUT_PITCH].copy(),
        pitch_rate=col[lay.OUT_PITCH_RATE].copy(), setdown=col[lay.OUT_SETDOWN].copy(),
        tension_top=col[lay.OUT_T_TOP].copy(), tension_bottom=col[lay.OUT_T_BOTTOM].copy(),
        tension_min=col[lay.OUT_V_MIN].copy(), wave_elevation=col[lay.OUT_ETA].copy(),
        energy=col[lay.OUT_ENERGY].copy(), hull_force=col[lay.OUT_F_HULL].copy(),
        x=model.x_ref.copy(), tendon=out_shape.copy(), events=events,
        event_durations=durations, event_counts=counts, min_tension=float(state.extremes[0]),
        min_tension_time=float(state.extremes[1]), status=_STATUS[status], dt=model.dt,
        ramp_duration=model.cfg.numerics.ramp_duration, tendon_loads=model.tendon_loads,
        config=model.cfg.to_dict(), sea_state=model.sea.to_dict(),
        wall_time=_time.perf_counter() - t0,
    )
