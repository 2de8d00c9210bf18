"""Reward, constraint cost and termination of the station-keeping task (pure functions).

See :class:`~tlp_env.env.TLPEnv` (Rewards, Episode End) for the definitions; every term is
capped so that rewards and costs stay finite.
"""

from __future__ import annotations

from ..physics import layout as lay

__all__ = ["OFFSET_CAP", "OFFSET_FREE", "REWARD_TERMS", "constraint_cost", "constraint_cost_v1",
           "failure_of", "reward_terms", "reward_terms_v1"]

#: Names of the reward terms, in the order of :func:`reward_terms` (``info`` keys).
REWARD_TERMS = ("reward_alive", "reward_offset", "reward_tension", "reward_effort",
                "reward_failure")
#: Cap of the normalised offset and tension excursion in the reward [-].
OFFSET_CAP = 10.0
_COST_CAP = 10.0
#: v1: the offset below this fraction of the watch circle costs nothing [-].
OFFSET_FREE = 0.5


def failure_of(status: int, finite: bool, t_min: float, t_max: float, t_high: float,
               keel_new: bool, deck_new: bool) -> str:
    """Why the episode terminates after a control step (``""``: it goes on).

    Precedence (first match): ``non_finite`` (kernel status or readings), ``geometry``,
    ``slack`` (``t_min <= 0``: the smallest vertical tension in the step [N]),
    ``tension_max`` (``t_max > t_high`` [N]), ``keel_out_of_water``, ``deck_under_water``
    (a new event in the step or the flag of the last state).
    """
    if status == lay.STATUS_NONFINITE or not finite:
        return "non_finite"
    if status == lay.STATUS_GEOMETRY:
        return "geometry"
    if t_min <= 0.0:
        return "slack"
    if t_max > t_high:
        return "tension_max"
    if keel_new:
        return "keel_out_of_water"
    if deck_new:
        return "deck_under_water"
    return ""


def reward_terms(weights: tuple[float, float, float, float, float], surge: float,
                 watch_circle: float, t_top: float, t0: float, stroke_change: float,
                 effort_scale: float, failed: bool) -> tuple[float, float, float, float, float]:
    """The five reward terms (:data:`REWARD_TERMS`).

    :param weights: ``(alive, offset, tension, effort, failure)`` weights.
    :param surge: hull surge [m]; :param watch_circle: its normalisation [m].
    :param t_top: top tension [N]; :param t0: still-water top tension [N].
    :param stroke_change: stroke change over the step [m]; :param effort_scale: the largest
        possible change [m] (0: locked tensioner, no effort term).
    :param failed: the step terminates the episode.
    """
    w_alive, w_offset, w_tension, w_effort, w_failure = weights
    off = min(abs(surge) / watch_circle, OFFSET_CAP)
    ten = min(abs(t_top - t0) / t0, OFFSET_CAP)
    eff = 0.0
    if effort_scale > 0.0:
        eff = min(abs(stroke_change) / effort_scale, 1.0)
        if eff != eff:
            eff = 1.0
    return (w_alive, -w_offset * off * off, -w_tension * ten * ten, -w_effort * eff * eff,
            -w_failure if failed else 0.0)


def reward_terms_v1(weights: tuple[float, float, float, float, float, float], surge: float,
                    watch_circle: float, t_top: float, t0: float, stroke_change: float,
                    effort_scale: float, failed: bool) -> tuple[float, float, float, float, float]:
    """The five reward terms of ``task="v1"`` (:data:`REWARD_TERMS`, same names as v0).

    With ``e = |surge| / watch_circle``, ``reward_offset = -w_offset (max(0, e - 0.5) /
    0.5)^2 - w_circle [e > 1]``: nothing inside half the watch circle, ``-w_offset`` at its
    edge, and every control step outside it costs ``w_circle`` more (the time outside the
    watch circle); ``e`` capped at 10. The other terms are those of :func:`reward_terms`.

    :param weights: ``(alive, offset, circle, tension, effort, failure)`` weights.
    """
    w_alive, w_offset, w_circle, w_tension, w_effort, w_failure = weights
    e = abs(surge) / watch_circle
    e = min(e, OFFSET_CAP) if e == e else OFFSET_CAP
    x = max(0.0, e - OFFSET_FREE) / (1.0 - OFFSET_FREE)
    r_offset = -w_offset * x * x - (w_circle if e > 1.0 else 0.0)
    alive, _, r_tension, r_effort, r_failure = reward_terms(
        (w_alive, 0.0, w_tension, w_effort, w_failure), surge, watch_circle, t_top, t0,
        stroke_change, effort_scale, failed)
    return alive, r_offset, r_tension, r_effort, r_failure


def constraint_cost_v1(surge: float, watch_circle: float, t_min: float, t_max: float,
                       t_low: float, t_high: float, t0: float) -> float:
    """``info["cost"]`` of ``task="v1"``: 1 if the hull is outside the watch circle at the
    end of the step (``|surge| > watch_circle`` [m]; summed over an episode at 1 s steps:
    the seconds outside), plus :func:`constraint_cost` of the tension band; capped at 11."""
    outside = 1.0 if not abs(surge) <= watch_circle else 0.0  # NaN counts as outside
    return outside + constraint_cost(t_min, t_max, t_low, t_high, t0)


def constraint_cost(t_min: float, t_max: float, t_low: float, t_high: float, t0: float) -> float:
    """``info["cost"]``: tension outside the allowable band ``[t_low, t_high]`` [N] over the
    step, in units of ``t0``: ``max(0, t_low - t_min) / t0 + max(0, t_max - t_high) / t0``,
    capped at 10 (NaN counts as 10)."""
    cost = 0.0
    if t_min < t_low:
        cost += (t_low - t_min) / t0
    if t_max > t_high:
        cost += (t_max - t_high) / t0
    return min(float(cost), _COST_CAP) if cost == cost else _COST_CAP
