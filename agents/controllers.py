"""Deployable station-keeping controllers of v1 and v2 (``tlp_env/StationKeeping-v1``, ``-v2``).

Every controller has stable-baselines3's ``predict(observation, state, episode_start,
deterministic) -> (action, state)`` for one observation ``(14,)`` or a batch ``(n, 14)``
(scaled as in :data:`tlp_env.env.observation.OBSERVATION_V1`), a ``name``,
``deployable = True`` (it reads only the observation) and a ``reset(env)`` hook (a no-op
for these: called after each ``env.reset`` by :func:`agents.evaluate.run_episode`).
``state`` carries the filters; ``episode_start`` (True after a reset) restarts them.

* :class:`PassiveV1` (``"passive"``): the neutral stroke.
* :class:`BaselineV1` (``"baseline"``): :class:`agents.baselines.ScheduledController`
  (stroke scheduled on the measured mean current plus surge-velocity feedback) with
  :data:`V1_SCHEDULED_GAINS`, re-tuned on v1.
* :class:`DampingController` (``"damping"``): an offset bias plus semi-active parametric
  damping of the surge mode, ``a = clip(bias(|y_f|) + k_d min(|y_f| / R, 1) sign(y_f) v_f,
  -1, 1)``, :data:`DAMPING_GAINS`.
* :class:`agents.lqg.LQGController` (``"lqg"``): LQR + Kalman filter on the reduced surge
  model :mod:`agents.surge_model`.

:data:`V1_CONTROLLERS` maps the names to factories ``f(control_dt) -> policy`` and
:func:`v1_policies` builds them in that order.

The derivation of the gains and the v1 grid that tuned them: ``docs/agents.md``, "How the
controllers work and were derived".

This module imports numpy, :mod:`agents.baselines` and :mod:`agents.observations`
(:mod:`tlp_env.env`); :mod:`agents.lqg` when the LQG is made.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .baselines import (
    PassiveController,
    ScheduledController,
    ScheduledGains,
    finite_fields,
    positive_control_dt,
)
from .observations import ObservationLayout, as_layout, batch, restart
from .tuned_params import tuned_parameters

__all__ = [
    "CONTROLLERS",
    "DAMPING_GAINS",
    "DAMPING_GAINS_V2",
    "V1_CONTROLLERS",
    "V1_SCHEDULED_GAINS",
    "V2_CONTROLLERS",
    "V2_SCHEDULED_GAINS",
    "BaselineV1",
    "DampingController",
    "DampingGains",
    "PassiveV1",
    "policies",
    "tuned_damping_gains_v2",
    "tuned_scheduled_gains_v2",
    "v1_policies",
]


class PassiveV1(PassiveController):
    """The neutral stroke (``a = 0``) on v1 observations (14 entries; ``layout="v2"``: v2's
    13)."""

    name = "passive"
    deployable = True

    def __init__(self, *, layout: str | ObservationLayout = "v1") -> None:
        super().__init__(layout=layout)

    def reset(self, env: Any = None) -> None:
        """No-op (stateless)."""


V1_SCHEDULED_GAINS = ScheduledGains(current_start=0.3, current_full=1.3, velocity_gain=0.0,
                                    velocity_filter=10.0)
"""Gains of :class:`BaselineV1` tuned on v1 (``docs/agents.md``, "How the controllers work")."""

V2_SCHEDULED_GAINS = ScheduledGains(current_start=0.3, current_full=0.5, velocity_gain=0.0,
                                    velocity_filter=10.0)
"""Gains of :class:`BaselineV1` on v2, derived, not tuned (``docs/agents.md``, "v2"): the
start of the tuning; the default is :func:`tuned_scheduled_gains_v2`."""


def tuned_scheduled_gains_v2() -> ScheduledGains:
    """The committed tuned gains of the v2 schedule (``agents/tuned/v2_baseline.json``)."""
    return ScheduledGains(**tuned_parameters("baseline"))


class BaselineV1(ScheduledController):
    """:class:`~agents.baselines.ScheduledController` on v1 observations with the v1 gains
    :data:`V1_SCHEDULED_GAINS`; ``layout="v2"``: on v2's (its ADCP current) with the tuned
    :func:`tuned_scheduled_gains_v2` (the derived :data:`V2_SCHEDULED_GAINS` by name)."""

    name = "baseline"
    deployable = True

    def __init__(self, gains: ScheduledGains | None = None, *, control_dt: float = 1.0,
                 layout: str | ObservationLayout = "v1") -> None:
        lay = as_layout(layout)
        if gains is None:
            gains = tuned_scheduled_gains_v2() if lay.version == "v2" else V1_SCHEDULED_GAINS
        super().__init__(gains, control_dt=control_dt, layout=lay)

    def reset(self, env: Any = None) -> None:
        """No-op (the filter lives in ``state``)."""


@dataclass(frozen=True, kw_only=True)
class DampingGains:
    """Gains of :class:`DampingController`.

    Attributes
    ----------
    bias_start : float
        ``b_0`` [-]: filtered offset (fraction of the watch circle) where the bias starts.
    bias_full : float
        ``b_1`` [-] (> ``b_0``): where the bias reaches full pull-in.
    damping_gain : float
        ``k_d`` [1/(m/s)]: action per m/s of filtered surge velocity away from the wellhead,
        at the watch circle (scaled by ``min(|y_f| / R, 1)``).
    filter_time : float
        ``tau`` [s] (> 0) of the low-pass filters of surge and surge velocity.
    """

    bias_start: float = 0.3
    bias_full: float = 0.7
    damping_gain: float = 10.0
    filter_time: float = 8.0

    def __post_init__(self) -> None:
        finite_fields(self, ("bias_start", "bias_full", "damping_gain", "filter_time"))
        if not 0.0 <= self.bias_start < self.bias_full:
            raise ValueError("DampingGains needs 0 <= bias_start < bias_full")
        if self.filter_time <= 0.0:
            raise ValueError("DampingGains.filter_time must be > 0 s")


DAMPING_GAINS = DampingGains(bias_start=0.2, bias_full=0.6, damping_gain=2.0, filter_time=8.0)
"""Gains of :class:`DampingController` tuned on v1 (``docs/agents.md``, "How the
controllers work")."""

DAMPING_GAINS_V2 = DampingGains(bias_start=0.02, bias_full=0.05, damping_gain=2.0,
                                filter_time=8.0)
"""Gains of :class:`DampingController` on v2, derived, not tuned (``docs/agents.md``, "v2"):
the start of the tuning; the default is :func:`tuned_damping_gains_v2`."""


def tuned_damping_gains_v2() -> DampingGains:
    """The committed tuned gains of the v2 damping controller
    (``agents/tuned/v2_damping.json``)."""
    return DampingGains(**tuned_parameters("damping"))


class DampingController:
    """Offset bias plus semi-active parametric damping of the surge mode (module docstring).

    Parameters
    ----------
    gains : DampingGains, optional
        Default :data:`DAMPING_GAINS` (v1), :func:`tuned_damping_gains_v2` (v2).
    control_dt : float
        Control step [s] (the filters' sample time), > 0.
    layout : str or ObservationLayout
        The observation read (:mod:`agents.observations`; default ``"v1"``).
    """

    name = "damping"
    deployable = True

    def __init__(self, gains: DampingGains | None = None, *, control_dt: float = 1.0,
                 layout: str | ObservationLayout = "v1") -> None:
        self.layout = as_layout(layout)
        if gains is None:
            gains = tuned_damping_gains_v2() if self.layout.version == "v2" else DAMPING_GAINS
        self.gains = gains
        self.control_dt = positive_control_dt(control_dt)
        self._alpha = 1.0 - math.exp(-self.control_dt / self.gains.filter_time)

    def reset(self, env: Any = None) -> None:
        """No-op (the filters live in ``state``)."""

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """The action(s); ``state`` is the filtered ``(surge [m], surge velocity [m/s])`` of
        shape ``(n, 2)`` returned by the previous call (None: start)."""
        lay = self.layout
        arr, single = batch(observation, lay)
        raw = np.stack([lay.si(arr, "surge"), lay.si(arr, "surge_velocity")], axis=1)
        prev = restart(state, raw, episode_start)
        filt = prev + self._alpha * (raw - prev)  # = raw at a (re)start: prev = raw
        g = self.gains
        e = np.abs(filt[:, 0]) / lay.watch_circle
        bias = np.clip((e - g.bias_start) / (g.bias_full - g.bias_start), 0.0, 1.0)
        a = bias + g.damping_gain * np.minimum(e, 1.0) * np.sign(filt[:, 0]) * filt[:, 1]
        action = np.clip(a, -1.0, 1.0).astype(np.float32)[:, None]
        return (action[0] if single else action), filt


def _lqg(version: str) -> Callable[[float], Any]:
    def make(control_dt: float) -> Any:
        from .lqg import LQGController

        return LQGController(control_dt=control_dt, layout=version)
    return make


def _controllers(version: str) -> dict[str, Callable[[float], Any]]:
    return {
        "passive": lambda dt: PassiveV1(layout=version),
        "baseline": lambda dt: BaselineV1(control_dt=dt, layout=version),
        "damping": lambda dt: DampingController(control_dt=dt, layout=version),
        "lqg": _lqg(version),
    }


V1_CONTROLLERS: dict[str, Callable[[float], Any]] = _controllers("v1")
"""The deployable v1 controllers by name: factories ``f(control_dt [s]) -> policy``."""
V2_CONTROLLERS: dict[str, Callable[[float], Any]] = _controllers("v2")
"""The deployable v2 controllers by name (the same four on v2's observation)."""
CONTROLLERS: dict[str, dict[str, Callable[[float], Any]]] = {"v1": V1_CONTROLLERS,
                                                             "v2": V2_CONTROLLERS}
"""The controllers of each env version that has them (v0: :mod:`agents.baselines`)."""


def policies(version: str, control_dt: float = 1.0) -> dict[str, Any]:
    """The deployable controllers of ``version`` (``"v1"``, ``"v2"``), in the order of
    :data:`V1_CONTROLLERS` ("passive", "baseline", "damping", "lqg"), for a control step
    ``control_dt`` [s]."""
    return {name: make(control_dt) for name, make in CONTROLLERS[version].items()}


def v1_policies(control_dt: float = 1.0) -> dict[str, Any]:
    """:func:`policies` of v1."""
    return policies("v1", control_dt)
