"""A preview oracle for v1: MPC that knows the episode's future disturbance. NOT deployable.

:class:`PreviewOracle` (``name = "oracle (not deployable)"``, ``deployable = False``) is an
upper reference for the deployable controllers of :mod:`agents.controllers`, not a
controller one could run at sea: it reads the episode's sea state (hence the future wind,
gusts, current ramp and fluctuation, waves and wave drift) from the environment.

How it knows the future (a passive copy of the env run through the episode) and its MPC on
the deviation from that passive response: ``docs/agents.md``, "Appendix: derivations".

Runs one 3600 s episode in about 30-50 s (the passive copy ~2-8 s of it).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

from tlp_env.env.observation import INDEX_V1

from .obs_v1 import SCALE, WATCH_CIRCLE, batch_v1
from .surge_model import SurgeModel, identify_surge_model

__all__ = ["PreviewOracle"]

_Y, _V, _S = (INDEX_V1[k] for k in ("surge", "surge_velocity", "stroke"))


class PreviewOracle:
    """MPC with perfect preview of the episode's disturbance (module docstring); NOT
    deployable (it reads the sea state and simulates the episode ahead).

    Parameters
    ----------
    horizon : float
        Prediction horizon [s] (default 240 s: two surge periods).
    dt : float
        Node spacing of the horizon [s].
    resolve_every : int
        Control steps between solves.
    circle_weight : float
        ``w_c``: penalty per second per unit of ``|y| / R - 1`` outside the watch circle.
    effort_weight : float
        ``w_e`` (the reward's 0.1).
    """

    name = "oracle (not deployable)"
    deployable = False

    def __init__(self, *, horizon: float = 240.0, dt: float = 4.0, resolve_every: int = 20,
                 circle_weight: float = 20.0, effort_weight: float = 0.1,
                 model: SurgeModel | None = None) -> None:
        self.horizon, self.dt = float(horizon), float(dt)
        self.n = round(self.horizon / self.dt)
        self.resolve_every = int(resolve_every)
        self.circle_weight, self.effort_weight = float(circle_weight), float(effort_weight)
        self.model = model
        self._solver = None
        self._passive: np.ndarray | None = None

    # ------------------------------------------------------------------ preview
    def reset(self, env: Any) -> None:
        """Run a copy of ``env`` (the unwrapped TLPEnv, just reset) with the neutral stroke
        in the same sea state; keep its surge, velocity and top tension."""
        u = getattr(env, "unwrapped", env)
        if self.model is None:
            self.model = identify_surge_model(u)
        self.control_dt = float(u.control_dt)
        twin = copy.deepcopy(u)
        twin.reset(options={"sea_state": u.sea_state})
        rows = []
        for _ in range(u.max_episode_steps):
            _, _, term, trunc, info = twin.step(np.zeros(1, dtype=np.float32))
            rows.append((info["surge"], 0.0, info["tension_top"]))
            if term or trunc:
                break
        twin.close()
        p = np.array(rows)
        p[:, 1] = np.gradient(p[:, 0], self.control_dt)
        self._passive = p
        m = self.model
        self._c = m.damping(float(np.mean(np.abs(p[:, 0]))), 1.0)
        self._build()
        self._t = 0
        self._plan: np.ndarray | None = None
        self._plan_t = 0
        self._warm: np.ndarray | None = None

    def _build(self) -> None:
        import casadi as ca

        m, n, dt = self.model, self.n, self.dt
        dy = ca.SX.sym("dy", n + 1)
        dv = ca.SX.sym("dv", n + 1)
        s = ca.SX.sym("s", n + 1)
        z = ca.SX.sym("z", n + 1)
        q = ca.SX.sym("q", n + 1)
        yp = ca.SX.sym("yp", n + 1)
        tex = ca.SX.sym("tex", n + 1)
        x0 = ca.SX.sym("x0", 3)
        g, lbg, ubg = [dy[0] - x0[0], dv[0] - x0[1], s[0] - x0[2]], [0, 0, 0], [0, 0, 0]
        obj = 0
        for k in range(n):
            acc = (-self._c * dv[k] - m.stiffness * dy[k]
                   - m.stroke_gain / m.length * s[k] * (yp[k] + dy[k])) / m.mass
            g += [dv[k + 1] - dv[k] - dt * acc, dy[k + 1] - dy[k] - dt * dv[k + 1],
                  s[k + 1] - s[k]]
            lbg += [0, 0, -m.rate * dt]
            ubg += [0, 0, m.rate * dt]
            obj += dt * self.effort_weight * ((s[k + 1] - s[k]) / (dt * m.rate)) ** 2
        for k in range(1, n + 1):
            y = (yp[k] + dy[k]) / WATCH_CIRCLE
            g += [z[k] - y + 0.5, z[k] + y + 0.5, q[k] - z[k] + 0.5]
            lbg += [0, 0, 0]
            ubg += [ca.inf] * 3
            obj += dt * ((z[k] / 0.5) ** 2 + self.circle_weight * q[k]
                         + ((tex[k] + m.stroke_gain * s[k]) / m.tension) ** 2)
        x = ca.vertcat(dy, dv, s, z, q)
        nlp = {"x": x, "p": ca.vertcat(yp, tex, x0), "f": obj, "g": ca.vertcat(*g)}
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                "ipopt.max_iter": 200, "ipopt.tol": 1e-6, "ipopt.warm_start_init_point": "yes"}
        self._solver = ca.nlpsol("oracle", "ipopt", nlp, opts)
        inf = np.inf
        n1 = n + 1
        self._lbx = np.concatenate([np.full(2 * n1, -inf), np.full(n1, -m.stroke_max),
                                    np.zeros(2 * n1)])
        self._ubx = np.concatenate([np.full(2 * n1, inf), np.full(n1, m.stroke_max),
                                    np.full(2 * n1, inf)])
        self._lbg, self._ubg = np.array(lbg, float), np.array(ubg, float)

    def _solve(self, t: int, y: float, v: float, s: float) -> None:
        p = self._passive
        times = t + np.arange(self.n + 1) * self.dt / self.control_dt
        idx = np.arange(1, p.shape[0] + 1)  # row j: the state after j + 1 control steps
        yp = np.interp(times, idx, p[:, 0])
        tex = np.interp(times, idx, p[:, 2]) - self.model.tension
        x0 = np.array([y - yp[0], v - np.interp(t, idx, p[:, 1]), s])
        n1 = self.n + 1
        if self._warm is None:
            guess = np.zeros(5 * n1)
            guess[2 * n1:3 * n1] = s
        else:
            guess = self._warm
        sol = self._solver(x0=guess, p=np.concatenate([yp, tex, x0]), lbx=self._lbx,
                           ubx=self._ubx, lbg=self._lbg, ubg=self._ubg)
        xs = np.asarray(sol["x"]).ravel()
        self._plan = xs[2 * n1:3 * n1]
        self._plan_t = t
        shift = max(1, round(self.resolve_every * self.control_dt / self.dt))
        warm = xs.reshape(5, n1)
        warm = np.concatenate([warm[:, shift:], np.repeat(warm[:, -1:], shift, 1)], axis=1)
        self._warm = warm.ravel()

    # ------------------------------------------------------------------ policy
    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """The action for one v1 observation (a batch of one is accepted; the oracle knows
        a single episode). ``state``: the control step count."""
        if self._passive is None:
            raise RuntimeError("PreviewOracle.reset(env) must be called after env.reset")
        arr, single = batch_v1(observation)
        if arr.shape[0] != 1:
            raise ValueError("PreviewOracle previews one episode: one observation at a time")
        t = 0 if state is None else int(np.asarray(state).ravel()[0])
        if episode_start is not None and bool(np.asarray(episode_start).ravel()[0]):
            t = 0
        o = arr[0]
        if self._plan is None or t - self._plan_t >= self.resolve_every or t < self._plan_t:
            self._solve(t, o[_Y] * WATCH_CIRCLE, o[_V], o[_S] * SCALE[_S])
        lead = (t - self._plan_t) * self.control_dt + self.model.lag
        nodes = np.arange(self.n + 1) * self.dt
        cmd = float(np.interp(lead, nodes, self._plan))
        action = np.array([[cmd / self.model.stroke_max]], dtype=np.float32)
        new = np.array([t + 1])
        return (action[0] if single else action), new
