"""Slowly varying tidal current: Ornstein-Uhlenbeck variation plus an eddy onset/decay ramp.

The surface tidal current of eq 102 becomes ``u_t(t) = r(t) + x(t)`` [m/s], signed along
``+y``: ``r(t)`` a half-cosine ramp from ``current_tidal`` to ``current_ramp_to``
(:class:`CurrentRamp`), ``x(t)`` a first-order Gauss-Markov (Ornstein-Uhlenbeck) process of
standard deviation ``current_std`` and correlation time ``current_timescale``, started from
its stationary distribution at ``t = 0``. The profile of eq 102 follows it, the wind-driven
part stays (:func:`~tlp_env.sea.current.current_profile_parts`). ``x`` is generated exactly
on knots ``k D`` and interpolated linearly in between (:class:`CurrentVariation`); its random
numbers come in blocks of :data:`BLOCK_KNOTS` knots from ``SeedSequence(seed, spawn_key=(2,
block))``, so that the knots of ``[0, T]`` do not depend on ``T`` or on the order they are
asked for. ``docs/sea.md`` ("Slowly varying current") gives the accuracy of the knots.
Numpy and the standard library only.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..base.validation import ValidationError, check_real
from .common import scalar_or_array
from .current import current_profile_parts
from .state import SeaState

__all__ = [
    "BLOCK_KNOTS",
    "CURRENT_STREAM",
    "KNOTS_PER_TIMESCALE",
    "MAX_HORIZON",
    "MAX_KNOT_INTERVAL",
    "CurrentRamp",
    "CurrentVariation",
    "check_ramp_within",
    "current_ramp",
    "current_velocity_at",
    "knot_interval",
    "ramp_value",
    "surface_current",
    "surface_current_at_start",
]

BLOCK_KNOTS = 4096
"""Number of knots generated per block (and per random stream) [-]."""

CURRENT_STREAM = 2
"""First ``spawn_key`` entry of the current's random streams: ``(2, block)``."""

KNOTS_PER_TIMESCALE = 50.0
"""Knots per correlation time ``tau`` (``D = tau / 50`` unless capped) [-]."""

MAX_KNOT_INTERVAL = 1.0
"""Largest knot interval ``D`` [s]."""

MAX_HORIZON = 1e7
"""Longest time horizon [s] of :meth:`CurrentVariation.knots` (116 days)."""


def knot_interval(sea: SeaState) -> float:
    """Knot interval ``D = min(tau / 50, 1 s)`` of the OU current variation [s].

    Parameters
    ----------
    sea : SeaState
        The sea state (``current_timescale``).
    """
    return min(sea.current_timescale / KNOTS_PER_TIMESCALE, MAX_KNOT_INTERVAL)


