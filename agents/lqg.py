"""LQG station keeping for v1 and v2: a Kalman filter, a steady-state target and a rescheduled LQR
on the reduced surge model :class:`agents.surge_model.SurgeModel` (python-control).

The model, the offset-free Kalman filter, the v1 and v2 targets and the rescheduled LQR are
derived in ``docs/agents.md``, "Appendix: derivations" (the LQG).

The step is scalar Python (a 4x3 gain, a 5-substep prediction) and, on v2, one numba loop
over the target's 61 candidates (:func:`agents.lqg_target.choose_target`): a fraction of the
env step (``benchmarks/bench_lqg.py``). This module imports numpy, scipy and python-control
(and numba through :mod:`agents.lqg_target`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .lqg_target import STEPS_PER_METRE, MovePrices, move_prices
from .observations import ObservationLayout, as_layout, batch
from .surge_model import SurgeModel, identify_surge_model
from .tuned_params import tuned_parameters

__all__ = ["STATE_SIZE", "V2_TARGET", "WAVE_NOISE", "LQGController"]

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
V2_TARGET_TIME = 600.0
"""Untuned time constant [s] of the v2 target's slow force estimate: 10 minutes, between
the 117 s surge mode and gusts (minutes) and the eddy ramps (10-40 min)."""
STATE_SIZE = 8
"""Columns of the filter state: predicted ``(y, v, s, F)``, the last command [m], the slow
force [N], the target's and its last reversal's grid indices (v2)."""
_GAINS: dict[tuple[Any, ...], tuple[float, float, float]] = {}
"""LQR gains by model, weights and operating point (shared by every controller)."""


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
    target_time : float, optional
        v2: time constant [s] of the target's slow force estimate (default tuned; 0: the
        Kalman force itself). v1 uses the Kalman force (0).
    layout : str or ObservationLayout
        The observation read (:mod:`agents.observations`; default ``"v1"``); with ``"v2"``
        the target is v2's (module docstring) with the defaults :data:`V2_TARGET`.
    offset_band, tension_weight, energy_weight : float, optional
        The target's offset divisor [-] (v1 0.5), weight of ``(k s / T0)^2`` [-] (v1 1;
        v2 none) and the energy weight ``w_e`` [-] of a pull-in (v1 0; v2 the env's).
    horizon : int, optional
        Steps over which the target weighs the offset (3600).

    Notes
    -----
    On v2 the defaults of ``offset_margin``, ``q_y``, ``r_u``, ``force_noise`` and
    ``target_time`` are the committed tuned values (``agents/tuned/v2_lqg.json``,
    :mod:`agents.tuning_v2`); the untuned start is v1's weights, margin 0 and
    :data:`V2_TARGET_TIME`. v2's fatigue and energy prices are read from the env given
    to :meth:`reset` (a default v2 env if none).
    """

    name = "lqg"
    deployable = True

    def __init__(self, model: SurgeModel | None = None, *, control_dt: float = 1.0,
                 offset_margin: float | None = None, q_y: float | None = None,
                 q_v: float = 0.0, r_u: float | None = None, force_noise: float | None = None,
                 target_time: float | None = None,
                 layout: str | ObservationLayout = "v1", offset_band: float | None = None,
                 tension_weight: float | None = None, energy_weight: float | None = None,
                 horizon: int | None = None) -> None:
        self.layout = as_layout(layout)
        v2 = self.layout.version == "v2"
        target = V2_TARGET if v2 else _V1_TARGET
        weights = {**_V1_WEIGHTS, "target_time": V2_TARGET_TIME if v2 else 0.0}
        if v2:  # the committed tuned values (agents.tuning_v2)
            tuned = tuned_parameters("lqg")
            target = {**target, "offset_margin": tuned["offset_margin"]}
            weights = {k: tuned.get(k, weights[k]) for k in weights}
        given_w = {"q_y": q_y, "r_u": r_u, "force_noise": force_noise,
                   "target_time": target_time}
        weights = {k: (weights[k] if v is None else v) for k, v in given_w.items()}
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
        self.q_y, self.q_v, self.r_u = float(weights["q_y"]), float(q_v), float(weights["r_u"])
        self.force_noise = float(weights["force_noise"])
        self.target_time = float(weights["target_time"])
        if not (math.isfinite(self.target_time) and self.target_time >= 0.0):
            raise ValueError(f"target_time must be a finite time >= 0 s, got {target_time!r}")
        self.model: SurgeModel | None = None
        self.prices: MovePrices | None = None
        if model is not None:
            self._set_model(model)

    # ------------------------------------------------------------------ design
    def _set_model(self, model: SurgeModel) -> None:
        import control

        self.model = model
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
        self._m_rows = tuple(tuple(float(v) for v in row) for row in self._m)
        self._grid = np.linspace(-model.stroke_max, model.stroke_max, 61)
        self._slow = (1.0 - math.exp(-dt / self.target_time)) if self.target_time else 1.0
        lay = self.layout
        self._read = tuple((lay.index[k], lay.unit[k])
                           for k in ("surge", "surge_velocity", "stroke", "current"))

    def _set_prices(self, env: Any) -> None:
        """v2's energy and fatigue prices (:func:`agents.lqg_target.move_prices`) of
        ``env`` (unwrapped v2 env; None: a default v2 env)."""
        made = None
        if env is None or not hasattr(env, "design_damage_step"):
            import gymnasium as gym

            import tlp_env  # noqa: F401 - registers the ids

            made = gym.make("tlp_env/StationKeeping-v2")
            env = made.unwrapped
        m = self.model
        self.prices = move_prices(env, m.stroke_max, m.tension, m.stroke_gain, m.rate,
                                  self.control_dt)
        if made is not None:
            made.close()

    def reset(self, env: Any = None) -> None:
        """Identify the model of ``env``'s platform (once per platform) and, on v2, read
        its fatigue and energy prices (once)."""
        if self.model is None:
            self._set_model(identify_surge_model(
                env, env_id=f"tlp_env/StationKeeping-{self.layout.version}"))
        if self.layout.version == "v2" and self.prices is None:
            self._set_prices(None if env is None else getattr(env, "unwrapped", env))

    def _gain(self, y0: float, s0: float, current: float) -> tuple[float, float, float]:
        key = (round(y0 / 0.5), round(s0 / 0.1), round(abs(current) / 0.25))
        full = (self.model, self.control_dt, self.q_y, self.q_v, self.r_u,
                self.layout.watch_circle, key)
        k = _GAINS.get(full)
        if k is None:
            import control

            m = self.model
            c = m.damping(key[0] * 0.5, key[2] * 0.25)
            a, b = m.discrete(key[0] * 0.5, key[1] * 0.1, c, self.control_dt)
            a, b = a[:3, :3], b[:3]
            half = 0.5 * self.layout.watch_circle
            q = np.diag([self.q_y / half ** 2, self.q_v, (m.stroke_gain / m.tension) ** 2])
            gain, _, _ = control.dlqr(a, b, q, np.array([[self.r_u]]))
            k = tuple(float(v) for v in np.asarray(gain).ravel())
            _GAINS[full] = k
        return k

    def target(self, force: float) -> tuple[float, float]:
        """v1's ``(y_ss, s*)`` [m, m] for an estimated force ``force`` [N] (module
        docstring; v2's target depends on the present one: :meth:`target_v2`)."""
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

    def target_v2(self, force: float, i_old: int, i_rev: int) -> tuple[int, int]:
        """v2's target and reversal grid indices (:attr:`prices`' grid) for the slow force
        ``force`` [N] from the present ones (:meth:`MovePrices.choose`)."""
        m = self.model
        return self.prices.choose(force * m.length / self.layout.watch_circle, i_old, i_rev,
                                  float(self.horizon), self.offset_margin, self.offset_band)

    # ------------------------------------------------------------------ policy
    def _fresh(self, y: float, v: float, s: float) -> list[float]:
        """The filter state at an episode's start: static balance at the measured offset,
        the target at the measured stroke."""
        m = self.model
        f = m.stiffness * y
        i = float(round(s * STEPS_PER_METRE) + (self.prices.zero if self.prices else 0))
        if self.prices is not None:
            i = float(min(max(i, 0), len(self.prices.grid) - 1))
        return [y, v, s, f, s, f, i, i]

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """The action(s); ``state`` ``(n, STATE_SIZE)`` (:data:`STATE_SIZE`; None: start)."""
        if self.model is None or (self.layout.version == "v2" and self.prices is None):
            self.reset(None)
        arr, single = batch(observation, self.layout)
        n = arr.shape[0]
        if state is None:
            starts = [True] * n
            prev = [[0.0] * STATE_SIZE] * n
        else:
            prev = np.asarray(state, dtype=np.float64).reshape(n, STATE_SIZE).tolist()
            starts = ([False] * n if episode_start is None else
                      np.asarray(episode_start, dtype=bool).reshape(-1).tolist())
        (iy, uy), (iv, uv), (i_s, us), (ic, uc) = self._read
        out = np.empty((n, STATE_SIZE))
        action = np.empty((n, 1), dtype=np.float32)
        for i, row in enumerate(arr.tolist()):
            zy, zv, zs, u = row[iy] * uy, row[iv] * uv, row[i_s] * us, row[ic] * uc
            st = self._fresh(zy, zv, zs) if starts[i] else prev[i]
            out[i], action[i, 0] = self._step(st, zy, zv, zs, u)
        return (action[0] if single else action), out

    def _step(self, st: list[float], zy: float, zv: float, zs: float, u: float
              ) -> tuple[list[float], float]:
        """One filter update, target, command and prediction (scalar arithmetic)."""
        m = self.model
        e0, e1, e2 = zy - st[0], zv - st[1], zs - st[2]
        x = [st[k] + r[0] * e0 + r[1] * e1 + r[2] * e2 for k, r in enumerate(self._m_rows)]
        slow = st[5] + self._slow * (x[3] - st[5])
        i_t, i_r = int(st[6]), int(st[7])
        if self.prices is None:
            y_ss, s_t = self.target(x[3])
        else:
            i_t, i_r = self.target_v2(slow, i_t, i_r)
            s_t = float(self.prices.grid[i_t])
            y_ss = slow * m.length / (m.tension + m.stroke_gain * s_t)
        c = m.damping(y_ss, u)
        k = self._gain(y_ss, s_t, u)
        smax = m.stroke_max
        cmd = s_t - (k[0] * (x[0] - y_ss) + k[1] * x[1] + k[2] * (x[2] - s_t))
        cmd = -smax if cmd < -smax else (smax if cmd > smax else cmd)
        y, v, s = self._advance(x[0], x[1], x[2], x[3], cmd, c)
        return [y, v, s, x[3], cmd, slow, float(i_t), float(i_r)], cmd / smax

    def _advance(self, y: float, v: float, s: float, f: float, cmd: float, c: float
                 ) -> tuple[float, float, float]:
        """The bilinear model over one control step (semi-implicit Euler, 5 substeps), with
        the tensioner's lag and rate limit."""
        m = self.model
        h = self.control_dt / 5.0
        rate, lag, t0, k, length, mass = (m.rate, m.lag, m.tension, m.stroke_gain, m.length,
                                          m.mass)
        for _ in range(5):
            ds = (cmd - s) / lag
            s += (-rate if ds < -rate else (rate if ds > rate else ds)) * h
            v += (f - c * v - (t0 + k * s) * y / length) / mass * h
            y += v * h
        return y, v, s
