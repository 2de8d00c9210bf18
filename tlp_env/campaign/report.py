"""``report.md`` of a campaign: what was run, tables of the statistics, the figures.

Figures come from :mod:`.plots` (imported only here, lazily, so that running campaigns never
needs matplotlib unless figures are asked for).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..base.files import atomic_write
from . import stats as _stats
from .spec import STATISTICS, CampaignSpec

__all__ = ["choose_plots", "dependence_table", "write"]

_OVERLAY_MAX = 8


def choose_plots(spec: CampaignSpec, n_runs: int) -> list[str]:
    """The plot kinds of a spec (``"auto"``: overlays for up to 8 runs, bands beyond)."""
    if spec.plots != ("auto",):
        kinds = list(spec.plots)
    elif n_runs <= _OVERLAY_MAX:
        kinds = ["overlay", "profiles", "psd", "scatter"]
    else:
        kinds = ["band", "range", "psd", "scatter", "profiles"]
    if not spec.keep_timeseries:
        kinds = [k for k in kinds if k not in ("overlay", "band", "range")]
    if not spec.varied:
        kinds = [k for k in kinds if k != "scatter"]
    if not spec.profile_times:
        kinds = [k for k in kinds if k != "profiles"]
    return kinds


def _fmt(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        v = float(v)
        return "n/a" if math.isnan(v) else f"{v:.4g}"
    return str(v)


def _numeric_params(ds: Any, spec: CampaignSpec) -> list[str]:
    return [p for p in spec.varied if ds[p].dtype.kind in "fiu" and np.ptp(ds[p].values) > 0]


def dependence_table(ds: Any, spec: CampaignSpec, statistics: Sequence[str] = ("mean", "std")
                     ) -> list[dict[str, Any]]:
    """Regression of each statistic of each output on each numeric varied parameter
    (:func:`.stats.dependence`), over the successful runs."""
    ok = ds["status"].values == "ok"
    rows = []
    for p in _numeric_params(ds, spec):
        x = ds[p].values.astype(float)[ok]
        for name in spec.outputs:
            for stat in statistics:
                y = ds[name].sel(statistic=stat).values[ok]
                rows.append({"parameter": p, "output": name, "statistic": stat,
                             **_stats.dependence(x, y)})
    return rows


def _profile_runs(ds: Any, spec: CampaignSpec, ok: np.ndarray) -> list[int]:
    """Runs whose tendon profiles are drawn: all of up to 4, else the extremes of the first
    numeric varied parameter (or the first run)."""
    if ok.size <= 4:
        return [int(i) for i in ok]
    numeric = _numeric_params(ds, spec)
    if numeric:
        x = ds[numeric[0]].values.astype(float)[ok]
        return [int(ok[np.argmin(x)]), int(ok[np.argmax(x)])]
    return [int(ok[0])]


def _figures(ds: Any, spec: CampaignSpec, fig_dir: Path, kinds: list[str]) -> list[Path]:
    from . import plots  # optional extra: matplotlib (only when figures are asked for)

    out = []
    outs = list(spec.plot_outputs)
    varied = list(spec.varied)
    ok = np.flatnonzero(ds["status"].values == "ok")
    title = spec.title
    dpi = spec.dpi
    # several grid axes and many runs: one column of panels per value of the first axis
    facet = spec.grid[0].path if len(spec.grid) > 1 and ok.size > 4 else None
    for kind in kinds:
        if ok.size == 0:
            break
        if kind == "overlay":
            out.append(plots.overlay(ds, outs, varied, fig_dir / "overlay.png", dpi=dpi,
                                     title=title, facet=facet))
        elif kind == "band":
            out.append(plots.band(ds, outs, fig_dir / "band.png", dpi=dpi,
                                  title=f"{title}: mean +/- std across runs"))
        elif kind == "range":
            out.append(plots.spread(ds, outs, fig_dir / "range.png", dpi=dpi,
                                    title=f"{title}: max - min across runs"))
        elif kind == "psd":
            out.append(plots.psd(ds, outs, varied, fig_dir / "psd.png", dpi=dpi,
                                 title=f"{title}: power spectral densities",
                                 overlay_max=_OVERLAY_MAX, facet=facet))
        elif kind == "profiles":
            runs = _profile_runs(ds, spec, ok)
            out.append(plots.profiles(ds, runs, varied, fig_dir / "profiles.png", dpi=dpi,
                                      title=f"{title}: tendon profiles"))
        elif kind == "scatter":
            stats_shown = [s for s in STATISTICS if s != "peak_frequency"]
            auto = spec.plots == ("auto",)
            for p in varied:
                if auto and len({str(v) for v in ds[p].values}) < 3:
                    continue  # "auto": only parameters with 3 values or more
                safe = p.replace(".", "_")
                out.append(plots.scatter(ds, outs, p, stats_shown,
                                         fig_dir / f"scatter_{safe}.png", dpi=dpi,
                                         title=f"{title}: statistics against {p}"))
    return out


def _markdown(ds: Any, spec: CampaignSpec, figures: list[Path]) -> str:
    ok = ds["status"].values == "ok"
    n, n_ok = ds.sizes["run"], int(np.count_nonzero(ok))
    versions = json.loads(ds.attrs["versions"])
    lines = [f"# {spec.title}", ""]
    if spec.description:
        lines += [spec.description.strip(), ""]
    varied = ", ".join(
        [f"`{a.path}` in {list(a.values)}" for a in spec.grid]
        + [f"`{d.path}` ~ {d.kind}({d.a:g}, {d.b:g})" for d in spec.sampled]) or "nothing"
    lines += [
        f"* campaign `{spec.name}`, spec hash `{spec.hash}`, {n} runs ({n_ok} ok, "
        f"{n - n_ok} failed)",
        f"* preset `{'varied' if 'preset' in spec.varied else spec.preset}`, fixed "
        f"{json.dumps(spec.fixed) if spec.fixed else 'none'}",
        f"* sea state {json.dumps(spec.sea)}; wave seeds `{spec.wave_seeds}` from seed "
        f"{spec.seed}",
        f"* varied: {varied}"
        + (f"; {spec.count} {spec.method} point(s) per cell" if spec.sampled else
           (f"; {spec.count} replicate(s) per cell" if spec.count > 1 else "")),
        f"* {spec.duration:g} s per run from `{spec.start}`, loads "
        f"`{'varied' if 'tendon_loads' in spec.varied else spec.tendon_loads}`, "
        f"output every {spec.sample_dt:g} s; statistics after the {spec.ramp_duration:g} s "
        "wave ramp",
        f"* tlp-env {versions.get('tlp_env')}, numpy {versions.get('numpy')}, numba "
        f"{versions.get('numba')}; all numbers in `campaign.nc`",
        "",
    ]
    # summary across runs
    lines += ["## Statistics across runs", "",
              "Each cell: smallest / mean / largest over the successful runs.", "",
              "| output | unit | " + " | ".join(spec.table_statistics) + " |",
              "|---|---|" + "---|" * len(spec.table_statistics)]
    for name in spec.outputs:
        cells = []
        for stat in spec.table_statistics:
            v = ds[name].sel(statistic=stat).values[ok]
            cells.append("n/a" if v.size == 0 else
                         f"{_fmt(v.min())} / {_fmt(v.mean())} / {_fmt(v.max())}")
        unit = ds[name].attrs.get("units", "")
        lines.append(f"| {name} | {unit} | " + " | ".join(cells) + " |")
    lines.append("")
    # dependence
    dep = dependence_table(ds, spec)
    if dep:
        lines += ["## Dependence on the varied parameters", "",
                  "Linear regression over the successful runs: slope, two-sided p-value of "
                  "a zero slope, fitted change over the sampled range relative to the mean, "
                  "and the ratio of the largest to the smallest |value|.", "",
                  "| parameter | output | statistic | slope | p-value | change / mean | "
                  "max/min |", "|---|---|---|---|---|---|---|"]
        for r in dep:
            lines.append(f"| {r['parameter']} | {r['output']} | {r['statistic']} | "
                         f"{_fmt(r['slope'])} | {_fmt(r['p_value'])} | "
                         f"{_fmt(r['relative_change'])} | {_fmt(r['ratio'])} |")
        lines.append("")
    # run table
    shown = list(spec.plot_outputs)
    head = ["run", *spec.varied, "status"]
    head += [f"{o} {s}" for o in shown for s in ("mean", "std", "min", "max")]
    head += ["slack ep.", "min tension [MN]"]
    lines += ["## Runs", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i in range(n):
        row = [str(i)] + [_fmt(ds[p].values[i]) for p in spec.varied]
        row.append(str(ds["status"].values[i]))
        for o in shown:
            row += [_fmt(ds[o].sel(statistic=s).values[i]) for s in ("mean", "std", "min", "max")]
        row += [str(int(ds["slack_episodes"].values[i])),
                _fmt(float(ds["min_tension"].values[i]) / 1e6)]
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    failed = [(i, str(ds["reason"].values[i])) for i in range(n) if not ok[i]]
    if failed:
        lines += ["## Failed runs", ""]
        lines += [f"* run {i}: {reason}" for i, reason in failed]
        lines.append("")
    slack = int(np.count_nonzero(ds["slack_episodes"].values > 0))
    if slack:
        lines += [f"**Tendon slack:** {slack} of {n} runs lost tension somewhere along the "
                  f"tendon (smallest vertical tension "
                  f"{float(np.nanmin(ds['min_tension'].values)) / 1e6:.3g} MN).", ""]
    if figures:
        lines += ["## Figures", ""]
        for f in figures:
            lines += [f"![{f.stem}](figures/{f.name})", ""]
    return "\n".join(lines)


def write(ds: Any, spec: CampaignSpec, out_dir: Path, *, plots: bool = True,
          report: bool = True) -> tuple[list[Path], Path | None]:
    """Write the figures (``out_dir/figures``) and ``out_dir/report.md``.

    Returns
    -------
    figures : list of Path
    report : Path or None
    """
    out_dir = Path(out_dir)
    if plots:  # figures of an earlier pass (another plot set) would be stale
        for old in (out_dir / "figures").glob("*.png"):
            old.unlink()  # a link is removed, its target untouched
    figures = _figures(ds, spec, out_dir / "figures", choose_plots(spec, ds.sizes["run"])
                       ) if plots else []
    path = None
    if report:
        path = out_dir / "report.md"
        with atomic_write(path, "w", encoding="utf-8") as f:  # a link there is replaced
            f.write(_markdown(ds, spec, figures) + "\n")
    return figures, path
