"""Drawing of :class:`tlp_env.TLPEnv`: rgb_array frames (matplotlib) and a live rerun viewer.

The only module of the package that imports a drawing library, and only when a frame is
drawn: ``matplotlib`` (the ``viz`` extra) for ``render_mode="rgb_array"``, ``rerun-sdk``
for ``render_mode="human"``. Both show the same scene in the vertical plane of the waves:
the tendon profile from the anchor (the wellhead) to the keel, the hull column (tilted by
its pitch), the water line with the wave profile, the wave direction, the current profile
as arrows, and the watch circle. Lateral distances are exaggerated with respect to
heights (the offset is a few percent of the depth).
"""

from __future__ import annotations

import math
import os
import sys
import warnings
from typing import Any

import numpy as np

from ..physics import kinematics
from ..sea import current_velocity, elevation

#: An environment (:class:`tlp_env.TLPEnv`; not imported here: the environment imports
#: this module).
TLPEnv = Any

__all__ = ["FrameRenderer", "HeadlessViewerWarning", "RerunViewer", "has_display", "scene"]

_N_CURRENT_ARROWS = 9
_WAVE_VIEW = 300.0  # half width of the wave-profile panel [m]


def scene(env: TLPEnv) -> dict[str, Any]:
    """Geometry of the current frame in metres (``y`` lateral, ``x`` up from the anchor).

    Keys: ``tendon`` (n, 2) points (y, x); ``hull`` (5, 2) closed outline; ``water`` (m, 2)
    water line in the view; ``wave_profile`` (k, 2) points (y, elevation) over +/-300 m
    about the hull; ``hull_band`` (y_left, y_right, draft, freeboard); ``depth``;
    ``current`` (levels [m], speeds [m/s]); ``span`` (half width of the view [m]);
    ``snapshot`` (the physics snapshot); ``text`` (a caption).
    """
    state, model, sea = env.sim_state, env.model, env.sea_state
    assert state is not None and model is not None and sea is not None
    cfg = model.cfg
    snap = state.snapshot()
    depth = cfg.site.depth
    tendon = np.column_stack([snap["tendon_y"], snap["tendon_x"]])
    y0, x0 = tendon[-1]
    phi = snap["pitch"]
    axis = np.array([math.sin(phi), math.cos(phi)])
    normal = np.array([math.cos(phi), -math.sin(phi)])
    half_d, length = 0.5 * cfg.hull.outer_diameter, cfg.hull.length
    keel = np.array([y0, x0])
    hull = np.array([keel - half_d * normal, keel + half_d * normal,
                     keel + half_d * normal + length * axis,
                     keel - half_d * normal + length * axis, keel - half_d * normal])
    span = max(1.3 * env.watch_circle, abs(y0) + half_d + 10.0)
    ys = np.linspace(-span, span, 161)
    wide = y0 + np.linspace(-_WAVE_VIEW, _WAVE_VIEW, 241)
    if model.components is not None:
        ramp = kinematics.ramp_factor(state.time, cfg.numerics.ramp_duration)[0]
        eta = ramp * np.asarray(elevation(model.components, ys, state.time))
        eta_wide = ramp * np.asarray(elevation(model.components, wide, state.time))
    else:
        eta = np.zeros_like(ys)
        eta_wide = np.zeros_like(wide)
    water = np.column_stack([ys, depth + eta])
    levels = np.linspace(0.05 * depth, depth, _N_CURRENT_ARROWS)
    speeds = np.asarray(current_velocity(sea, levels, depth), dtype=float)
    tp = sea.peak_period if sea.has_waves else float("nan")
    text = (f"t = {snap['time']:6.1f} s   Hs = {sea.hs:4.1f} m   Tp = {tp:4.1f} s   "
            f"current {sea.current_tidal + sea.current_wind:+.2f} m/s\n"
            f"surge {snap['surge']:+6.2f} m   pitch {math.degrees(phi):+.3f} deg   "
            f"T_top {snap['tension_top'] / 1e6:5.1f} MN   stroke {snap['stroke']:+.2f} m")
    return {"tendon": tendon, "hull": hull, "water": water, "depth": depth,
            "wave_profile": np.column_stack([wide, eta_wide]),
            "hull_band": (y0 - half_d, y0 + half_d, depth - x0, length - (depth - x0)),
            "current": (levels, speeds), "span": span, "snapshot": snap, "text": text,
            "watch_circle": env.watch_circle, "wave_dir": 1.0 if sea.has_waves else 0.0,
            "failure": env.failure}


