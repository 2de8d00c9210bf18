"""Stability limits of the time step of :func:`tlp_env.physics.kernels.integrate` with
explicit Morison drag (used by :func:`tlp_env.model.build.build_model`).

The scheme: half kick with the explicit forces, drift (bending by Crank-Nicolson), the
forces evaluated with the velocity predicted to the end of the step, half kick. Linearised
quadratic drag ``1/2 rho C_D D |u - v| (u - v)`` about a relative speed ``U`` is a damping of
``rho C_D D U`` [N s/m^2] per unit length. Units SI.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import scipy.linalg

from ..physics.statics import EquilibriumError
from ..sea import SeaState, WaveComponents, depth_factors

__all__ = [
    "STEPS_PER_WAVE_PERIOD",
    "block_drag_dt",
    "damped_mode_dt",
    "drag_speed",
    "resolution_message",
    "scheme_growth",
    "stable_dt",
    "step_tension",
    "wave_resolution_dt",
]

#: Time steps per period of the shortest wave component [-] (issue 23). With fewer, the
#: response to short waves (the one-parameter PM sea of a tiny Hs has its peak at a fraction
#: of a second) is not converged in the time step, and below one step per period it is
#: garbage: PM Hs 1 mm at the default step (62.5 ms, against a shortest period of 53 ms)
#: gave 3.4 m of surge standard deviation instead of 7.7e-6 m. Measured on the quarter ISSC
#: (default Tp, 300 s, surge std against 160 steps per period): 40 steps keep it within
#: 8.5 % for every Hs from 1 mm to 20 m (within 2 % at Hs 1 mm, 1 cm, 10 cm and >= 0.3 m; the
#: worst cases, Hs 2-7 cm, are the hull's lightly damped pitch resonance at 0.65 s driven by
#: a few discrete components), 20 steps only within 22 %.
STEPS_PER_WAVE_PERIOD = 40


def wave_resolution_dt(sea: SeaState, comps: Any) -> float:
    """Largest time step [s] that resolves the sea: the shortest component period
    ``2 pi / max(omega)`` over :data:`STEPS_PER_WAVE_PERIOD`; ``inf`` without waves."""
    if comps is None or comps.omega.shape[0] == 0:
        return math.inf
    return 2.0 * math.pi / float(np.max(comps.omega)) / STEPS_PER_WAVE_PERIOD


def resolution_message(sea: SeaState, dt: float, dt_sea: float) -> str:
    """The one-line refusal of a fixed ``numerics.dt`` that does not resolve the sea."""
    period = dt_sea * STEPS_PER_WAVE_PERIOD
    return (f"numerics.dt = {dt:g} s does not resolve the sea: its shortest wave component "
            f"(the sea of Hs {sea.hs:g} m, Tp {sea.peak_period:.3g} s, cut off at "
            f"{sea.cutoff_frequency:.4g} rad/s) has a period of {period:.3g} s, and the step "
            f"must be <= 1/{STEPS_PER_WAVE_PERIOD} of it ({dt_sea:.3g} s); leave numerics.dt unset "
            "(the step then adapts) or give the sea longer waves (--tp, --hs)")


def scheme_growth(a_mat: np.ndarray, b_mat: np.ndarray, dt: float) -> float:
    """Spectral radius of one step of the scheme of :func:`tlp_env.physics.kernels.integrate`
    for ``x'' = -A x - B x'`` (half kick, drift, force at the predicted velocity, half kick);
    state ``(x, v, a)``. ``A``, ``B`` in [1/s^2], [1/s]; ``dt`` [s]."""
    n = a_mat.shape[0]
    eye, zero, h = np.eye(n), np.zeros((n, n)), 0.5 * dt
    v1 = np.hstack([zero, eye, h * eye])
    x1 = np.hstack([eye, zero, zero]) + dt * v1
    w = v1 + np.hstack([zero, zero, h * eye])
    a1 = -a_mat @ x1 - b_mat @ w
    return float(np.max(np.abs(np.linalg.eigvals(np.vstack([x1, v1 + h * a1, a1])))))


def block_drag_dt(m: np.ndarray, k: np.ndarray, c: np.ndarray) -> float:
    """Largest stable step [s] of the scheme for ``M x'' = -K x - C x'`` (bisection on the
    spectral radius of the step, relative precision 1e-6). ``M`` [kg, kg m, kg m^2],
    ``K`` and ``C`` in the matching stiffness and damping units."""
    a_mat, b_mat = np.linalg.solve(m, k), np.linalg.solve(m, c)
    omega = math.sqrt(max(float(np.max(np.real(np.linalg.eigvals(a_mat)))), 0.0))
    lam = max(float(np.max(np.real(np.linalg.eigvals(b_mat)))), 0.0)
    lo = damped_mode_dt(omega, lam) * 0.5  # the scalar bound with the worst rates: safe
    hi = 2.0 / omega if omega > 0.0 else 1.0 / lam
    while hi - lo > 1e-6 * hi:
        mid = 0.5 * (lo + hi)
        if scheme_growth(a_mat, b_mat, mid) <= 1.0 + 1e-12:
            lo = mid
        else:
            hi = mid
    return lo


def damped_mode_dt(omega: float, lam: float) -> float:
    """Stability limit [s] of the time step for one mode ``x'' = -omega^2 x - lam x'``.

    The scheme of :func:`tlp_env.physics.kernels.integrate` (half kick, drift, force at the
    velocity predicted to the end of the step, half kick) is stable for this mode iff
    ``omega^2 dt^2 / 4 + lam dt <= 1`` (Jury test of its amplification matrix), i.e.
    ``dt <= 2 / (lam + sqrt(lam^2 + omega^2))``: ``2 / omega`` without damping and
    ``1 / lam`` for damping alone (half of forward Euler's ``2 / lam``, because the drag
    is evaluated at the predicted velocity).

    Parameters
    ----------
    omega : float
        Undamped angular frequency [rad/s], >= 0.
    lam : float
        Damping rate ``c / m`` [1/s], >= 0; not both zero.
    """
    return 2.0 / (lam + math.hypot(lam, omega))


def drag_speed(sea: SeaState, comps: WaveComponents | None, x: float,
                depth: float) -> float:
    """Largest expected relative speed [m/s] of the water past a member at height ``x``:
    ``1.2 (|u_t| + |u_w| + 4 sigma_u(x)) + 0.5``, the current's largest value over the depth
    plus four standard deviations of the linear-wave horizontal velocity at ``x`` (at the
    mean water level: the velocity under the highest crests, which Wheeler stretching carries
    to the crest), with a margin of 20 % + 0.5 m/s for the member's own motion."""
    sigma_u = 0.0
    if comps is not None:
        fc, _ = depth_factors(comps.k, min(x, depth), depth)
        sigma_u = math.sqrt(0.5 * float(np.sum((comps.amplitude * comps.omega * fc) ** 2)))
    u_c = abs(sea.current_tidal) + abs(sea.current_wind)
    return 1.2 * (u_c + 4.0 * sigma_u) + 0.5


