"""The v2 LQG's steady-state target: the stroke that minimises v2's offset over the horizon
plus the energy and the rainflow fatigue of *moving* there from where the stroke is.

Why it prices moves (the first target limit-cycled on eddy episodes): ``docs/agents.md``,
"Why the v2 LQG chattered".

This target prices each candidate stroke ``s`` (a 0.1 m grid of the stroke range) from the
present target ``s_old`` and the last reversal ``s_rev`` of the target's path:

* offset: ``N max(0, |y_ss(s)| / R - e_0)^2 / b^2`` over the horizon ``N`` (3600 steps),
  ``y_ss(s) = F L / (T0 + k s)`` with the slow force estimate ``F``;
* energy (v2 ``w_e``): ``w_e max(0, s+ - s_old+) (T0 + k (s + s_old) / 2) / (T0 r dt)``,
  the positive work of pulling in (``s+ = max(s, 0)``; paying out returns nothing);
* fatigue (v2 ``w_f``, the env's S-N curve and stress per newton): the half cycle of
  tension range ``k |s - s_rev|`` less the one already paid, ``D(k|s - s_rev|) -
  D(k|s_old - s_rev|)``, when the move goes on away from ``s_rev``; a new half cycle
  ``D(k |s - s_old|)`` when it reverses (rainflow counts the path's turning points, not
  its steps: creeping there in small moves costs the same as one). ``D(dT) = w_f 0.5 /
  (N_SN(dT) D_step)``.

The target moves only if a candidate costs less than staying; the move costs are a
hysteresis derived from the reward, not a tuned dead band. This module imports numpy and
numba (:func:`choose_target`, ``cache=True``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

__all__ = ["STEPS_PER_METRE", "MovePrices", "choose_target", "move_prices"]

STEPS_PER_METRE = 10
"""Grid points per metre of stroke of the target (0.1 m)."""


@dataclass(frozen=True)
class MovePrices:
    """The target's grid and prices (module docstring), reward units.

    Attributes
    ----------
    grid : ndarray
        Candidate strokes [m], ``-s_max .. s_max`` every 0.1 m; index ``zero`` is 0 m.
    fatigue : ndarray
        ``D(k j 0.1 m)`` [-] for ``j = 0 .. len(grid) - 1``: the reward of half a tension
        cycle of ``j`` grid steps of stroke.
    energy : float
        Reward [-] of one metre of pull-in at ``T0`` (``w_e / (r dt)``).
    tension, stroke_gain : float
        ``T0`` [N] and ``k`` [N/m] (the energy's tension factor).
    """

    grid: np.ndarray
    fatigue: np.ndarray
    energy: float
    tension: float
    stroke_gain: float

    @property
    def zero(self) -> int:
        """Index of the neutral stroke in :attr:`grid`."""
        return (len(self.grid) - 1) // 2

    def choose(self, force_offset: float, i_old: int, i_rev: int, horizon: float,
               margin: float, band: float) -> tuple[int, int]:
        """The new ``(target, reversal)`` indices from the target ``i_old`` and the
        reversal ``i_rev`` (module docstring): ``i_old`` unless a move costs less than
        staying. ``force_offset`` is ``F L / R`` [N] (the normalised offset at stroke ``s``
        is ``|F L / R| / (T0 + k s)``); ``horizon`` ``N`` [steps], ``margin`` ``e_0`` and
        ``band`` ``b`` [-] of the offset cost."""
        return choose_target(force_offset, i_old, i_rev, horizon, margin, band, self.grid,
                             self.fatigue, self.energy, self.tension, self.stroke_gain)


@njit(cache=True)
def choose_target(force_offset: float, i_old: int, i_rev: int, horizon: float,
                  margin: float, band: float, grid: np.ndarray, fatigue: np.ndarray,
                  energy: float, tension: float, stroke_gain: float) -> tuple[int, int]:
    """:meth:`MovePrices.choose` as one loop over the grid (numba): the cost of each
    candidate (offset over the horizon + energy + rainflow fatigue of the move)."""
    s_old = grid[i_old]
    away = i_old - i_rev
    best, i_best = np.inf, i_old
    cost_old = 0.0
    for j in range(grid.shape[0]):
        s = grid[j]
        e = abs(force_offset) / (tension + stroke_gain * s) - margin
        cost = horizon * (e / band) ** 2 if e > 0.0 else 0.0
        up = max(s, 0.0) - max(s_old, 0.0)
        if up > 0.0:
            cost += energy * up * (1.0 + stroke_gain * 0.5 * (s + s_old) / tension)
        if away == 0 or (j - i_old) * away >= 0:  # on away from the reversal (or staying)
            cost += fatigue[abs(j - i_rev)] - fatigue[abs(away)]
        else:  # a reversal: a new half cycle from the present target
            cost += fatigue[abs(j - i_old)]
        if j == i_old:
            cost_old = cost
        if cost < best:
            best, i_best = cost, j
    if not best < cost_old:
        return i_old, i_rev
    if away != 0 and (i_best - i_old) * away < 0:
        return i_best, i_old
    return i_best, i_rev


def move_prices(env: Any, stroke_max: float, tension: float, stroke_gain: float,
                rate: float, control_dt: float) -> MovePrices:
    """The :class:`MovePrices` of a v2 env (unwrapped :class:`tlp_env.env.v2.TLPEnvV2`: its
    ``fatigue``, ``design_damage_step`` and ``reward_weights``) for a stroke range
    ``+/-stroke_max`` [m], ``T0`` [N], ``k`` [N/m], rate limit [m/s] and step [s]."""
    n_half = round(stroke_max * STEPS_PER_METRE)
    grid = np.arange(-n_half, n_half + 1) / STEPS_PER_METRE
    w = env.reward_weights
    d_step = float(env.design_damage_step)
    ranges = stroke_gain * np.arange(2 * n_half + 1) / STEPS_PER_METRE
    fatigue = np.array([w["fatigue"] * env.fatigue.damage_of_ranges([r], 0.5) / d_step
                        for r in ranges])
    return MovePrices(grid=grid, fatigue=fatigue, energy=w["energy"] / (rate * control_dt),
                      tension=float(tension), stroke_gain=float(stroke_gain))
