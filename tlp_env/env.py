"""Gymnasium environment of the single-tendon TLP: station keeping with a top tensioner.

The environment is a thin layer over the physics core: every control step commands the
tensioner's stroke (:meth:`~tlp_env.physics.model.SimState.command_stroke`) and advances the
one copy of the physics (:meth:`~tlp_env.physics.model.SimState.step`); nothing physical is
computed here. See :class:`TLPEnv` for the specification and ``docs/env.md`` for a guide.

Registered ids (when :mod:`tlp_env` is imported with gymnasium installed):
``"tlp_env/StationKeeping-v0"`` (tensioner on) and ``"tlp_env/Passive-v0"`` (locked).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import asdict
from typing import Any, ClassVar, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import presets
from .config import TLPConfig
from .physics import layout as lay
from .physics.model import Actuator, Model, SimState, build_model, parse_tendon_loads
from .sea_distribution import SeaStateDistribution
from .waves import SeaState

__all__ = [
    "DEFAULT_TENSIONER",
    "ENV_ID_PASSIVE",
    "ENV_ID_STATION_KEEPING",
    "FAILURE_REASONS",
    "OBSERVATION",
    "REWARD_WEIGHTS",
    "TLPEnv",
    "make_time_limited",
]

ENV_ID_STATION_KEEPING = "tlp_env/StationKeeping-v0"
"""Gymnasium id of the actuated environment."""
ENV_ID_PASSIVE = "tlp_env/Passive-v0"
"""Gymnasium id of the passive platform (locked tensioner; the action has no effect)."""

DEFAULT_TENSIONER = Actuator(stroke_min=-3.0, stroke_max=3.0, rate_max=0.2, time_constant=2.0)
"""Default tensioner: +/-3 m stroke, 0.2 m/s, 2 s first-order lag."""

REWARD_WEIGHTS: Mapping[str, float] = {
    "alive": 1.0, "offset": 1.0, "tension": 1.0, "effort": 0.1, "failure": 50.0,
}
"""Default reward weights (see :class:`TLPEnv`, Rewards)."""

OBSERVATION: tuple[tuple[str, str, str, str], ...] = (
    ("surge", "hull surge (keel pin) from the wellhead, along +y", "m", "/ watch_circle"),
    ("surge_velocity", "hull surge velocity", "m/s", "/ 1 m/s"),
    ("pitch", "hull pitch, towards +y", "rad", "/ 1e-3 rad"),
    ("pitch_rate", "hull pitch rate", "rad/s", "/ 1e-3 rad/s"),
    ("tension_top", "axial tendon tension at the keel (load cell)", "N",
     "(T - T0) / T0, T0 the still-water top tension"),
    ("tension_bottom", "axial tendon tension at the anchor (load cell)", "N",
     "(T - Tb0) / T0, Tb0 the still-water bottom tension"),
    ("stroke", "tensioner stroke, > 0 pulls the tendon in", "m", "/ max(|stroke limits|)"),
    ("stroke_command", "commanded stroke (the last action in metres)", "m",
     "/ max(|stroke limits|)"),
    ("setdown", "set-down l - L, hull lowered (includes the stroke)", "m", "/ 1 m"),
    ("wave_elevation", "wave elevation at the hull (wave staff)", "m", "/ 10 m"),
    ("flow_hull", "current meter at mid-draft, instantaneous (current + wave orbital)", "m/s",
     "/ 2 m/s"),
    ("current_hull", "current meter at mid-draft, averaged (the steady current)", "m/s",
     "/ 2 m/s"),
)
"""Observation entries: (name, quantity, unit, scaling). Every entry is clipped to
``[-OBS_CLIP, OBS_CLIP]`` after scaling."""

OBS_CLIP = 100.0
"""Bound of every scaled observation entry."""

FAILURE_REASONS = (
    "non_finite", "geometry", "slack", "tension_max", "keel_out_of_water", "deck_under_water",
)
"""Values of ``info["failure"]`` on termination, in order of precedence (``""`` otherwise)."""

_PITCH_SCALE = 1e-3
_ETA_SCALE = 10.0
_FLOW_SCALE = 2.0
_MODEL_CACHE_SIZE = 16
_OPTION_KEYS = frozenset({"sea_state"})


def _positive(name: str, value: Any, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a number > 0 [{unit}], got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be finite and > 0 [{unit}], got {value!r}")
    return v


class TLPEnv(gym.Env[np.ndarray, np.ndarray]):
    """Station keeping of a single-tendon tension leg platform with a top tensioner.

    ## Description

    The coupled finite-difference tendon and rigid pitching hull of Adrezin & Benaroya
    (1999) (``docs/model.md``), in random seas with current and wind. A current pushes the
    hull off the wellhead (the anchor, ``y = 0``); the waves make it oscillate about that
    offset. A tensioner at the keel pulls the tendon in or pays it out: pulling in shortens
    the effective tendon, so the hull sinks deeper, gains buoyancy (about
    ``rho g A_wp`` = 2.25 MN per metre of stroke for the quarter ISSC) and the tendon tension
    rises, which stiffens the inverted pendulum and reduces the offset, at the price of a
    tension excursion (fatigue) and actuator work. The stroke acts through the physics (the
    kernel shortens the tendon); tension and set-down follow from it.

    **Episodes are sea states**: each :meth:`reset` draws the significant wave height, peak
    period, surface current (speed, direction, power-law/wind-driven split) and wind from
    ``sea_distribution`` (default: a Gulf-of-Mexico-like operational climate, see
    :mod:`tlp_env.sea_distribution`) using ``self.np_random``, and starts at the static
    equilibrium under that current.

    ``"tlp_env/Passive-v0"`` is the passive platform (``actuation=False``): the tensioner is
    locked at zero stroke, **the action has no effect** (it is still validated), and the
    observation is the same.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``: the commanded stroke, ``a * stroke_max`` for ``a >= 0`` and
    ``a * |stroke_min|`` for ``a < 0``; ``+1`` commands the largest tension increase. The
    actual stroke follows through a first-order lag with rate and stroke limits:

    | Num | Action | Min | Max | Unit (after scaling) |
    |-----|--------|-----|-----|----------------------|
    | 0 | tensioner stroke command | -1 | 1 | m: -1 -> ``stroke_min``, +1 -> ``stroke_max`` |

    | Tensioner (``DEFAULT_TENSIONER``) | Default | Unit |
    |---|---|---|
    | ``stroke_min``, ``stroke_max`` | -3, +3 | m (positive pulls the tendon in) |
    | ``rate_max`` | 0.2 | m/s |
    | ``time_constant`` | 2.0 | s (``d stroke/dt = (command - stroke) / tau``, rate-limited) |

    Out-of-range actions are clipped to [-1, 1] (``info["action_clipped"]``); a NaN action is
    treated as 0, the neutral stroke (``info["action_invalid"]``); an action that is not one
    number raises ``ValueError``.

    ## Observation Space

    ``Box(-100, 100, (12,), float32)``; each entry is scaled as shown and clipped to +/-100.
    Everything is what instruments on a real platform measure (motion sensors, tendon load
    cells, the tensioner's encoder, a wave staff, a current meter); nothing is privileged.

    | Num | Observation | Unit | Scaling |
    |-----|-------------|------|---------|
    | 0 | hull surge (keel pin) from the wellhead, along +y | m | / ``watch_circle`` |
    | 1 | hull surge velocity | m/s | / 1 m/s |
    | 2 | hull pitch, towards +y | rad | / 1e-3 rad |
    | 3 | hull pitch rate | rad/s | / 1e-3 rad/s |
    | 4 | top tendon tension | N | (T - T0) / T0, T0 = still-water top tension |
    | 5 | bottom tendon tension | N | (T - Tb0) / T0, Tb0 = still-water bottom tension |
    | 6 | tensioner stroke | m | / max(abs(stroke limits)) (0 when locked) |
    | 7 | commanded stroke | m | / max(abs(stroke limits)) |
    | 8 | set-down (hull lowered; includes the stroke) | m | / 1 m |
    | 9 | wave elevation at the hull | m | / 10 m |
    | 10 | current meter at mid-draft, instantaneous (current + waves) | m/s | / 2 m/s |
    | 11 | current meter at mid-draft, averaged (steady current) | m/s | / 2 m/s |

    ## Rewards

    ``reward = reward_alive + reward_offset + reward_tension + reward_effort + reward_failure``,
    each term in ``info`` (weights ``w`` from ``reward_weights``):

    | Term | Definition |
    |---|---|
    | ``reward_alive`` | ``w_alive`` (1): makes surviving worth more than failing |
    | ``reward_offset`` | ``-w_offset (surge / watch_circle)^2``, ``watch_circle`` = 5 % of depth |
    | ``reward_tension`` | ``-w_tension ((T_top - T0) / T0)^2``: tension excursion (fatigue) |
    | ``reward_effort`` | ``-w_effort (|d stroke| / (rate_max control_dt))^2`` (0 when locked) |
    | ``reward_failure`` | ``-w_failure`` (50) on a terminating step, else 0 |

    The normalised offset and tension excursion are capped at 10 (rewards stay finite).
    ``info["cost"]`` (for constrained RL) is ``max(0, T_lo - T_min) / T0 + max(0, T_max -
    T_hi) / T0``, with ``(T_lo, T_hi) = tension_limits * T0`` the allowable band, ``T_min``
    the smallest tension along the tendon and ``T_max`` the largest top tension during the
    step; it is 0 inside the band.

    ## Starting State

    The static equilibrium of the tendon and hull under the drawn current and mean wind (no
    start-up transient from current), at rest, stroke 0. The waves ramp in over the first
    ``wave_ramp`` seconds (half-cosine, default 30 s, which leaves no measurable start-up
    transient; 60 s in :mod:`tlp_env.simulate`).

    ## Episode End

    Terminated (``info["failure"]`` names the reason, first match in this order):

    1. ``"non_finite"``: the state became NaN or infinite;
    2. ``"geometry"``: a tendon segment turned horizontal (model assumption violated);
    3. ``"slack"``: the tension fell to zero somewhere along the tendon at any time step
       within the control step;
    4. ``"tension_max"``: the top tension exceeded the allowable maximum
       ``tension_limits[1] * T0`` at any time step;
    5. ``"keel_out_of_water"`` / 6. ``"deck_under_water"``: the wave left the keel dry or
       flooded the deck (model assumptions of the hull).

    Truncated only by the time limit, set at registration: the registered ids wrap the env
    in ``gymnasium.wrappers.TimeLimit`` with ``round(episode_seconds / control_dt)`` steps
    (600). A bare ``TLPEnv`` never truncates. Observations and rewards are always finite;
    after a non-finite state the last finite observation is returned.

    ## Arguments

    All keyword-only, validated (``ValueError`` naming the argument):

    | Argument | Default | Meaning |
    |---|---|---|
    | ``config`` | ``presets.quarter_issc()`` | the platform (:class:`~tlp_env.config.TLPConfig`) |
    | ``control_dt`` | 1.0 | control step [s]; the physics time step divides it |
    | ``episode_seconds`` | 600.0 | episode length [s] (sets the registered time limit) |
    | ``actuation`` | True | False: tensioner locked (the passive platform) |
    | ``tensioner`` | ``DEFAULT_TENSIONER`` | an :class:`~tlp_env.physics.model.Actuator` or dict |
    | ``sea_distribution`` | ``SeaStateDistribution()`` | distribution (or its dict) of episodes |
    | ``reward_weights`` | ``REWARD_WEIGHTS`` | overrides of the weights (see Rewards) |
    | ``watch_circle`` | 5 % of depth | offset normalisation radius [m] |
    | ``tension_limits`` | (0.1, 2.0) | allowable band, fractions of T0 |
    | ``wave_ramp`` | 30.0 | wave ramp [s]; None keeps ``config.numerics.ramp_duration`` |
    | ``tendon_loads`` | ``"all"`` | the paper's load case: ``"all"``, ``"hull"`` or int k |
    | ``render_mode`` | None | ``"rgb_array"`` (matplotlib) or ``"human"`` (rerun viewer) |

    ``reset(options={"sea_state": SeaState(...)})`` (or a dict of SeaState fields) pins the
    sea state; ``info["sea_state"]`` (reset) reports it as a dict of SeaState fields.

    Step ``info`` keys: the ``reward_*`` terms, ``cost``, ``failure``, ``time`` [s],
    ``surge`` [m], ``pitch`` [rad], ``setdown`` [m], ``tension_top``, ``tension_bottom`` [N],
    ``tension_min`` (smallest tension along the tendon in the step) [N], ``tension_max``
    (largest top tension in the step) [N], ``stroke`` [m], ``action_clipped``,
    ``action_invalid``.

    For loggers: :meth:`telemetry` (the physics snapshot plus the last action, rewards, cost,
    failure and sea state) and :meth:`episode_metadata` (what re-simulates the episode).

    ## Version History

    * v0: initial version.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"],
                                          "render_fps": 1}

    def __init__(
        self,
        *,
        config: TLPConfig | None = None,
        control_dt: float = 1.0,
        episode_seconds: float = 600.0,
        actuation: bool = True,
        tensioner: Actuator | Mapping[str, float] | None = None,
        sea_distribution: SeaStateDistribution | Mapping[str, Any] | None = None,
        reward_weights: Mapping[str, float] | None = None,
        watch_circle: float | None = None,
        tension_limits: tuple[float, float] = (0.1, 2.0),
        wave_ramp: float | None = 30.0,
        tendon_loads: str | int = "all",
        render_mode: str | None = None,
    ) -> None:
        """
        :param config: the platform; default ``presets.quarter_issc()``.
        :param control_dt: control step [s], > 0 and <= 60.
        :param episode_seconds: episode length [s], >= ``control_dt``.
        :param actuation: whether the tensioner acts (False: locked, the action has no effect).
        :param tensioner: tensioner limits (``Actuator`` or a dict of its fields); only with
            ``actuation=True``.
        :param sea_distribution: the distribution of episodes' sea states (or its dict).
        :param reward_weights: weights overriding ``REWARD_WEIGHTS`` (keys ``alive, offset,
            tension, effort, failure``), each finite and >= 0.
        :param watch_circle: offset normalisation radius [m], > 0; default 5 % of depth.
        :param tension_limits: allowable band ``(low, high)`` as fractions of the still-water
            top tension, ``0 <= low < 1 < high``.
        :param wave_ramp: wave ramp duration [s], >= 0; None keeps the config's.
        :param tendon_loads: load case ``"all"``, ``"hull"`` or int ``k``.
        :param render_mode: None, ``"rgb_array"`` or ``"human"``.
        """
        super().__init__()
        if config is None:
            config = presets.quarter_issc()
        if not isinstance(config, TLPConfig):
            raise ValueError(f"config must be a TLPConfig, got {type(config).__name__}")
        control_dt = _positive("control_dt", control_dt, "s")
        if control_dt > 60.0:
            raise ValueError(f"control_dt must be <= 60 s, got {control_dt}")
        episode_seconds = _positive("episode_seconds", episode_seconds, "s")
        if episode_seconds < control_dt:
            raise ValueError(f"episode_seconds must be >= control_dt ({control_dt} s), "
                             f"got {episode_seconds}")
        if not isinstance(actuation, (bool, np.bool_)):
            raise ValueError(f"actuation must be True or False, got {actuation!r}")
        actuation = bool(actuation)
        if actuation:
            if tensioner is None:
                tensioner = DEFAULT_TENSIONER
            elif isinstance(tensioner, Mapping):
                tensioner = Actuator(**tensioner)
            elif not isinstance(tensioner, Actuator):
                raise ValueError("tensioner must be an Actuator or a dict of its fields, "
                                 f"got {type(tensioner).__name__}")
        else:
            if tensioner is not None:
                raise ValueError("tensioner must be None with actuation=False (the passive "
                                 "platform has a locked tensioner)")
            tensioner = Actuator()
        if sea_distribution is None:
            sea_distribution = SeaStateDistribution()
        elif isinstance(sea_distribution, Mapping):
            sea_distribution = SeaStateDistribution.from_dict(sea_distribution)
        elif not isinstance(sea_distribution, SeaStateDistribution):
            raise ValueError("sea_distribution must be a SeaStateDistribution or a dict of "
                             f"its fields, got {type(sea_distribution).__name__}")
        weights = dict(REWARD_WEIGHTS)
        if reward_weights is not None:
            if not isinstance(reward_weights, Mapping):
                raise ValueError(f"reward_weights must be a dict, got {reward_weights!r}")
            unknown = sorted(set(reward_weights) - set(REWARD_WEIGHTS))
            if unknown:
                raise ValueError(f"reward_weights has unknown key(s) {unknown}; keys are "
                                 f"{sorted(REWARD_WEIGHTS)}")
            for k, v in reward_weights.items():
                if isinstance(v, bool) or not isinstance(v, (int, float)) or \
                        not math.isfinite(v) or v < 0.0:
                    raise ValueError(f"reward_weights[{k!r}] must be finite and >= 0, got {v!r}")
                weights[k] = float(v)
        if watch_circle is None:
            watch_circle = 0.05 * config.site.depth
        watch_circle = _positive("watch_circle", watch_circle, "m")
        try:
            lo, hi = (float(v) for v in tension_limits)
        except (TypeError, ValueError):
            raise ValueError(f"tension_limits must be a pair (low, high), "
                             f"got {tension_limits!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < 1.0 < hi):
            raise ValueError(f"tension_limits must satisfy 0 <= low < 1 < high (fractions of "
                             f"the still-water top tension), got {tension_limits!r}")
        if wave_ramp is not None:
            if isinstance(wave_ramp, bool) or not isinstance(wave_ramp, (int, float)) or \
                    not math.isfinite(wave_ramp) or wave_ramp < 0.0:
                raise ValueError(f"wave_ramp must be None or a duration >= 0 s, got {wave_ramp!r}")
            wave_ramp = float(wave_ramp)
            config = config.replace(**{"numerics.ramp_duration": wave_ramp})
        parse_tendon_loads(tendon_loads, config.numerics.n_nodes - 1)  # validates
        if not isinstance(tendon_loads, str):
            tendon_loads = int(tendon_loads)  # JSON-safe (numpy ints)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of "
                             f"{self.metadata['render_modes']}, got {render_mode!r}")

        self.config = config
        self.control_dt = control_dt
        self.episode_seconds = episode_seconds
        self.actuation = actuation
        self.tensioner = tensioner
        self.sea_distribution = sea_distribution
        self.reward_weights = weights
        self.watch_circle = watch_circle
        self.tension_limits = (lo, hi)
        self.wave_ramp = wave_ramp
        self.tendon_loads = tendon_loads
        self.render_mode = render_mode
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / control_dt}

        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.observation_space = spaces.Box(-OBS_CLIP, OBS_CLIP, shape=(len(OBSERVATION),),
                                            dtype=np.float32)

        # constants of the step loop (sea-state independent)
        self._t0 = config.tension_top_still
        self._tb0 = config.tension_bottom_still
        self._t_lo = lo * self._t0
        self._t_hi = hi * self._t0
        self._up = tensioner.stroke_max
        self._down = -tensioner.stroke_min
        self._s_scale = max(self._up, self._down) or 1.0
        self._effort_scale = tensioner.rate_max * control_dt
        self._w = (weights["alive"], weights["offset"], weights["tension"], weights["effort"],
                   weights["failure"])
        self._length = config.tendon.length
        self._models: OrderedDict[SeaState, Model] = OrderedDict()

        # episode state
        self._model: Model | None = None
        self._state: SimState | None = None
        self._sea: SeaState | None = None
        self._n_sub = 0
        self._current_hull = 0.0
        self._sea_dict: dict[str, Any] = {}
        self._n = 0
        self._tendon_length = self._length
        self._obs = np.zeros(len(OBSERVATION), dtype=np.float32)
        self._last_surge = 0.0
        self._last_t_top = 0.0
        self._ep_min_tension = self._step_min = math.inf
        self._ep_max_tension = self._step_max = -math.inf
        self._phys = (0.0,) * 7
        self._failure = ""
        self._terms = (0.0, 0.0, 0.0, 0.0, 0.0)
        self._cost = 0.0
        self._action = 0.0
        self._reset_seed: int | None = None
        self._renderer: Any = None
        if render_mode == "human":
            from .graphics import RerunViewer  # raises with what to install

            self._renderer = RerunViewer()

    # ------------------------------------------------------------------ properties
    @property
    def max_episode_steps(self) -> int:
        """Steps of an episode, ``round(episode_seconds / control_dt)`` (the time limit)."""
        return max(1, round(self.episode_seconds / self.control_dt))

    @property
    def sea_state(self) -> SeaState | None:
        """The sea state of the current episode (None before the first reset)."""
        return self._sea

    @property
    def failure(self) -> str:
        """Why the current episode terminated (one of ``FAILURE_REASONS``), ``""`` if it did not."""
        return self._failure

    @property
    def model(self) -> Model | None:
        """The physics model of the current episode (read-only use)."""
        return self._model

    @property
    def sim_state(self) -> SimState | None:
        """The physics state of the current episode (read-only use)."""
        return self._state

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode: draw (or pin) a sea state and start at its static equilibrium.

        :param seed: seeds ``self.np_random`` (as every Gymnasium env).
        :param options: ``{"sea_state": SeaState or dict of its fields}`` pins the sea state.
        :return: the observation and ``info`` (``sea_state`` as a dict, and the step keys).
        """
        super().reset(seed=seed)
        self._reset_seed = None if seed is None else int(seed)
        sea = None
        if options:
            unknown = sorted(set(options) - _OPTION_KEYS)
            if unknown:
                raise ValueError(f"unknown reset option(s) {unknown}; options are "
                                 f"{sorted(_OPTION_KEYS)}")
            pinned = options.get("sea_state")
            if isinstance(pinned, SeaState):
                sea = pinned
            elif isinstance(pinned, Mapping):
                sea = SeaState.from_dict(pinned)
            elif pinned is not None:
                raise ValueError("options['sea_state'] must be a SeaState or a dict of its "
                                 f"fields, got {type(pinned).__name__}")
        if sea is None:
            sea = self.sea_distribution.sample(self.np_random)
        model = self._model_for(sea)
        state = model.new_state("static")
        self._sea, self._model, self._state = sea, model, state
        self._n_sub = max(1, round(self.control_dt / model.dt))
        self._current_hull = model.current_hull  # per-episode constants (for telemetry)
        self._sea_dict = sea.to_dict()
        self._n = model.n
        self._tendon_length = model.cfg.tendon.length
        self._failure = ""
        self._terms = (0.0, 0.0, 0.0, 0.0, 0.0)
        self._cost = 0.0
        self._action = 0.0
        self._ep_min_tension = self._step_min = float(state.dg[lay.DG_V_MIN])
        self._ep_max_tension = self._step_max = float(state.dg[lay.DG_T_TOP])
        obs, _, self._last_surge, self._last_t_top = self._observe(state)
        self._obs = obs
        info = self._info(state, False, False)
        info["sea_state"] = sea.to_dict()
        if self.render_mode == "human":
            self.render()
        return obs.copy(), info

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Command the stroke and advance the physics by ``control_dt``.

        :param action: one number in [-1, 1] (array of shape (1,) or scalar); clipped if
            outside, NaN treated as 0.
        :return: ``(observation, reward, terminated, truncated, info)``; ``truncated`` is
            always False (the registered TimeLimit truncates).
        """
        state = self._state
        if state is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        # ---- action
        if type(action) is np.ndarray and action.size == 1:
            a = float(action.reshape(-1)[0])
        else:
            arr = np.asarray(action, dtype=float)
            if arr.size != 1:
                raise ValueError(f"action must be one number in [-1, 1] (shape (1,)), got "
                                 f"shape {arr.shape}")
            a = float(arr.reshape(-1)[0])
        invalid = a != a
        clipped = False
        if invalid:
            a = 0.0
        elif a > 1.0 or a < -1.0:
            a = 1.0 if a > 1.0 else -1.0
            clipped = True
        self._action = a
        if self._failure:  # stepping a terminated episode: nothing moves
            info = self._info(state, clipped, invalid)
            return self._obs.copy(), 0.0, True, False, info

        # ---- physics
        st = state.st
        stroke_prev = st[lay.ST_STROKE]
        state.command_stroke(a * self._up if a >= 0.0 else a * self._down)
        ext = state.extremes
        ext[0] = math.inf
        ext[2] = -math.inf
        ev = state.ev_count
        keel0 = ev[lay.EV_KEEL_DRY]
        deck0 = ev[lay.EV_DECK_WET]
        status = state.step(self._n_sub)[0]
        t_min = ext[0]
        t_max = ext[2]

        # ---- observation and failure
        obs, finite, surge, t_top = self._observe(state)
        dg = state.dg
        if status == lay.STATUS_NONFINITE or not finite:
            failure = "non_finite"
            obs, surge, t_top = self._obs, self._last_surge, self._last_t_top
        elif status == lay.STATUS_GEOMETRY:
            failure = "geometry"
        elif t_min <= 0.0:
            failure = "slack"
        elif t_max > self._t_hi:
            failure = "tension_max"
        elif ev[lay.EV_KEEL_DRY] > keel0 or dg[lay.DG_KEEL_DRY] > 0.5:
            failure = "keel_out_of_water"
        elif ev[lay.EV_DECK_WET] > deck0 or dg[lay.DG_DECK_WET] > 0.5:
            failure = "deck_under_water"
        else:
            failure = ""
        self._failure = failure
        self._obs, self._last_surge, self._last_t_top = obs, surge, t_top

        # ---- reward and cost (finite by construction: every term is capped)
        w_alive, w_offset, w_tension, w_effort, w_failure = self._w
        off = min(abs(surge) / self.watch_circle, 10.0)
        ten = min(abs(t_top - self._t0) / self._t0, 10.0)
        eff = 0.0
        if self._effort_scale > 0.0:
            eff = min(abs(float(st[lay.ST_STROKE] - stroke_prev)) / self._effort_scale, 1.0)
            if eff != eff:
                eff = 1.0
        r_offset = -w_offset * off * off
        r_tension = -w_tension * ten * ten
        r_effort = -w_effort * eff * eff
        r_failure = -w_failure if failure else 0.0
        self._terms = (w_alive, r_offset, r_tension, r_effort, r_failure)
        reward = w_alive + r_offset + r_tension + r_effort + r_failure
        if failure == "non_finite":  # extremes of a broken step mean nothing
            t_min, t_max = self._step_min, self._step_max
        cost = 0.0
        if t_min < self._t_lo:
            cost += (self._t_lo - t_min) / self._t0
        if t_max > self._t_hi:
            cost += (t_max - self._t_hi) / self._t0
        self._cost = min(float(cost), 10.0) if cost == cost else 10.0
        if math.isfinite(t_min) and math.isfinite(t_max):
            self._step_min, self._step_max = float(t_min), float(t_max)
            self._ep_min_tension = min(self._ep_min_tension, self._step_min)
            self._ep_max_tension = max(self._ep_max_tension, self._step_max)

        info = self._info(state, clipped, invalid)
        if self.render_mode == "human":
            self.render()
        return obs.copy(), float(reward), bool(failure), False, info

    def render(self) -> np.ndarray | None:
        """``"rgb_array"``: an (H, W, 3) uint8 image of the tendon, hull, water line, waves
        and current; ``"human"``: logs the frame to the rerun viewer; None: nothing."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode: pass render_mode='rgb_array' "
                            "or 'human' to TLPEnv")
            return None
        if self._state is None:
            raise gym.error.ResetNeeded("call reset() before render()")
        from . import graphics

        if self.render_mode == "rgb_array":
            if self._renderer is None:
                self._renderer = graphics.FrameRenderer()
            return self._renderer.draw(self)
        self._renderer.log(self)
        return None

    def close(self) -> None:
        """Release the renderer (safe to call twice)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------ loggers
    #: Keys of :meth:`telemetry_scalars`, in order: the non-array entries of
    #: :meth:`telemetry` except ``sea_state``.
    TELEMETRY_SCALARS: ClassVar[tuple[str, ...]] = (
        "time", "surge", "surge_velocity", "pitch", "pitch_rate", "setdown", "tension_top",
        "tension_bottom", "tension_min", "wave_elevation", "current_hull", "flow_hull",
        "hull_force", "stroke", "stroke_command", "stroke_rate", "keel_dry", "deck_wet",
        "action", "reward", "reward_alive", "reward_offset", "reward_tension",
        "reward_effort", "reward_failure", "cost", "failure", "episode_min_tension",
        "episode_max_tension",
    )
    _N_PHYSICAL = 18  # telemetry(): the physical scalars, then the tendon arrays, the rest

    def telemetry(self) -> dict[str, Any]:
        """The current state for loggers (one flat dict per step).

        Keys: everything of :meth:`~tlp_env.physics.model.SimState.snapshot` (SI units;
        ``tendon_x``, ``tendon_y``, ``tendon_velocity`` arrays, anchor first), plus ``action``
        (the last action after clipping, float in [-1, 1]), ``reward`` and the ``reward_*``
        terms of the last step, ``cost``, ``failure`` (str, ``""`` if none), ``sea_state``
        (dict of SeaState fields), ``episode_min_tension`` and ``episode_max_tension`` [N]
        (extremes since reset over every time step).

        Loggers that run every step can use the cheaper :meth:`telemetry_scalars` (the same
        values as a tuple, keys :attr:`TELEMETRY_SCALARS`) and :meth:`tendon_arrays`.
        """
        values = self.telemetry_scalars()
        keys = self.TELEMETRY_SCALARS
        k = self._N_PHYSICAL
        snap = dict(zip(keys[:k], values[:k], strict=True))
        snap["tendon_x"], snap["tendon_y"], snap["tendon_velocity"] = self.tendon_arrays()
        snap.update(zip(keys[k:], values[k:], strict=True))
        snap["sea_state"] = dict(self._sea_dict)  # a copy (its values are scalars)
        return snap

    def telemetry_scalars(self) -> tuple[Any, ...]:
        """The scalar entries of :meth:`telemetry` (all but the tendon arrays and
        ``sea_state``) as a tuple in the order of :attr:`TELEMETRY_SCALARS`: ``float``
        values, except ``keel_dry`` and ``deck_wet`` (``bool``) and ``failure`` (``str``).
        The same values as :meth:`telemetry`, without building a dict (for loggers that
        record every step). The first ``len(TELEMETRY_SCALARS) - 11`` are read from the
        physics state (:attr:`sim_state`), the rest are :meth:`telemetry_controls`."""
        state = self._state
        if state is None:
            raise gym.error.ResetNeeded("call reset() before telemetry()")
        z, zv, dg, st = state.z, state.zv, state.dg, state.st
        n = self._n
        return (
            float(st[lay.ST_TIME]), float(z[n - 1]), float(zv[n - 1]), float(z[n]),
            float(zv[n]), float(self._tendon_length - dg[lay.DG_L]),
            float(dg[lay.DG_T_TOP]), float(dg[lay.DG_T_BOTTOM]), float(dg[lay.DG_V_MIN]),
            float(dg[lay.DG_ETA]), self._current_hull, float(dg[lay.DG_U_HULL]),
            float(dg[lay.DG_F_HULL]), float(st[lay.ST_STROKE]), float(st[lay.ST_STROKE_CMD]),
            float(st[lay.ST_STROKE_RATE]), bool(dg[lay.DG_KEEL_DRY] > 0.5),
            bool(dg[lay.DG_DECK_WET] > 0.5), *self.telemetry_controls(),
        )

    def telemetry_controls(self) -> tuple[Any, ...]:
        """The last 11 entries of :meth:`telemetry_scalars`, those not read from the physics
        state: ``action``, ``reward``, the five ``reward_*`` terms, ``cost``, ``failure``,
        ``episode_min_tension``, ``episode_max_tension``."""
        terms = self._terms
        return (float(self._action), float(sum(terms)), terms[0], terms[1], terms[2],
                terms[3], terms[4], self._cost, self._failure, self._ep_min_tension,
                self._ep_max_tension)

    def tendon_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """New arrays ``(tendon_x, tendon_y, tendon_velocity)`` of :meth:`telemetry`: node
        heights above the anchor and lateral displacements [m], lateral velocities [m/s],
        anchor first."""
        state = self._state
        if state is None:
            raise gym.error.ResetNeeded("call reset() before telemetry()")
        n = self._n
        x, y, v = np.empty(n + 1), np.empty(n + 1), np.empty(n + 1)
        x[0] = y[0] = v[0] = 0.0  # the anchor
        # as SimState.snapshot(): the node heights are the sums of the segments' heights
        # (np.cumsum is np.add.accumulate, with more call overhead)
        np.add.accumulate(state.segment_heights[1:], out=x[1:])
        y[1:] = state.z[:n]
        v[1:] = state.zv[:n]
        return x, y, v

    def tendon_sources(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The physics arrays behind :meth:`tendon_arrays`, for compiled loggers: segment
        heights ``h``, coordinates ``z`` and their rates ``w`` (the state's own arrays:
        read them, do not write; updated in place by every step, new ones after
        :meth:`reset`). With ``n = len(h) - 1``:
        ``tendon_x = [0, cumsum(h[1:])]``, ``tendon_y = [0, z[:n]]``, ``tendon_velocity =
        [0, w[:n]]``."""
        state = self._state
        if state is None:
            raise gym.error.ResetNeeded("call reset() before telemetry()")
        return state.segment_heights, state.z, state.zv

    def env_kwargs(self) -> dict[str, Any]:
        """JSON-safe keyword arguments that rebuild this env with ``config`` (see
        :meth:`episode_metadata`)."""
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
        }

    def episode_metadata(self) -> dict[str, Any]:
        """What re-simulates the current episode exactly (JSON-safe).

        Keys: ``config`` (``TLPConfig.to_dict()`` of the effective config, the wave ramp
        applied), ``sea_state`` (dict), ``env_kwargs`` (:meth:`env_kwargs`), ``seed`` (the
        seed of the last ``reset``, None if it had none), ``env_id`` (None if not made by
        ``gymnasium.make``), ``physics_dt`` [s], ``substeps`` per control step, ``actuator``
        (the tensioner's limits), ``tendon_loads``. Replay: ``TLPEnv.from_episode_metadata(m)``
        then ``reset(options={"sea_state": m["sea_state"]})`` and the same actions.
        """
        if self._sea is None or self._model is None:
            raise gym.error.ResetNeeded("call reset() before episode_metadata()")
        return {
            "config": self.config.to_dict(),
            "sea_state": self._sea.to_dict(),
            "env_kwargs": self.env_kwargs(),
            "seed": self._reset_seed,
            "env_id": self.spec.id if self.spec is not None else None,
            "physics_dt": self._model.dt,
            "substeps": self._n_sub,
            "actuator": asdict(self.tensioner),
            "tendon_loads": self.tendon_loads,
        }

    @classmethod
    def from_episode_metadata(cls, metadata: Mapping[str, Any], **overrides: Any) -> TLPEnv:
        """Rebuild the env of :meth:`episode_metadata` (unwrapped; ``overrides`` replace
        keyword arguments, e.g. ``render_mode``)."""
        kwargs = dict(metadata["env_kwargs"])
        kwargs.update(overrides)
        return cls(config=TLPConfig.from_dict(metadata["config"]), **kwargs)

    # ------------------------------------------------------------------ internals
    def _model_for(self, sea: SeaState) -> Model:
        """The physics model of ``sea`` (an LRU cache: pinned sea states skip the static
        solve; models are read-only for the kernels)."""
        model = self._models.get(sea)
        if model is not None:
            self._models.move_to_end(sea)
            return model
        model = build_model(self.config, sea, tendon_loads=self.tendon_loads,
                            sync_dt=self.control_dt, actuator=self.tensioner)
        self._models[sea] = model
        if len(self._models) > _MODEL_CACHE_SIZE:
            self._models.popitem(last=False)
        return model

    def _observe(self, state: SimState) -> tuple[np.ndarray, bool, float, float]:
        """The scaled observation, whether the raw values were finite, surge [m] and top
        tension [N]."""
        z, zv, dg, st = state.z, state.zv, state.dg, state.st
        n = state.model.n
        raw = (z[n - 1], zv[n - 1], z[n], zv[n], dg[lay.DG_T_TOP], dg[lay.DG_T_BOTTOM],
               st[lay.ST_STROKE], st[lay.ST_STROKE_CMD], self._length - dg[lay.DG_L],
               dg[lay.DG_ETA], dg[lay.DG_U_HULL])
        finite = math.isfinite(sum(raw))  # inf or NaN anywhere (fsum would raise)
        t0, s = self._t0, self._s_scale
        obs = np.array((
            raw[0] / self.watch_circle, raw[1], raw[2] / _PITCH_SCALE, raw[3] / _PITCH_SCALE,
            (raw[4] - t0) / t0, (raw[5] - self._tb0) / t0, raw[6] / s, raw[7] / s, raw[8],
            raw[9] / _ETA_SCALE, raw[10] / _FLOW_SCALE, self._current_hull / _FLOW_SCALE,
        ))
        if not finite:
            np.nan_to_num(obs, copy=False, nan=0.0)
        obs.clip(-OBS_CLIP, OBS_CLIP, out=obs)  # in float64: the float32 cast cannot overflow
        obs = obs.astype(np.float32)
        return obs, finite, float(raw[0]), float(raw[4])

    def _info(self, state: SimState, clipped: bool, invalid: bool) -> dict[str, Any]:
        """The step ``info`` (physical values of the last finite state)."""
        if self._failure != "non_finite":
            z, dg, st = state.z, state.dg, state.st
            n = state.model.n
            self._phys = (float(st[lay.ST_TIME]), float(z[n - 1]), float(z[n]),
                          float(self._length - dg[lay.DG_L]), float(dg[lay.DG_T_TOP]),
                          float(dg[lay.DG_T_BOTTOM]), float(st[lay.ST_STROKE]))
        time, surge, pitch, setdown, t_top, t_bottom, stroke = self._phys
        terms = self._terms
        return {
            "reward_alive": terms[0], "reward_offset": terms[1], "reward_tension": terms[2],
            "reward_effort": terms[3], "reward_failure": terms[4],
            "cost": self._cost, "failure": self._failure, "time": time,
            "surge": surge, "pitch": pitch, "setdown": setdown,
            "tension_top": t_top, "tension_bottom": t_bottom,
            "tension_min": self._step_min, "tension_max": self._step_max,
            "stroke": stroke, "action_clipped": clipped, "action_invalid": invalid,
        }

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None  # figures and viewer connections do not pickle
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        if self.render_mode == "human":
            from .graphics import RerunViewer

            self._renderer = RerunViewer()


def make_time_limited(**kwargs: Any) -> gym.Env:
    """Entry point of the registered ids: ``TLPEnv(**kwargs)`` in a ``TimeLimit`` of
    ``round(episode_seconds / control_dt)`` steps (so the limit follows the kwargs)."""
    env = TLPEnv(**kwargs)
    return gym.wrappers.TimeLimit(env, max_episode_steps=env.max_episode_steps)


make_time_limited.metadata = TLPEnv.metadata  # type: ignore[attr-defined]
