"""Learning curves of ``tlp train`` runs, the data of :func:`agents.plots.plot_learning_curves`
(``docs/agents.md``, v1 "Training", "Several training seeds").

A run directory holds ``run.json`` (``config``, ``validation_seeds``, on v1/v2
``validation_references``) and ``eval/evaluations.npz`` (SB3's ``EvalCallback``:
``timesteps`` [environment steps], ``results`` the return of every validation episode at
every evaluation). Runs are grouped by ``(algo, residual, lagrangian)``; a group's band is
the 95 % Student-t interval of the mean over its seeds, ``mean +/- t_{0.975, n-1} s /
sqrt(n)`` (``s`` of the per-seed mean returns, ddof 1; no band with one seed).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from tlp_env.base.validation import check_real

from .constants import VALIDATION_SEED_START
from .figure_io import read_json

if TYPE_CHECKING:
    from .config import TrainConfig

__all__ = ["BAND_CONFIDENCE", "CURVE_FILE", "CurveGroup", "RunCurve", "curve_groups",
           "read_references", "read_run", "reference_returns", "run_references",
           "seed_band", "validation_references"]

CURVE_FILE = "learning_curve.png"
BAND_CONFIDENCE = 0.95
"""Level of the band over training seeds."""
RUN_FILE = "run.json"
EVALUATIONS = Path("eval") / "evaluations.npz"


# ---------------------------------------------------------------------------- references
def reference_returns(env_id: str, env_kwargs: Mapping[str, Any], episodes: int, *,
                      progress: bool = False, workers: int = 1,
                      label: str = "validation references") -> dict[str, float]:
    """Mean return per episode of passive and of every deployable classical controller
    (:func:`agents.policy_sets.policy_set`) on the validation sea states of training (the
    ``EvalCallback``'s episodes: seeds ``9_000_000 + k``, ``k < episodes``); ``progress``
    reports the episodes on stderr."""
    from .evaluate import compare
    from .metrics import summarise
    from .policy_sets import policy_set

    control_dt = float(env_kwargs.get("control_dt", 1.0))
    res = compare(policy_set(env_id, control_dt, oracle=False), episodes=episodes,
                  seed=VALIDATION_SEED_START, env_id=env_id, env_kwargs=dict(env_kwargs),
                  progress=progress, label=label, workers=workers)
    return {name: float(summarise(eps)["reward"]) for name, eps in res.items()}


def validation_references(config: TrainConfig, *, progress: bool = False) -> dict[str, float]:
    """:func:`reference_returns` on the validation sea states of ``config``
    (``config.eval_episodes`` of them)."""
    return reference_returns(config.env_id, config.env_kwargs, config.eval_episodes,
                             progress=progress, label="tlp train: validation references")


# ---------------------------------------------------------------------------- runs
@dataclass(frozen=True)
class RunCurve:
    """The validation history of one ``tlp train`` run.

    :param path: the run directory.
    :param group: ``(algo, residual, lagrangian)`` of its config (residual None: none).
    :param seed: the training seed (``config.seed``).
    :param env_id: the env id it was trained and validated on.
    :param env_kwargs: the env keyword arguments (``config.env_kwargs``).
    :param validation_seeds: first and last seed of the validation sea states.
    :param timesteps: environment steps at each evaluation, shape ``(k,)``.
    :param returns: return of each validation episode at each evaluation, ``(k, episodes)``.
    :param references: ``run.json``'s ``validation_references`` (name -> mean return per
        episode on the same validation sea states), None if it has none.
    """

    path: Path
    group: tuple[str, str | None, bool]
    seed: int
    env_id: str
    env_kwargs: dict[str, Any]
    validation_seeds: tuple[int, int]
    timesteps: np.ndarray
    returns: np.ndarray
    references: dict[str, float] | None

    @property
    def episodes(self) -> int:
        """Validation episodes per evaluation."""
        return int(self.returns.shape[1])

    @property
    def mean(self) -> np.ndarray:
        """Mean return over the validation episodes at each evaluation, ``(k,)``."""
        return self.returns.mean(axis=1)


def _bad(path: Path, what: str) -> ValueError:
    return ValueError(f"run {str(path)!r}: {what}")


def read_run(path: str | Path) -> RunCurve:
    """Read a ``tlp train`` run directory (``run.json`` and ``eval/evaluations.npz``).

    :raises ValueError: one line naming the run: not a directory, a file missing or not
        readable, a field missing, no evaluation, results of the wrong shape or not finite.
    """
    run = Path(path)
    if not run.is_dir():
        raise _bad(run, "is not a directory (a run directory of tlp train)")
    if not (run / RUN_FILE).exists():
        raise _bad(run, f"has no {RUN_FILE} (not a run directory of tlp train)")
    record = read_json(run / RUN_FILE, f"run {str(run)!r}: {RUN_FILE}")
    config = record.get("config") if isinstance(record, dict) else None
    if not isinstance(config, dict) or not isinstance(config.get("algo"), str):
        raise _bad(run, f"{RUN_FILE} has no config with an algo")
    evaluations = run / EVALUATIONS
    if not evaluations.is_file():
        raise _bad(run, f"has no {EVALUATIONS} (trained with --eval-freq 0?)")
    try:
        with np.load(evaluations) as data:
            steps = np.asarray(data["timesteps"], dtype=float)
            returns = np.asarray(data["results"], dtype=float)
    except (OSError, KeyError, ValueError) as exc:
        raise _bad(run, f"{EVALUATIONS} cannot be read: {exc}") from None
    if returns.ndim != 2 or steps.ndim != 1 or returns.shape[0] != steps.size:
        raise _bad(run, f"{EVALUATIONS}: results {returns.shape} do not match timesteps "
                        f"{steps.shape} (evaluations x episodes)")
    if steps.size == 0 or returns.shape[1] == 0:
        raise _bad(run, f"{EVALUATIONS} holds no evaluation")
    if not (np.all(np.isfinite(returns)) and np.all(np.isfinite(steps))):
        raise _bad(run, f"{EVALUATIONS} holds a non-finite value")
    episodes = int(config.get("eval_episodes", returns.shape[1]))
    if episodes != returns.shape[1]:
        raise _bad(run, f"{EVALUATIONS} has {returns.shape[1]} episodes per evaluation, "
                        f"its config eval_episodes {episodes}")
    seeds = record.get("validation_seeds") or [VALIDATION_SEED_START,
                                               VALIDATION_SEED_START + episodes - 1]
    refs = record.get("validation_references")
    residual = config.get("residual")
    return RunCurve(path=run, group=(config["algo"], str(residual) if residual else None,
                                     bool(config.get("lagrangian", False))),
                    seed=int(config.get("seed", 0)), env_id=str(config.get("env_id", "")),
                    env_kwargs=dict(config.get("env_kwargs") or {}),
                    validation_seeds=(int(seeds[0]), int(seeds[1])), timesteps=steps,
                    returns=returns,
                    references=({str(k): float(v) for k, v in refs.items()}
                                if isinstance(refs, dict) else None))


def seed_band(values: Any, confidence: float = BAND_CONFIDENCE
              ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Mean over seeds and its Student-t interval.

    :param values: per-seed values, shape ``(seeds, k)`` (e.g. the mean validation return
        of each seed at ``k`` evaluations).
    :param confidence: level of the interval, in (0, 1).
    :return: ``(mean, low, high)``, each ``(k,)``; low and high None with one seed.
    """
    from scipy.stats import t as student_t

    x = np.asarray(values, dtype=float)
    mean = x.mean(axis=0)
    n = x.shape[0]
    if n < 2:
        return mean, None, None
    half = student_t.ppf(0.5 + confidence / 2, n - 1) * x.std(axis=0, ddof=1) / math.sqrt(n)
    return mean, mean - half, mean + half


