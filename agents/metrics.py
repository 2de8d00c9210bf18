"""Per-episode metrics of an evaluation, their summaries and the Markdown tables.

:class:`EpisodeMetrics` is what :func:`agents.evaluate.run_episode` measures in one
episode; :func:`summarise` turns a policy's episodes into the table's metrics,
:func:`format_table` prints every policy side by side (all episodes, then the strong-current
ones of v0 or the hard ones of v1), :func:`results_to_json` is the ``--json`` layout.

Metrics (per policy, over all episodes):

=====================  ==========================================================================
``mean abs offset``    mean of ``|surge|`` over all control steps [m]
``max offset``         largest ``|surge|`` [m]
``outside``            share of the control steps with ``|surge|`` > watch circle [%]
``T_top min / max``    extremes of the top tension sampled at the control steps [MN]
``excursion``          RMS of ``(T_top - T0) / T0`` over the steps [%] (the reward's fatigue term)
``travel``             actuator travel ``sum |d stroke|`` per episode [m]
``cost``               ``sum info["cost"]`` per episode (tension outside the allowable band)
``reward``             return per episode (the env's reward)
``fail``               terminated episodes
``surge std``          (v1) standard deviation of the surge over all steps [m]
``outside s``          (v1) seconds beyond the watch circle per episode
=====================  ==========================================================================
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

__all__ = ["EDDY_CURRENT", "EpisodeMetrics", "describe_regime", "format_table", "is_hard",
           "results_to_json", "summarise"]

EDDY_CURRENT = 0.5
"""Episodes whose power-law current speed is at least this [m/s] (the Loop-Current eddy
draws of the default site) get their own table: control matters there."""

_V1_ONLY = ("surge_sum", "surge_sq_sum", "outside_s", "regime")

@dataclass(frozen=True)
class EpisodeMetrics:
    """One episode of one policy (SI units unless stated).

    Attributes
    ----------
    seed : int
        Seed of the sea state (``agents.sea_states``).
    hs, current : float
        Significant wave height [m] and power-law surface current [m/s] of the sea state.
    steps : int
        Control steps run.
    offset_abs_sum, offset_max : float
        Sum over the steps of ``|surge|`` [m s / control_dt] and its largest value [m].
    outside_steps : int
        Steps with ``|surge|`` beyond the watch circle.
    tension_min, tension_max : float
        Extremes of the sampled top tension [N].
    excursion_sq_sum : float
        Sum over the steps of ``((T_top - T0) / T0)^2`` [-].
    travel : float
        Actuator travel ``sum |d stroke|`` [m].
    cost, reward : float
        Sums of ``info["cost"]`` and of the reward.
    failure : str
        ``info["failure"]`` of the last step (``""``: none).
    surge_sum, surge_sq_sum : float
        Sums over the steps of the surge [m] and of its square [m^2] (v1: ``surge std``).
    outside_s : float or None
        Seconds beyond the watch circle (v1; None in v0).
    regime : dict or None
        The episode's regime ``{"storm": bool, "eddy": str}`` (v1; None in v0).
    """

    seed: int
    hs: float
    current: float
    steps: int
    offset_abs_sum: float
    offset_max: float
    outside_steps: int
    tension_min: float
    tension_max: float
    excursion_sq_sum: float
    travel: float
    cost: float
    reward: float
    failure: str
    surge_sum: float = 0.0
    surge_sq_sum: float = 0.0
    outside_s: float | None = None
    regime: dict[str, Any] | None = None


def summarise(episodes: Sequence[EpisodeMetrics]) -> dict[str, float]:
    """The table's metrics over ``episodes`` (see the module docstring)."""
    if not episodes:
        raise ValueError("no episodes to summarise")
    steps = sum(e.steps for e in episodes)
    n = len(episodes)
    out = {
        "episodes": n,
        "mean_abs_offset": sum(e.offset_abs_sum for e in episodes) / steps,
        "max_offset": max(e.offset_max for e in episodes),
        "outside_pct": 100.0 * sum(e.outside_steps for e in episodes) / steps,
        "tension_min_MN": min(e.tension_min for e in episodes) / 1e6,
        "tension_max_MN": max(e.tension_max for e in episodes) / 1e6,
        "excursion_rms_pct": 100.0 * math.sqrt(sum(e.excursion_sq_sum for e in episodes) / steps),
        "travel_m": sum(e.travel for e in episodes) / n,
        "cost": sum(e.cost for e in episodes) / n,
        "reward": sum(e.reward for e in episodes) / n,
        "failures": sum(1 for e in episodes if e.failure),
    }
    if all(e.regime is not None for e in episodes):  # v1
        # within-episode variance (about each episode's own mean offset), step-weighted:
        # the motion a controller can damp, not the spread of the sea states' mean offsets
        var = sum(max(e.surge_sq_sum - e.surge_sum**2 / e.steps, 0.0)
                  for e in episodes if e.steps) / steps
        out["surge_std"] = math.sqrt(var)
        out["outside_s"] = sum(float(e.outside_s or 0.0) for e in episodes) / n
    return out


