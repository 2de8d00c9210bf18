"""The scorecard of an evaluation: normalised scores per regime with paired, stratified
bootstrap confidence intervals, the site-weighted score, the cost against its limit, the
dynamic headroom, and the metadata that makes the numbers traceable.

Inputs are per-episode returns ``R[policy][i]`` of every policy on the *same* episodes
``i`` (same seeds), the regime of each episode, its importance weight back to the site
climate (``info["regime"]["weight"]`` of v2) and its cost [s].

Normalisation (passive 0, top reference 1). Per episode ``i`` of regime ``r``::

    z_i = (R_i - P_i) / (mean_r(T) - mean_r(P))

with ``P`` the passive return, ``T`` the top reference's and ``mean_r`` the mean over the
regime's episodes. The regime's mean of ``z`` is then the ratio of the mean gains, which
stays finite in calm episodes where passive and top nearly tie (a per-episode ratio would
divide by ~0); the interquartile mean (IQM: the mean of the middle 50 % of the ``z_i``) is
its robust companion (Agarwal et al. 2021, "Deep RL at the edge of the statistical
precipice"). "All" normalises every episode by the pooled gain.

Confidence intervals: percentile intervals of a **paired, stratified** bootstrap: each
replicate resamples episodes with replacement *within* each regime (the design's strata
keep their sizes) and uses the same resampled episodes for every policy (the comparison is
paired: the sea-state noise common to two policies cancels). The resampling is written here
because :func:`scipy.stats.bootstrap` has no strata and rliable's stratified bootstrap
brings ``arch`` and plotting dependencies for twenty lines of index arithmetic.
"""

from __future__ import annotations

import math
import platform
import subprocess
import sys
from collections.abc import Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "CONFIDENCE",
    "N_BOOTSTRAP",
    "REGIMES",
    "iqm",
    "regime_label",
    "run_metadata",
    "scorecard",
    "stratified_bootstrap_indices",
]

REGIMES = ("calm", "storm", "eddy inside", "eddy onset", "eddy decay",
           "storm + strong current")
"""The strata of the scorecard (:func:`regime_label`)."""
CONFIDENCE = 0.95
"""Level of the intervals."""
N_BOOTSTRAP = 2000
"""Bootstrap replicates: the Monte Carlo error of a 95 % percentile bound is then about
0.5 % of the interval's width (Efron & Tibshirani 1993, ch. 19), well below the
sea-state spread it measures."""


def regime_label(regime: Mapping[str, Any] | None) -> str:
    """The stratum of an episode's regime (``info["regime"]``: ``storm`` bool, ``eddy`` in
    none/inside/onset/decay): a storm with any eddy is "storm + strong current"."""
    if not regime:
        return "calm"
    storm, eddy = bool(regime.get("storm")), str(regime.get("eddy", "none"))
    if storm:
        return "storm + strong current" if eddy != "none" else "storm"
    return "calm" if eddy == "none" else f"eddy {eddy}"


def iqm(x: Any) -> float:
    """Interquartile mean: the mean of the middle 50 % of ``x`` (the 25 % trimmed mean,
    :func:`scipy.stats.trim_mean`)."""
    from scipy.stats import trim_mean

    return float(trim_mean(np.asarray(x, dtype=float), 0.25))


def stratified_bootstrap_indices(strata: Sequence[str], n: int, seed: int) -> np.ndarray:
    """``n`` bootstrap replicates of episode indices, resampled with replacement within
    each stratum: an ``(n, len(strata))`` int array (each row keeps every stratum's size)."""
    labels = np.asarray(strata)
    rng = np.random.default_rng(seed)
    out = np.empty((n, labels.size), dtype=np.intp)
    col = 0
    for label in dict.fromkeys(labels.tolist()):  # first-seen order: deterministic
        members = np.flatnonzero(labels == label)
        out[:, col:col + members.size] = rng.choice(members, size=(n, members.size))
        col += members.size
    return out


