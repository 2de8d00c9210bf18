"""Long-term distribution of sea states at a site: the episodes of :class:`tlp_env.TLPEnv`.

A sea state (waves, current, wind) is drawn per episode from :class:`SeaStateDistribution`.
The default is a *representative* deep-water, Gulf-of-Mexico-like operational
(non-hurricane) climate, chosen (not fitted) to have the broad features of the NOAA NDBC
buoy climatologies of the deep central Gulf (stations 42001, 42003, 42040):

* waves: three-parameter Weibull ``Hs`` and log-normal ``Tp`` given ``Hs`` (the conditional
  model of DNV-RP-C205 sec. 3.6.3), steeper seas than ``max_steepness`` raised to it;
* spectrum: JONSWAP with the peak factor of DNV-RP-C205 sec. 3.5.5.5 (:func:`jonswap_gamma_dnv`);
* current: a Loop Current eddy (``eddy_probability``) or the background, along or against
  the waves, as the power-law part of eq 102; wind-driven part ``wind_current_factor U10``
  (DNV-RP-C205 sec. 4.1.4);
* wind along the waves, the fully developed PM speed ``U19.5 = sqrt(g Hs / 0.21)`` reduced
  to 10 m (1/7.5 power law) times a log-normal factor (``wind_scatter``).

``docs/env.md`` ("The site distribution") gives the formulas, the default parameters and the
scatter diagram. Replace the defaults with your site's for engineering work. This module
imports only numpy and the standard library.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..base.validation import check_choice, check_int, check_real, fields_from_dict
from .common import G_DEFAULT as _G
from .state import CURRENT_PROFILES, SeaState

__all__ = ["SeaStateDistribution", "jonswap_gamma_dnv"]

_U10_PER_U195 = (10.0 / 19.5) ** (1.0 / 7.5)
_TP_MAX = 25.0  # upper clip of the peak period [s]


def jonswap_gamma_dnv(hs: float, tp: float) -> float:
    """JONSWAP peak enhancement factor of DNV-RP-C205 sec. 3.5.5.5 [-].

    Parameters
    ----------
    hs : float
        Significant wave height [m], > 0.
    tp : float
        Peak period [s], > 0.
    """
    phi = tp / math.sqrt(hs)
    if phi <= 3.6:
        return 5.0
    if phi >= 5.0:
        return 1.0
    return math.exp(5.75 - 1.15 * phi)


def _pair(name: str, value: Any, lo: float = 0.0) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"SeaStateDistribution.{name} must be a pair (low, high), "
                         f"got {value!r}") from None
    if not (math.isfinite(a) and math.isfinite(b) and lo <= a <= b):
        raise ValueError(f"SeaStateDistribution.{name} must satisfy {lo} <= low <= high "
                         f"(finite), got {value!r}")
    return a, b


def _triple(name: str, value: Any) -> tuple[float, float, float]:
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        out = ()
    if len(out) != 3 or not all(math.isfinite(v) for v in out):
        raise ValueError(f"SeaStateDistribution.{name} must be three finite numbers, "
                         f"got {value!r}")
    return out  # type: ignore[return-value]


@dataclass(frozen=True, kw_only=True)
class SeaStateDistribution:
    """Joint distribution of waves, current and wind at a site (frozen, validated).

    Defaults: the Gulf-of-Mexico-like operational climate of ``docs/env.md``.

    Attributes
    ----------
    hs_scale, hs_shape, hs_location : float
        Weibull scale ``alpha`` [m] (> 0), shape ``beta`` [-] (> 0) and location ``gamma``
        [m] (>= 0) of the significant wave height.
    hs_max : float
        The Weibull is truncated above this height [m] (> ``hs_location``).
    tp_mu : (float, float, float)
        ``(a0, a1, a2)`` of the mean of ``ln Tp``, ``a0 + a1 Hs^a2`` (``Tp`` in s, ``Hs`` in m).
    tp_sigma : (float, float, float)
        ``(b0, b1, b2)`` of the standard deviation of ``ln Tp``, ``b0 + b1 exp(b2 Hs)`` (> 0).
    max_steepness : float
        Largest deep-water steepness ``2 pi Hs / (g Tp^2)`` [-] (default 1/15); shorter
        peak periods are raised to it. Peak periods above 25 s are lowered to 25 s.
    gamma : float or None
        JONSWAP peak factor [-] in [1, 10]; ``None``: :func:`jonswap_gamma_dnv`.
    eddy_probability : float
        Probability [-] that the site is in a Loop Current eddy.
    eddy_speed, background_speed : (float, float)
        Uniform ranges of the surface current speed [m/s] in and out of an eddy.
    opposing_probability : float
        Probability [-] that the current flows against the waves (negative ``current_tidal``).
    current_profile : {"power", "uniform"}
        Profile of the drawn current (see :class:`~tlp_env.sea.SeaState`).
    wind_scatter : float
        Log-standard deviation [-] of the wind speed about the fully developed value (>= 0).
    wind_current_factor : float
        Wind-driven surface current per unit 10 m wind speed [-] (>= 0).
    n_components : int
        Wave components of each drawn sea state.
    """

    hs_scale: float = 1.0
    hs_shape: float = 1.4
    hs_location: float = 0.2
    hs_max: float = 10.0
    tp_mu: tuple[float, float, float] = (0.15, 1.55, 0.2)
    tp_sigma: tuple[float, float, float] = (0.10, 0.12, -0.5)
    max_steepness: float = 1.0 / 15.0
    gamma: float | None = None
    eddy_probability: float = 0.3
    eddy_speed: tuple[float, float] = (0.5, 2.0)
    background_speed: tuple[float, float] = (0.0, 0.3)
    opposing_probability: float = 0.5
    current_profile: str = "power"
    wind_scatter: float = 0.25
    wind_current_factor: float = 0.02
    n_components: int = 100

    def __post_init__(self) -> None:
        def real(name: str, **bounds: Any) -> None:
            object.__setattr__(self, name, check_real(f"SeaStateDistribution.{name}",
                                                      getattr(self, name), **bounds))

        real("hs_scale", gt=0.0, unit="m")
        real("hs_shape", gt=0.0)
        real("hs_location", ge=0.0, unit="m")
        real("hs_max", gt=self.hs_location, rule=f"> hs_location ({self.hs_location} m)")
        real("max_steepness", gt=0.0, le=0.2)
        for name in ("eddy_probability", "opposing_probability"):
            real(name, ge=0.0, le=1.0, rule="a probability in [0, 1]")
        real("wind_scatter", ge=0.0)
        real("wind_current_factor", ge=0.0)
        real("gamma", ge=1.0, le=10.0, allow_none=True)
        object.__setattr__(self, "tp_mu", _triple("tp_mu", self.tp_mu))
        object.__setattr__(self, "tp_sigma", _triple("tp_sigma", self.tp_sigma))
        for name in ("eddy_speed", "background_speed"):
            object.__setattr__(self, name, _pair(name, getattr(self, name)))
        check_choice("SeaStateDistribution.current_profile", self.current_profile,
                     CURRENT_PROFILES)
        object.__setattr__(self, "n_components", check_int(
            "SeaStateDistribution.n_components", self.n_components, lo=1, hi=10_000))
        b0, b1, b2 = self.tp_sigma
        for h in (self.hs_location, self.hs_max):
            if b0 + b1 * math.exp(b2 * h) <= 0.0:
                raise ValueError("SeaStateDistribution.tp_sigma must give a standard "
                                 f"deviation > 0 for every Hs, got {self.tp_sigma!r}")

    # ------------------------------------------------------------------ distributions
    def hs_cdf(self, hs: Any) -> np.ndarray:
        """Cumulative probability of the significant wave height ``hs`` [m] (truncated)."""
        h = np.asarray(hs, dtype=float)
        x = np.clip((h - self.hs_location) / self.hs_scale, 0.0, None)
        f = -np.expm1(-(x**self.hs_shape))
        return np.clip(f / self._hs_mass, 0.0, 1.0)

    @property
    def _hs_mass(self) -> float:
        x = (self.hs_max - self.hs_location) / self.hs_scale
        return -math.expm1(-(x**self.hs_shape))

    def tp_log_mean(self, hs: Any) -> np.ndarray:
        """Mean ``mu(Hs)`` of ``ln Tp`` (``Tp`` in s) given ``hs`` [m]."""
        a0, a1, a2 = self.tp_mu
        return a0 + a1 * np.asarray(hs, dtype=float) ** a2

    def tp_log_std(self, hs: Any) -> np.ndarray:
        """Standard deviation ``sigma(Hs)`` of ``ln Tp`` given ``hs`` [m]."""
        b0, b1, b2 = self.tp_sigma
        return b0 + b1 * np.exp(b2 * np.asarray(hs, dtype=float))

    def tp_min(self, hs: Any) -> np.ndarray:
        """Shortest peak period [s] allowed by ``max_steepness`` at ``hs`` [m]."""
        return np.sqrt(2.0 * math.pi * np.asarray(hs, dtype=float) / (_G * self.max_steepness))

    def scatter_diagram(self, hs_edges: Any, tp_edges: Any, n_quad: int = 16) -> np.ndarray:
        """Probability of each (Hs, Tp) cell (rows: Hs bins, columns: Tp bins).

        Integrates the joint density exactly in ``Tp`` (log-normal CDF, with the steepness
        and 25 s clips) and by Gauss-Legendre quadrature in ``Hs``; cells outside the edges
        are not counted, so the sum is < 1 unless the edges cover the support.
        """
        he = np.asarray(hs_edges, dtype=float)
        te = np.asarray(tp_edges, dtype=float)
        xg, wg = np.polynomial.legendre.leggauss(n_quad)
        out = np.zeros((he.size - 1, te.size - 1))
        erf = np.vectorize(math.erf)
        for i in range(he.size - 1):
            lo, hi = max(he[i], self.hs_location), min(he[i + 1], self.hs_max)
            if hi <= lo:
                continue
            p_bin = float(self.hs_cdf(hi) - self.hs_cdf(lo))
            h = 0.5 * (hi - lo) * xg + 0.5 * (hi + lo)
            # density of Hs at the nodes, normalised over the bin
            x = (h - self.hs_location) / self.hs_scale
            k = self.hs_shape
            pdf = k / self.hs_scale * x ** (k - 1.0) * np.exp(-(x**k))
            w = wg * pdf
            w = w / w.sum() * p_bin if w.sum() > 0 else w
            mu, sd, tmin = self.tp_log_mean(h), self.tp_log_std(h), self.tp_min(h)

            def cdf(t: float, mu=mu, sd=sd, tmin=tmin) -> np.ndarray:
                z = (math.log(max(t, 1e-12)) - mu) / (sd * math.sqrt(2.0))
                c = 0.5 * (1.0 + erf(z))
                c = np.where(t < tmin, 0.0, c)
                return np.where(t >= _TP_MAX, 1.0, c)

            cdfs = np.array([cdf(t) for t in te])  # (n_edges, n_quad)
            out[i] = (np.diff(cdfs, axis=0) * w[None, :]).sum(axis=1)
        return out

    # ------------------------------------------------------------------ sampling
    def sample(self, rng: np.random.Generator) -> SeaState:
        """Draw one sea state.

        Parameters
        ----------
        rng : numpy.random.Generator
            Source of randomness (the environment's ``np_random``); the draws are made in a
            fixed order, so the same generator state gives the same sea state.
        """
        u_hs, u_eddy, u_speed, u_dir = rng.random(4)
        z_tp, z_wind = rng.standard_normal(2)
        seed = int(rng.integers(0, 2**31 - 1))
        hs = self.hs_location + self.hs_scale * (-math.log1p(-u_hs * self._hs_mass)) ** (
            1.0 / self.hs_shape)
        hs = min(max(hs, 1e-3), self.hs_max)
        tp = math.exp(float(self.tp_log_mean(hs)) + float(self.tp_log_std(hs)) * z_tp)
        tp = min(max(tp, float(self.tp_min(hs))), _TP_MAX)
        gamma = jonswap_gamma_dnv(hs, tp) if self.gamma is None else self.gamma
        lo, hi = self.eddy_speed if u_eddy < self.eddy_probability else self.background_speed
        speed = lo + (hi - lo) * u_speed
        if u_dir < self.opposing_probability:
            speed = -speed
        u10 = _U10_PER_U195 * math.sqrt(_G * hs / 0.21) * math.exp(self.wind_scatter * z_wind)
        return SeaState(
            hs=hs, tp=tp, spectrum="jonswap", gamma=gamma, n_components=self.n_components,
            current_tidal=speed, current_wind=self.wind_current_factor * u10,
            current_profile=self.current_profile, wind_speed=u10, seed=seed,
        )

    def draw(self, rng: np.random.Generator) -> tuple[SeaState, None]:
        """:meth:`sample` with the interface of
        :meth:`tlp_env.sea.climate.SiteClimate.draw`: ``(sea_state, None)`` (this
        distribution has no regimes)."""
        return self.sample(rng), None

    # ------------------------------------------------------------------ I/O
    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict of the fields (tuples as lists)."""
        return {k: list(v) if isinstance(v, tuple) else v
                for k, v in dataclasses.asdict(self).items()}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SeaStateDistribution:
        """Inverse of :meth:`to_dict`; unknown keys are errors naming them."""
        return cls(**fields_from_dict(cls, d, "SeaStateDistribution"))

