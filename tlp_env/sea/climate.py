"""Site climate of the v1 station-keeping benchmark: storms, Loop Current eddies, gusts.

:class:`SiteClimate` draws one sea state per episode of ``tlp_env/StationKeeping-v1``: a
*representative* deep-water Gulf of Mexico climate (not measured data of one site), the
operational sea states of :class:`~tlp_env.sea.distribution.SeaStateDistribution` with the
two regimes in which station keeping is hard, each drawn independently per episode:

* **winter storms** (fronts, "northers"; NOAA NDBC buoys 42001, 42003, 42040; the "winter
  storm" population of API RP 2INT-MET (2007) sec. 4): ``Hs``, the 1-hour wind at 10 m and
  the deep-water steepness ``2 pi Hs / (g Tp^2)`` uniform in their ranges;
* **Loop Current eddies** (API RP 2INT-MET sec. 5: 1.0-1.9 m/s for the 10- to 100-year
  central-Gulf current): out of an eddy, inside one, or at its edge, an onset or a decay as a
  half-cosine ramp (its 10-40 min *compress* the hours to a day an eddy front takes to pass);
  inside, an Ornstein-Uhlenbeck fluctuation of the current;
* **gusts** always (NPD/Froya spectrum, DNV-RP-C205 sec. 2.3.2.11, ISO 19901-1 A.7).

The current flows against the waves with probability ``opposing_probability`` (a 2-D model);
the wind-driven current is ``wind_current_factor U10`` along the wind (DNV-RP-C205 sec.
4.1.4). ``docs/env.md`` ("The site climate") gives the defaults and their sources; the wave
drift comes from the platform (``hydro.wave_drift``). Standard library, numpy and the sea
state only.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..base.validation import ValidationError, check_int, check_real, fields_from_dict
from .common import G_DEFAULT as _G
from .distribution import SeaStateDistribution, jonswap_gamma_dnv
from .state import SeaState

__all__ = ["EDDY_STATES", "KIND", "SiteClimate", "distribution_from"]

KIND = "site_climate"
"""Value of the ``"kind"`` key of :meth:`SiteClimate.to_dict` (tells it from a
:class:`~tlp_env.sea.distribution.SeaStateDistribution` dict)."""

EDDY_STATES = ("none", "inside", "onset", "decay")
"""Eddy regimes of an episode, in the order of ``eddy_probabilities``."""


def _error(message: str) -> ValidationError:
    """A ValidationError whose field is the message's first word (``SiteClimate.<field>``)."""
    return ValidationError(message.split()[0].rstrip(":"), message)


def _operational() -> SeaStateDistribution:
    """The operational (non-storm, out-of-eddy) sea states: the v0 climate without its
    eddies (the eddies are a regime of :class:`SiteClimate`)."""
    return SeaStateDistribution(eddy_probability=0.0, background_speed=(0.05, 0.4))


def _range(name: str, value: Any, lo: float, hi: float, unit: str) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise _error(f"SiteClimate.{name} must be a pair (low, high) [{unit}], "
                              f"got {value!r}") from None
    if not (math.isfinite(a) and math.isfinite(b) and lo <= a <= b <= hi):
        raise _error(f"SiteClimate.{name} must satisfy {lo:g} <= low <= high <= "
                              f"{hi:g} [{unit}], got {value!r}")
    return a, b


