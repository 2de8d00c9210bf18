"""Reduced surge model of the single-tendon TLP, identified from the simulator (SI units).

Used by the model-based controllers of :mod:`agents.controllers` (LQG) and
:mod:`agents.oracle` (preview MPC).

Derivation (the inverted pendulum ``m y'' + c y' + (T0 + k s) y / L = F(t)`` and how each
coefficient is identified): ``docs/agents.md``, "Appendix: derivations".

This module imports numpy and (for :func:`identify_surge_model`) :mod:`tlp_env`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["SurgeModel", "identify_surge_model"]


@dataclass(frozen=True, kw_only=True)
class SurgeModel:
    """Parameters of the reduced surge model (see the module docstring), SI units.

    Attributes
    ----------
    mass : float
        Effective surge mass ``m`` [kg].
    length : float
        Tendon length ``L`` [m].
    tension : float
        Still-water top tension ``T0`` [N].
    stroke_gain : float
        Tension per metre of stroke ``k`` [N/m].
    damping0 : float
        Damping in still water ``c_0`` [N s/m].
    lag : float
        Tensioner time constant ``tau`` [s] (these three: the env's tensioner,
        ``tlp_env.env.DEFAULT_TENSIONER`` for a locked one).
    rate : float
        Tensioner rate limit [m/s].
    stroke_max : float
        Stroke limit [m] (symmetric).
    current_floor : float
        ``u_floor`` [m/s] of :meth:`damping`.
    """

    mass: float
    length: float
    tension: float
    stroke_gain: float
    damping0: float
    lag: float
    rate: float
    stroke_max: float
    current_floor: float = 0.3

    @property
    def stiffness(self) -> float:
        """``T0 / L`` [N/m]: the pendulum stiffness at the neutral stroke."""
        return self.tension / self.length

    @property
    def period(self) -> float:
        """Undamped surge period at the neutral stroke [s]."""
        return 2.0 * math.pi * math.sqrt(self.mass / self.stiffness)

    def damping(self, mean_offset: float = 0.0, current: float = 0.0) -> float:
        """Linearised damping ``c`` [N s/m] at a mean offset [m] and current speed [m/s]."""
        u = max(abs(current), self.current_floor)
        return self.damping0 + 2.0 * self.tension * abs(mean_offset) / (self.length * u)

    def continuous(self, y0: float, s0: float, c: float) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` of the linearisation about ``(y0, s0)``: state ``(y, v, s, F)``, input
        the stroke command (``F`` a constant disturbance, ``F' = 0``)."""
        m, L, k = self.mass, self.length, self.stroke_gain
        a = np.array([[0.0, 1.0, 0.0, 0.0],
                      [-(self.tension + k * s0) / (L * m), -c / m, -k * y0 / (L * m), 1.0 / m],
                      [0.0, 0.0, -1.0 / self.lag, 0.0],
                      [0.0, 0.0, 0.0, 0.0]])
        b = np.array([[0.0], [0.0], [1.0 / self.lag], [0.0]])
        return a, b

    def discrete(self, y0: float, s0: float, c: float, dt: float
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Zero-order-hold discretisation of :meth:`continuous` over ``dt`` [s]."""
        from scipy.linalg import expm

        a, b = self.continuous(y0, s0, c)
        n = a.shape[0]
        big = np.zeros((n + 1, n + 1))
        big[:n, :n] = a * dt
        big[:n, n:] = b * dt
        e = expm(big)
        return e[:n, :n], e[:n, n:]


def identify_surge_model(env: Any = None, *, damping_ratio: float = 0.005,
                         env_id: str = "tlp_env/StationKeeping-v1") -> SurgeModel:
    """Identify :class:`SurgeModel` from the simulator's platform.

    :param env: a :class:`tlp_env.TLPEnv` (or a wrapper of one); default an ``env_id``
        with its defaults.
    :param env_id: the id made when ``env`` is None (default v1).
    :param damping_ratio: still-water damping ratio of ``c_0`` [-].
    :return: the model: ``L`` and ``D`` from the config, ``T0`` the still-water top tension
        of the static solution, ``m`` from the linearised surge period in still water,
        ``k = rho g pi D^2 / 4``.
    """
    from tlp_env.env import DEFAULT_TENSIONER
    from tlp_env.model.linear import linear_modes

    if env is None:
        import gymnasium as gym

        import tlp_env  # noqa: F401 - registers the ids

        made = gym.make(env_id)
        u = made.unwrapped
        made.close()
    else:
        u = getattr(env, "unwrapped", env)
    cfg, t0, act = u.config, float(u.settings.tension_top_still), u.settings.tensioner
    length = float(cfg.tendon.length)
    period = linear_modes(cfg).surge_period()
    stiffness = t0 / length
    mass = stiffness * (period / (2.0 * math.pi)) ** 2
    site = cfg.site
    k = site.water_density * site.gravity * math.pi * cfg.hull.outer_diameter ** 2 / 4.0
    c0 = 2.0 * damping_ratio * math.sqrt(stiffness * mass)
    if act.rate_max <= 0.0:  # a locked tensioner (Passive ids): the one v1 controllers drive
        act = DEFAULT_TENSIONER
    lag, rate = float(act.time_constant), float(act.rate_max)
    smax = float(min(abs(act.stroke_min), abs(act.stroke_max)))
    return SurgeModel(mass=mass, length=length, tension=t0, stroke_gain=k, damping0=c0,
                      lag=lag, rate=rate, stroke_max=smax)