class FrameRenderer:
    """Draws frames with matplotlib's Agg canvas (no pyplot, no window)."""

    def __init__(self, width: int = 640, height: int = 480) -> None:
        try:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure
        except ImportError as exc:  # pragma: no cover - depends on the environment
            import gymnasium as gym

            raise gym.error.DependencyNotInstalled(
                "render_mode='rgb_array' needs matplotlib: pip install 'tlp-env[viz]' "
                "(or pip install matplotlib)"
            ) from exc
        dpi = 100
        self.fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes((0.09, 0.1, 0.58, 0.78))
        self.ax_wave = self.fig.add_axes((0.75, 0.55, 0.23, 0.33))

    def draw(self, env: TLPEnv) -> np.ndarray:
        """The frame as an (H, W, 3) uint8 array."""
        sc = scene(env)
        ax = self.ax
        ax.clear()
        span, depth = sc["span"], sc["depth"]
        water = sc["water"]
        top = depth + max(0.2 * depth, float(np.max(water[:, 1]) - depth) + 40.0)
        ax.fill_between(water[:, 0], 0.0, water[:, 1], color="#cfe8fb", zorder=0)
        ax.plot(water[:, 0], water[:, 1], color="#1f77b4", lw=1.2, zorder=1)
        ax.axhline(depth, color="#1f77b4", lw=0.6, ls="--", zorder=1)
        ax.axhline(0.0, color="#7f6a4f", lw=3.0, zorder=1)
        for r in (-sc["watch_circle"], sc["watch_circle"]):
            ax.axvline(r, color="#d62728", lw=0.8, ls=":", zorder=1)
        ax.text(sc["watch_circle"], 0.02 * depth, " watch\n circle", color="#d62728",
                fontsize=7, va="bottom")
        levels, speeds = sc["current"]
        scale = 0.1 * span  # 1 m/s = 10 % of the half width
        y_start = -0.6 * span
        for lev, u in zip(levels, speeds, strict=True):
            if abs(u) > 1e-6:
                ax.annotate("", xy=(y_start + u * scale, lev), xytext=(y_start, lev),
                            arrowprops={"arrowstyle": "->", "color": "#2ca02c", "lw": 1.2})
        ax.text(y_start, 0.55 * depth, f"current\n{speeds[-1]:+.2f} m/s", color="#2ca02c",
                fontsize=7, ha="center", va="bottom",
                bbox={"fc": "#cfe8fb", "ec": "none", "alpha": 0.8})
        if sc["wave_dir"]:
            ax.annotate("waves", xy=(-0.45 * span, depth + 0.09 * depth),
                        xytext=(-0.95 * span, depth + 0.09 * depth), va="center", fontsize=7,
                        color="#1f77b4",
                        arrowprops={"arrowstyle": "->", "color": "#1f77b4", "lw": 1.5})
        tendon = sc["tendon"]
        ax.plot(tendon[:, 0], tendon[:, 1], color="#333333", lw=1.6, zorder=3)
        ax.plot([0.0], [0.0], marker="^", color="#333333", ms=8, zorder=3)
        hull = sc["hull"]
        ax.fill(hull[:, 0], hull[:, 1], color="#ff7f0e", alpha=0.85, zorder=4)
        ax.set_xlim(-span, span)
        ax.set_ylim(-0.02 * top, top)
        ax.set_xlabel("lateral position y [m] (exaggerated)")
        ax.set_ylabel("height above anchor x [m]")
        title = sc["text"]
        if sc["failure"]:
            title += f"   [{sc['failure']}]"
        self.fig.suptitle(title, fontsize=8, x=0.02, ha="left")
        # the waves at their true scale around the hull
        aw = self.ax_wave
        aw.clear()
        prof = sc["wave_profile"]
        y_left, y_right, draft, freeboard = sc["hull_band"]
        aw.fill_between(prof[:, 0], -draft - 5.0, prof[:, 1], color="#cfe8fb")
        aw.plot(prof[:, 0], prof[:, 1], color="#1f77b4", lw=1.0)
        aw.fill([y_left, y_right, y_right, y_left], [-draft, -draft, freeboard, freeboard],
                color="#ff7f0e", alpha=0.85)
        aw.set_xlim(prof[0, 0], prof[-1, 0])
        aw.set_ylim(-draft - 5.0, freeboard + 5.0)
        aw.set_title("waves at true scale", fontsize=7)
        aw.set_xlabel("y [m]", fontsize=7)
        aw.set_ylabel("elevation [m]", fontsize=7)
        aw.tick_params(labelsize=6)
        self.canvas.draw()
        buf = np.asarray(self.canvas.buffer_rgba())
        return np.ascontiguousarray(buf[..., :3])

    def close(self) -> None:
        """Drop the figure."""
        self.fig.clear()