@dataclass(frozen=True, kw_only=True)
class SiteClimate:
    """The v1 site climate (frozen, validated; the module docstring gives the sources).

    Attributes
    ----------
    operational : SeaStateDistribution
        Waves, wind and background current outside storms (its ``eddy_probability`` is 0:
        eddies are drawn here). Default: the v0 climate with a 0.05-0.4 m/s background.
    storm_probability : float
        Probability [-] that the episode is a winter storm.
    storm_hs : (float, float)
        Uniform range of the storm's significant wave height [m], within [0.5, 15].
    storm_wind : (float, float)
        Uniform range of the storm's 1-hour mean wind at 10 m [m/s], within [5, 40].
    storm_steepness : (float, float)
        Uniform range of the storm sea's deep-water steepness ``2 pi Hs / (g Tp^2)`` [-],
        within [0.02, 0.1].
    eddy_probabilities : (float, float, float, float)
        Probabilities [-] of :data:`EDDY_STATES` ("none", "inside", "onset", "decay"),
        summing to 1.
    eddy_speed : (float, float)
        Uniform range of the eddy's surface current speed [m/s], within [0, 3].
    eddy_ramp_duration : (float, float)
        Uniform range of the onset/decay ramp duration [s], within [0, 1e5].
    eddy_ramp_start : (float, float)
        Uniform range of the ramp's start time [s] after the episode's start, within
        [0, 1e6].
    eddy_std : (float, float)
        Uniform range of the standard deviation of the current's fluctuation inside the
        eddy (and during a ramp) [m/s], within [0, 0.5].
    eddy_timescale : (float, float)
        Uniform range of its correlation time [s], within [10, 1e5].
    opposing_probability : float
        Probability [-] that the current flows against the waves.
    wind_current_factor : float
        Wind-driven surface current per unit 10 m wind speed [-], in [0, 0.05].
    wind_components : int
        Gust components of each sea state (NPD spectrum), in [1, 10000].
    """

    operational: SeaStateDistribution = field(default_factory=_operational)
    storm_probability: float = 0.35
    storm_hs: tuple[float, float] = (3.5, 6.0)
    storm_wind: tuple[float, float] = (15.0, 22.0)
    storm_steepness: tuple[float, float] = (1.0 / 25.0, 1.0 / 17.0)
    eddy_probabilities: tuple[float, float, float, float] = (0.35, 0.25, 0.25, 0.15)
    eddy_speed: tuple[float, float] = (0.8, 1.8)
    eddy_ramp_duration: tuple[float, float] = (600.0, 2400.0)
    eddy_ramp_start: tuple[float, float] = (300.0, 1800.0)
    eddy_std: tuple[float, float] = (0.02, 0.08)
    eddy_timescale: tuple[float, float] = (600.0, 3600.0)
    opposing_probability: float = 0.25
    wind_current_factor: float = 0.02
    wind_components: int = 200

    def __post_init__(self) -> None:
        if isinstance(self.operational, Mapping):
            object.__setattr__(self, "operational",
                               SeaStateDistribution.from_dict(self.operational))
        if not isinstance(self.operational, SeaStateDistribution):
            raise _error("SiteClimate.operational must be a SeaStateDistribution or "
                                  f"a dict of its fields, got {type(self.operational).__name__}")
        for name in ("storm_probability", "opposing_probability"):
            object.__setattr__(self, name, check_real(f"SiteClimate.{name}",
                                                      getattr(self, name), ge=0.0, le=1.0))
        object.__setattr__(self, "wind_current_factor", check_real(
            "SiteClimate.wind_current_factor", self.wind_current_factor, ge=0.0, le=0.05))
        object.__setattr__(self, "wind_components", check_int(
            "SiteClimate.wind_components", self.wind_components, lo=1, hi=10_000))
        for name, lo, hi, unit in (("storm_hs", 0.5, 15.0, "m"), ("storm_wind", 5.0, 40.0, "m/s"),
                                   ("storm_steepness", 0.02, 0.1, "-"),
                                   ("eddy_speed", 0.0, 3.0, "m/s"),
                                   ("eddy_ramp_duration", 0.0, 1e5, "s"),
                                   ("eddy_ramp_start", 0.0, 1e6, "s"),
                                   ("eddy_std", 0.0, 0.5, "m/s"),
                                   ("eddy_timescale", 10.0, 1e5, "s")):
            object.__setattr__(self, name, _range(name, getattr(self, name), lo, hi, unit))
        try:
            probs = tuple(float(p) for p in self.eddy_probabilities)
        except (TypeError, ValueError):
            probs = ()
        if (len(probs) != len(EDDY_STATES) or not all(0.0 <= p <= 1.0 for p in probs)
                or abs(sum(probs) - 1.0) > 1e-9):
            raise _error(f"SiteClimate.eddy_probabilities must be {len(EDDY_STATES)} "
                                  f"probabilities of {list(EDDY_STATES)} summing to 1, got "
                                  f"{self.eddy_probabilities!r}")
        object.__setattr__(self, "eddy_probabilities", probs)

    # ------------------------------------------------------------------ sampling
    def draw(self, rng: np.random.Generator) -> tuple[SeaState, dict[str, Any]]:
        """Draw one sea state and its regime.

        :param rng: source of randomness (the environment's ``np_random``); the draws are
            made in a fixed order (same generator state, same sea state).
        :return: the sea state and ``{"storm": bool, "eddy": one of EDDY_STATES}``.
        """
        base = self.operational.sample(rng)
        u_storm, u_hs, u_wind, u_steep, u_eddy, u_speed, u_back, u_dir, u_dur, u_start, \
            u_std, u_tau = rng.random(12)
        storm = bool(u_storm < self.storm_probability)
        hs, tp, gamma, u10 = base.hs, base.tp, base.gamma, base.wind_speed
        if storm:
            hs = _uniform(self.storm_hs, u_hs)
            u10 = _uniform(self.storm_wind, u_wind)
            tp = math.sqrt(2.0 * math.pi * hs / (_G * _uniform(self.storm_steepness, u_steep)))
            gamma = jonswap_gamma_dnv(hs, tp)
        eddy = EDDY_STATES[int(np.searchsorted(np.cumsum(self.eddy_probabilities), u_eddy,
                                               side="right").clip(0, len(EDDY_STATES) - 1))]
        lo, hi = self.operational.background_speed
        background = lo + (hi - lo) * u_back
        speed = _uniform(self.eddy_speed, u_speed)
        sign = -1.0 if u_dir < self.opposing_probability else 1.0
        current: dict[str, Any] = {"current_tidal": sign * background}
        if eddy != "none":
            current = {"current_tidal": sign * speed,
                       "current_std": _uniform(self.eddy_std, u_std),
                       "current_timescale": _uniform(self.eddy_timescale, u_tau)}
        if eddy in ("onset", "decay"):
            start, end = (background, speed) if eddy == "onset" else (speed, background)
            current.update(current_tidal=sign * start, current_ramp_to=sign * end,
                           current_ramp_start=_uniform(self.eddy_ramp_start, u_start),
                           current_ramp_duration=_uniform(self.eddy_ramp_duration, u_dur))
        sea = dataclasses.replace(
            base, hs=hs, tp=tp, gamma=gamma, wind_speed=u10,
            current_wind=self.wind_current_factor * u10, wind_spectrum="npd",
            wind_components=self.wind_components, **current)
        return sea, {"storm": storm, "eddy": eddy}

    def sample(self, rng: np.random.Generator) -> SeaState:
        """Draw one sea state (:meth:`draw` without the regime): the interface of
        :class:`~tlp_env.sea.distribution.SeaStateDistribution`."""
        return self.draw(rng)[0]

    # ------------------------------------------------------------------ I/O
    def to_dict(self) -> dict[str, Any]:
        """JSON-safe dict of the fields (tuples as lists), with ``"kind": "site_climate"``."""
        out: dict[str, Any] = {"kind": KIND}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = (v.to_dict() if isinstance(v, SeaStateDistribution)
                           else list(v) if isinstance(v, tuple) else v)
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SiteClimate:
        """Inverse of :meth:`to_dict`; unknown keys are errors naming them."""
        kind = d.get("kind", KIND) if isinstance(d, Mapping) else KIND
        if kind != KIND:
            raise _error(f"SiteClimate.from_dict: kind must be {KIND!r}, got {kind!r}")
        fields = {k: v for k, v in d.items() if k != "kind"} if isinstance(d, Mapping) else d
        return cls(**fields_from_dict(cls, fields, "SiteClimate"))


def distribution_from(value: Any, name: str = "sea_distribution"
                      ) -> SeaStateDistribution | SiteClimate:
    """A distribution of episodes from itself or its dict: a dict with ``"kind":
    "site_climate"`` is a :class:`SiteClimate`, any other dict a
    :class:`~tlp_env.sea.distribution.SeaStateDistribution`.

    Raises
    ------
    ValueError
        For anything else (``name`` is the argument named in the message).
    """
    if isinstance(value, Mapping):
        if value.get("kind") == KIND:
            return SiteClimate.from_dict(value)
        return SeaStateDistribution.from_dict(value)
    if not isinstance(value, (SeaStateDistribution, SiteClimate)):
        raise ValidationError(name, f"{name} must be a SeaStateDistribution, a SiteClimate "
                                    f"or a dict of its fields, got {type(value).__name__}")
    return value


def _uniform(bounds: tuple[float, float], u: float) -> float:
    lo, hi = bounds
    return float(lo + (hi - lo) * u)
