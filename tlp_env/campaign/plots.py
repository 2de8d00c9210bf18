"""Campaign figures (PNG) in the styles of the paper's Figs. 9-13 (``docs/campaigns.md``,
"Figures and report").

The only module of the package that imports matplotlib (through ``matplotlib.figure.Figure``,
no pyplot state, no GUI backend). Every function (``overlay``, ``band``, ``spread``,
``profiles``, ``psd``, ``scatter``) takes the campaign dataset of
:func:`tlp_env.campaign.store.assemble`, writes one PNG and returns its path.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..base.files import atomic_write

try:  # this whole module is the optional extra: matplotlib (Pillow comes with it)
    from matplotlib import colormaps
    from matplotlib.figure import Figure
    from PIL import Image
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise ImportError("campaign plots need matplotlib: pip install 'tlp-env[campaign]'"
                      ) from exc

__all__ = ["band", "label_of_output", "overlay", "profiles", "psd", "scatter", "spread"]

_PARAM_LABELS = {
    "hydro.cd": "$C_D$", "hydro.cm": "$C_M$", "hydro.ca": "$C_A$", "sea.hs": "$H_s$",
    "sea.tp": "$T_p$", "sea.current_tidal": "current", "tendon_loads": "loads on",
    "preset": "", "sea.wind_speed": "wind",
}
_LOADS = {"all": "whole tendon", "hull": "hull only"}
_STAT_LABELS = {"mean": "mean", "std": "std", "min": "min", "max": "max",
                "highest_third": "highest 1/3 (double ampl.)",
                "peak_frequency": "spectral peak [rad/s]"}


def label_of_output(ds: Any, name: str) -> str:
    """Axis label ``"hull surge [m]"`` of an output."""
    unit = ds[name].attrs.get("units", "")
    nice = {"surge": "hull surge", "pitch": "hull pitch", "setdown": "set-down",
            "tension_top": "top tension", "tension_bottom": "bottom tension",
            "tension_min": "min. vertical tension"}.get(name)
    if nice is None and name.startswith("tendon_surge_"):
        nice = f"tendon surge at {name[len('tendon_surge_'):-1]} m"
    return f"{nice or name} [{unit}]" if unit else (nice or name)


def _param_value(path: str, value: Any) -> str:
    if path == "tendon_loads":
        v = str(value)
        return _LOADS.get(v, f"hull + top {v} nodes")
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.3g}"
    return str(value)


def run_label(ds: Any, i: int, varied: Sequence[str]) -> str:
    """Legend label of run ``i`` from its varied parameters."""
    parts = []
    for p in varied:
        name = _PARAM_LABELS.get(p, p)
        value = _param_value(p, ds[p].values[i])
        parts.append(f"{name} = {value}" if name and p != "tendon_loads" else
                     (f"{name} {value}" if name else value))
    return ", ".join(parts) or f"run {i}"


def _ok(ds: Any) -> np.ndarray:
    return np.asarray(ds["status"].values == "ok")


def _shade_ramp(ax: Any, ds: Any) -> None:
    ramp = float(ds.attrs.get("ramp_duration", 0.0))
    if ramp > 0:
        ax.axvspan(0.0, ramp, color="0.9", lw=0, zorder=0)


def _save(fig: Any, path: Path, dpi: int) -> Path:
    """Write ``fig`` as a 256-colour palette PNG (about 3 x smaller than matplotlib's RGBA
    output and indistinguishable for line plots; Pillow comes with matplotlib)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    buf.seek(0)
    with Image.open(buf) as im, atomic_write(path) as f:  # the one writer (tlp_env.base.files)
        im.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(
            f, format="png", optimize=True)
    return path