_COLUMNS = (
    ("mean abs offset", "mean_abs_offset", "m", "{:.3f}"),
    ("max offset", "max_offset", "m", "{:.2f}"),
    ("outside", "outside_pct", "%", "{:.2f}"),
    ("T_top min", "tension_min_MN", "MN", "{:.2f}"),
    ("T_top max", "tension_max_MN", "MN", "{:.2f}"),
    ("excursion", "excursion_rms_pct", "% rms", "{:.2f}"),
    ("travel", "travel_m", "m/ep", "{:.2f}"),
    ("cost", "cost", "/ep", "{:.3f}"),
    ("reward", "reward", "/ep", "{:.2f}"),
    ("fail", "failures", "", "{:d}"),
)


_COLUMNS_V1 = (
    *_COLUMNS[:3],
    ("outside time", "outside_s", "s/ep", "{:.1f}"),
    ("surge std", "surge_std", "m", "{:.3f}"),
    *_COLUMNS[3:],
)


def _table(summaries: Mapping[str, Mapping[str, float]],
           labels: Mapping[str, str] | None = None) -> list[str]:
    columns = _COLUMNS_V1 if all("surge_std" in s for s in summaries.values()) else _COLUMNS
    labels = labels or {}
    head = ["policy", *(c[0] for c in columns)]
    units = ["", *(c[2] for c in columns)]
    rows = [[labels.get(name, name), *(fmt.format(s[key]) for _, key, _, fmt in columns)]
            for name, s in summaries.items()]
    widths = [max(len(r[i]) for r in [head, units, *rows]) for i in range(len(head))]

    def line(cells: Sequence[str]) -> str:
        return "| " + " | ".join(c.ljust(w) if i == 0 else c.rjust(w)
                                 for i, (c, w) in enumerate(zip(cells, widths, strict=True))
                                 ) + " |"

    sep = "|" + "|".join("-" * (w + 1) + ("-" if i == 0 else ":")
                         for i, w in enumerate(widths)) + "|"
    return [line(head), line(units), sep, *(line(r) for r in rows)]


def format_table(results: Mapping[str, Sequence[EpisodeMetrics]], *, seed: int | None = None,
                 eddy_current: float = EDDY_CURRENT,
                 not_deployable: Sequence[str] = ()) -> str:
    """Markdown tables of :func:`compare`'s results: all episodes, then the eddy ones
    (``|current| >= eddy_current`` m/s), where the tensioner has something to do; for v1
    results (episodes with a regime) the hard ones instead: a storm or an eddy.

    :param not_deployable: names marked "(not deployable)" (e.g. the preview oracle).
    """
    first = next(iter(results.values()))
    n = len(first)
    labels = {name: f"{name} (not deployable)" for name in not_deployable}
    from .sea_states import seed_set

    kind = "held-out" if seed is None or seed_set(seed) == "test" else seed_set(seed)
    title = f"{n} {kind} sea states" + (f" (seeds {seed}..{seed + n - 1})"
                                        if seed is not None else "")
    lines = [f"All {title}:", ""]
    lines += _table({name: summarise(eps) for name, eps in results.items()}, labels)
    if all(e.regime is not None for e in first):
        return "\n".join(lines + _hard_table(results, first, labels))
    idx = [i for i, e in enumerate(first) if abs(e.current) >= eddy_current]
    if idx:
        lines += ["", f"The {len(idx)} of them with a current of {eddy_current:g} m/s or more "
                      f"(seeds {', '.join(str(first[i].seed) for i in idx)}):", ""]
        lines += _table({name: summarise([eps[i] for i in idx])
                         for name, eps in results.items()})
    else:
        lines += ["", f"(none of them has a current of {eddy_current:g} m/s or more)"]
    return "\n".join(lines)


def _hard_table(results: Mapping[str, Sequence[EpisodeMetrics]],
                first: Sequence[EpisodeMetrics], labels: Mapping[str, str]) -> list[str]:
    idx = [i for i, e in enumerate(first) if is_hard(e.regime)]
    if not idx:
        return ["", "(none of them is hard: no storm, no eddy)"]
    what = ", ".join(f"{first[i].seed} ({describe_regime(first[i].regime)})" for i in idx)
    return ["", f"The {len(idx)} hard ones (a storm or an eddy; seeds {what}):", "",
            *_table({name: summarise([eps[i] for i in idx]) for name, eps in results.items()},
                    labels)]


def is_hard(regime: Mapping[str, Any] | None) -> bool:
    """A v1 episode with a storm or an eddy (inside, onset or decay)."""
    return bool(regime) and (bool(regime.get("storm")) or regime.get("eddy", "none") != "none")


def describe_regime(regime: Mapping[str, Any] | None) -> str:
    """``"storm, eddy onset"``, ``"eddy inside"``, ``"storm"``, ``"calm"``."""
    if not regime:
        return "calm"
    parts = (["storm"] if regime.get("storm") else []) + (
        [f"eddy {regime['eddy']}"] if regime.get("eddy", "none") != "none" else [])
    return ", ".join(parts) or "calm"


def results_to_json(results: Mapping[str, Sequence[EpisodeMetrics]]) -> dict[str, Any]:
    """JSON-safe per-episode metrics and summaries (v0 episodes without the v1 fields)."""
    def episode(e: EpisodeMetrics) -> dict[str, Any]:
        d = asdict(e)
        if e.regime is None:
            for key in _V1_ONLY:
                d.pop(key)
        return d

    return {name: {"summary": summarise(eps), "episodes": [episode(e) for e in eps]}
            for name, eps in results.items()}