class CurrentVariation:
    """Knots of the OU variation ``x(t)`` of a sea state's tidal current, generated on demand.

    Parameters
    ----------
    sea : SeaState
        The sea state (``current_std``, ``current_timescale``, ``seed``).

    Attributes
    ----------
    interval : float
        Knot interval ``D`` [s] (:func:`knot_interval`).
    sigma : float
        Standard deviation [m/s].
    tau : float
        Correlation time [s].

    Notes
    -----
    With ``sigma = 0`` every knot is exactly 0 and no random number is drawn. Knot ``k``
    (time ``k D``) depends only on the seed and ``k``.

    Examples
    --------
    >>> cv = CurrentVariation(SeaState(current_std=0.1, current_timescale=600.0, seed=3))
    >>> a = cv.knots(100.0)           # knots covering [0, 100] s
    >>> b = cv.knots(5000.0)[: a.size]  # extended later: the first knots are unchanged
    >>> bool((a == b).all())
    True
    """

    def __init__(self, sea: SeaState) -> None:
        self.sigma = sea.current_std
        self.tau = sea.current_timescale
        self.interval = knot_interval(sea)
        self._seed = sea.seed
        self._rho = math.exp(-self.interval / self.tau)
        self._innovation = self.sigma * math.sqrt(-math.expm1(-2.0 * self.interval / self.tau))
        self._values = np.zeros(0)

    def _extend(self, n_knots: int) -> None:
        """Generate whole blocks until at least ``n_knots`` knots exist."""
        have = self._values.size
        if have >= n_knots:
            return
        n_blocks = -(-n_knots // BLOCK_KNOTS) - have // BLOCK_KNOTS
        new = np.zeros(n_blocks * BLOCK_KNOTS)
        if self.sigma > 0.0:
            x = self._values[-1] if have else 0.0
            for i in range(n_blocks):
                block = have // BLOCK_KNOTS + i
                seq = np.random.SeedSequence(self._seed, spawn_key=(CURRENT_STREAM, block))
                xi = np.random.default_rng(seq).standard_normal(BLOCK_KNOTS)
                out = new[i * BLOCK_KNOTS:(i + 1) * BLOCK_KNOTS]
                start = 0
                if block == 0:
                    x = self.sigma * xi[0]  # stationary start
                    out[0] = x
                    start = 1
                for k in range(start, BLOCK_KNOTS):
                    x = self._rho * x + self._innovation * xi[k]
                    out[k] = x
        self._values = np.concatenate([self._values, new])

    def knots(self, t_end: float) -> NDArray[np.float64]:
        """Knot values ``x(k D)`` [m/s] for ``k = 0 .. ceil(t_end / D)`` (read-only copy).

        Parameters
        ----------
        t_end : float
            Time horizon [s], in ``[0, 1e7]`` (116 days). Asking again with a larger
            horizon extends the knots; the earlier ones never change.

        Returns
        -------
        ndarray
            ``ceil(t_end / D) + 1`` knot values [m/s].
        """
        t_end = check_real("t_end", t_end, ge=0.0, le=MAX_HORIZON, unit="s")
        n = math.ceil(t_end / self.interval) + 1
        self._extend(n)
        out = self._values[:n].copy()
        out.setflags(write=False)
        return out

    def value(self, t: ArrayLike) -> float | NDArray[np.float64]:
        """``x(t)`` [m/s] by linear interpolation between the knots.

        Parameters
        ----------
        t : float or array_like
            Times [s], ``>= 0``.
        """
        t = np.asarray(t, dtype=float)
        if np.any(~(t >= 0.0)) or np.any(~np.isfinite(t)):
            raise ValueError("CurrentVariation.value: t must be finite and >= 0 s")
        if self.sigma == 0.0:
            return scalar_or_array(np.zeros(t.shape))
        t_max = float(np.max(t)) if t.size else 0.0
        knots = self.knots(t_max + self.interval)
        grid = np.arange(knots.size) * self.interval
        return scalar_or_array(np.interp(t, grid, knots))


class CurrentRamp(NamedTuple):
    """Eddy onset/decay ramp as plain numbers (kernel-ready).

    ``r(t) = u_from`` for ``t < start``; ``u_to`` for ``t >= start + duration``;
    ``u_from + (u_to - u_from) (1 - cos(pi (t - start) / duration)) / 2`` in between.
    """

    u_from: float
    """Surface tidal current before the ramp [m/s]."""
    u_to: float
    """Surface tidal current after the ramp [m/s] (``= u_from``: no ramp)."""
    start: float
    """Start time [s]."""
    duration: float
    """Duration [s] (0: a step at ``start``)."""


def current_ramp(sea: SeaState) -> CurrentRamp:
    """The ramp of ``sea`` as a :class:`CurrentRamp` (``u_to = u_from`` without a ramp)."""
    u_to = sea.current_tidal if sea.current_ramp_to is None else sea.current_ramp_to
    return CurrentRamp(sea.current_tidal, u_to, sea.current_ramp_start,
                       sea.current_ramp_duration)


def ramp_value(ramp: CurrentRamp, t: ArrayLike) -> float | NDArray[np.float64]:
    """Numpy reference of the half-cosine ramp ``r(t)`` [m/s] of a :class:`CurrentRamp`.

    Parameters
    ----------
    ramp : CurrentRamp
        The ramp.
    t : float or array_like
        Times [s].
    """
    t = np.asarray(t, dtype=float)
    u = np.full(t.shape, ramp.u_from)
    if ramp.u_to == ramp.u_from:
        return scalar_or_array(u)
    end = ramp.start + ramp.duration
    u = np.where(t >= end, ramp.u_to, u)
    inside = (t >= ramp.start) & (t < end)
    if ramp.duration > 0.0 and np.any(inside):
        s = 0.5 * (1.0 - np.cos(math.pi * (t[inside] - ramp.start) / ramp.duration))
        u[inside] = ramp.u_from + (ramp.u_to - ramp.u_from) * s
    return scalar_or_array(u)


def surface_current(sea: SeaState, t: ArrayLike,
                    variation: CurrentVariation | None = None) -> float | NDArray[np.float64]:
    """Numpy reference of the surface tidal current ``u_t(t) = r(t) + x(t)`` [m/s].

    Parameters
    ----------
    sea : SeaState
        The sea state.
    t : float or array_like
        Times [s], ``>= 0``.
    variation : CurrentVariation, optional
        A :class:`CurrentVariation` of ``sea`` to reuse (its knots are cached).

    Returns
    -------
    float or ndarray
        ``u_t(t)`` [m/s], signed along ``+y``; exactly ``current_tidal`` everywhere with the
        defaults (no variation, no ramp, no random numbers drawn).
    """
    u = np.asarray(ramp_value(current_ramp(sea), t), dtype=float)
    if sea.current_std > 0.0:
        cv = CurrentVariation(sea) if variation is None else variation
        u = u + np.asarray(cv.value(t))
    return scalar_or_array(u)


def surface_current_at_start(sea: SeaState) -> float:
    """``u_t(0)`` [m/s]: the surface tidal current the static start is computed with."""
    return float(surface_current(sea, 0.0))


def current_velocity_at(sea: SeaState, x: ArrayLike, depth: float, t: ArrayLike,
                        variation: CurrentVariation | None = None) -> NDArray[np.float64]:
    """Numpy reference of the time-varying current ``u_c(x, t)`` [m/s] (x and t broadcast).

    Parameters
    ----------
    sea : SeaState
        The sea state.
    x : float or array_like
        Height above the seabed [m], ``>= 0``.
    depth : float
        Water depth [m].
    t : float or array_like
        Times [s], ``>= 0``.
    variation : CurrentVariation, optional
        Reused knots.
    """
    factor, wind = current_profile_parts(sea, x, depth)
    return factor * np.asarray(surface_current(sea, t, variation)) + wind


def check_ramp_within(sea: SeaState, duration: float) -> None:
    """Refuse a current ramp that ends after the run (for the simulator, which knows it).

    Parameters
    ----------
    sea : SeaState
        The sea state.
    duration : float
        Run duration [s], ``> 0``.

    Raises
    ------
    ValueError
        (:class:`~tlp_env.base.validation.ValidationError`) naming ``current_ramp_start`` and
        ``current_ramp_duration`` if ``start + duration`` of the ramp exceeds the run.
    """
    duration = check_real("duration", duration, gt=0.0, unit="s")
    if sea.current_ramp_to is None:
        return
    end = sea.current_ramp_start + sea.current_ramp_duration
    if end > duration:
        raise ValidationError(
            "SeaState.current_ramp_start",
            f"SeaState.current_ramp_start + SeaState.current_ramp_duration must be <= the run "
            f"duration {duration:g} s, got {sea.current_ramp_start:g} + "
            f"{sea.current_ramp_duration:g} = {end:g} s",
        )
