"""LQG station keeping for v1 and v2: a Kalman filter, a steady-state target and a rescheduled LQR
on the reduced surge model :class:`agents.surge_model.SurgeModel` (python-control).

Model (derivation in :mod:`agents.surge_model`)
-----------------------------------------------
State ``x = (y, v, s, F)``: surge [m], surge velocity [m/s], stroke [m] and the
environmental force [N]; input the stroke command ``s_c`` [m]::

    y' = v
    m v' = F - c v - (T0 + k s) y / L
    s' = (s_c - s) / tau
    F' = w_F                    (random walk: gusts, eddy ramps, slow drift)

Estimation (output-disturbance / offset-free design, Pannocchia & Rawlings, *AIChE J.* 49
(2003) 426): the measurements are ``(y, v, s)`` (observation entries ``surge``,
``surge_velocity``, ``stroke``, found by :mod:`agents.observations`), whose wave-frequency
part (7-12 s, not in the model: 0.5 m, 0.3 m/s, 0.01 m standard deviation) is treated as
measurement noise, plus the instruments' own noise of the layout (v2: GNSS 0.1 m, Doppler
0.02 m/s, encoder 1 mm; v1: none by default). The gain is the steady-state Kalman gain
(:func:`control.dlqe`) of the model linearised about the neutral point; the prediction
integrates the bilinear model itself.

Target (the reward's steady trade-off): for the estimated force ``F`` the steady offset at
stroke ``s`` is ``y_ss(s) = F L / (T0 + k s)``; the target stroke ``s*`` minimises, on a
grid of the stroke range, ``(max(0, |y_ss| / R - e_0) / 0.5)^2 + (k s / T0)^2``: the
offset term of the v1 reward with a margin (``e_0`` < 0.5, for the motion about the mean)
and its tension-excursion term (``tlp_env.env.reward.reward_terms_v1``). On v2
(``layout="v2"``) the target is v2's trade-off instead: its offset term ``(y_ss / R)^2``
(``e_0`` = 0, band 1) and no tension term (v2 charges no mean tension), plus the
tensioner's energy of a pull-in, ``w_e T0 s / (T0 r_max dt)`` in reward units (the v2
energy term, ``w_e`` = 0.1), spread over the ``N`` = 3600 steps of the episode:
``+ w_e max(s, 0) / (r_max dt N)`` (the pay-back rule of :mod:`agents.controllers`, v2).

Regulation: the LQR (:func:`control.dlqr`) of the model linearised about ``(y_ss(s*), s*)``
(input gain ``-k y_ss / (m L)``: the authority grows with the offset, so the gain is
rescheduled each step, cached per 0.5 m of offset, 0.1 m of stroke and 0.25 m/s of
current) on the deviations
``(y - y_ss, v, s - s*)`` with ``Q = diag(q_y / (R / 2)^2, q_v, (k / T0)^2)`` and
``R_u = r_u``; ``s_c = clip(s* - K dx, -s_max, s_max)``.

This module imports numpy, scipy and python-control.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .observations import ObservationLayout, batch
from .observations import layout as _layout
from .surge_model import SurgeModel, identify_surge_model
from .tuned_params import tuned_parameters

__all__ = ["V2_TARGET", "WAVE_NOISE", "LQGController"]

WAVE_NOISE = (0.5, 0.3, 0.01)
"""Standard deviations of the wave-frequency part of the measured ``(y [m], v [m/s],
s [m])``, which the surge model does not have (measurement noise of the filter)."""
V2_TARGET = {"offset_margin": 0.0, "offset_band": 1.0, "tension_weight": 0.0,
             "energy_weight": 0.1, "horizon": 3600}
"""The target's parameters on v2 (module docstring): v2's offset term, no tension term,
its energy weight ``w_e`` (``REWARD_WEIGHTS_V2["energy"]``) over its 3600-step episode."""
_V1_TARGET = {"offset_margin": 0.45, "offset_band": 0.5, "tension_weight": 1.0,
              "energy_weight": 0.0, "horizon": 3600}
_V1_WEIGHTS = {"q_y": 1.0, "r_u": 0.01, "force_noise": 2e4}
"""The LQR weights and the Kalman force noise of v1 (and the untuned start of v2's)."""


class LQGController:
    """Kalman filter + steady-state target + rescheduled LQR (module docstring).

    Parameters
    ----------
    model : SurgeModel, optional
        Default :func:`agents.surge_model.identify_surge_model` (of the env given to
        :meth:`reset`, or of the v1 defaults).
    control_dt : float
        Control step [s].
    offset_margin : float, optional
        ``e_0`` [-]: the target's offset term starts at this fraction of the watch circle
        (default: v1 0.45; v2 the tuned value).
    q_y, q_v, r_u : float, optional
        LQR weights on ``((y - y_ss) / (R / 2))^2`` [-], ``v^2`` [s^2/m^2] and ``s_c^2``
        [1/m^2] (defaults: v1 1, 0, 0.01; v2 ``q_y`` and ``r_u`` tuned).
    force_noise : float, optional
        Standard deviation of the force's random walk per step [N] (v1 2e4; v2 tuned).
    layout : str or ObservationLayout
        The observation read (:mod:`agents.observations`; default ``"v1"``); with ``"v2"``
        the target's defaults are :data:`V2_TARGET`.
    offset_band, tension_weight, energy_weight : float, optional
        The target's offset divisor [-] (v1 0.5), weight of ``(k s / T0)^2`` [-] (v1 1) and
        the energy weight ``w_e`` [-] of a pull-in (v1 0); default: the layout's.
    horizon : int, optional
        Steps the pull-in's energy is spread over (3600).

    Notes
    -----
    On v2 the defaults of ``offset_margin``, ``q_y``, ``r_u`` and ``force_noise`` are the
    committed tuned values (``agents/tuned/v2_lqg.json``, :mod:`agents.tuning_v2`); the
    untuned start was v1's weights with v2's target (margin 0).
    """

    name = "lqg"
    deployable = True

    def __init__(self, model: SurgeModel | None = None, *, control_dt: float = 1.0,
                 offset_margin: float | None = None, q_y: float | None = None,
                 q_v: float = 0.0, r_u: float | None = None, force_noise: float | None = None,
                 layout: str | ObservationLayout = "v1", offset_band: float | None = None,
                 tension_weight: float | None = None, energy_weight: float | None = None,
                 horizon: int | None = None) -> None:
        self.layout = layout if isinstance(layout, ObservationLayout) else _layout(layout)
        target = V2_TARGET if self.layout.version == "v2" else _V1_TARGET
        weights = _V1_WEIGHTS
        if self.layout.version == "v2":  # the committed tuned values (agents.tuning_v2)
            tuned = tuned_parameters("lqg")
            target = {**target, "offset_margin": tuned["offset_margin"]}
            weights = {k: tuned[k] for k in _V1_WEIGHTS}
        given_w = {"q_y": q_y, "r_u": r_u, "force_noise": force_noise}
        weights = {k: (weights[k] if v is None else v) for k, v in given_w.items()}
        q_y, r_u, force_noise = weights["q_y"], weights["r_u"], weights["force_noise"]
        given = {"offset_margin": offset_margin, "offset_band": offset_band,
                 "tension_weight": tension_weight, "energy_weight": energy_weight,
                 "horizon": horizon}
        target = {k: (target[k] if v is None else v) for k, v in given.items()}
        self.control_dt = float(control_dt)
        self.offset_margin = float(target["offset_margin"])
        self.offset_band = float(target["offset_band"])
        self.tension_weight = float(target["tension_weight"])
        self.energy_weight = float(target["energy_weight"])
        self.horizon = int(target["horizon"])
        self.q_y, self.q_v, self.r_u = float(q_y), float(q_v), float(r_u)
        self.force_noise = float(force_noise)
        self.model: SurgeModel | None = None
        self._gains: dict[tuple[int, int, int], np.ndarray] = {}
        if model is not None:
            self._set_model(model)

    # ------------------------------------------------------------------ design
    def _set_model(self, model: SurgeModel) -> None:
        import control

        self.model = model
        self._gains = {}
        dt = self.control_dt
        c_nom = model.damping(5.0, 1.0)
        a, _ = model.discrete(0.0, 0.0, c_nom, dt)
        g = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
        qn = np.diag([0.002 ** 2, self.force_noise ** 2])
        c = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0]])
        sig = self.layout.sigma
        rn = np.diag([WAVE_NOISE[0] ** 2 + sig["surge"] ** 2,
                      WAVE_NOISE[1] ** 2 + sig["surge_velocity"] ** 2,
                      WAVE_NOISE[2] ** 2 + sig["stroke"] ** 2])
        _, p, _ = control.dlqe(a, g, c, qn, rn)
        # filtered-estimate gain (measurement update) from the predicted covariance
        self._m = p @ c.T @ np.linalg.inv(c @ p @ c.T + rn)
        self._c = c
        self._grid = np.linspace(-model.stroke_max, model.stroke_max, 61)

    def reset(self, env: Any = None) -> None:
        """Identify the model of ``env``'s platform (once per platform)."""
        if self.model is None:
            self._set_model(identify_surge_model(
                env, env_id=f"tlp_env/StationKeeping-{self.layout.version}"))

    def _gain(self, y0: float, s0: float, current: float) -> np.ndarray:
        import control

        key = (round(y0 / 0.5), round(s0 / 0.1), round(abs(current) / 0.25))
        k = self._gains.get(key)
        if k is None:
            m = self.model
            c = m.damping(key[0] * 0.5, key[2] * 0.25)
            a, b = m.discrete(key[0] * 0.5, key[1] * 0.1, c, self.control_dt)
            a, b = a[:3, :3], b[:3]
            half = 0.5 * self.layout.watch_circle
            q = np.diag([self.q_y / half ** 2, self.q_v, (m.stroke_gain / m.tension) ** 2])
            k, _, _ = control.dlqr(a, b, q, np.array([[self.r_u]]))
            k = np.asarray(k)
            self._gains[key] = k
        return k

    def target(self, force: float) -> tuple[float, float]:
        """``(y_ss, s*)`` [m, m] for an estimated force ``force`` [N]."""
        m = self.model
        s = self._grid
        y = force * m.length / (m.tension + m.stroke_gain * s)
        e = np.abs(y) / self.layout.watch_circle
        j = (np.maximum(0.0, e - self.offset_margin) / self.offset_band) ** 2 \
            + self.tension_weight * (m.stroke_gain * s / m.tension) ** 2 + (e > 1.0)
        if self.energy_weight:
            j = j + self.energy_weight * np.maximum(s, 0.0) / (
                m.rate * self.control_dt * self.horizon)
        i = int(np.argmin(j))
        return float(y[i]), float(s[i])

    def _advance(self, x: np.ndarray, cmd: float, c: float) -> np.ndarray:
        """The bilinear model over one control step (semi-implicit Euler, 5 substeps)."""
        m = self.model
        y, v, s, f = x
        h = self.control_dt / 5.0
        for _ in range(5):
            ds = (cmd - s) / m.lag
            s += max(-m.rate, min(m.rate, ds)) * h
            v += (f - c * v - (m.tension + m.stroke_gain * s) * y / m.length) / m.mass * h
            y += v * h
        return np.array([y, v, s, f])

    # ------------------------------------------------------------------ policy
    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """The action(s); ``state`` ``(n, 5)``: the predicted ``(y, v, s, F)`` and the
        previous command [m] (None: start)."""
        if self.model is None:
            self.reset(None)
        lay = self.layout
        arr, single = batch(observation, lay)
        n = arr.shape[0]
        z = np.stack([lay.si(arr, "surge"), lay.si(arr, "surge_velocity"),
                      lay.si(arr, "stroke")], 1)
        current = lay.si(arr, "current")
        m = self.model
        fresh = np.zeros((n, 5))
        fresh[:, :3] = z
        fresh[:, 3] = m.stiffness * z[:, 0]  # static balance at the measured offset
        fresh[:, 4] = z[:, 2]
        if state is None:
            st = fresh
        else:
            st = np.array(state, dtype=np.float64).reshape(n, 5)
            if episode_start is not None:
                start = np.asarray(episode_start, dtype=bool).reshape(-1)
                st = np.where(start[:, None], fresh, st)
        out = np.empty((n, 5))
        action = np.empty((n, 1), dtype=np.float32)
        for i in range(n):
            x = st[i, :4] + self._m @ (z[i] - self._c @ st[i, :4])
            y_ss, s_t = self.target(x[3])
            u = float(current[i])
            c = m.damping(y_ss, u)
            k = self._gain(y_ss, s_t, u)
            dx = np.array([x[0] - y_ss, x[1], x[2] - s_t])
            cmd = float(np.clip(s_t - (k @ dx)[0], -m.stroke_max, m.stroke_max))
            out[i, :4] = self._advance(x, cmd, c)
            out[i, 4] = cmd
            action[i, 0] = cmd / m.stroke_max
        return (action[0] if single else action), out
