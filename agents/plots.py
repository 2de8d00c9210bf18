"""Figures of the evaluations and trainings (matplotlib on Agg, imported when called; each
PNG written by :func:`agents.figure_io.save_png`). ``docs/agents.md`` shows each figure.

* :func:`plot_distributions`: per policy the ``|surge|`` and top-tension distributions over
  all steps (``tlp evaluate --plots``: ``offset_distribution.png``, ``tension_distribution.png``);
* :func:`plot_learning_curve`, :func:`write_learning_curve`: ``tlp train``'s
  ``learning_curve.png`` (one run against passive and the best classical controller);
* :func:`plot_learning_curves`: several runs (seeds) with the band over seeds
  (:mod:`agents.learning_curve`);
* :func:`plot_scorecard` (:mod:`agents.scorecard_figure`): ``tlp evaluate --json``'s scorecard.

:func:`main` is ``python -m agents.plots {curves,scorecard} ... --out F.png [--force]``:
every input and ``--out`` are checked before the work; a mistake is one line
``python -m agents.plots: error: ...`` and status 2; only ``--out`` is written (an
existing one refused without ``--force``).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

import numpy as np

from tlp_env.base.files import refuse_input_as_output
from tlp_env.base.paths import check_output_file

from .figure_io import pyplot, save_png
from .learning_curve import (
    CURVE_FILE,
    EVALUATIONS,
    RUN_FILE,
    RunCurve,
    curve_groups,
    read_references,
    read_run,
    reference_returns,
    run_references,
)
from .scorecard_figure import plot_scorecard, read_card, scorecard_figure

if TYPE_CHECKING:
    from .config import TrainConfig

__all__ = ["OFFSET_PNG", "TENSION_PNG", "curves_figure", "main", "plot_distributions",
           "plot_learning_curve", "plot_learning_curves", "plot_scorecard", "read_card",
           "scorecard_figure", "write_learning_curve"]

OFFSET_PNG = "offset_distribution.png"
TENSION_PNG = "tension_distribution.png"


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
    """Write the two distribution figures to ``out_dir`` (created) and return their paths:
    per policy a violin with its median, the 1-99 % quantiles as a line and the maximum.

    :param samples: policy -> per-episode ``(|surge| [m], T_top [N])`` arrays
        (:func:`agents.evaluate.compare`'s ``samples``).
    :param watch_circle: drawn as a line on the offset figure [m].
    :param tension_still: the still-water top tension, drawn on the tension figure [N].
    :param title: a line above both figures (e.g. the env id and the seeds).
    :param labels: names shown instead of the policy names.
    """
    plt = pyplot()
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
        paths.append(save_png(plt, fig, out / fname))
    return paths


def _best_classical(references: Mapping[str, float]) -> str | None:
    """The highest reference other than passive (the first of a tie), or None."""
    return max((k for k in references if k != "passive"), key=references.__getitem__,
               default=None)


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
    plt = pyplot()
    fig, (ax, ax_d) = plt.subplots(2, 1, figsize=(7.0, 5.6), sharex=True,
                                   gridspec_kw={"height_ratios": (3, 2)})
    best = max(references, key=references.__getitem__, default=None)
    steps = mean = None
    if evaluations is not None and Path(evaluations).is_file():
        with np.load(evaluations) as data:
            steps, returns = data["timesteps"], np.asarray(data["results"], dtype=float)
        if steps.size:
            mean = returns.mean(axis=1)
            ax.plot(steps, mean, marker="o", ms=3, color="C0",
                    label=f"agent (validation, mean of {returns.shape[1]})")
    for k, (name, value) in enumerate(references.items()):
        ax.axhline(value, color=f"C{k + 1}", ls="--", lw=1.2, label=f"{name}: {value:.1f}")
    ax.set_ylabel("return per validation episode")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    if best is not None:
        k_best = list(references).index(best) + 1
        ax_d.axhline(0.0, color=f"C{k_best}", ls="--", lw=1.2, label=best)
        if mean is not None:
            ax_d.plot(steps, mean - references[best], marker="o", ms=3, color="C0",
                      label=f"agent - {best}")
        ax_d.legend(fontsize=8, loc="lower right")
    ax_d.set_ylabel("return - best reference")
    ax_d.set_xlabel("timesteps")
    ax_d.grid(alpha=0.3)
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return save_png(plt, fig, path)


# ---------------------------------------------------------------------------- seeds
def plot_learning_curves(run_dirs: Sequence[str | os.PathLike[str] | RunCurve],
                         references: Mapping[str, float] | None,
                         out: str | os.PathLike[str], *, title: str = "") -> Path:
    """Write the learning curves of several training runs (seeds) to ``out`` (a PNG): per
    group of :func:`agents.learning_curve.curve_groups` its mean, band and seeds, the
    references as lines; below, the groups minus the best reference other than passive
    (``docs/agents.md``, v1 "Training", "Several training seeds").

    :param run_dirs: run directories of ``tlp train`` (``run.json``,
        ``eval/evaluations.npz``) or their :func:`~agents.learning_curve.read_run`, all
        validated on the same episodes.
    :param references: name -> mean return per validation episode (e.g. passive,
        baseline, damping, lqg on the same sea states); None: the runs'
        ``validation_references`` if they all have them, else no lines.
    :param out: the PNG to write (nothing else is written).
    :param title: a line above the figure (default: the env id and validation seeds).
    :raises ValueError: one line: a run that cannot be read, runs on different validation
        episodes, a seed twice in a group (:func:`agents.learning_curve.curve_groups`).
    """
    runs = [d if isinstance(d, RunCurve) else read_run(d) for d in run_dirs]
    groups = curve_groups(runs)
    refs = dict(references) if references is not None else run_references(runs) or {}
    first = runs[0]
    lo, hi = first.validation_seeds
    title = title or (f"{first.env_id}: {first.episodes} validation sea states (seeds "
                      f"{lo:_}-{hi:_})\nband: 95 % Student-t interval of the mean over "
                      "seeds; thin lines: each seed")
    plt = pyplot()
    return save_png(plt, curves_figure(plt, groups, refs, title), out)


def curves_figure(plt: Any, groups: Sequence[Any], references: Mapping[str, float],
                  title: str) -> Any:
    """The figure of :func:`plot_learning_curves` (returned open, for tests to read)."""
    best = _best_classical(references)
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
        ax_d, gap = axes[1, 0], references[best]
        k_best = len(groups) + list(references).index(best)
        ax_d.axhline(0.0, color=f"C{k_best}", ls="--", lw=1.1, label=best)
        for k, group in enumerate(groups):
            ax_d.plot(group.timesteps, group.mean - gap, color=f"C{k}", lw=2.0,
                      marker="o", ms=3, label=f"{group.name} - {best}")
            if group.low is not None:
                ax_d.fill_between(group.timesteps, group.low - gap, group.high - gap,
                                  color=f"C{k}", alpha=0.2, lw=0)
        ax_d.set_ylabel(f"return - {best}")
        ax_d.grid(alpha=0.3)
        ax_d.legend(fontsize=7, loc="lower right")
    axes[-1, 0].set_xlabel("agent steps (tlp train's timesteps: control steps, or "
                           "decisions with residual_hold)")
    fig.tight_layout()
    return fig


def write_learning_curve(config: TrainConfig, out: Path, references: dict[str, float]
                         ) -> str | None:
    """Write ``learning_curve.png`` in the run directory ``out`` from its
    ``eval/evaluations.npz`` and return its name (None if matplotlib is missing: a note on
    stderr). ``references``: name -> mean return per validation episode; passive and the
    best other one are drawn."""
    lines = {"passive": references["passive"]} if "passive" in references else {}
    best = _best_classical(references)
    if best is not None:
        lines[f"best classical ({best})"] = references[best]
    what = f" + residual on {config.residual}" if config.residual else ""
    try:
        plot_learning_curve(out / EVALUATIONS, lines, out / CURVE_FILE,
                            title=f"{config.algo}{what}, {config.env_id}: "
                                  f"{config.eval_episodes} validation sea states")
    except ImportError:  # pragma: no cover
        print("tlp train: no learning curve (pip install matplotlib)", file=sys.stderr)
        return None
    return CURVE_FILE


# ---------------------------------------------------------------------------- command
PROG = "python -m agents.plots"


class _Parser(argparse.ArgumentParser):
    """An argument parser whose mistakes are a ``ValueError``: one line and status 2 in
    :func:`main`, like the other bad inputs (``tlp_env.cli.errors.UsageError`` is the
    layer above ``agents``: not importable here)."""

    def error(self, message: str) -> NoReturn:
        raise ValueError(message)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description="Figures of agents' trainings and evaluations.")
    sub = p.add_subparsers(dest="figure", required=True, metavar="{curves,scorecard}")
    c = sub.add_parser(
        "curves", help="learning curves of several training runs (seeds)",
        description="Mean validation return per episode against environment steps of "
                    "tlp train runs, grouped by (algo, residual, lagrangian): per group the "
                    "mean over seeds with its 95 % Student-t interval over seeds (no band "
                    "with one seed), each seed as a thin line; the references (passive and "
                    "the tuned controllers on the same validation episodes) as lines. "
                    "References: --references FILE, else those in the runs' run.json, "
                    "else computed (minutes; progress on stderr).")
    c.add_argument("runs", nargs="+", metavar="RUN_DIR", help="run directories of tlp train")
    c.add_argument("--out", required=True, metavar="FILE.png", help="the figure to write")
    how = c.add_mutually_exclusive_group()
    how.add_argument("--references", metavar="FILE",
                     help="JSON {name: mean return per validation episode} (or a run.json)")
    how.add_argument("--compute-references", action="store_true",
                     help="evaluate passive and the tuned controllers on the runs' "
                          "validation episodes now (ignores those in run.json)")
    how.add_argument("--no-references", action="store_true", help="draw no reference lines")
    c.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes for --compute-references (default: all cores)")
    c.add_argument("--title", default="", help="a line above the figure")
    c.add_argument("--force", action="store_true", help="overwrite an existing --out")
    s = sub.add_parser(
        "scorecard", help="the scorecard of tlp evaluate --json as a figure",
        description="Per regime, all episodes and site-weighted: the normalised score "
                    "(passive 0, top reference 1) of each policy with its paired stratified "
                    "bootstrap 95 % interval; the paired difference from the best deployable "
                    "controller; the cost against its limit.")
    s.add_argument("card", metavar="CARD.json", help="the file of tlp evaluate --json")
    s.add_argument("--out", required=True, metavar="FILE.png", help="the figure to write")
    s.add_argument("--force", action="store_true", help="overwrite an existing --out")
    return p


def _check_out(out: str, force: bool, inputs: dict[str, str]) -> Path:
    """--out: a .png that can be written, not an input, not existing without --force."""
    if Path(out).suffix.lower() != ".png":
        raise ValueError(f"--out {out!r} must name a .png file")
    path = check_output_file(out, "--out", force=force)
    refuse_input_as_output(path, inputs)
    if importlib.util.find_spec("matplotlib") is None:
        raise ValueError("the figures need matplotlib: pip install 'tlp-env[viz]'")
    return path


def _curves(args: argparse.Namespace) -> None:
    runs = [read_run(d) for d in args.runs]  # every run read and checked before the work
    groups = curve_groups(runs)
    inputs = {f"{r.path / name}": str(r.path / name) for r in runs
              for name in (RUN_FILE, EVALUATIONS)}
    if args.references:
        inputs["--references"] = args.references
    out = _check_out(args.out, args.force, inputs)
    references = None
    if args.no_references:
        references = {}
    elif args.references:
        references = read_references(args.references)
    elif args.compute_references or any(r.references is None for r in runs):
        from tlp_env.campaign.backends import check_worker_count, default_workers

        check_worker_count("--workers", args.workers)
        first = runs[0]
        print(f"{PROG}: evaluating passive and the controllers on the {first.episodes} "
              f"validation episodes of {first.env_id}", file=sys.stderr, flush=True)
        references = reference_returns(first.env_id, first.env_kwargs, first.episodes,
                                       progress=True, workers=args.workers or
                                       default_workers(), label=f"{PROG} curves")
    plot_learning_curves(runs, references, out, title=args.title)
    for g in groups:
        band = ("" if g.low is None else
                f" (95 % t-interval {g.low[-1]:.1f} .. {g.high[-1]:.1f})")
        print(f"  {g.name}: {len(g.runs)} seed(s) {[r.seed for r in g.runs]}, at "
              f"{g.timesteps[-1]:,.0f} steps mean {g.mean[-1]:.1f}{band}")
    print(f"wrote {out}")


def _scorecard(args: argparse.Namespace) -> None:
    card = read_card(args.card)  # checked before --out is touched
    out = _check_out(args.out, args.force, {"CARD.json": args.card})
    plot_scorecard({"scorecard": card[0], "metadata": card[1]}, out)
    print(f"wrote {out}")


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``python -m agents.plots``; 0 on success, 2 for a mistake (one line on stderr),
    4 if the figure could not be written."""
    from tlp_env.base.files import WriteError

    try:
        args = _parser().parse_args(argv)
        (_curves if args.figure == "curves" else _scorecard)(args)
    except WriteError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 4
    except ValueError as exc:
        print(f"{PROG}: error: {str(exc).strip().splitlines()[0]}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover - python -m agents.plots
    raise SystemExit(main())