def _z(returns: np.ndarray, passive: np.ndarray, top: np.ndarray) -> np.ndarray:
    """Per-episode normalised scores ``(R - P) / (mean T - mean P)`` over the last axis
    (nan where that mean gain is not positive)."""
    gain = np.mean(top, axis=-1, keepdims=True) - np.mean(passive, axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(gain > 0.0, (returns - passive) / np.where(gain > 0, gain, 1.0),
                        np.nan)


def _ratio(gain: np.ndarray, whole: np.ndarray) -> np.ndarray:
    """``gain / whole`` (nan where ``whole`` is not positive)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(whole > 0.0, gain / np.where(whole > 0, whole, 1.0), np.nan)


def _interval(samples: np.ndarray) -> list[float]:
    """The percentile interval of the finite bootstrap replicates."""
    finite = samples[np.isfinite(samples)]
    if finite.size == 0:
        return [math.nan, math.nan]
    lo, hi = np.percentile(finite, [50 * (1 - CONFIDENCE), 50 * (1 + CONFIDENCE)])
    return [float(lo), float(hi)]


def _mean_score(r: np.ndarray, p: np.ndarray, t: np.ndarray,
                w: np.ndarray | None = None) -> np.ndarray:
    """The score of every policy (rows of ``r``) over the episodes of the last axis: its
    mean gain over passive divided by the top reference's, both weighted by ``w`` if given
    (the site's score: the importance-weighted gains, so that the top reference scores 1
    at the site as well)."""
    if w is None:
        return _ratio(np.mean(r - p, axis=-1), np.mean(t - p, axis=-1))
    return _ratio(np.sum((r - p) * w, axis=-1), np.sum((t - p) * w, axis=-1))


def scorecard(returns: Mapping[str, Sequence[float]], *, regimes: Sequence[str],
              passive: str = "passive", top: str | None = None,
              static: str | None = None, baseline: str | None = None,
              weights: Sequence[float] | None = None,
              costs: Mapping[str, Sequence[float]] | None = None,
              cost_limit: float | None = None, seed: int = 0,
              n_bootstrap: int = N_BOOTSTRAP) -> dict[str, Any]:
    """The scorecard of per-episode returns.

    :param returns: policy -> per-episode return, the same episodes for all.
    :param regimes: the stratum of each episode (:func:`regime_label`).
    :param passive: the lower reference (score 0).
    :param top: the upper reference (score 1); default: the per-episode best of all
        policies ("best known", an upper reference by construction on these episodes).
    :param static: the best constant stroke in hindsight, for the dynamic headroom
        ``(top - static) / (top - passive)``.
    :param baseline: a policy the others are compared with, paired (``difference``: mean
        return minus the baseline's per episode, with its interval).
    :param weights: importance weights of the episodes back to the site climate: adds the
        score at the site, ``site`` = ``sum w (R - P) / sum w (T - P)`` (the top reference
        scores 1 there too).
    :param costs: policy -> per-episode cost [s]; with ``cost_limit`` [s per episode].
    :param seed: seed of the bootstrap (the card is deterministic).
    :return: JSON-safe dict (an undefined number, where a reference gain is not positive,
        is None): ``policies`` -> ``{regime or "all": {n, mean, iqm, ci}, site, return,
        difference, cost}``; ``top``, ``headroom``; ``regimes`` -> episode counts.
    """
    names = list(returns)
    n = len(regimes)
    if any(len(returns[k]) != n for k in names):
        raise ValueError(f"every policy needs one return per episode ({n}); got "
                         f"{ {k: len(returns[k]) for k in names} }")
    if passive not in returns:
        raise ValueError(f"the passive reference {passive!r} is not among {names}")
    r = np.array([np.asarray(returns[k], dtype=float) for k in names])
    labels = np.asarray(regimes)
    p = r[names.index(passive)]
    t = r[names.index(top)] if top is not None else r.max(axis=0)
    present = [g for g in REGIMES if np.any(labels == g)] + sorted(
        set(labels.tolist()) - set(REGIMES))
    groups = {g: np.flatnonzero(labels == g) for g in present}
    boot = stratified_bootstrap_indices(labels.tolist(), n_bootstrap, seed)  # (B, n)
    rb, pb, tb = r[:, boot], p[boot], t[boot]  # (policies, B, n), (B, n), (B, n)
    point: dict[str, np.ndarray] = {"all": _mean_score(r, p, t)}
    reps: dict[str, np.ndarray] = {"all": _mean_score(rb, pb, tb)}  # (policies, B)
    for g, members in groups.items():
        cols = np.isin(boot[0], members)  # a stratum's columns are the same in every row
        point[g] = _mean_score(r[:, members], p[members], t[members])
        reps[g] = _mean_score(rb[:, :, cols], pb[:, cols], tb[:, cols])
    if weights is not None:
        w = np.asarray(weights, dtype=float)
        point["site"] = _mean_score(r, p, t, w)
        reps["site"] = _mean_score(rb, pb, tb, w[boot])
    z_all = _z(r, p, t)
    card: dict[str, Any] = {"regimes": {g: int(v.size) for g, v in groups.items()},
                            "top": top or "best known (per-episode best of all policies)",
                            "confidence": CONFIDENCE, "n_bootstrap": n_bootstrap,
                            "policies": {}}
    for j, name in enumerate(names):
        entry: dict[str, Any] = {}
        for g in point:
            entry[g] = {"mean": float(point[g][j]), "ci": _interval(reps[g][j])}
            if g in groups:
                zg = _z(r[j, groups[g]], p[groups[g]], t[groups[g]])
                entry[g].update(n=int(groups[g].size), iqm=iqm(zg) if np.all(
                    np.isfinite(zg)) else math.nan)
            elif g == "all":
                entry[g].update(n=n, iqm=iqm(z_all[j]) if np.all(np.isfinite(z_all[j]))
                                else math.nan)
        entry["return"] = {"mean": float(r[j].mean()), "ci": _interval(rb[j].mean(-1))}
        if baseline is not None:
            d = r[j] - r[names.index(baseline)]
            entry["difference"] = {"vs": baseline, "mean": float(d.mean()),
                                   "ci": _interval(d[boot].mean(-1))}
        if costs is not None and name in costs:
            c = np.asarray(costs[name], dtype=float)
            entry["cost"] = {"mean": float(c.mean()), "ci": _interval(c[boot].mean(-1)),
                             "limit": cost_limit,
                             "episodes_over_limit": (int(np.sum(c > cost_limit))
                                                     if cost_limit is not None else None)}
        card["policies"][name] = entry
    if static is not None:
        s = r[names.index(static)]
        card["headroom"] = {"static": static,
                            "mean": float(_ratio(np.sum(t - s), np.sum(t - p))),
                            "ci": _interval(_ratio(np.sum(tb - s[boot], -1),
                                                   np.sum(tb - pb, -1)))}
    return _json_safe(card)


def _json_safe(value: Any) -> Any:
    """``value`` with every non-finite float as None (JSON has no nan; a score is undefined
    where the reference gain is not positive)."""
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def run_metadata(*, env_id: str, env_kwargs: Mapping[str, Any], seeds: Sequence[int],
                 extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """What a result needs to be traced: the commit (``git describe``, or ``unknown``
    outside a checkout), Python, the platform, the versions of the packages the numbers
    depend on, the env id, its kwargs and the seeds."""
    root = Path(__file__).resolve().parents[1]
    try:
        commit = subprocess.run(["git", "-C", str(root), "describe", "--always", "--dirty",
                                 "--abbrev=12"], capture_output=True, text=True,
                                timeout=10).stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        commit = "unknown"
    versions = {}
    for pkg in ("tlp-env", "numpy", "scipy", "numba", "gymnasium", "torch",
                "stable-baselines3", "sb3-contrib", "control", "casadi", "fatpack"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            continue
    return {"commit": commit, "python": sys.version.split()[0],
            "platform": platform.platform(), "versions": versions, "env_id": env_id,
            "env_kwargs": dict(env_kwargs), "seeds": [int(s) for s in seeds],
            **dict(extra or {})}
