"""Classical station-keeping controllers with the stable-baselines3 ``predict`` interface.

* :class:`PassiveController`: no action (the neutral stroke, ``a = 0``).
* :class:`ScheduledController`: the tensioner stroke scheduled on the measured mean current,
  plus surge-velocity feedback; :data:`TUNED_GAINS` are its gains tuned on training sea
  states (:func:`tune_scheduled_controller`, ``docs/agents.md``).

Both take observations of :class:`tlp_env.TLPEnv` (one of shape ``(12,)`` or a batch
``(n, 12)``) and return actions in ``[-1, 1]`` of shape ``(1,)`` or ``(n, 1)``, so they run
wherever an SB3 model does (``stable_baselines3.common.evaluation.evaluate_policy``, the
evaluation of :mod:`agents.evaluate`).

The control law ``a = clip(ramp(|u|) + k_v sign(y) v_f, -1, 1)``, why it has this form and
its tuning table: ``docs/agents.md``, "Baselines".

The readings are found by :mod:`agents.observations` (``layout=``: v0 by default, v1 and
v2 for :mod:`agents.controllers`). This module imports numpy and :mod:`tlp_env.env` (the
observation table; gymnasium in the tuning function).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from tlp_env.env import OBSERVATION, OBSERVATION_INDEX

from .observations import ObservationLayout, as_layout, batch, restart

__all__ = [
    "CURRENT_SCALE",
    "TUNED_GAINS",
    "PassiveController",
    "ScheduledController",
    "ScheduledGains",
    "tune_scheduled_controller",
]

_CURRENT = OBSERVATION_INDEX["current_hull"]
#: Scaling of the averaged current-meter observation ``current_hull`` [m/s per unit], the
#: env's own (``OBSERVATION`` entry "current_hull").
CURRENT_SCALE = float(OBSERVATION[_CURRENT].scale)


def finite_fields(gains: Any, names: Sequence[str]) -> None:
    """Check that the fields ``names`` of the frozen dataclass ``gains`` are finite numbers
    and store them as floats (the gains' ``__post_init__``).

    :raises ValueError: ``"<Class>.<field> must be a finite number, got ..."``.
    """
    for name in names:
        v = getattr(gains, name)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{type(gains).__name__}.{name} must be a finite number, got {v!r}")
        object.__setattr__(gains, name, float(v))


def positive_control_dt(control_dt: Any) -> float:
    """``control_dt`` [s] as a float (the controllers' filter sample time).

    :raises ValueError: not a finite number > 0.
    """
    if not (isinstance(control_dt, (int, float)) and math.isfinite(control_dt)
            and control_dt > 0.0):
        raise ValueError(f"control_dt must be > 0 s, got {control_dt!r}")
    return float(control_dt)


class PassiveController:
    """The passive platform: always the neutral stroke (``a = 0``).

    ``predict`` has the signature of ``stable_baselines3``'s ``BaseAlgorithm.predict``;
    ``layout`` (:mod:`agents.observations`), when given, checks the observation's size.
    """

    name = "passive"

    def __init__(self, *, layout: str | ObservationLayout | None = None) -> None:
        self.layout = None if layout is None else as_layout(layout)

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, None]:
        """Zero action(s).

        :param observation: one observation ``(size,)`` or a batch ``(n, size)``.
        :param state: ignored (stateless).
        :param episode_start: ignored.
        :param deterministic: ignored (deterministic).
        :return: ``(action, None)``, action of shape ``(1,)`` or ``(n, 1)`` (float32).
        """
        arr, single = batch(observation, self.layout or as_layout("v0"),
                            check_size=self.layout is not None)
        action = np.zeros((arr.shape[0], 1), dtype=np.float32)
        return (action[0] if single else action), None


@dataclass(frozen=True, kw_only=True)
class ScheduledGains:
    """Gains of :class:`ScheduledController`.

    Attributes
    ----------
    current_start : float
        ``u_0`` [m/s]: below this measured current speed the scheduled stroke is 0.
    current_full : float
        ``u_1`` [m/s] (> ``u_0``): at and above it the scheduled stroke is full pull-in (+1).
    velocity_gain : float
        ``k_v`` [1 / (m/s)]: action per m/s of filtered surge velocity away from the
        wellhead (0: no feedback).
    velocity_filter : float
        ``tau_v`` [s] (> 0): time constant of the low-pass filter of the surge velocity.
    """

    current_start: float = 0.9
    current_full: float = 1.7
    velocity_gain: float = 0.0
    velocity_filter: float = 10.0

    def __post_init__(self) -> None:
        finite_fields(self, ("current_start", "current_full", "velocity_gain",
                             "velocity_filter"))
        if not 0.0 <= self.current_start < self.current_full:
            raise ValueError("ScheduledGains needs 0 <= current_start < current_full [m/s], got "
                             f"{self.current_start} and {self.current_full}")
        if self.velocity_filter <= 0.0:
            raise ValueError(f"ScheduledGains.velocity_filter must be > 0 s, "
                             f"got {self.velocity_filter}")


TUNED_GAINS = ScheduledGains(current_start=0.9, current_full=1.7, velocity_gain=0.0,
                             velocity_filter=10.0)
"""Gains tuned on the training sea states ``agents.sea_states.TUNING_SEEDS`` with
:func:`tune_scheduled_controller` (``docs/agents.md`` gives the tuning table)."""


class ScheduledController:
    """Tension scheduled on the measured mean current plus surge-velocity feedback.

    ``a = clip(ramp(|u|) + k_v sign(y) v_f, -1, 1)``, ``ramp(|u|) = clip((|u| - u_0) / (u_1 -
    u_0), 0, 1)``, with ``u`` the current [m/s], ``y`` the surge [m] and ``v_f`` the surge
    velocity [m/s] through a first-order low-pass of time constant ``tau_v`` [s].

    Parameters
    ----------
    gains : ScheduledGains, optional
        The gains (default :data:`TUNED_GAINS`).
    control_dt : float
        Control step of the environment [s] (the filter's sample time), > 0.
    layout : str or ObservationLayout
        Where the readings are in the observation (:mod:`agents.observations`; default
        ``"v0"``, the 12 entries of ``tlp_env.env.OBSERVATION``).
    """

    name = "baseline"

    def __init__(self, gains: ScheduledGains | None = None, *, control_dt: float = 1.0,
                 layout: str | ObservationLayout = "v0") -> None:
        self.gains = TUNED_GAINS if gains is None else gains
        self.control_dt = positive_control_dt(control_dt)
        self.layout = as_layout(layout)
        self._alpha = 1.0 - math.exp(-self.control_dt / self.gains.velocity_filter)

    def schedule(self, current: Any) -> np.ndarray:
        """The scheduled action (no feedback) for measured current(s) ``current`` [m/s]."""
        g = self.gains
        u = np.abs(np.asarray(current, dtype=np.float64))
        return np.clip((u - g.current_start) / (g.current_full - g.current_start), 0.0, 1.0)

    def predict(self, observation: Any, state: np.ndarray | None = None,
                episode_start: Any = None, deterministic: bool = True
                ) -> tuple[np.ndarray, np.ndarray]:
        """The action(s) for observation(s) of :class:`tlp_env.TLPEnv`.

        :param observation: one observation or a batch ``(n, size)`` of the controller's
            layout (``tlp_env.env.OBSERVATION``: 12 entries, by default).
        :param state: the filtered surge velocity [m/s] returned by the previous call, shape
            ``(n,)``; None starts the filter (as at an episode start).
        :param episode_start: bool(s) of shape ``(n,)``: restart the filter of those
            environments (SB3's convention; True after a reset).
        :param deterministic: ignored (deterministic).
        :return: ``(action, state)``: action of shape ``(1,)`` or ``(n, 1)`` (float32) and the
            new filter state ``(n,)``, to pass back on the next call.
        """
        lay = self.layout
        arr, single = batch(observation, lay)
        v = lay.si(arr, "surge_velocity")
        prev = restart(state, v, episode_start)
        vf = prev + self._alpha * (v - prev)  # = v at a (re)start: prev = v
        u = lay.si(arr, "current")
        y = arr[:, lay.index["surge"]]
        a = self.schedule(u) + self.gains.velocity_gain * np.sign(y) * vf
        action = np.clip(a, -1.0, 1.0).astype(np.float32)[:, None]
        return (action[0] if single else action), vf


# ---------------------------------------------------------------------------- tuning
def _episode_return(env: Any, policy: Any, sea: Any) -> float:
    obs, _ = env.reset(options={"sea_state": sea})
    state, start, total = None, True, 0.0
    while True:
        action, state = policy.predict(obs, state=state, episode_start=np.array([start]))
        start = False
        obs, reward, terminated, truncated, _ = env.step(action)
        total += float(reward)
        if terminated or truncated:
            return total


def tune_scheduled_controller(
    seeds: Iterable[int] | None = None,
    *,
    current_start: Sequence[float] = (0.6, 0.8, 0.9, 1.0, 1.1, 1.2),
    current_full: Sequence[float] = (1.3, 1.5, 1.6, 1.7, 1.9, 2.2),
    velocity_gain: Sequence[float] = (0.0, 0.5, 2.0, 8.0, -2.0),
    velocity_filter: float = 10.0,
    env_kwargs: dict[str, Any] | None = None,
) -> tuple[ScheduledGains, list[dict[str, float]]]:
    """Tune :class:`ScheduledController` on training sea states: maximise the mean return.

    Two stages, each a grid: the schedule ``(u_0, u_1)`` without feedback, then the
    velocity gain ``k_v`` with the best schedule. Each candidate runs one episode per
    seed, the same (pinned) sea states for all.

    :param seeds: seeds of the sea states (default ``agents.sea_states.TUNING_SEEDS``,
        training range).
    :param current_start: grid of ``u_0`` [m/s].
    :param current_full: grid of ``u_1`` [m/s] (pairs with ``u_1 <= u_0`` are skipped).
    :param velocity_gain: grid of ``k_v`` [1/(m/s)].
    :param velocity_filter: ``tau_v`` [s] (fixed).
    :param env_kwargs: keyword arguments of ``gymnasium.make("tlp_env/StationKeeping-v0")``.
    :return: the best gains and the table of every candidate (gains and mean return).
    """
    import gymnasium as gym

    import tlp_env  # noqa: F401 - registers the ids

    from .sea_states import TUNING_SEEDS, draw_sea_states

    seeds = list(TUNING_SEEDS if seeds is None else seeds)
    env = gym.make("tlp_env/StationKeeping-v0", **(env_kwargs or {}))
    dist = env.unwrapped.sea_distribution
    seas = [draw_sea_states(1, s, dist)[0] for s in seeds]
    control_dt = env.unwrapped.control_dt
    table: list[dict[str, float]] = []

    def score(gains: ScheduledGains) -> float:
        ctrl = ScheduledController(gains, control_dt=control_dt)
        value = float(np.mean([_episode_return(env, ctrl, sea) for sea in seas]))
        table.append({**asdict(gains), "mean_return": value})
        return value

    best: tuple[float, ScheduledGains] | None = None
    for u0, u1 in itertools.product(current_start, current_full):
        if u1 <= u0:
            continue
        g = ScheduledGains(current_start=u0, current_full=u1, velocity_gain=0.0,
                           velocity_filter=velocity_filter)
        s = score(g)
        if best is None or s > best[0]:
            best = (s, g)
    assert best is not None, "empty grid"
    for kv in velocity_gain:
        if kv == 0.0:
            continue
        g = ScheduledGains(current_start=best[1].current_start,
                           current_full=best[1].current_full, velocity_gain=kv,
                           velocity_filter=velocity_filter)
        s = score(g)
        if s > best[0]:
            best = (s, g)
    env.close()
    return best[1], table
