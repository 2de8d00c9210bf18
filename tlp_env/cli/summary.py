"""The one summary table of a response, printed by ``tlp simulate`` and ``tlp run``.

``tlp simulate`` fills it from a :class:`~tlp_env.model.simulate.Response` (its
:meth:`~tlp_env.model.simulate.Response.summary`), ``tlp run`` from a recording's telemetry with
the same statistics (after the wave ramp); a recording adds the actuator stroke, the reward
and the cost.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["ROWS", "format_summary", "ramp_note", "recording_statistics",
           "response_statistics"]

#: Rows of the table: statistic key, label, factor from SI, unit shown. A row is printed
#: when its key is in the statistics.
ROWS: tuple[tuple[str, str, float, str], ...] = (
    ("surge_mean", "surge mean", 1.0, "m"),
    ("surge_std", "surge std", 1.0, "m"),
    ("surge_max_abs", "surge max |.|", 1.0, "m"),
    ("setdown_mean", "set-down mean", 1.0, "m"),
    ("setdown_max", "set-down max", 1.0, "m"),
    ("tension_top_min", "top tension min", 1e-6, "MN"),
    ("tension_top_max", "top tension max", 1e-6, "MN"),
    ("tension_bottom_min", "bottom tension min", 1e-6, "MN"),
    ("tension_bottom_max", "bottom tension max", 1e-6, "MN"),
    ("pitch_std", "pitch std", 180.0 / math.pi, "deg"),
    ("pitch_max_abs", "pitch max |.|", 180.0 / math.pi, "deg"),
    ("min_tension", "min tension (all nodes)", 1e-6, "MN"),
    ("slack_events", "slack episodes", 1.0, "-"),
    ("stroke_max_abs", "stroke max |.|", 1.0, "m"),
    ("reward_total", "reward total", 1.0, "-"),
    ("cost_total", "cost total", 1.0, "-"),
)


def response_statistics(res: Any) -> dict[str, float]:
    """The statistics of a :class:`~tlp_env.model.simulate.Response` (SI units)."""
    return dict(res.summary())


def recording_statistics(rec: Any, ramp: float) -> dict[str, float]:
    """The statistics of a recording's telemetry, as :meth:`Response.summary` computes them.

    Parameters
    ----------
    rec : logging_tools.Recording
        The recording (its ``telemetry`` arrays, SI units).
    ramp : float
        Wave ramp [s]: statistics use the samples at ``time >= ramp`` (all of them if none).

    Returns
    -------
    dict
        The keys of :data:`ROWS` that the recording has: the minimum tension over all
        samples [N], the slack episodes counted where the smallest tension falls to zero or
        below, the largest stroke [m], the total reward and cost [-].
    """
    tel = rec.telemetry
    t = tel["time"]
    s = t >= ramp
    if not np.any(s):
        s = np.ones_like(t, dtype=bool)
    out: dict[str, float] = {}

    def add(key: str, column: str, fn: Any) -> None:
        if column in tel:
            out[key] = float(fn(tel[column][s]))

    add("surge_mean", "surge", np.mean)
    add("surge_std", "surge", np.std)
    add("surge_max_abs", "surge", lambda a: np.max(np.abs(a)))
    add("setdown_mean", "setdown", np.mean)
    add("setdown_max", "setdown", np.max)
    add("tension_top_min", "tension_top", np.min)
    add("tension_top_max", "tension_top", np.max)
    add("tension_bottom_min", "tension_bottom", np.min)
    add("tension_bottom_max", "tension_bottom", np.max)
    add("pitch_std", "pitch", np.std)
    add("pitch_max_abs", "pitch", lambda a: np.max(np.abs(a)))
    if "tension_min" in tel:
        slack = tel["tension_min"] <= 0.0
        out["min_tension"] = float(np.min(tel["tension_min"]))
        out["slack_events"] = float(np.sum(slack[1:] & ~slack[:-1]) + bool(slack[:1].any()))
    if "stroke" in tel:
        out["stroke_max_abs"] = float(np.max(np.abs(tel["stroke"])))
    if "reward" in tel:
        out["reward_total"] = float(np.sum(tel["reward"]))
    if "cost" in tel:
        out["cost_total"] = float(np.sum(tel["cost"]))
    return out


def ramp_note(duration: float, ramp: float) -> str | None:
    """A warning when a run of ``duration`` [s] ends within the ``ramp`` [s], else None."""
    if ramp > 0.0 and duration <= ramp:
        return (f"the run ({duration:g} s) ends within the {ramp:g} s wave ramp: its "
                "statistics cover the whole run, ramp included")
    return None


def format_summary(stats: Mapping[str, float], *, ramp: float, duration: float,
                   notes: Sequence[str] = ()) -> str:
    """The summary table: one row per statistic, then a line saying what it covers.

    Parameters
    ----------
    stats : mapping
        Statistics in SI units, keyed as in :data:`ROWS`.
    ramp : float
        Wave ramp [s].
    duration : float
        Simulated time of the run [s]; within the ramp the statistics cover the whole run.
    notes : sequence of str
        More facts for the last line (status, still-water tension...).
    """
    rows = [(label, stats[key] * scale, unit) for key, label, scale, unit in ROWS
            if key in stats]
    width = max(len(r[0]) for r in rows)
    lines = [f"{'quantity':<{width}}  {'value':>12}  unit", "-" * (width + 20)]
    lines += [f"{name:<{width}}  {value:>12.4f}  {unit}" for name, value, unit in rows]
    covers = ("statistics of the whole run (it ends within the wave ramp)"
              if ramp_note(duration, ramp) else f"statistics after the {ramp:g} s wave ramp")
    lines.append("(" + "; ".join([covers, *notes]) + ")")
    return "\n".join(lines)
