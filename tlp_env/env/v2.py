"""``tlp_env/StationKeeping-v2`` and ``tlp_env/Passive-v2``: reward and cost apart, fatigue
as fatigue, the platform sensed as it senses itself, the hull's coefficients uncertain.

:class:`TLPEnvV2` is :class:`~tlp_env.env.TLPEnv` with the v2 task (docs/env.md, "v2", has
the card with every decision and its reason):

* **reward** (the operator's objective, every term <= 0): the offset ``-w (y / R)^2``, the
  tendon's fatigue damage (rainflow-counted top-tension cycles on a DNV-RP-C203 S-N curve,
  :mod:`.fatigue`) in units of the design damage rate, the tensioner's energy (positive
  work ``T ds``) in units of its rated power, and on a terminating failure the worst reward
  the rest of the episode could have scored (:func:`worst_step_reward` per remaining step),
  so that no failure is worth more than surviving, whatever the tensioner;
* **cost** (``info["cost"]``, the constraint, in seconds): the time outside the watch circle
  plus the time with the tendon tension outside its band, ``2 control_dt`` per remaining
  step on a failure; its limit per episode is :attr:`TLPEnvV2.cost_limit`;
* **sensing** (:mod:`.sensors`): instrument noise on by default, the current from an ADCP
  averaged over 2 minutes;
* **model uncertainty** (:class:`ModelUncertainty`): the hull's C_D and C_M drawn per
  episode from the paper's [0.6, 2.0] (section 15), hidden from the observation, reported in
  ``info`` and the episode metadata, fixed by ``model_coefficients``;
* **climate**: :class:`~tlp_env.sea.climate.SiteClimate`'s over-sampled regime mix, with the
  importance weight of each episode's regime back to the site (:func:`regime_weight`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any, ClassVar, Self

import numpy as np

from ..base.validation import ValidationError, check_real
from ..model.model import Model
from ..params.config import TLPConfig
from ..sea import SeaState
from ..sea.climate import EDDY_STATES, SiteClimate
from .core import TLPEnv
from .fatigue import RainflowDamage, TendonFatigue
from .ids import V2_EPISODE_SECONDS
from .loggers import _TELEMETRY
from .sensors import ObserverV2
from .settings import EnvSettings
from .v1 import v1_platform

__all__ = [
    "COST_LIMIT_FRACTION", "COST_WEIGHT", "DESIGN_FATIGUE_FACTOR", "DESIGN_LIFE",
    "ENERGY_CAP", "FATIGUE_CAP", "FATIGUE_WINDOW", "MAX_STROKE", "OFFSET_CAP",
    "SITE_EDDY_FREQUENCIES", "SITE_STORM_FREQUENCY", "V2_EPISODE_SECONDS", "V2_ONLY_KWARGS",
    "ModelUncertainty", "TLPEnvV2", "regime_weight", "site_weighted_mean", "v2_kwargs",
    "v2_platform", "worst_step_reward",
]

COST_LIMIT_FRACTION = 0.01
"""The cost limit per episode as a fraction of its duration [-]: 1 % (36 s an hour)."""
COST_WEIGHT = 1.0
"""The stated lambda [1/s] of the unconstrained scalarisation ``reward - lambda cost``
(kwarg ``cost_weight``; default 0, the reward alone): a second of violation weighs as a step
at the watch circle's edge, where the offset term is -1."""
DESIGN_LIFE = 20.0 * 365.25 * 86400.0
"""Design service life of the tendon [s] (20 years)."""
DESIGN_FATIGUE_FACTOR = 10.0
"""Design fatigue factor of a tendon [-] (API RP 2T, DNV-OS-C105: 10 for a critical,
non-inspectable member): the allowable damage is 1/10 over the design life."""
FATIGUE_WINDOW = 10.0
"""Counting window of the rainflow damage in the reward [s]."""
OFFSET_CAP = 3.0
"""Cap of the normalised offset ``|y| / R`` in the reward [-] (3 R = 15 % of depth)."""
FATIGUE_CAP = 1.0e4
"""Cap of the fatigue term per step, in design-rate steps [-]: prices in full a cycle of up
to about 19 MN of top-tension range (more than the default tensioner's full stroke, 13.5 MN,
adds), so that the per-step reward, and with it the failure's bound, stays finite."""
ENERGY_CAP = 3.0
"""Cap of the energy term per step, in steps at rated power [-]."""
MAX_STROKE = 20.0
"""Largest stroke limit v2 accepts [m] (|stroke_min|, stroke_max; 5 % of the tendon)."""
SITE_STORM_FREQUENCY = 0.02
"""Fraction of the time a winter storm (Hs 3.5-6 m) is at the site [-] (about a week a
year)."""
SITE_EDDY_FREQUENCIES: tuple[float, float, float, float] = (0.74, 0.25, 0.005, 0.005)
"""Fractions of the time of the eddy regimes ("none", "inside", "onset", "decay") at the
site [-]: an eddy over the site a quarter of the time, its front passing in a few hours
a few times a year. Storms and eddies are independent (an atmospheric and an oceanic
process): the joint frequency is the product."""