class HeadlessViewerWarning(UserWarning):
    """``render_mode="human"`` on a machine without a display: frames go to memory."""


def has_display() -> bool:
    """Whether a viewer window can open (Linux and BSD need X11 or Wayland)."""
    if not sys.platform.startswith(("linux", "freebsd", "openbsd")):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class RerunViewer:
    """Logs frames and time series to a rerun viewer (``render_mode="human"``).

    The viewer is spawned on construction (:meth:`connect`); the entity tree is
    ``scene/{tendon,hull,water,current}`` (2-D, metres) and ``telemetry/*`` scalars on the
    ``sim_time`` timeline. Without a display (a headless machine, CI) or when the viewer
    cannot be started, it warns once (:class:`HeadlessViewerWarning`) and logs to a memory
    sink instead (:meth:`save` writes it to an ``.rrd`` file); it never raises for that.
    """

    def __init__(self, application_id: str = "tlp_env") -> None:
        try:
            import rerun as rr
        except ImportError as exc:
            import gymnasium as gym

            raise gym.error.DependencyNotInstalled(
                "render_mode='human' needs the rerun viewer: pip install rerun-sdk "
                "(or use render_mode='rgb_array', which needs matplotlib)"
            ) from exc
        self.rr = rr
        self.rec = rr.RecordingStream(application_id)
        self.connect()

    def connect(self) -> None:
        """Spawn a local viewer and stream to it; headless (or if spawning fails), log to
        memory with one warning (tests replace this with a memory sink)."""
        self.headless = not has_display()
        if not self.headless:
            try:
                self.rec.spawn()
                return
            except Exception as exc:  # no viewer binary, no window system
                reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        else:
            reason = "no display (DISPLAY / WAYLAND_DISPLAY unset)"
        self.headless = True
        self.memory = self.rec.memory_recording()
        warnings.warn(f"render_mode='human': {reason}; the rerun frames are kept in memory "
                      "(env.unwrapped._renderer.save('frames.rrd') writes them), or use "
                      "render_mode='rgb_array'", HeadlessViewerWarning, stacklevel=4)

    def save(self, path: str) -> None:
        """Write what was logged so far to an ``.rrd`` file [path]."""
        self.rec.save(path)

    def log(self, env: TLPEnv) -> None:
        """Log the current frame and the telemetry scalars."""
        rr, rec = self.rr, self.rec
        sc = scene(env)
        snap = sc["snapshot"]
        rec.set_time("sim_time", duration=float(snap["time"]))
        rec.log("scene/tendon", rr.LineStrips2D([sc["tendon"]], colors=[(50, 50, 50)]))
        rec.log("scene/hull", rr.LineStrips2D([sc["hull"]], colors=[(255, 127, 14)]))
        rec.log("scene/water", rr.LineStrips2D([sc["water"]], colors=[(31, 119, 180)]))
        levels, speeds = sc["current"]
        scale = 0.1 * sc["span"]
        origins = np.column_stack([np.full(levels.shape, -0.6 * sc["span"]), levels])
        vectors = np.column_stack([speeds * scale, np.zeros_like(levels)])
        rec.log("scene/current", rr.Arrows2D(origins=origins, vectors=vectors,
                                             colors=[(44, 160, 44)]))
        for key in ("surge", "pitch", "tension_top", "tension_bottom", "stroke",
                    "wave_elevation"):
            rec.log(f"telemetry/{key}", rr.Scalars(float(snap[key])))

    def close(self) -> None:
        """Flush the stream (never raises: a viewer that went away loses the frames); a
        headless stream's unsaved frames are discarded quietly (rerun would log "Dropping
        data in MemorySink" when the process ends)."""
        try:
            self.rec.flush()
            memory = getattr(self, "memory", None)
            if memory is not None:
                memory.drain_as_bytes()
        except Exception as exc:  # a closed viewer or a broken connection
            warnings.warn(f"rerun viewer: could not flush ({exc})", HeadlessViewerWarning,
                          stacklevel=2)
