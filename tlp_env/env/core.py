"""The Gymnasium environment of the single-tendon TLP: station keeping with a top tensioner.

The environment is a thin layer over the physics core: every control step commands the
tensioner's stroke (:meth:`~tlp_env.model.model.SimState.command_stroke`) and advances the
one copy of the physics (:meth:`~tlp_env.model.model.SimState.step`); nothing physical is
computed here. The settings are validated by :mod:`.settings`, the observation is scaled
by :mod:`.observation`, the reward, cost and termination are :mod:`.reward`'s functions
(called by :mod:`.step_parts`, which a task overrides), and rendering lives in
:mod:`tlp_env.env.render`. See :class:`TLPEnv` for the specification
and ``docs/env.md`` for a guide.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any, ClassVar, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..model.model import Actuator, Model, SimState
from ..params.config import TLPConfig
from ..physics import layout as lay
from ..physics import quantities
from ..sea import SeaState
from ..sea.distribution import SeaStateDistribution
from . import render
from .action import parse_action
from .loggers import LoggerInterface
from .observation import markdown_table
from .reward import (
    REWARD_TERMS,
    failure_of,
    reward_terms,
    reward_terms_v1,
)
from .settings import OBS_CLIP, RENDER_MODES, EnvSettings
from .step_parts import INFO_KEYS, StepParts

__all__ = ["TLPEnv"]

#: Most physics steps in one control step (a tiny ``numerics.dt`` would stall ``step()``
#: for hours: refused at ``reset()``).
MAX_SUBSTEPS = 1_000_000
_OPTION_KEYS = frozenset({"sea_state"})


class TLPEnv(StepParts, LoggerInterface, gym.Env[np.ndarray, np.ndarray]):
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
    :mod:`tlp_env.sea.distribution`) using ``self.np_random``, and starts at the static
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

{observation_table}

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
    | ``config`` | ``presets.quarter_issc()`` | the platform (:class:`~tlp_env.TLPConfig`) |
    | ``control_dt`` | 1.0 | control step [s]; the physics time step divides it |
    | ``episode_seconds`` | 600.0 | episode length [s] (sets the registered time limit) |
    | ``actuation`` | True | False: tensioner locked (the passive platform) |
    | ``tensioner`` | ``DEFAULT_TENSIONER`` | an :class:`~tlp_env.model.model.Actuator` or dict |
    | ``sea_distribution`` | ``SeaStateDistribution()`` | distribution (or its dict) of episodes |
    | ``reward_weights`` | ``REWARD_WEIGHTS`` | overrides of the weights (see Rewards) |
    | ``watch_circle`` | 5 % of depth | offset normalisation radius [m] |
    | ``tension_limits`` | (0.1, 2.0) | allowable band, fractions of T0 |
    | ``wave_ramp`` | 30.0 | wave ramp [s]; None keeps ``config.numerics.ramp_duration`` |
    | ``tendon_loads`` | ``"all"`` | the paper's load case: ``"all"``, ``"hull"`` or int k |
    | ``render_mode`` | None | ``"rgb_array"`` (matplotlib) or ``"human"`` (rerun viewer) |
    | ``task`` | ``"v0"`` | ``"v0"``, ``"v1"``, ``"v2"``: observation, reward and cost |
    | ``sensor_noise`` | 0.0 | multiplier [-] of each instrument's noise (0: exact readings) |
    | ``sensor_delay`` | 0.0 | delay of every reading [s], whole control steps |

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
    * v1 (``task="v1"``, ids ``tlp_env/StationKeeping-v1`` and ``tlp_env/Passive-v1``,
      :mod:`tlp_env.env.v1`): the platform with topsides and wave drift, episodes of the
      site climate :class:`~tlp_env.sea.climate.SiteClimate` (storms, eddy onsets and
      decays, gusts), one hour long, the anemometer in the observation, a reward and cost
      of the watch circle (docs/env.md, "v1"). v0 is unchanged.
    * v2 (``task="v2"``, :class:`~tlp_env.env.v2.TLPEnvV2`): reward and cost apart, fatigue,
      noisy sensors, drawn coefficients (docs/env.md, "v2").
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": list(RENDER_MODES), "render_fps": 1}
    #: The ``info`` keys of the reward terms, in the order of ``self._terms``.
    REWARD_KEYS: ClassVar[tuple[str, ...]] = REWARD_TERMS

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
        task: str = "v0",
        sensor_noise: float = 0.0,
        sensor_delay: float = 0.0,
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
        :param task: ``"v0"``, ``"v1"`` or ``"v2"``: observation table, reward, cost (docs/env.md).
        :param sensor_noise: multiplier [-] (>= 0, <= 100) of each instrument's noise
            (``ObservationEntry.noise``); 0 (default): exact readings.
        :param sensor_delay: delay of every reading [s], a whole number of control steps
            (>= 0, <= 600); 0 (default): none.
        """
        super().__init__()
        settings = EnvSettings.from_kwargs(
            config=config, control_dt=control_dt, episode_seconds=episode_seconds,
            actuation=actuation, tensioner=tensioner, sea_distribution=sea_distribution,
            reward_weights=reward_weights, watch_circle=watch_circle,
            tension_limits=tension_limits, wave_ramp=wave_ramp, tendon_loads=tendon_loads,
            render_mode=render_mode, task=task, sensor_noise=sensor_noise,
            sensor_delay=sensor_delay)
        self.settings = settings
        self.config = settings.config
        self.control_dt = settings.control_dt
        self.episode_seconds = settings.episode_seconds
        self.actuation = settings.actuation
        self.tensioner = settings.tensioner
        self.sea_distribution = settings.sea_distribution
        self.reward_weights = settings.reward_weights
        self.watch_circle = settings.watch_circle
        self.tension_limits = settings.tension_limits
        self.wave_ramp = settings.wave_ramp
        self.tendon_loads = settings.tendon_loads
        self.render_mode = settings.render_mode
        self.task = settings.task
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / settings.control_dt}

        self._observer = self._make_observer(settings)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.observation_space = spaces.Box(-OBS_CLIP, OBS_CLIP, shape=(self._observer.size,),
                                            dtype=np.float32)

        # constants of the step loop (sea-state independent)
        self._t0 = settings.tension_top_still
        self._t_lo, self._t_hi = settings.tension_band
        self._up = settings.tensioner.stroke_max
        self._down = -settings.tensioner.stroke_min
        self._effort_scale = settings.effort_scale
        w = settings.reward_weights
        self._v1 = settings.task == "v1"
        # the weights in the order of the task's reward function (that of its defaults)
        self._w = tuple(w[k] for k in settings.weight_keys)
        self._reward_terms = reward_terms_v1 if self._v1 else reward_terms
        self._regime: dict[str, Any] = {}
        self._noise_seed: int | None = None
        self._models: OrderedDict[Any, Model] = OrderedDict()  # _cached_model's
        self._values = np.zeros(len(quantities.QUANTITIES))
        self._tel_values = np.zeros(len(quantities.TELEMETRY))

        # episode state
        self._model: Model | None = None
        self._state: SimState | None = None
        self._sea: SeaState | None = None
        self._n_sub = 0
        self._sea_dict: dict[str, Any] = {}
        self._n = 0
        self._obs = np.zeros(self._observer.size, dtype=np.float32)
        self._last_surge = 0.0
        self._last_t_top = 0.0
        self._ep_min_tension = self._step_min = math.inf
        self._ep_max_tension = self._step_max = -math.inf
        self._info_values = (0.0,) * len(INFO_KEYS)
        self._failure = ""
        self._terms = (0.0,) * len(self.REWARD_KEYS)
        self._cost = 0.0
        self._action = 0.0
        self._reset_seed: int | None = None
        self._renderer: Any = None
        if render_mode == "human":
            self._renderer = render.RerunViewer()

    # ------------------------------------------------------------------ properties
    @property
    def max_episode_steps(self) -> int:
        """Steps of an episode, ``round(episode_seconds / control_dt)`` (the time limit)."""
        return self.settings.max_episode_steps

    @property
    def sea_state(self) -> SeaState | None:
        """The sea state of the current episode (None before the first reset)."""
        return self._sea

    @property
    def failure(self) -> str:
        """Why the current episode terminated (one of ``FAILURE_REASONS``), ``""`` if it did not."""
        return self._failure

    def static_failure(self) -> tuple[str, str]:
        """The termination that the reset state (the static equilibrium under the drawn
        current and mean wind, before any wave) already meets, and why in words:
        ``("", "")`` if none; e.g. ``("tension_max", "top tension 121.5 MN above the
        allowable 69.2 MN (tension_limits[1] x T0)")`` in a current the platform cannot hold.
        The first step of such an episode terminates; ``tlp run`` refuses it up front."""
        state = self._require_state("static_failure")
        dg = state.dg
        t_min, t_top = float(dg[lay.DG_V_MIN]), float(dg[lay.DG_T_TOP])
        why = failure_of(lay.STATUS_OK, True, t_min, t_top, self._t_hi,
                         dg[lay.DG_KEEL_DRY] > 0.5, dg[lay.DG_DECK_WET] > 0.5)
        words = {"slack": f"smallest tendon tension {t_min / 1e6:.1f} MN, <= 0",
                 "tension_max": f"top tension {t_top / 1e6:.1f} MN above the allowable "
                                f"{self._t_hi / 1e6:.1f} MN (tension_limits[1] x T0)",
                 "keel_out_of_water": "the set-down lifts the keel out of the water",
                 "deck_under_water": "the set-down puts the deck under water"}
        return why, words.get(why, why)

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
        self._regime = {}
        if sea is None or self._observer.noisy:
            # with sensor noise, a pinned sea state is drawn too (and discarded), so that
            # the noise that follows from np_random is that of the drawn episode
            drawn, regime = self.sea_distribution.draw(self.np_random)
            if sea is None:
                sea, self._regime = drawn, regime or {}
        self._noise_seed = self._observer.noise_seed(self.np_random)
        model = self._model_for(sea)
        state = model.new_state("static")
        self._sea, self._model, self._state = sea, model, state
        self._n_sub = max(1, round(self.control_dt / model.dt))
        if self._n_sub > MAX_SUBSTEPS:
            raise ValueError(
                f"control_dt {self.control_dt:g} s is {self._n_sub:.3g} physics steps of "
                f"{model.dt:.3g} s; the limit is {MAX_SUBSTEPS:g} (numerics.dt too small)")
        self._sea_dict = sea.to_dict()
        self._n = model.n
        self._failure = ""
        self._terms = (0.0,) * len(self.REWARD_KEYS)
        self._cost = 0.0
        self._action = 0.0
        self._ep_min_tension = self._step_min = float(state.dg[lay.DG_V_MIN])
        self._ep_max_tension = self._step_max = float(state.dg[lay.DG_T_TOP])
        obs, _, self._last_surge, self._last_t_top = self._observe(state, first=True)
        self._obs = obs
        info = self._info(state, False, False)
        info["sea_state"] = sea.to_dict()
        if self._regime:
            info["regime"] = dict(self._regime)
        if self.render_mode == "human":
            self.render()
        return obs.copy(), info

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Command the stroke and advance the physics by ``control_dt``.

        :param action: one real number in [-1, 1] (array of shape (1,) or scalar); clipped if
            outside, NaN treated as 0; anything else raises ``ValueError``.
        :return: ``(observation, reward, terminated, truncated, info)``; ``truncated`` is
            always False (the registered TimeLimit truncates).
        """
        state = self._require_state("step")
        a, clipped, invalid = parse_action(action)
        self._action = a
        if self._failure:  # stepping a terminated episode: nothing moves
            info = self._info(state, clipped, invalid)
            return self._obs.copy(), 0.0, True, False, info

        # ---- physics
        st = state.st
        stroke_prev = st[lay.ST_STROKE]
        state.command_stroke(a * self._up if a >= 0.0 else a * self._down)
        extremes = state.extremes  # the step's own extremes: reset, then kept by the kernel
        extremes[lay.EX_V_MIN] = math.inf
        extremes[lay.EX_T_TOP_MAX] = -math.inf
        ev = state.ev_count
        keel0 = ev[lay.EV_KEEL_DRY]
        deck0 = ev[lay.EV_DECK_WET]
        status = state.step(self._n_sub)[0]
        t_min = extremes[lay.EX_V_MIN]  # least vertical tension over the step [N]
        t_max = extremes[lay.EX_T_TOP_MAX]  # greatest top tension over the step [N]

        # ---- observation and failure
        obs, finite, surge, t_top = self._observe(state)
        dg = state.dg
        failure = failure_of(status, finite, t_min, t_max, self._t_hi,
                             ev[lay.EV_KEEL_DRY] > keel0 or dg[lay.DG_KEEL_DRY] > 0.5,
                             ev[lay.EV_DECK_WET] > deck0 or dg[lay.DG_DECK_WET] > 0.5)
        if failure == "non_finite":
            obs, surge, t_top = self._obs, self._last_surge, self._last_t_top
        self._failure = failure
        self._obs, self._last_surge, self._last_t_top = obs, surge, t_top

        # ---- reward and cost (finite by construction: every term is capped)
        if failure == "non_finite":  # extremes of a broken step mean nothing
            t_min, t_max = self._step_min, self._step_max
        reward = self._score(surge, t_top, float(st[lay.ST_STROKE] - stroke_prev), t_min,
                             t_max, failure)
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
        self._require_state("render")
        if self.render_mode == "rgb_array":
            if self._renderer is None:
                self._renderer = render.FrameRenderer()
            return self._renderer.draw(self)
        self._renderer.log(self)
        return None

    def close(self) -> None:
        """Release the renderer (safe to call twice)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None  # figures and viewer connections do not pickle
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        if self.render_mode == "human":
            self._renderer = render.RerunViewer()


# the public name (recordings' metadata and pickles refer to ``tlp_env.env:TLPEnv``)
TLPEnv.__module__ = "tlp_env.env"
TLPEnv.__doc__ = (TLPEnv.__doc__ or "").replace(
    "{observation_table}", "\n".join("    " + line for line in markdown_table().splitlines()))