def v2_platform() -> TLPConfig:
    """The v2 platform: :func:`~tlp_env.env.v1.v1_platform` with the hull's added mass held
    at the slender-cylinder ``C_A = 1`` (``hydro.ca``, so that C_M can be drawn below 1, as
    the paper's Monte Carlo does) and the Froude-Krylov keel pressure for the vertical wave
    force (what offshore codes do; the paper's quasi-static buoyancy overstates the
    wave-frequency tension cycles that fatigue now counts)."""
    return v1_platform().replace(**{"hydro.ca": 1.0,
                                    "hydro.vertical_wave_force": "froude_krylov"})


def v2_kwargs(**kwargs: Any) -> dict[str, Any]:
    """The :class:`~tlp_env.env.TLPEnv` keyword arguments of a v2 env: the v2 defaults
    (one-hour episodes, the instruments' noise, :func:`v2_platform`, the site climate), then
    ``kwargs`` (which win)."""
    out: dict[str, Any] = {"task": "v2", "episode_seconds": V2_EPISODE_SECONDS,
                           "sensor_noise": 1.0, **kwargs}
    if out.get("config") is None:
        out["config"] = v2_platform()
    if out.get("sea_distribution") is None:
        out["sea_distribution"] = SiteClimate()
    return out


#: The keyword arguments of :class:`TLPEnvV2` that :class:`~tlp_env.env.TLPEnv` does not take.
V2_ONLY_KWARGS = ("cost_weight", "model_uncertainty", "model_coefficients", "scf")


def worst_step_reward(weights: Mapping[str, float]) -> float:
    """The largest penalty one surviving step can score [-] (> 0): every term at its cap."""
    return (weights["offset"] * OFFSET_CAP ** 2 + weights["fatigue"] * FATIGUE_CAP
            + weights["energy"] * ENERGY_CAP)


@dataclass(frozen=True, kw_only=True)
class ModelUncertainty:
    """What is drawn per episode about the platform (hidden from the observation).

    Attributes
    ----------
    cd_hull, cm_hull : (float, float)
        Uniform ranges of the hull's drag and inertia coefficients [-] (the paper's Monte
        Carlo, section 15: [0.6, 2.0] each). ``(x, x)`` fixes one.
    hull_mass : float
        Relative tolerance [-] of the hull mass (uniform in ``(1 +/- tol) M``), in [0, 0.1].
    tendon_stiffness : float
        Relative tolerance [-] of the tendon steel's Young's modulus, in [0, 0.1].
    """

    cd_hull: tuple[float, float] = (0.6, 2.0)
    cm_hull: tuple[float, float] = (0.6, 2.0)
    hull_mass: float = 0.0
    tendon_stiffness: float = 0.0

    def __post_init__(self) -> None:
        for name in ("cd_hull", "cm_hull"):
            value = getattr(self, name)
            try:
                lo, hi = (float(v) for v in value)
            except (TypeError, ValueError):
                raise ValidationError(f"model_uncertainty.{name}", f"model_uncertainty."
                                      f"{name} must be a pair (low, high), got {value!r}"
                                      ) from None
            if not (0.0 <= lo <= hi <= 5.0):
                raise ValidationError(f"model_uncertainty.{name}", f"model_uncertainty."
                                      f"{name} must satisfy 0 <= low <= high <= 5, got "
                                      f"{value!r}")
            object.__setattr__(self, name, (lo, hi))
        for name in ("hull_mass", "tendon_stiffness"):
            object.__setattr__(self, name, check_real(f"model_uncertainty.{name}",
                                                      getattr(self, name), ge=0.0, le=0.1))

    def draw(self, rng: np.random.Generator, config: TLPConfig) -> dict[str, float]:
        """The coefficients of one episode (four uniform draws from ``rng``, always, in a
        fixed order): ``cd_hull``, ``cm_hull`` [-], ``hull_mass`` [kg],
        ``tendon_youngs_modulus`` [Pa]."""
        u = rng.random(4)
        return {"cd_hull": _uniform(self.cd_hull, u[0]), "cm_hull": _uniform(self.cm_hull, u[1]),
                "hull_mass": float(config.hull.mass * (1.0 + self.hull_mass * (2.0 * u[2] - 1.0))),
                "tendon_youngs_modulus": float(config.tendon.youngs_modulus * (
                    1.0 + self.tendon_stiffness * (2.0 * u[3] - 1.0)))}


