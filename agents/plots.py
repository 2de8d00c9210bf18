"""Figures of the evaluations and trainings (matplotlib, Agg backend; imported when called).

* :func:`plot_distributions`: per policy, the distribution over all steps of ``|surge|``
  and of the top tension (violins with the median and the 1 / 99 % quantiles), one PNG
  each: ``offset_distribution.png``, ``tension_distribution.png``.
* :func:`plot_learning_curve`: the validation return of ``tlp train``'s evaluations
  (``eval/evaluations.npz``) against the timesteps, with horizontal lines for passive and
  the best classical controller on the same validation sea states:
  ``learning_curve.png``.
* :func:`plot_learning_curves`: several training runs (seeds) of one or more algorithms:
  per group of seeds the mean validation return with its 95 % t-interval over seeds
  (:mod:`agents.learning_curve`), each seed as a thin line, the references as lines.
* :func:`plot_scorecard`: the scorecard of ``tlp evaluate --json`` (:mod:`agents.scorecard`):
  per regime the normalised score of each policy with its 95 % interval, the paired
  difference from the best deployable controller and the cost against its limit.

``python -m agents.plots curves RUN_DIR [RUN_DIR ...] --out F.png`` and
``python -m agents.plots scorecard CARD.json --out F.png`` make the last two
(:mod:`agents.plots_cli`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tlp_env.base.files import atomic_path

__all__ = ["OFFSET_PNG", "TENSION_PNG", "plot_distributions", "plot_learning_curve",
           "plot_learning_curves", "plot_scorecard"]

OFFSET_PNG = "offset_distribution.png"
TENSION_PNG = "tension_distribution.png"


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _violins(ax: Any, data: Sequence[np.ndarray], names: Sequence[str]) -> None:
    pos = np.arange(1, len(data) + 1)
    ax.violinplot([d if d.size else np.zeros(1) for d in data], positions=pos,
                  showextrema=False, showmedians=True)
    for p, d in zip(pos, data, strict=True):
        if d.size:
            lo, hi = np.quantile(d, [0.01, 0.99])
            ax.plot([p, p], [lo, hi], color="0.3", lw=0.8)
            ax.plot(p, d.max(), marker="_", color="C3", ms=12)
    ax.set_xticks(pos, names, rotation=20, ha="right")
    ax.grid(axis="y", alpha=0.3)


def plot_distributions(samples: Mapping[str, Sequence[tuple[np.ndarray, np.ndarray]]],
                       out_dir: str | os.PathLike[str], *, watch_circle: float | None = None,
                       tension_still: float | None = None, title: str = "",
                       labels: Mapping[str, str] | None = None) -> list[Path]:
    """Write the two distribution figures to ``out_dir`` (created) and return their paths.

    :param samples: policy -> per-episode ``(|surge| [m], T_top [N])`` arrays
        (:func:`agents.evaluate.compare`'s ``samples``).
    :param watch_circle: drawn as a line on the offset figure [m].
    :param tension_still: the still-water top tension, drawn on the tension figure [N].
    :param title: a line above both figures (e.g. the env id and the seeds).
    :param labels: names shown instead of the policy names.
    """
    plt = _pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    labels = labels or {}
    names = [labels.get(n, n) for n in samples]
    paths = []
    for k, (fname, ylabel, scale, ref, ref_label) in enumerate((
            (OFFSET_PNG, "|surge| [m]", 1.0, watch_circle, "watch circle"),
            (TENSION_PNG, "top tension [MN]", 1e-6,
             None if tension_still is None else tension_still * 1e-6, "still water T0"))):
        data = [np.concatenate([ep[k] for ep in eps]) * scale if eps else np.zeros(0)
                for eps in samples.values()]
        fig, ax = plt.subplots(figsize=(max(5.0, 1.2 * len(data) + 2.0), 4.0))
        _violins(ax, data, names)
        if ref is not None:
            ax.axhline(ref, color="C1", ls="--", lw=1.0, label=ref_label)
            ax.legend(loc="upper right", fontsize=8)
        ax.set_ylabel(ylabel)
        ax.set_title((title + "\n" if title else "") + "all control steps: median, 1-99 %, max",
                     fontsize=9)
        fig.tight_layout()
        path = out / fname
        with atomic_path(path, suffix=".png") as tmp:  # the one writer (tlp_env.base.files)
            fig.savefig(tmp, dpi=110, format="png")
        plt.close(fig)
        paths.append(path)
    return paths


def plot_learning_curve(evaluations: str | os.PathLike[str] | None,
                        references: Mapping[str, float], path: str | os.PathLike[str], *,
                        title: str = "") -> Path:
    """Write the learning curve: mean validation return against the timesteps, with a
    horizontal line per reference (e.g. ``{"passive": ..., "best classical (lqg)": ...}``),
    and below it the agent's mean return minus the best reference's on the same sea states
    (the differences that matter are a few per episode, invisible on the scale of the
    spread between sea states).

    :param evaluations: the ``EvalCallback``'s ``evaluations.npz`` (None or missing: the
        references only).
    """
    plt = _pyplot()
    fig, (ax, ax_d) = plt.subplots(2, 1, figsize=(7.0, 5.6), sharex=True,
                                   gridspec_kw={"height_ratios": (3, 2)})
    best = max(references.items(), key=lambda kv: kv[1]) if references else None
    steps = mean = None
    if evaluations is not None and Path(evaluations).is_file():
        with np.load(evaluations) as data:
            steps, returns = data["timesteps"], np.asarray(data["results"], dtype=float)
        if steps.size:
            mean = returns.mean(axis=1)
            n = returns.shape[1]
            ax.plot(steps, mean, marker="o", ms=3, color="C0",
                    label=f"agent (validation, mean of {n})")
    for k, (name, value) in enumerate(references.items()):
        ax.axhline(value, color=f"C{k + 1}", ls="--", lw=1.2, label=f"{name}: {value:.1f}")
    ax.set_ylabel("return per validation episode")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    if best is not None:
        k_best = list(references).index(best[0]) + 1
        ax_d.axhline(0.0, color=f"C{k_best}", ls="--", lw=1.2, label=best[0])
        if mean is not None:
            ax_d.plot(steps, mean - best[1], marker="o", ms=3, color="C0",
                      label=f"agent - {best[0]}")
        ax_d.legend(fontsize=8, loc="lower right")
    ax_d.set_ylabel("return - best reference")
    ax_d.set_xlabel("timesteps")
    ax_d.grid(alpha=0.3)
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return _save(plt, fig, path)


def _save(plt: Any, fig: Any, path: str | os.PathLike[str]) -> Path:
    """Write ``fig`` as a PNG at ``path`` through :func:`tlp_env.base.files.atomic_path`."""
    out = Path(path)
    try:
        with atomic_path(out, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=110, format="png")
    finally:
        plt.close(fig)
    return out


# ---------------------------------------------------------------------------- seeds
def plot_learning_curves(run_dirs: Sequence[str | os.PathLike[str]],
                         references: Mapping[str, float] | None,
                         out: str | os.PathLike[str], *, title: str = "") -> Path:
    """Write the learning curves of several training runs (seeds) to ``out`` (a PNG).

    Runs are grouped by ``(algo, residual, lagrangian)``
    (:func:`agents.learning_curve.curve_groups`); per group: the mean over seeds of the
    mean validation return per episode against the environment steps, its 95 % Student-t
    interval over seeds as a band (none with one seed: the legend says so) and every seed
    as a thin line. The references are horizontal lines; below, each group's mean (and
    band) minus the best reference other than passive (the differences that matter are a
    few per episode, invisible on the scale of the spread between sea states).

    :param run_dirs: run directories of ``tlp train`` (``run.json``,
        ``eval/evaluations.npz``), all validated on the same episodes.
    :param references: name -> mean return per validation episode (e.g. passive,
        baseline, damping, lqg on the same sea states); None: the runs'
        ``validation_references`` if they all have them, else no lines.
    :param out: the PNG to write (nothing else is written).
    :param title: a line above the figure (default: the env id and validation seeds).
    :raises ValueError: one line: a run that cannot be read, runs on different validation
        episodes, a seed twice in a group (:func:`agents.learning_curve.curve_groups`).
    """
    from .learning_curve import curve_groups, read_run, run_references

    runs = [read_run(d) for d in run_dirs]
    groups = curve_groups(runs)
    refs = dict(references) if references is not None else run_references(runs) or {}
    first = runs[0]
    lo, hi = first.validation_seeds
    title = title or (f"{first.env_id}: {first.episodes} validation sea states (seeds "
                      f"{lo:_}-{hi:_})\nband: 95 % Student-t interval of the mean over "
                      "seeds; thin lines: each seed")
    plt = _pyplot()
    return _save(plt, curves_figure(plt, groups, refs, title), out)


def curves_figure(plt: Any, groups: Sequence[Any], references: Mapping[str, float],
                  title: str) -> Any:
    """The figure of :func:`plot_learning_curves` (returned open, for tests to read)."""
    others = {k: v for k, v in references.items() if k != "passive"}
    best = max(others.items(), key=lambda kv: kv[1]) if others else None
    rows = 2 if best is not None else 1
    fig, axes = plt.subplots(rows, 1, figsize=(7.5, 3.4 + 2.4 * rows), sharex=True,
                             squeeze=False, gridspec_kw={"height_ratios": (3, 2)[:rows]})
    ax = axes[0, 0]
    for k, group in enumerate(groups):
        color = f"C{k}"
        for run in group.runs:
            ax.plot(run.timesteps, run.mean, color=color, lw=0.6, alpha=0.45)
        ax.plot(group.timesteps, group.mean, color=color, lw=2.0, marker="o", ms=3,
                label=group.label)
        if group.low is not None:
            ax.fill_between(group.timesteps, group.low, group.high, color=color, alpha=0.2,
                            lw=0)
    for j, (name, value) in enumerate(references.items()):
        ax.axhline(value, color=f"C{len(groups) + j}", ls="--", lw=1.1,
                   label=f"{name}: {value:.1f}")
    ax.set_ylabel("mean return per validation episode")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(title, fontsize=8)
    if best is not None:
        ax_d = axes[1, 0]
        k_best = len(groups) + list(references).index(best[0])
        ax_d.axhline(0.0, color=f"C{k_best}", ls="--", lw=1.1, label=best[0])
        for k, group in enumerate(groups):
            ax_d.plot(group.timesteps, group.mean - best[1], color=f"C{k}", lw=2.0,
                      marker="o", ms=3, label=f"{group.name} - {best[0]}")
            if group.low is not None:
                ax_d.fill_between(group.timesteps, group.low - best[1], group.high - best[1],
                                  color=f"C{k}", alpha=0.2, lw=0)
        ax_d.set_ylabel(f"return - {best[0]}")
        ax_d.grid(alpha=0.3)
        ax_d.legend(fontsize=7, loc="lower right")
    axes[-1, 0].set_xlabel("environment steps")
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------- scorecard
def read_card(card: str | os.PathLike[str] | Mapping[str, Any]
              ) -> tuple[dict[str, Any], dict[str, Any]]:
    """The scorecard and the metadata of ``tlp evaluate --json``'s file (or of its dict).

    :raises ValueError: one line naming the file: unreadable, not JSON, no ``scorecard``
        with ``policies``, a policy without its ``all`` score.
    """
    import json

    where = "the scorecard"
    if isinstance(card, Mapping):
        data: Any = card
    else:
        where = repr(str(card))
        try:
            data = json.loads(Path(card).read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ValueError(f"{where} cannot be read: {exc}") from None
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
    """Write the scorecard as a figure to ``out`` (a PNG).

    Top: per regime (then all episodes, then the site-weighted score) the normalised score
    of every policy (passive 0, the top reference 1, both drawn as lines) with its paired
    stratified bootstrap 95 % interval as error bars, on a symlog axis (linear in [-1, 1],
    logarithmic beyond: a controller that chatters scores -50 where the others lie in
    [0, 1]). Below left: the paired difference of the mean return per episode from the
    best deployable controller, with its interval; below right: the mean cost per episode
    [s] with its interval, the limit as a line, and the episodes over it.

    :param card: ``tlp evaluate --json``'s file (``{policies, scorecard, metadata}``) or
        that dict.
    :param out: the PNG to write (nothing else is written).
    :raises ValueError: one line: the file cannot be read or holds no scorecard.
    """
    sc, meta = read_card(card)
    plt = _pyplot()
    return _save(plt, scorecard_figure(plt, sc, meta), out)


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
    ticks = [f"{g}\n(n={counts[g]})" if g in counts else
             (f"all\n(n={n_all})" if g == "all" and n_all else
              "site-\nweighted" if g == "site" else g) for g in columns]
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
    ax.set_xticks(range(len(columns)), ticks, fontsize=8)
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
            limit = cost.get("limit") if cost.get("limit") is not None else limit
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


if __name__ == "__main__":  # pragma: no cover - python -m agents.plots
    from agents.plots_cli import main

    raise SystemExit(main())