def _margins(fig: Any, left: float = 0.8, right: float = 0.2, top: float = 0.45,
             bottom: float = 0.5, hspace: float = 0.12, wspace: float = 0.2) -> None:
    """Fixed margins in inches (constrained layout costs a second per figure)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=left / w, right=1.0 - right / w, top=1.0 - top / h,
                        bottom=bottom / h, hspace=hspace, wspace=wspace)


def _time_figure(n: int, title: str) -> tuple[Any, list[Any]]:
    fig = Figure(figsize=(8.0, 1.9 * n + 0.8))
    axes = list(np.atleast_1d(fig.subplots(n, 1, sharex=True)))
    _margins(fig, left=0.95)
    fig.suptitle(title, fontsize=10, y=1.0 - 0.12 / fig.get_size_inches()[1], va="top")
    axes[-1].set_xlabel("time [s]")
    return fig, axes


def overlay(ds: Any, outputs: Sequence[str], varied: Sequence[str], path: Path, *,
            dpi: int = 100, title: str = "", facet: str | None = None) -> Path:
    """Time series of every (successful) run overlaid, one panel per output (Figs. 9, 11).

    With ``facet`` (a varied parameter), one column of panels per value of it."""
    t = ds["time"].values
    groups, shown = _facets(ds, np.flatnonzero(_ok(ds)), varied, facet)
    n, m = len(outputs), len(groups)
    fig = Figure(figsize=(8.0 if m == 1 else 4.6 * m + 0.4, 1.9 * n + 0.9))
    axes = np.asarray(fig.subplots(n, m, sharex=True, squeeze=False))
    _margins(fig, left=0.95, top=0.55, wspace=0.3)
    fig.suptitle(title, fontsize=10, y=1.0 - 0.1 / fig.get_size_inches()[1], va="top")
    for c, (group_name, runs) in enumerate(groups):
        for k, i in enumerate(runs):
            for r, name in enumerate(outputs):
                axes[r, c].plot(t, ds[f"{name}_series"].values[i], lw=0.7, color=f"C{k % 10}",
                                label=run_label(ds, int(i), shown) if r == 0 else None)
        for r, name in enumerate(outputs):
            ax = axes[r, c]
            _shade_ramp(ax, ds)
            if c == 0:
                ax.set_ylabel(label_of_output(ds, name), fontsize=8)
            ax.tick_params(labelsize=8)
            ax.grid(alpha=0.3)
        if group_name:
            axes[0, c].set_title(group_name, fontsize=9)
        axes[-1, c].set_xlabel("time [s]")
        if axes[0, c].get_legend_handles_labels()[0]:
            axes[0, c].legend(fontsize=7, ncol=min(2 if m > 1 else 4, runs.size), loc="best")
    return _save(fig, path, dpi)


def band(ds: Any, outputs: Sequence[str], path: Path, *, dpi: int = 100,
         title: str = "") -> Path:
    """Mean across runs and mean +/- one standard deviation over time (Fig. 12)."""
    t = ds["time"].values
    ok = _ok(ds)
    fig, axes = _time_figure(len(outputs), title)
    for ax, name in zip(axes, outputs, strict=True):
        y = ds[f"{name}_series"].values[ok]
        m, s = np.mean(y, axis=0), np.std(y, axis=0)
        ax.fill_between(t, m - s, m + s, color="C0", alpha=0.2, lw=0)
        ax.plot(t, m + s, color="C0", lw=0.6, ls="--", label="mean + std")
        ax.plot(t, m, color="k", lw=0.8, label="mean")
        ax.plot(t, m - s, color="C3", lw=0.6, ls="--", label="mean - std")
        _shade_ramp(ax, ds)
        ax.set_ylabel(label_of_output(ds, name), fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3, loc="best")
    return _save(fig, path, dpi)


def spread(ds: Any, outputs: Sequence[str], path: Path, *, dpi: int = 100,
           title: str = "") -> Path:
    """Largest minus smallest value across runs at each time (Fig. 13)."""
    t = ds["time"].values
    ok = _ok(ds)
    fig, axes = _time_figure(len(outputs), title)
    for ax, name in zip(axes, outputs, strict=True):
        y = ds[f"{name}_series"].values[ok]
        ax.plot(t, np.max(y, axis=0) - np.min(y, axis=0), color="C2", lw=0.7)
        _shade_ramp(ax, ds)
        ax.set_ylabel(f"max - min of\n{label_of_output(ds, name)}", fontsize=8)
        ax.grid(alpha=0.3)
    return _save(fig, path, dpi)


def profiles(ds: Any, runs: Sequence[int], varied: Sequence[str], path: Path, *,
             dpi: int = 100, title: str = "") -> Path:
    """Tendon lateral displacement against height at the snapshot times (Fig. 10)."""
    runs = list(runs)
    fig = Figure(figsize=(max(5.0, 2.6 * len(runs) + 1.2), 4.6))
    axes = list(np.atleast_1d(fig.subplots(1, len(runs), sharey=True)))
    _margins(fig, left=0.8, top=0.6, bottom=0.55, wspace=0.08)
    fig.suptitle(title, fontsize=10, y=1.0 - 0.1 / 4.6, va="top")
    times = ds["snapshot_time"].values
    cmap = colormaps["viridis"]
    for ax, i in zip(axes, runs, strict=True):
        x = ds["node_height"].values[i]
        for k, t in enumerate(times):
            ax.plot(ds["tendon_profile"].values[i, k], x, lw=0.9,
                    color=cmap(k / max(1, len(times) - 1)), label=f"t = {t:g} s")
        ax.axvline(0.0, color="0.6", lw=0.6)
        ax.set_xlabel("lateral displacement [m]")
        ax.set_title(run_label(ds, i, varied), fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("height above anchor [m]")
    axes[-1].legend(fontsize=7, loc="best")
    return _save(fig, path, dpi)


def _band_limit(omega: np.ndarray, s: np.ndarray, fraction: float = 0.999) -> float:
    """Frequency below which ``fraction`` of the variance of ``s`` lies (at least 4 bins)."""
    s = np.nan_to_num(s)
    c = np.cumsum(s)
    if c[-1] <= 0:
        return float(omega[-1])
    k = int(np.searchsorted(c, fraction * c[-1]))
    return float(omega[min(omega.size - 1, max(k + 1, 4))]) * 1.1


def _facets(ds: Any, ok: np.ndarray, varied: Sequence[str], facet: str | None
            ) -> tuple[list[tuple[str, np.ndarray]], list[str]]:
    """Runs grouped by the value of ``facet`` (one group without it) and the parameters left
    for the legend."""
    if facet is None:
        return [("", ok)], list(varied)
    values = [str(v) for v in ds[facet].values]
    keys = list(dict.fromkeys(values[i] for i in ok))
    groups = [(_param_value(facet, k), np.asarray([i for i in ok if values[i] == k]))
              for k in keys]
    return groups, [p for p in varied if p != facet]


def psd(ds: Any, outputs: Sequence[str], varied: Sequence[str], path: Path, *,
        dpi: int = 100, title: str = "", overlay_max: int = 8, facet: str | None = None
        ) -> Path:
    """PSD of each output: the runs overlaid (up to ``overlay_max`` per panel), else the
    mean PSD across runs and the band between the smallest and largest. With ``facet``, one
    column of panels per value of that varied parameter."""
    w = ds["omega"].values
    groups, shown = _facets(ds, np.flatnonzero(_ok(ds)), varied, facet)
    n, m = len(outputs), len(groups)
    fig = Figure(figsize=(8.0 if m == 1 else 4.6 * m + 0.4, 1.9 * n + 0.9))
    axes = np.asarray(fig.subplots(n, m, squeeze=False))
    _margins(fig, left=0.95, top=0.55, hspace=0.3, wspace=0.3)
    fig.suptitle(title, fontsize=10, y=1.0 - 0.1 / fig.get_size_inches()[1], va="top")
    for c, (group_name, runs) in enumerate(groups):
        for r, name in enumerate(outputs):
            ax = axes[r, c]
            s = ds[f"{name}_psd"].values[runs]
            if s.size == 0 or not np.any(np.isfinite(s[:, 1:]) & (s[:, 1:] > 0.0)):
                continue  # no run of the group has a spectrum (all failed): an empty panel
            if runs.size <= overlay_max:
                for k, i in enumerate(runs):
                    ax.semilogy(w[1:], s[k, 1:], lw=0.8, color=f"C{k % 10}",
                                label=run_label(ds, int(i), shown))
            else:
                ax.fill_between(w[1:], s[:, 1:].min(axis=0), s[:, 1:].max(axis=0),
                                color="C0", alpha=0.25, lw=0, label="range of runs")
                ax.semilogy(w[1:], s[:, 1:].mean(axis=0), color="k", lw=0.8,
                            label="mean PSD")
            top = _band_limit(w, s.mean(axis=0))
            ax.set_xlim(0.0, top)
            visible = s[:, 1:][:, w[1:] <= top]
            peak = float(np.nanmax(visible)) if visible.size else 0.0
            if peak > 0:
                ax.set_ylim(peak * 1e-5, peak * 3.0)
            if c == 0:
                unit = ds[name].attrs.get("units", "")
                ax.set_ylabel(f"PSD of {label_of_output(ds, name).split(' [')[0]}\n"
                              f"[{unit}$^2$ s/rad]", fontsize=8)
            ax.tick_params(labelsize=8)
            ax.grid(alpha=0.3)
        if group_name:
            axes[0, c].set_title(group_name, fontsize=9)
        axes[-1, c].set_xlabel("angular frequency [rad/s]")
        if axes[0, c].get_legend_handles_labels()[0]:
            axes[0, c].legend(fontsize=7, ncol=min(2 if m > 1 else 4, runs.size),
                              loc="upper right")
    return _save(fig, path, dpi)


def scatter(ds: Any, outputs: Sequence[str], param: str, statistics: Sequence[str],
            path: Path, *, dpi: int = 100, title: str = "") -> Path:
    """Each statistic (columns) of each output (rows) against the varied ``param``."""
    ok = _ok(ds)
    values = ds[param].values
    numeric = values.dtype.kind in "fiu"
    if numeric:
        x = values.astype(float)
        ticks = None
    else:
        cats = list(dict.fromkeys(str(v) for v in values))
        x = np.asarray([cats.index(str(v)) for v in values], dtype=float)
        ticks = [_param_value(param, c) for c in cats]
    fig = Figure(figsize=(2.4 * len(statistics) + 0.9, 1.8 * len(outputs) + 1.0))
    axes = np.atleast_2d(fig.subplots(len(outputs), len(statistics), sharex=True,
                                      squeeze=False))
    _margins(fig, left=0.95, top=0.55, bottom=0.65, hspace=0.15, wspace=0.55)
    fig.suptitle(title, fontsize=10, y=1.0 - 0.1 / fig.get_size_inches()[1], va="top")
    for r, name in enumerate(outputs):
        for c, stat in enumerate(statistics):
            ax = axes[r, c]
            y = ds[name].sel(statistic=stat).values
            ax.plot(x[ok], y[ok], "o", ms=3.5, color="C0")
            if np.any(~ok):
                ax.plot(x[~ok], np.zeros(np.count_nonzero(~ok)), "x", ms=5, color="C3",
                        label="failed")
            if numeric and np.count_nonzero(ok) >= 3 and np.ptp(x[ok]) > 0:
                fit = np.polyfit(x[ok], y[ok], 1)
                xs = np.linspace(x[ok].min(), x[ok].max(), 2)
                ax.plot(xs, np.polyval(fit, xs), color="0.5", lw=0.8)
            if r == 0:
                ax.set_title(_STAT_LABELS.get(stat, stat), fontsize=8)
            if c == 0:
                ax.set_ylabel(label_of_output(ds, name), fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel(_PARAM_LABELS.get(param, param) or param)
        if ticks is not None:
            ax.set_xticks(range(len(ticks)), ticks, rotation=20, fontsize=7)
    return _save(fig, path, dpi)
