"""Deployable station-keeping controllers of the v1 benchmark (``tlp_env/StationKeeping-v1``).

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

Why damping works (semi-active parametric damping)
--------------------------------------------------
The restoring force is ``T y / L`` (:mod:`agents.surge_model`). Pulling in (``dT > 0``)
while the hull moves away from the wellhead (``y v > 0``) and paying out while it comes
back makes ``dT y / L`` oppose the motion; the work per cycle is
``-integral(dT y v / L) dt < 0`` (a variable-stiffness damper, Karnopp, Crosby & Harwood,
*J. Eng. Ind.* 96 (1974) 619; Nishimura et al., *Earthq. Eng. Struct. Dyn.* 22 (1993) for
variable-stiffness structures). The authority is proportional to ``|y| / L`` (no lever at
the wellhead), hence the schedule ``min(|y_f| / R, 1)``, with ``R`` the 22.5 m watch
circle. ``y_f`` and ``v_f`` are the surge and surge velocity through a first-order low-pass
of time constant ``tau`` (the 2 s, 0.2 m/s tensioner cannot follow the 7-12 s waves; at the
117 s surge period ``tau`` = 8 s costs 23 degrees of phase). The bias
``clip((|y_f| / R - b_0) / (b_1 - b_0), 0, 1)`` pulls in when the mean offset grows
(offset ~ drag L / T).

Tuning (training seeds, :func:`agents.tuning_v1.tune_grid`)
-----------------------------------------------------------
Both the baseline and the damping controller were tuned by a grid over the hard training
sea states of ``agents.sea_states.TUNING_SEEDS`` (the seeds whose ``info["regime"]`` is a
storm or an eddy onset: the mild ones return ~3600 whatever the controller does)::

    PYTHONPATH=. python -m agents.tuning_v1 tune --seeds 6

(``agents/tuning_v1.py``, ``main``), 6 seeds [2, 3, 4, 5, 6, 11], mean return per episode:

* baseline, ``(u_0, u_1)`` [m/s] with ``k_v = 0``: (0.3, 0.9) 2990.0, (0.3, 1.3) **3001.1**,
  (0.6, 0.9) 2994.9, (0.6, 1.3) 2991.0.
* damping, ``(b_0, b_1) = (0.2, 0.6)``, ``tau`` = 8 s: ``k_d`` = 0: 3017.4, 5: 2899.1,
  15: 2761.6 (the grid was stopped there for time). The return falls with ``k_d``: the
  v1 reward pays the tension excursion and the stroke effort of damping, and rewards the
  smaller oscillation only near and beyond half the watch circle. :data:`DAMPING_GAINS`
  keeps the bias ``(0.2, 0.6)`` and a small ``k_d`` = 2 (its purpose is to damp: it lowers
  the surge standard deviation in storms, ``tests/test_controllers_v1.py``); the
  return-optimal gain on this grid is ``k_d`` = 0 (the bias alone).

This module imports numpy, :mod:`agents.baselines` and :mod:`agents.obs_v1`
(:mod:`tlp_env.env`); :mod:`agents.lqg` when the LQG is made.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from tlp_env.env.observation import INDEX_V1

from .baselines import (
    PassiveController,
    ScheduledController,
    ScheduledGains,
    finite_fields,
    positive_control_dt,
)
from .obs_v1 import SCALE, WATCH_CIRCLE, batch_v1, restart

__all__ = [
    "DAMPING_GAINS",
    "V1_CONTROLLERS",
    "V1_SCHEDULED_GAINS",
    "BaselineV1",
    "DampingController",
    "DampingGains",
    "PassiveV1",
    "v1_policies",
]

_SURGE = INDEX_V1["surge"]
_VEL = INDEX_V1["surge_velocity"]
_SURGE_SCALE = float(SCALE[_SURGE])
_VEL_SCALE = float(SCALE[_VEL])


class PassiveV1(PassiveController):
    """The neutral stroke (``a = 0``) on v1 observations (14 entries)."""

    name = "passive"
    deployable = True

    def reset(self, env: Any = None) -> None:
        """No-op (stateless)."""

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, None]:
        """Zero action(s) of shape ``(1,)`` or ``(n, 1)``."""
        arr, single = batch_v1(observation)
        return super().predict(arr[0] if single else arr, state, episode_start, deterministic)


V1_SCHEDULED_GAINS = ScheduledGains(current_start=0.3, current_full=1.3, velocity_gain=0.0,
                                    velocity_filter=10.0)
"""Gains of :class:`BaselineV1` tuned on v1 (see the module docstring)."""


class BaselineV1(ScheduledController):
    """:class:`~agents.baselines.ScheduledController` with the v1 gains
    :data:`V1_SCHEDULED_GAINS` (it reads v0's first 12 entries, which v1 keeps)."""

    name = "baseline"
    deployable = True

    def __init__(self, gains: ScheduledGains | None = None, *, control_dt: float = 1.0) -> None:
        super().__init__(V1_SCHEDULED_GAINS if gains is None else gains, control_dt=control_dt)

    def reset(self, env: Any = None) -> None:
        """No-op (the filter lives in ``state``)."""

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """See :meth:`agents.baselines.ScheduledController.predict` (14-entry observations)."""
        arr, single = batch_v1(observation)
        return super().predict(arr[0] if single else arr, state, episode_start, deterministic)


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
"""Gains of :class:`DampingController` tuned on v1 (see the module docstring)."""


class DampingController:
    """Offset bias plus semi-active parametric damping of the surge mode (module docstring).

    Parameters
    ----------
    gains : DampingGains, optional
        Default :data:`DAMPING_GAINS`.
    control_dt : float
        Control step [s] (the filters' sample time), > 0.
    """

    name = "damping"
    deployable = True

    def __init__(self, gains: DampingGains | None = None, *, control_dt: float = 1.0) -> None:
        self.gains = DAMPING_GAINS if gains is None else gains
        self.control_dt = positive_control_dt(control_dt)
        self._alpha = 1.0 - math.exp(-self.control_dt / self.gains.filter_time)

    def reset(self, env: Any = None) -> None:
        """No-op (the filters live in ``state``)."""

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """The action(s); ``state`` is the filtered ``(surge [m], surge velocity [m/s])`` of
        shape ``(n, 2)`` returned by the previous call (None: start)."""
        arr, single = batch_v1(observation)
        raw = np.stack([arr[:, _SURGE] * _SURGE_SCALE, arr[:, _VEL] * _VEL_SCALE], axis=1)
        prev = restart(state, raw, episode_start)
        filt = prev + self._alpha * (raw - prev)  # = raw at a (re)start: prev = raw
        g = self.gains
        e = np.abs(filt[:, 0]) / WATCH_CIRCLE
        bias = np.clip((e - g.bias_start) / (g.bias_full - g.bias_start), 0.0, 1.0)
        a = bias + g.damping_gain * np.minimum(e, 1.0) * np.sign(filt[:, 0]) * filt[:, 1]
        action = np.clip(a, -1.0, 1.0).astype(np.float32)[:, None]
        return (action[0] if single else action), filt


def _lqg(control_dt: float) -> Any:
    from .lqg import LQGController

    return LQGController(control_dt=control_dt)


V1_CONTROLLERS: dict[str, Callable[[float], Any]] = {
    "passive": lambda dt: PassiveV1(),
    "baseline": lambda dt: BaselineV1(control_dt=dt),
    "damping": lambda dt: DampingController(control_dt=dt),
    "lqg": _lqg,
}
"""The deployable v1 controllers by name: factories ``f(control_dt [s]) -> policy``."""


def v1_policies(control_dt: float = 1.0) -> dict[str, Any]:
    """The deployable v1 controllers, in the order of :data:`V1_CONTROLLERS` ("passive",
    "baseline", "damping", "lqg"), for a control step ``control_dt`` [s]."""
    return {name: make(control_dt) for name, make in V1_CONTROLLERS.items()}
