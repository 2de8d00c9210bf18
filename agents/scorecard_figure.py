"""The scorecard of ``tlp evaluate --json`` (:mod:`agents.scorecard`) as a figure:
:func:`plot_scorecard` (``python -m agents.plots scorecard``, ``tlp evaluate --figure``)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .figure_io import pyplot, read_json, save_png

__all__ = ["plot_scorecard", "read_card", "scorecard_figure"]


def read_card(card: str | os.PathLike[str] | Mapping[str, Any]
              ) -> tuple[dict[str, Any], dict[str, Any]]:
    """The scorecard and the metadata of ``tlp evaluate --json``'s file (or of its dict).

    :raises ValueError: one line naming the file: unreadable, not JSON, no ``scorecard``
        with ``policies``, a policy without its ``all`` score.
    """
    where = "the scorecard"
    if isinstance(card, Mapping):
        data: Any = card
    else:
        where = repr(str(card))
        data = read_json(card, where)
    sc = data.get("scorecard") if isinstance(data, Mapping) else None
    policies = sc.get("policies") if isinstance(sc, Mapping) else None
    if not isinstance(policies, Mapping) or not policies:
        raise ValueError(f"{where} has no scorecard with policies (the JSON of tlp evaluate "
                         "--json on v1 or v2)")
    for name, entry in policies.items():
        if not isinstance(entry, Mapping) or not isinstance(entry.get("all"), Mapping) \
                or "mean" not in entry["all"]:
            raise ValueError(f"{where}: policy {name!r} has no score over all episodes")
    meta = data.get("metadata")
    return dict(sc), dict(meta) if isinstance(meta, Mapping) else {}


def plot_scorecard(card: str | os.PathLike[str] | Mapping[str, Any],
                   out: str | os.PathLike[str]) -> Path:
    """Write the scorecard as a figure to ``out`` (a PNG): per regime, all episodes and
    site-weighted, each policy's normalised score with its interval (symlog axis); below,
    the paired difference from the best deployable controller [return per episode] and
    the cost [s per episode] against its limit (``docs/agents.md``, "Evaluation", "The
    scorecard as a figure").

    :param card: ``tlp evaluate --json``'s file (``{policies, scorecard, metadata}``) or
        that dict.
    :param out: the PNG to write (nothing else is written).
    :raises ValueError: one line: the file cannot be read or holds no scorecard.
    """
    sc, meta = read_card(card)
    plt = pyplot()
    return save_png(plt, scorecard_figure(plt, sc, meta), out)


def _errorbar(ax: Any, x: float, entry: Mapping[str, Any] | None, **kw: Any) -> bool:
    """One point with its interval (nothing if the value is undefined); drawn or not."""
    if not isinstance(entry, Mapping) or entry.get("mean") is None:
        return False
    mean, ci = float(entry["mean"]), entry.get("ci")
    yerr = None
    if isinstance(ci, (list, tuple)) and len(ci) == 2 and None not in ci:
        yerr = [[max(mean - float(ci[0]), 0.0)], [max(float(ci[1]) - mean, 0.0)]]
    ax.errorbar([x], [mean], yerr=yerr, capsize=2.5, lw=1.0, ms=4.5, **kw)
    return True


def scorecard_figure(plt: Any, sc: Mapping[str, Any], meta: Mapping[str, Any]) -> Any:
    """The figure of :func:`plot_scorecard` (returned open, for tests to read)."""
    policies: Mapping[str, Any] = sc["policies"]
    names = list(policies)
    hidden = set(meta.get("not_deployable") or ())
    label = {n: n + (" (not deployable)" if n in hidden else "") for n in names}
    counts = dict(sc.get("regimes") or {})
    columns = [*counts, "all"] + (["site"] if any("site" in e for e in policies.values())
                                  else [])
    n_all = next((e["all"].get("n") for e in policies.values() if e["all"].get("n")), None)
    ticks = {"all": f"all\n(n={n_all})" if n_all else "all", "site": "site-\nweighted",
             **{g: f"{g}\n(n={n})" for g, n in counts.items()}}  # a regime's name first
    fig = plt.figure(figsize=(max(9.0, 1.3 * len(columns) + 2.5), 8.0))
    grid = fig.add_gridspec(2, 2, height_ratios=(3, 2))
    ax = fig.add_subplot(grid[0, :])
    width = 0.8 / max(len(names), 1)
    style = {n: {"color": f"C{j}", "fmt": "D" if n in hidden else "o",
                 "mfc": "none" if n in hidden else f"C{j}"} for j, n in enumerate(names)}
    for j, name in enumerate(names):
        drawn = False
        for i, g in enumerate(columns):
            x = i + (j - (len(names) - 1) / 2) * width
            drawn |= _errorbar(ax, x, policies[name].get(g),
                               label=None if drawn else label[name], **style[name])
    ax.axhline(0.0, color="0.35", lw=0.9, ls="--")
    ax.axhline(1.0, color="0.1", lw=0.9, ls=":")
    ax.set_yscale("symlog", linthresh=1.0)
    from matplotlib.ticker import FuncFormatter

    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ends = [float(v) for e in policies.values() for g in columns
            if isinstance(e.get(g), Mapping)
            for v in (e[g].get("mean"), *(e[g].get("ci") or ())) if v is not None]
    ax.set_ylim(1.3 * min(min(ends, default=0.0), -1.0) - 0.5,
                10.0 * max(max(ends, default=1.0), 1.0))  # room above 1 for the legend
    ax.set_xticks(range(len(columns)), [ticks[g] for g in columns], fontsize=8)
    for i in range(1, len(columns)):
        ax.axvline(i - 0.5, color="0.85", lw=0.6)
    ax.set_xlim(-0.5, len(columns) - 0.5)
    ax.set_ylabel("normalised score (symlog: linear in [-1, 1])", fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", ncol=len(names))
    conf = float(sc.get("confidence") or 0.95)
    top = sc.get("top") or "the top reference"
    seeds = list(meta.get("seeds") or ())
    where = (f"{meta.get('env_id', '')}: {len(seeds)} episodes, seeds {seeds[0]}..{seeds[-1]}"
             if seeds else str(meta.get("env_id", "")))
    ax.set_title(f"{where} (commit {meta.get('commit', 'unknown')})\nscore: passive 0 (dashed),"
                 f" {top} 1 (dotted); {conf:.0%} paired stratified bootstrap intervals "
                 f"({sc.get('n_bootstrap', '?')} replicates)", fontsize=8)
    baseline = sc.get("baseline")
    ax_d = fig.add_subplot(grid[1, 0])
    ax_c = fig.add_subplot(grid[1, 1])
    limit = None
    for j, name in enumerate(names):
        entry = policies[name]
        diff = entry.get("difference")
        if _errorbar(ax_d, j, diff, **style[name]):
            ax_d.annotate(f"{diff['mean']:+.1f}", (j, diff["mean"]), textcoords="offset points",
                          xytext=(5, 3), fontsize=7)
        cost = entry.get("cost")
        if _errorbar(ax_c, j, cost, **style[name]):
            limit = limit if cost.get("limit") is None else cost["limit"]
            over = cost.get("episodes_over_limit")
            if over is not None and entry["all"].get("n"):
                ax_c.annotate(f"{over}/{entry['all']['n']} over", (j, cost["mean"]),
                              textcoords="offset points", xytext=(5, 3), fontsize=7)
    ax_d.axhline(0.0, color="0.35", lw=0.9, ls="--")
    ax_d.set_ylabel(f"return - {baseline or 'baseline'} [per episode]", fontsize=8)
    ax_d.set_title(f"paired difference from the best deployable controller ({baseline})",
                   fontsize=8)
    if limit is not None:
        ax_c.axhline(float(limit), color="C3", lw=1.0, ls="--",
                     label=f"limit {float(limit):g} s per episode")
        ax_c.legend(fontsize=7, loc="upper right")
    ax_c.set_ylim(bottom=0.0)
    ax_c.set_ylabel("cost [s per episode]", fontsize=8)
    ax_c.set_title("cost (v2: time outside the watch circle) against its limit", fontsize=8)
    for a in (ax_d, ax_c):
        a.set_xticks(range(len(names)), [label[n].replace(" (", "\n(") for n in names],
                     fontsize=7)
        a.set_xlim(-0.6, len(names) - 0.4)
        a.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return fig
