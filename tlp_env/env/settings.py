"""The validated settings of :class:`~tlp_env.env.TLPEnv` (one frozen dataclass).

:class:`EnvSettings` holds every keyword argument of the environment after validation
(``ValueError`` naming the argument and its allowed range), with the derived constants of
the step loop (still-water tensions, the allowable band, scales). The environment itself
only reads them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

from ..base.validation import check_bool, check_choice, check_real
from ..model.model import Actuator, parse_tendon_loads
from ..params import presets
from ..params.config import TLPConfig
from ..sea.climate import SiteClimate, distribution_from
from ..sea.current_variation import MAX_HORIZON
from ..sea.distribution import SeaStateDistribution

__all__ = [
    "DEFAULT_CONTROL_DT",
    "DEFAULT_TENSIONER",
    "FAILURE_REASONS",
    "OBS_CLIP",
    "RENDER_MODES",
    "REWARD_WEIGHTS",
    "REWARD_WEIGHTS_V1",
    "REWARD_WEIGHTS_V2",
    "TASKS",
    "EnvSettings",
]

#: The control step [s] of an environment made without ``control_dt`` (every registered id).
DEFAULT_CONTROL_DT = 1.0

TASKS = ("v0", "v1", "v2")
"""Values of ``task``: the observation table, reward and cost of each benchmark version."""

DEFAULT_TENSIONER = Actuator(stroke_min=-3.0, stroke_max=3.0, rate_max=0.2, time_constant=2.0)
"""Default tensioner: +/-3 m stroke, 0.2 m/s, 2 s first-order lag."""

REWARD_WEIGHTS: Mapping[str, float] = {
    "alive": 1.0, "offset": 1.0, "tension": 1.0, "effort": 0.1, "failure": 50.0,
}
"""Default reward weights of ``task="v0"`` (see :class:`~tlp_env.env.TLPEnv`, Rewards), in
the order of :func:`~tlp_env.env.reward.reward_terms`' ``weights``."""

REWARD_WEIGHTS_V1: Mapping[str, float] = {
    "alive": 1.0, "offset": 1.0, "circle": 1.0, "tension": 1.0, "effort": 0.1,
    "failure": 50.0,
}
"""Default reward weights of ``task="v1"`` (docs/env.md, v1), in the order of
:func:`~tlp_env.env.reward.reward_terms_v1`' ``weights``: ``circle`` weighs each second
outside the watch circle."""

REWARD_WEIGHTS_V2: Mapping[str, float] = {"offset": 1.0, "fatigue": 1.0, "energy": 0.1}
"""Default reward weights of ``task="v2"`` (:mod:`tlp_env.env.v2`, docs/env.md, v2)."""

#: The default weights of each task (their keys are the task's weights, in order).
_WEIGHTS_OF_TASK: Mapping[str, Mapping[str, float]] = {
    "v0": REWARD_WEIGHTS, "v1": REWARD_WEIGHTS_V1, "v2": REWARD_WEIGHTS_V2}

OBS_CLIP = 100.0
"""Bound of every scaled observation entry."""

FAILURE_REASONS = (
    "non_finite", "geometry", "slack", "tension_max", "keel_out_of_water", "deck_under_water",
)
"""Values of ``info["failure"]`` on termination, in order of precedence (``""`` otherwise)."""

RENDER_MODES = ("human", "rgb_array")
"""Render modes of the environment."""


def _tensioner(actuation: bool, tensioner: Any) -> Actuator:
    if not actuation:
        if tensioner is not None:
            raise ValueError("tensioner must be None with actuation=False (the passive "
                             "platform has a locked tensioner)")
        return Actuator()
    if tensioner is None:
        return DEFAULT_TENSIONER
    if isinstance(tensioner, Mapping):
        return Actuator(**tensioner)
    if not isinstance(tensioner, Actuator):
        raise ValueError("tensioner must be an Actuator or a dict of its fields, "
                         f"got {type(tensioner).__name__}")
    return tensioner