@dataclass(frozen=True)
class CurveGroup:
    """The training seeds of one ``(algo, residual, lagrangian)``.

    :param runs: the runs, by seed.
    :param timesteps: the evaluations every run has [environment steps], ``(k,)``.
    :param mean: mean over seeds of the mean validation return per episode, ``(k,)``.
    :param low: lower end of its 95 % t-interval (None with one seed).
    :param high: upper end (None with one seed).
    """

    runs: tuple[RunCurve, ...]
    timesteps: np.ndarray
    mean: np.ndarray
    low: np.ndarray | None
    high: np.ndarray | None

    @property
    def name(self) -> str:
        """``td3``, ``td3 + residual on lqg``, ``ppo, lagrangian``."""
        algo, residual, lagrangian = self.runs[0].group
        return (algo + (f" + residual on {residual}" if residual else "")
                + (", lagrangian" if lagrangian else ""))

    @property
    def label(self) -> str:
        """The legend's entry: the name, the number of seeds and the band."""
        n = len(self.runs)
        if n == 1:
            return f"{self.name}: 1 seed (no band)"
        return f"{self.name}: mean of {n} seeds, {BAND_CONFIDENCE:.0%} t-interval"


def _same_episodes(runs: Sequence[RunCurve]) -> None:
    """Refuse runs validated on different episodes (env id, kwargs, seeds)."""
    first = runs[0]
    for run in runs[1:]:
        for what, a, b in (("env id", first.env_id, run.env_id),
                           ("env kwargs", first.env_kwargs, run.env_kwargs),
                           ("validation seeds", first.validation_seeds, run.validation_seeds)):
            if a != b:
                raise ValueError(f"runs {str(first.path)!r} and {str(run.path)!r} were "
                                 f"validated on different episodes ({what} {a} vs {b}); "
                                 "one figure takes runs on the same validation episodes")


