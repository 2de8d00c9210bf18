"""The one summary table of a response, printed by ``tlp simulate`` and ``tlp run``.

``tlp simulate`` fills it from a :class:`~tlp_env.model.simulate.Response` (its
:meth:`~tlp_env.model.simulate.Response.summary`), ``tlp run`` from its episode's telemetry
(:func:`tlp_env.env.episode.telemetry_statistics`) with the same statistics (after the wave
ramp); an episode adds the actuator stroke, the reward and the cost.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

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
    """The statistics of a recording's telemetry (its ``telemetry`` arrays, SI units), as
    :meth:`Response.summary` computes them, after the wave ``ramp`` [s]:
    :func:`tlp_env.env.episode.telemetry_statistics`."""
    from ..env.episode import telemetry_statistics

    return telemetry_statistics(rec.telemetry, ramp)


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