def _distribution(value: Any, task: str) -> SeaStateDistribution | SiteClimate:
    if value is None:
        return SiteClimate() if task in ("v1", "v2") else SeaStateDistribution()
    return distribution_from(value)


def _weights(reward_weights: Any, task: str) -> dict[str, float]:
    defaults = _WEIGHTS_OF_TASK[task]
    weights = dict(defaults)
    if reward_weights is None:
        return weights
    if not isinstance(reward_weights, Mapping):
        raise ValueError(f"reward_weights must be a dict, got {reward_weights!r}")
    unknown = sorted(set(reward_weights) - set(defaults))
    if unknown:
        raise ValueError(f"reward_weights has unknown key(s) {unknown}; keys of task "
                         f"{task!r} are {sorted(defaults)}")
    for k, v in reward_weights.items():
        weights[k] = check_real(f"reward_weights[{k!r}]", v, ge=0.0)
    return weights


def _tension_limits(value: Any) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"tension_limits must be a pair (low, high), got {value!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < 1.0 < hi):
        raise ValueError(f"tension_limits must satisfy 0 <= low < 1 < high (fractions of "
                         f"the still-water top tension), got {value!r}")
    return lo, hi


@dataclass(frozen=True)
class EnvSettings:
    """Every keyword argument of :class:`~tlp_env.env.TLPEnv`, validated.

    Build it with :meth:`from_kwargs` (the environment's arguments, defaults applied); the
    attributes are the validated values (``config`` with the wave ramp applied) and the
    derived constants of the step loop.
    """

    config: TLPConfig
    control_dt: float
    episode_seconds: float
    actuation: bool
    tensioner: Actuator
    sea_distribution: SeaStateDistribution | SiteClimate
    reward_weights: dict[str, float]
    watch_circle: float
    tension_limits: tuple[float, float]
    wave_ramp: float | None
    tendon_loads: str | int
    render_mode: str | None
    task: str = "v0"
    sensor_noise: float = 0.0
    sensor_delay: float = 0.0

    @classmethod
    def from_kwargs(cls, *, config: TLPConfig | None = None, control_dt: Any = DEFAULT_CONTROL_DT,
                    episode_seconds: Any = 600.0, actuation: Any = True,
                    tensioner: Any = None, sea_distribution: Any = None,
                    reward_weights: Any = None, watch_circle: Any = None,
                    tension_limits: Any = (0.1, 2.0), wave_ramp: Any = 30.0,
                    tendon_loads: Any = "all", render_mode: Any = None, task: Any = "v0",
                    sensor_noise: Any = 0.0, sensor_delay: Any = 0.0) -> EnvSettings:
        """Validate the environment's keyword arguments (see :class:`~tlp_env.env.TLPEnv`,
        Arguments); ``ValueError`` names the argument and its allowed range."""
        if config is None:
            config = presets.quarter_issc()
        if not isinstance(config, TLPConfig):
            raise ValueError(f"config must be a TLPConfig, got {type(config).__name__}")
        control_dt = check_real("control_dt", control_dt, gt=0.0, le=60.0, unit="s")
        episode_seconds = check_real("episode_seconds", episode_seconds, ge=control_dt,
                                     le=MAX_HORIZON, unit="s",
                                     rule=f"in [control_dt ({control_dt:g} s), {MAX_HORIZON:g}] s "
                                          "(116 days: the varying current's horizon)")
        actuation = check_bool("actuation", actuation)
        tensioner = _tensioner(actuation, tensioner)
        task = check_choice("task", task, TASKS)
        distribution = _distribution(sea_distribution, task)
        weights = _weights(reward_weights, task)
        sensor_noise = check_real("sensor_noise", sensor_noise, ge=0.0, le=100.0, unit="-",
                                  rule="a multiple >= 0 (and <= 100) of the instruments' "
                                       "noise")
        sensor_delay = check_real("sensor_delay", sensor_delay, ge=0.0, le=600.0, unit="s")
        steps = sensor_delay / control_dt
        if abs(steps - round(steps)) > 1e-9 * max(1.0, steps):
            raise ValueError(f"sensor_delay must be a whole number of control steps "
                             f"(control_dt = {control_dt:g} s), got {sensor_delay:g} s")
        if watch_circle is None:
            watch_circle = 0.05 * config.site.depth
        watch_circle = check_real("watch_circle", watch_circle, gt=0.0, unit="m")
        limits = _tension_limits(tension_limits)
        if wave_ramp is not None:
            wave_ramp = check_real("wave_ramp", wave_ramp, ge=0.0, unit="s",
                                   rule="None or a duration >= 0 s")
            config = config.replace(**{"numerics.ramp_duration": wave_ramp})
        parse_tendon_loads(tendon_loads, config.numerics.n_nodes - 1)  # validates
        if not isinstance(tendon_loads, str):
            tendon_loads = int(tendon_loads)  # JSON-safe (numpy ints)
        if render_mode is not None:
            check_choice("render_mode", render_mode, RENDER_MODES)
        return cls(config=config, control_dt=control_dt, episode_seconds=episode_seconds,
                   actuation=actuation, tensioner=tensioner, sea_distribution=distribution,
                   reward_weights=weights, watch_circle=watch_circle, tension_limits=limits,
                   wave_ramp=wave_ramp, tendon_loads=tendon_loads, render_mode=render_mode,
                   task=task, sensor_noise=sensor_noise, sensor_delay=sensor_delay)

    # ------------------------------------------------------------ derived constants
    @property
    def weight_keys(self) -> tuple[str, ...]:
        """The reward weights' keys of the task, in the order of its reward function."""
        return tuple(_WEIGHTS_OF_TASK[self.task])

    @property
    def tension_top_still(self) -> float:
        """Still-water top tension ``T0`` [N] of the platform."""
        return self.config.tension_top_still

    @property
    def tension_bottom_still(self) -> float:
        """Still-water bottom tension [N]."""
        return self.config.tension_bottom_still

    @property
    def tension_band(self) -> tuple[float, float]:
        """The allowable top-tension band ``tension_limits * T0`` [N]."""
        t0 = self.tension_top_still
        return self.tension_limits[0] * t0, self.tension_limits[1] * t0

    @property
    def stroke_scale(self) -> float:
        """Observation scale of the stroke [m]: the larger stroke limit (1 when locked)."""
        return max(self.tensioner.stroke_max, -self.tensioner.stroke_min) or 1.0

    @property
    def effort_scale(self) -> float:
        """The largest stroke change in one control step [m] (0 when locked)."""
        return self.tensioner.rate_max * self.control_dt

    @property
    def delay_steps(self) -> int:
        """The sensor delay in control steps."""
        return round(self.sensor_delay / self.control_dt)

    @property
    def max_episode_steps(self) -> int:
        """Steps of an episode, ``round(episode_seconds / control_dt)`` (the time limit)."""
        return max(1, round(self.episode_seconds / self.control_dt))

    def env_kwargs(self) -> dict[str, Any]:
        """JSON-safe keyword arguments that rebuild the environment with ``config``."""
        return {
            "control_dt": self.control_dt,
            "episode_seconds": self.episode_seconds,
            "actuation": self.actuation,
            "tensioner": asdict(self.tensioner) if self.actuation else None,
            "sea_distribution": self.sea_distribution.to_dict(),
            "reward_weights": dict(self.reward_weights),
            "watch_circle": self.watch_circle,
            "tension_limits": list(self.tension_limits),
            "wave_ramp": self.wave_ramp,
            "tendon_loads": self.tendon_loads,
            "render_mode": self.render_mode,
            **({"task": self.task, "sensor_noise": self.sensor_noise,
                "sensor_delay": self.sensor_delay} if self.task != "v0" or self.sensor_noise
               or self.sensor_delay else {}),
        }