_COEFFICIENTS = ("cd_hull", "cm_hull", "hull_mass", "tendon_youngs_modulus")


def _coefficients(value: Mapping[str, Any], config: TLPConfig) -> dict[str, float]:
    """Fixed coefficients: the given keys, the nominal config's for the rest."""
    if not isinstance(value, Mapping):
        raise ValidationError("model_coefficients", "model_coefficients must be None or a "
                              f"dict with keys {list(_COEFFICIENTS)}, got {value!r}")
    unknown = sorted(set(value) - set(_COEFFICIENTS))
    if unknown:
        raise ValidationError("model_coefficients", f"model_coefficients has unknown key(s) "
                              f"{unknown}; keys are {list(_COEFFICIENTS)}")
    out = {"cd_hull": config.hydro.hull_cd, "cm_hull": config.hydro.hull_cm,
           "hull_mass": config.hull.mass, "tendon_youngs_modulus": config.tendon.youngs_modulus}
    for k, v in value.items():
        out[k] = check_real(f"model_coefficients[{k!r}]", v, ge=0.0)
    return out


def regime_weight(distribution: Any, regime: Mapping[str, Any] | None) -> float:
    """The importance weight [-] of an episode's regime back to the site climate: its site
    frequency (:data:`SITE_STORM_FREQUENCY`, :data:`SITE_EDDY_FREQUENCIES`, independent)
    over its probability in ``distribution`` (a :class:`SiteClimate`; 1 for anything else
    or an episode without a regime)."""
    if not isinstance(distribution, SiteClimate) or not regime:
        return 1.0
    storm = bool(regime["storm"])
    k = EDDY_STATES.index(regime["eddy"])
    p_mix = ((distribution.storm_probability if storm else 1.0 - distribution.storm_probability)
             * distribution.eddy_probabilities[k])
    p_site = ((SITE_STORM_FREQUENCY if storm else 1.0 - SITE_STORM_FREQUENCY)
              * SITE_EDDY_FREQUENCIES[k])
    return p_site / p_mix if p_mix > 0.0 else 0.0


def site_weighted_mean(values: Any, weights: Any) -> float:
    """The self-normalised importance-weighted mean ``sum(w x) / sum(w)`` of per-episode
    ``values`` with their :func:`regime_weight` ``weights`` (the score at the site)."""
    x, w = np.asarray(values, dtype=float), np.asarray(weights, dtype=float)
    return float(np.sum(w * x) / np.sum(w))


