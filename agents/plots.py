"""Figures of the evaluations and trainings (matplotlib, Agg backend; imported when called).

* :func:`plot_distributions`: per policy, the distribution over all steps of ``|surge|``
  and of the top tension (violins with the median and the 1 / 99 % quantiles), one PNG
  each: ``offset_distribution.png``, ``tension_distribution.png``.
* :func:`plot_learning_curve`: the validation return of ``tlp train``'s evaluations
  (``eval/evaluations.npz``) against the timesteps, with horizontal lines for passive and
  the best classical controller on the same validation sea states:
  ``learning_curve.png``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tlp_env.base.files import atomic_path

__all__ = ["OFFSET_PNG", "TENSION_PNG", "plot_distributions", "plot_learning_curve"]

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
    out = Path(path)
    with atomic_path(out, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return out