def curve_groups(runs: Sequence[RunCurve], confidence: float = BAND_CONFIDENCE
                 ) -> list[CurveGroup]:
    """Group runs by ``(algo, residual, lagrangian)`` (first-seen order) and compute each
    group's mean and band over seeds at the evaluations all its runs have.

    :raises ValueError: one line: no run; runs on different validation episodes; the same
        run twice or two runs of one seed in a group; a group whose runs share no
        evaluation timestep.
    """
    if not runs:
        raise ValueError("no run directory given")
    _same_episodes(runs)
    by_group: dict[tuple[str, str | None, bool], list[RunCurve]] = {}
    for run in runs:
        by_group.setdefault(run.group, []).append(run)
    groups = []
    for members in by_group.values():
        seen: dict[int, RunCurve] = {}
        for run in members:
            if run.seed in seen:
                raise ValueError(f"runs {str(seen[run.seed].path)!r} and {str(run.path)!r} "
                                 f"are both seed {run.seed} of {members[0].group[0]}: a band "
                                 "over seeds takes each seed once")
            seen[run.seed] = run
        members = sorted(members, key=lambda r: r.seed)
        common = np.unique(members[0].timesteps)
        for run in members[1:]:
            common = np.intersect1d(common, run.timesteps)
        if common.size == 0:
            raise ValueError(f"the runs of {members[0].group[0]} share no evaluation "
                             "timestep (different --eval-freq or --n-envs)")
        # (seeds, k): each run at the first of its evaluations at each common timestep
        means = np.array([run.mean[np.intersect1d(run.timesteps, common,
                                                  return_indices=True)[1]]
                          for run in members])
        mean, low, high = seed_band(means, confidence)
        groups.append(CurveGroup(runs=tuple(members), timesteps=common, mean=mean,
                                 low=low, high=high))
    return groups


def run_references(runs: Sequence[RunCurve], rtol: float = 1e-6) -> dict[str, float] | None:
    """The references stored in the runs' ``run.json`` (``validation_references``), if
    every run has them and they agree (within ``rtol``: the same episodes and code give
    the same returns); None if a run has none.

    :raises ValueError: the runs' references differ (computed by different code: pass them
        with ``--references`` or recompute them).
    """
    if any(run.references is None for run in runs):
        return None
    first = runs[0]
    for run in runs[1:]:
        a, b = first.references or {}, run.references or {}
        if set(a) != set(b) or any(not math.isclose(a[k], b[k], rel_tol=rtol) for k in a):
            raise ValueError(f"the validation references of {str(first.path)!r} and "
                             f"{str(run.path)!r} differ ({a} vs {b}); give them with "
                             "--references FILE or --compute-references")
    return dict(first.references or {})


def read_references(path: str | Path) -> dict[str, float]:
    """A JSON file of reference returns: an object ``{name: mean return per episode}`` or a
    ``run.json`` with ``validation_references``.

    :raises ValueError: one line naming the file: unreadable, not JSON, not such an
        object, a value that is not a finite number.
    """
    p = Path(path)
    data = read_json(p, f"--references {str(p)!r}")
    if isinstance(data, dict) and isinstance(data.get("validation_references"), dict):
        data = data["validation_references"]
    if not isinstance(data, dict) or not data:
        raise ValueError(f"--references {str(p)!r} must be a JSON object {{name: mean return "
                         "per episode}} (or a run.json with validation_references)")
    return {str(name): check_real(f"--references {str(p)!r}: {name!r}", value,
                                  rule="a finite number (mean return per episode)")
            for name, value in data.items()}