class TLPEnvV2(TLPEnv):
    """``tlp_env/StationKeeping-v2`` (``actuation=True``) and ``tlp_env/Passive-v2``.

    The keyword arguments of :class:`~tlp_env.env.TLPEnv` with the v2 defaults (platform
    :func:`v2_platform`, ``SiteClimate()``, 3600 s, ``sensor_noise=1``) and:

    :param cost_weight: lambda [1/s] >= 0 of ``reward - lambda cost`` (default 0: the reward
        is the operator's objective alone; :data:`COST_WEIGHT` is the stated scalarisation).
    :param model_uncertainty: a :class:`ModelUncertainty` or a dict of its fields (default:
        C_D and C_M of the hull uniform in [0.6, 2.0]).
    :param model_coefficients: None (drawn per episode) or a dict fixing ``cd_hull``,
        ``cm_hull``, ``hull_mass`` [kg], ``tendon_youngs_modulus`` [Pa] (missing keys: the
        platform's own).
    :param scf: stress concentration factor [-] of the tendon's girth weld, >= 1 (default:
        DNV-RP-C203's misalignment SCF with ``delta = 0.05 t``).

    Step ``info`` adds ``cost_watch_circle`` and ``cost_tension`` [s], ``fatigue_damage``
    (credited in the step) and ``fatigue_damage_episode`` [-], ``tensioner_energy`` [J],
    ``cd_hull``, ``cm_hull``; reset ``info`` adds ``model_coefficients`` and the regime's
    ``weight`` (:func:`regime_weight`).
    """

    REWARD_KEYS: ClassVar[tuple[str, ...]] = ("reward_offset", "reward_fatigue", "reward_energy",
                                              "reward_failure")
    #: Keys of :meth:`telemetry_scalars` (the physics quantities, then the v2 controls).
    TELEMETRY_SCALARS: ClassVar[tuple[str, ...]] = (
        *(q.name for q in _TELEMETRY), "action", "reward", *REWARD_KEYS, "cost", "failure",
        "episode_min_tension", "episode_max_tension", "fatigue_damage_episode")

    def __init__(self, *, cost_weight: float = 0.0,
                 model_uncertainty: ModelUncertainty | Mapping[str, Any] | None = None,
                 model_coefficients: Mapping[str, float] | None = None,
                 scf: float | None = None, **kwargs: Any) -> None:
        kwargs = v2_kwargs(**kwargs)
        task = kwargs.pop("task")
        if task != "v2":
            raise ValidationError("task", f"task of TLPEnvV2 must be 'v2', got {task!r}")
        super().__init__(task="v2", **kwargs)
        self.cost_weight = check_real("cost_weight", cost_weight, ge=0.0, unit="1/s")
        if isinstance(model_uncertainty, Mapping):
            model_uncertainty = ModelUncertainty(**model_uncertainty)
        elif model_uncertainty is None:
            model_uncertainty = ModelUncertainty()
        elif not isinstance(model_uncertainty, ModelUncertainty):
            raise ValidationError("model_uncertainty", "model_uncertainty must be None, a "
                                  "ModelUncertainty or a dict of its fields, got "
                                  f"{type(model_uncertainty).__name__}")
        self.model_uncertainty = model_uncertainty
        self.model_coefficients = (None if model_coefficients is None
                                   else _coefficients(model_coefficients, self.config))
        t = self.tensioner
        if max(t.stroke_max, -t.stroke_min) > MAX_STROKE:
            raise ValidationError("tensioner", f"tensioner stroke limits must be within "
                                  f"+/-{MAX_STROKE:g} m in v2, got ({t.stroke_min:g}, "
                                  f"{t.stroke_max:g}) m")
        tendon = self.config.tendon
        area = math.pi * (tendon.outer_diameter ** 2 - tendon.inner_diameter ** 2) / 4.0
        thickness = (tendon.outer_diameter - tendon.inner_diameter) / 2.0
        if scf is None:  # DNV-RP-C203 girth weld, misalignment delta_m = 0.05 t
            scf = 1.0 + 6.0 * 0.05 * math.exp(-math.sqrt(thickness / tendon.outer_diameter))
        self.scf = check_real("scf", scf, ge=1.0, le=10.0)
        self.fatigue = TendonFatigue(area=area, thickness=thickness, scf=self.scf)
        self._rainflow = RainflowDamage(self.fatigue,
                                        max(1, round(FATIGUE_WINDOW / self.control_dt)))
        #: Design damage of one control step [-]: ``control_dt / (DFF x design life)``.
        self.design_damage_step = self.control_dt / (DESIGN_FATIGUE_FACTOR * DESIGN_LIFE)
        #: Rated work of the tensioner in one step [J]: ``T0 rate_max control_dt``.
        self.rated_work = self._t0 * t.rate_max * self.control_dt
        #: The published cost limit per episode [s].
        self.cost_limit = COST_LIMIT_FRACTION * self.episode_seconds
        self._r_worst = worst_step_reward(self.reward_weights)
        self._horizon = self.max_episode_steps
        self._coeffs: dict[str, float] = {}
        self._k = 0
        self._t_prev = self._t0
        self._reward = 0.0
        self._step_extra = (0.0, 0.0, 0.0, 0.0)  # circle cost, tension cost, damage, energy

    # ------------------------------------------------------------------ hooks of TLPEnv
    def _make_observer(self, settings: EnvSettings) -> ObserverV2:
        return ObserverV2(settings)

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """As :meth:`TLPEnv.reset`; also draws the model coefficients (after the sea state
        and the noise seed) unless ``model_coefficients`` fixes them."""
        self._rainflow.reset(None)
        self._k = 0
        self._step_extra = (0.0, 0.0, 0.0, 0.0)
        obs, info = super().reset(seed=seed, options=options)
        self._t_prev = info["tension_top"]
        self._rainflow.reset(self._t_prev)
        info["model_coefficients"] = dict(self._coeffs)
        if "regime" in info:
            info["regime"]["weight"] = regime_weight(self.sea_distribution, info["regime"])
        return obs, info

    def _model_for(self, sea: SeaState) -> Model:
        coeffs = (dict(self.model_coefficients) if self.model_coefficients is not None
                  else self.model_uncertainty.draw(self.np_random, self.config))
        self._coeffs = coeffs
        return self._cached_model((sea, tuple(coeffs.values())), sea, {
            "hydro.cd_hull": coeffs["cd_hull"], "hydro.cm_hull": coeffs["cm_hull"],
            "hull.mass": coeffs["hull_mass"],
            "tendon.youngs_modulus": coeffs["tendon_youngs_modulus"]})

    def _score(self, surge: float, t_top: float, stroke_change: float, t_min: float,
               t_max: float, failure: str) -> float:
        w_offset, w_fatigue, w_energy = self._w
        dt = self.control_dt
        self._k += 1
        # offset: (y / R)^2, capped
        e = abs(surge) / self.watch_circle
        e = min(e, OFFSET_CAP) if e == e else OFFSET_CAP
        r_offset = -w_offset * e * e
        # fatigue: the damage of the cycles counted in this step, in design-rate steps
        damage = self._rainflow.add(t_top)
        remaining = max(1, self._horizon - self._k + 1)
        if failure or self._k >= self._horizon:
            damage += self._rainflow.close()
        r_fatigue = -w_fatigue * min(damage / self.design_damage_step, FATIGUE_CAP)
        # energy: positive work of the tensioner on the tendon, in steps at rated power
        work = 0.5 * (t_top + self._t_prev) * stroke_change
        self._t_prev = t_top
        energy = work if work > 0.0 else 0.0
        r_energy = 0.0
        if self.rated_work > 0.0:
            r_energy = -w_energy * min(energy / self.rated_work, ENERGY_CAP)
        # failure: the worst the rest of the episode could have scored
        r_failure = -self._r_worst * remaining if failure else 0.0
        # cost [s]: outside the watch circle, tension outside the band
        c_circle = dt if not abs(surge) <= self.watch_circle else 0.0  # NaN: outside
        c_tension = dt if (not t_min >= self._t_lo) or t_max > self._t_hi else 0.0
        if failure:
            c_circle = c_tension = dt * remaining
        self._cost = c_circle + c_tension
        self._step_extra = (c_circle, c_tension, damage, energy)
        self._terms = (r_offset, r_fatigue, r_energy, r_failure)
        self._reward = (r_offset + r_fatigue + r_energy + r_failure
                        - self.cost_weight * self._cost)
        return self._reward

    def _info(self, state: Any, clipped: bool, invalid: bool) -> dict[str, Any]:
        info = super()._info(state, clipped, invalid)
        c_circle, c_tension, damage, energy = self._step_extra
        info["cost_watch_circle"] = c_circle
        info["cost_tension"] = c_tension
        info["fatigue_damage"] = damage
        info["fatigue_damage_episode"] = self._rainflow.total
        info["tensioner_energy"] = energy
        info["cd_hull"] = self._coeffs.get("cd_hull", math.nan)
        info["cm_hull"] = self._coeffs.get("cm_hull", math.nan)
        return info

    # ------------------------------------------------------------------ loggers
    def telemetry_controls(self) -> tuple[Any, ...]:
        """The v2 entries of :meth:`telemetry_scalars` not read from the physics state."""
        return (float(self._action), float(self._reward), *self._terms, self._cost,
                self._failure, self._ep_min_tension, self._ep_max_tension,
                self._rainflow.total)

    def env_kwargs(self) -> dict[str, Any]:
        """As :meth:`TLPEnv.env_kwargs`, with the v2 keyword arguments."""
        out = self.settings.env_kwargs()
        out.pop("task", None)
        out.update(cost_weight=self.cost_weight,
                   model_uncertainty=asdict(self.model_uncertainty),
                   model_coefficients=self.model_coefficients, scf=self.scf)
        return out

    def episode_metadata(self) -> dict[str, Any]:
        """As :meth:`TLPEnv.episode_metadata`, with ``model_coefficients`` (the episode's
        drawn or fixed coefficients), ``regime`` (with its ``weight``) and ``cost_limit``
        [s]."""
        meta = super().episode_metadata()
        meta["model_coefficients"] = dict(self._coeffs)
        meta["regime"] = {**self._regime,
                          "weight": regime_weight(self.sea_distribution, self._regime)}
        meta["cost_limit"] = self.cost_limit
        return meta

    @classmethod
    def from_episode_metadata(cls, metadata: Mapping[str, Any], **overrides: Any) -> Self:
        """Rebuild the env of :meth:`episode_metadata` with the episode's coefficients
        fixed (``model_coefficients``), so that the replay is the recorded episode."""
        overrides.setdefault("model_coefficients", metadata.get("model_coefficients"))
        return super().from_episode_metadata(metadata, **overrides)


def _uniform(bounds: tuple[float, float], u: float) -> float:
    lo, hi = bounds
    return float(lo + (hi - lo) * u)