def step_tension(cfg: Any, sea: SeaState, actuator: Any,
                 static_tension: float = 0.0) -> float:
    """The tension [N] the stability bounds of :func:`stable_dt` are taken at: the larger
    still-water tension, or ``static_tension`` (the equilibrium's largest axial tension)
    where it exceeds what the bounds' 20 % margin covers (the crest, stroke and dynamics
    term ``rho g A_wp (1.5 Hs + 1 m + stroke)`` included)."""
    still = max(cfg.tension_top_still, cfg.tension_bottom_still)
    waves_stroke = (cfg.site.water_density * cfg.site.gravity * cfg.hull.waterplane_area
                    * (1.5 * sea.hs + 1.0 + actuator.stroke_max))
    if static_tension + waves_stroke > 1.2 * (still + waves_stroke):
        return static_tension  # the mean loads leave no margin: the equilibrium's
    return still


def stable_dt(cfg: Any, sea: SeaState, actuator: Any, mbar: float,
               h: float, hull_block: tuple[float, float, float],
               comps: WaveComponents | None = None,
               static_tension: float = 0.0) -> tuple[float, float]:
    """Explicit stability limits [s]: ``(undamped, drag)``.

    ``undamped`` (today's limit, with which ``numerics.cfl`` is used): string (tension)
    waves and the hull block, ``2 / omega_max``, for the largest crest expected (1.5 Hs +
    1 m above the still water level), the tensioner's full stroke and a 20 % margin for
    set-down and dynamics. Bending is integrated implicitly and does not limit the step.

    ``drag``: the explicit Morison drag, linearised about the relative speed ``U`` of
    :func:`drag_speed` (which carries its own margin), has the rate ``rho C_D D U`` per unit
    length. Tendon nodes: the scalar bound :func:`damped_mode_dt` with
    ``lam_t = rho C_D,t D_o U_t / m_bar`` (``U_t`` at the tendon top) and the highest string
    mode ``omega_t^2 = 4 V_0 / (m_bar h^2)``. Hull block (pin surge, pitch): the exact bound
    of the scheme (:func:`block_drag_dt`) for the mass block ``M``, the stiffness
    ``diag(2 V_0 / h, pitch restoring)`` and the damping ``C = rho C_D,h D_H U_h [[T_w,
    T_w^2/2], [T_w^2/2, T_w^3/3]]`` of the column wetted to ``T_w = min(L_H, T + stroke +
    Hs/2)`` plus the pin node's tendon drag ``lam_t m_bar h / 2``. ``V_0`` is the
    still-water tension with the full stroke. ``inf`` without drag.

    ``static_tension`` [N]: the largest axial tension of the static equilibrium under the
    mean loads (0: not known yet). A strong current raises it through the set-down (the
    keel goes deeper: about 2.25 MN per metre for the quarter ISSC, 121 MN at 10 m/s); where
    it exceeds what the 20 % margin covers, the string and hull-block bounds use it in place
    of the still-water tension (:func:`tlp_env.model.build.build_model` rebuilds).
    """
    rho, g = cfg.site.water_density, cfg.site.gravity
    awp = cfg.hull.waterplane_area
    waves_stroke = rho * g * awp * (1.5 * sea.hs + 1.0 + actuator.stroke_max)
    tension = step_tension(cfg, sea, actuator, static_tension)
    v_max = 1.2 * (tension + waves_stroke)
    omega2 = 4.0 * v_max / (mbar * h * h)
    myy, myp, mpp = hull_block
    block_m = np.array([[myy + 0.5 * mbar * h, myp], [myp, mpp]])
    block_k = np.array([[2.0 * v_max / h, 0.0], [0.0, max(cfg.pitch_restoring, 1.0)]])
    omega2 = max(omega2, float(np.max(np.real(scipy.linalg.eigvals(block_k, block_m)))))
    dt_undamped = 2.0 / math.sqrt(omega2)

    hydro, depth = cfg.hydro, cfg.site.depth
    dt_drag = math.inf
    if hydro.tendon_cd > 0.0 or hydro.hull_cd > 0.0:
        v0 = tension + rho * g * awp * actuator.stroke_max
        u_t = drag_speed(sea, comps, cfg.tendon.length, depth)
        lam_t = rho * hydro.tendon_cd * cfg.tendon.outer_diameter * u_t / mbar
        dt_drag = damped_mode_dt(2.0 * math.sqrt(v0 / mbar) / h, lam_t)
        u_h = drag_speed(sea, comps, depth, depth)
        t_w = min(cfg.hull.length, cfg.draft + actuator.stroke_max + 0.5 * sea.hs)
        c_h = rho * hydro.hull_cd * cfg.hull.outer_diameter * u_h
        with np.errstate(over="ignore", invalid="ignore"):
            block_c = c_h * np.array([[t_w, t_w**2 / 2.0], [t_w**2 / 2.0, t_w**3 / 3.0]])
            block_c[0, 0] += 0.5 * h * mbar * lam_t
        if not (np.all(np.isfinite(block_c)) and math.isfinite(lam_t)):
            raise EquilibriumError(
                f"the drag of hydro.cd (tendon {hydro.tendon_cd:g}, hull {hydro.hull_cd:g}) at "
                f"relative speeds up to {u_t:.3g} m/s (tendon) and {u_h:.3g} m/s (hull: "
                "current, wind-driven current and waves) has no finite stable time step: the "
                "coefficients or the loads are beyond what the platform can hold")
        block_k0 = np.array([[2.0 * v0 / h, 0.0], [0.0, max(cfg.pitch_restoring, 1.0)]])
        dt_drag = min(dt_drag, block_drag_dt(block_m, block_k0, block_c))
    return dt_undamped, dt_drag
