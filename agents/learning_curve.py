"""The v1/v2 learning curve of ``tlp train``: validation returns of the references and the
figure ``learning_curve.png`` (validation return against timesteps, with passive and the
best classical controller on the same validation sea states)."""

from __future__ import annotations

import sys
from pathlib import Path

from .config import TrainConfig
from .sea_states import VALIDATION_SEED_START

__all__ = ["CURVE_FILE", "validation_references", "write_learning_curve"]

CURVE_FILE = "learning_curve.png"


def validation_references(config: TrainConfig, *, progress: bool = False) -> dict[str, float]:
    """Mean return of passive and of every deployable classical controller
    (:func:`agents.policy_sets.policy_set`) on the validation sea states of ``config``
    (the ``EvalCallback``'s episodes: seeds ``9_000_000 + k``, ``k < eval_episodes``);
    ``progress`` reports the episodes on stderr."""
    from .evaluate import compare
    from .metrics import summarise
    from .policy_sets import policy_set

    control_dt = float(config.env_kwargs.get("control_dt", 1.0))
    res = compare(policy_set(config.env_id, control_dt, oracle=False),
                  episodes=config.eval_episodes, seed=VALIDATION_SEED_START,
                  env_id=config.env_id, env_kwargs=config.env_kwargs, progress=progress,
                  label="tlp train: validation references")
    return {name: float(summarise(eps)["reward"]) for name, eps in res.items()}


def write_learning_curve(config: TrainConfig, out: Path, references: dict[str, float]
                         ) -> str | None:
    """Write ``learning_curve.png`` (None if matplotlib is missing: a note on stderr)."""
    try:
        from .plots import plot_learning_curve
    except ImportError:  # pragma: no cover - matplotlib comes with the rl extra's users
        print("tlp train: no learning curve (pip install matplotlib)", file=sys.stderr)
        return None
    lines = {"passive": references["passive"]} if "passive" in references else {}
    others = {k: v for k, v in references.items() if k != "passive"}
    if others:
        best = max(others, key=others.__getitem__)
        lines[f"best classical ({best})"] = others[best]
    what = f" + residual on {config.residual}" if config.residual else ""
    try:
        plot_learning_curve(out / "eval" / "evaluations.npz", lines, out / CURVE_FILE,
                            title=f"{config.algo}{what}, {config.env_id}: "
                                  f"{config.eval_episodes} validation sea states")
    except ImportError:  # pragma: no cover
        print("tlp train: no learning curve (pip install matplotlib)", file=sys.stderr)
        return None
    return CURVE_FILE
