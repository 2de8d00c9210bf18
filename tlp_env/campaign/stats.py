"""Statistics of response time series and of campaigns (numpy and scipy only).

Per output and run, after the wave ramp: ``mean``, ``std`` (population), ``min``, ``max``,
``highest_third`` (:func:`highest_third`) and ``peak_frequency`` [rad/s] of the Welch PSD
(zero frequency excluded); definitions in ``docs/campaigns.md``, "Results". Power spectral
densities are one-sided, in ``unit^2 s / rad`` against angular frequency [rad/s], so that
their integral over ``omega`` is the variance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.signal import welch
from scipy.special import stdtr  # (not scipy.stats: it takes a second to import)

__all__ = [
    "dependence",
    "highest_third",
    "psd",
    "series_statistics",
    "welch_segment",
]


def highest_third(y: np.ndarray) -> float:
    """Mean of the highest third of the zero-up-crossing double amplitudes of ``y``.

    Parameters
    ----------
    y : ndarray
        A sampled signal (any unit).

    Returns
    -------
    float
        In the unit of ``y``; ``nan`` if ``y`` has no complete up-crossing cycle.
    """
    d = np.asarray(y, dtype=float) - np.mean(y)
    up = np.flatnonzero((d[:-1] < 0.0) & (d[1:] >= 0.0)) + 1
    if up.size < 2:
        return math.nan
    seg = d[up[0]: up[-1]]
    starts = up[:-1] - up[0]
    heights = np.maximum.reduceat(seg, starts) - np.minimum.reduceat(seg, starts)
    k = max(1, math.ceil(heights.size / 3))
    return float(np.mean(np.sort(heights)[-k:]))


def welch_segment(n: int) -> int:
    """Welch segment length for ``n`` samples: half the record (two segments, 50 % overlap
    gives three averages), at least 16 samples and at most ``n``."""
    return int(min(n, max(16, n // 2)))


def psd(y: np.ndarray, dt: float, nperseg: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD of ``y`` (Hann window, mean removed).

    Parameters
    ----------
    y : ndarray
        Signal sampled every ``dt`` [s].
    dt : float
        Sampling interval [s].
    nperseg : int, optional
        Segment length (default :func:`welch_segment`).

    Returns
    -------
    omega : ndarray
        Angular frequencies [rad/s].
    s : ndarray
        Spectral density [unit^2 s/rad].
    """
    y = np.asarray(y, dtype=float)
    nperseg = welch_segment(y.size) if nperseg is None else nperseg
    f, s = welch(y, fs=1.0 / dt, nperseg=nperseg, detrend="constant", window="hann")
    return 2.0 * np.pi * f, s / (2.0 * np.pi)


def series_statistics(y: np.ndarray, dt: float, nperseg: int | None = None
                      ) -> tuple[dict[str, float], np.ndarray, np.ndarray]:
    """The statistics of one output (module docstring) and its PSD.

    Parameters
    ----------
    y : ndarray
        The signal after the ramp, sampled every ``dt`` [s]; must be finite.
    dt : float
        Sampling interval [s].
    nperseg : int, optional
        Welch segment length.

    Returns
    -------
    stats : dict
        ``{"mean", "std", "min", "max", "highest_third", "peak_frequency"}``.
    omega, s : ndarray
        The PSD (see :func:`psd`).
    """
    y = np.asarray(y, dtype=float)
    omega, s = psd(y, dt, nperseg)
    peak = float(omega[1 + int(np.argmax(s[1:]))]) if s.size > 1 else math.nan
    stats = {
        "mean": float(np.mean(y)), "std": float(np.std(y)), "min": float(np.min(y)),
        "max": float(np.max(y)), "highest_third": highest_third(y), "peak_frequency": peak,
    }
    return stats, omega, s


def dependence(x: Sequence[float] | np.ndarray, y: Sequence[float] | np.ndarray
               ) -> dict[str, Any]:
    """Linear regression of ``y`` on ``x`` over the finite pairs, and what it means in size.

    Returns
    -------
    dict
        ``slope``, ``intercept``, ``r``, ``p_value`` (two-sided, slope = 0), ``stderr``,
        ``n``; ``change`` = slope x (max x - min x), the fitted change over the sampled
        range, and ``relative_change`` = ``change / |mean y|``; ``ratio`` = max |y| / min |y|
        and ``spread`` = (max y - min y) / |mean y|.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    out: dict[str, Any] = {"n": int(x.size)}
    if x.size < 3 or np.ptp(x) == 0.0:
        return {**out, "slope": math.nan, "intercept": math.nan, "r": math.nan,
                "p_value": math.nan, "stderr": math.nan, "change": math.nan,
                "relative_change": math.nan, "ratio": math.nan, "spread": math.nan}
    n = x.size
    dx, dy = x - x.mean(), y - y.mean()
    sxx, syy, sxy = float(dx @ dx), float(dy @ dy), float(dx @ dy)
    slope = sxy / sxx
    intercept = float(y.mean()) - slope * float(x.mean())
    r = sxy / np.sqrt(sxx * syy) if syy > 0 else 0.0
    r = float(np.clip(r, -1.0, 1.0))
    dof = n - 2
    resid = max(0.0, syy - slope * sxy)
    stderr = float(np.sqrt(resid / dof / sxx))
    if stderr > 0:
        p_value = float(2.0 * stdtr(dof, -abs(slope) / stderr))
    else:
        p_value = 0.0 if slope != 0 else 1.0
    mean = abs(float(np.mean(y)))
    change = slope * float(np.ptp(x))
    ay = np.abs(y)
    return {
        **out, "slope": slope, "intercept": intercept, "r": r, "p_value": p_value,
        "stderr": stderr,
        "change": change, "relative_change": change / mean if mean > 0 else math.nan,
        "ratio": float(ay.max() / ay.min()) if ay.min() > 0 else math.inf,
        "spread": float(np.ptp(y)) / mean if mean > 0 else math.nan,
    }
