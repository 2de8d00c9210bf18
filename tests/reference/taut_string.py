"""Static equilibrium of a taut, inextensible tendon under steady current drag.

Independent reference for the static offset of the single-tendon TLP. It does not import
``tlp_env``: every input is a plain float and only numpy/scipy are used.

Model
-----
Frame: ``x`` vertical up from the anchor (seabed, ``x = 0``), ``y`` horizontal. Arc length
``s`` runs from the anchor (``s = 0``) to the keel pin (``s = l``). The tendon is an
inextensible string (bending neglected: ``EI / P ~ 130 m^2`` against ``l = 415 m``, so the
bending boundary layers are ~11 m long and change the offset by far less than 0.1 %).

* Vertical tension component ``V(s) = V_top - w_e (l - s)``, with ``w_e = (m_s - rho A_o) g``
  (sealed, air-filled tendon).
* Horizontal component ``H(s)``, ``tan(theta) = H / V``, ``theta`` from the vertical.
* ``dH/ds = -q_y``, ``dx/ds = cos(theta)``, ``dy/ds = sin(theta)``, with the Morison drag on the
  normal relative velocity ``q_y = 0.5 rho C_D,t D_o |u_n| u_n cos(theta)``,
  ``u_n = u_c(x) cos(theta)``.
* Top boundary condition: ``H(l)`` = hull current drag over the wetted length ``x in [L, d]``
  plus wind drag over the freeboard ``z in [0, L + L_H - d]`` (pitch ignored for loads).
* ``V_top = rho g (A_c (d - L) + V_P) - M g`` depends on the projected length
  ``L = x(l) = integral_0^l cos(theta) ds``.

The ODEs are integrated from the top down (``solve_ivp``, DOP853, tight tolerances) for a
trial ``L``; the anchor condition ``x(0) = 0`` is met by a Brent root on ``L``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

__all__ = ["current_speed", "hull_horizontal_load", "static_offset"]


def current_speed(x, *, depth, current_tidal, current_wind=0.0, profile="power"):
    """Steady current speed at height ``x`` above the seabed.

    Parameters
    ----------
    x : float or array_like
        Height above the seabed [m]. Values above the mean water level (``x > depth``) take
        the surface value; values below 0 are clipped to 0.
    depth : float
        Water depth ``d`` [m].
    current_tidal : float
        Surface tidal current ``u_t`` [m/s] (signed, along ``+y``).
    current_wind : float, optional
        Surface wind-driven current ``u_w`` [m/s] (signed).
    profile : {"power", "uniform"}, optional
        ``"power"``: ``u_c = (x/d)^(1/7) u_t + (x/d) u_w`` (paper eq. 102);
        ``"uniform"``: ``u_c = u_t + u_w``.

    Returns
    -------
    float or ndarray
        Current speed [m/s].
    """
    xi = np.clip(np.asarray(x, dtype=float) / depth, 0.0, 1.0)
    if profile == "power":
        u = xi ** (1.0 / 7.0) * current_tidal + xi * current_wind
    elif profile == "uniform":
        u = np.full_like(xi, current_tidal + current_wind)
    else:
        raise ValueError(f"unknown current profile {profile!r} (use 'power' or 'uniform')")
    return u if u.ndim else float(u)


def hull_horizontal_load(
    projected_length,
    *,
    depth,
    hull_diameter,
    hull_length,
    cd_hull,
    current_tidal,
    current_wind=0.0,
    profile="power",
    wind_speed=0.0,
    wind_reference_height=10.0,
    wind_exponent=7.5,
    cd_wind=1.0,
    rho=1025.0,
    rho_air=1.225,
):
    """Steady horizontal fluid load on the upright hull column.

    Parameters
    ----------
    projected_length : float
        Keel height ``L`` above the seabed [m].
    depth, hull_diameter, hull_length : float
        Water depth ``d``, column diameter ``D_H`` and column length ``L_H`` [m].
    cd_hull : float
        Hull drag coefficient [-].
    current_tidal, current_wind : float
        Surface tidal and wind-driven current speeds [m/s].
    profile : {"power", "uniform"}
        Current profile, see :func:`current_speed`.
    wind_speed : float
        Wind speed ``U_ref`` at the reference height [m/s] (signed, along ``+y``).
    wind_reference_height : float
        Reference height ``h_ref`` above the mean water level [m].
    wind_exponent : float
        Exponent ``n`` of ``U(z) = U_ref (z / h_ref)^(1/n)`` [-].
    cd_wind : float
        Wind drag coefficient of the column [-].
    rho, rho_air : float
        Water and air densities [kg/m^3].

    Returns
    -------
    current_force, wind_force : float
        Current drag over ``x in [L, d]`` and wind drag over ``z in [0, L + L_H - d]`` [N].
    """
    current_force = 0.0
    if projected_length < depth:

        def dfdx(x):
            u = current_speed(
                x,
                depth=depth,
                current_tidal=current_tidal,
                current_wind=current_wind,
                profile=profile,
            )
            return 0.5 * rho * cd_hull * hull_diameter * abs(u) * u

        current_force = quad(dfdx, projected_length, depth, epsabs=0.0, epsrel=1e-13)[0]
    freeboard = max(projected_length + hull_length - depth, 0.0)
    # int_0^Z (z/h)^(2/n) dz = h (Z/h)^(2/n + 1) / (2/n + 1), exactly.
    p = 2.0 / wind_exponent + 1.0
    h = wind_reference_height
    integral = h * (freeboard / h) ** p / p
    wind_force = 0.5 * rho_air * cd_wind * hull_diameter * abs(wind_speed) * wind_speed * integral
    return current_force, wind_force


def static_offset(
    *,
    length,
    outer_diameter,
    inner_diameter,
    steel_density,
    depth,
    hull_diameter,
    hull_length,
    hull_mass,
    pontoon_volume,
    cd_tendon,
    cd_hull,
    current_tidal,
    current_wind=0.0,
    profile="power",
    wind_speed=0.0,
    wind_reference_height=10.0,
    wind_exponent=7.5,
    cd_wind=1.0,
    rho=1025.0,
    rho_air=1.225,
    g=9.81,
    n_points=201,
):
    """Static offset of a taut inextensible tendon + upright hull under steady current and wind.

    Parameters
    ----------
    length : float
        Tendon length ``l`` (arc length) [m].
    outer_diameter, inner_diameter : float
        Tendon outer and inner diameters ``D_o``, ``D_i`` [m]; sealed, air-filled tendon.
    steel_density : float
        Tendon steel density ``rho_s`` [kg/m^3].
    depth : float
        Water depth ``d`` [m].
    hull_diameter, hull_length : float
        Hull column diameter ``D_H`` and length ``L_H`` [m].
    hull_mass : float
        Hull mass ``M`` [kg].
    pontoon_volume : float
        Pontoon displaced volume ``V_P`` [m^3] (always submerged).
    cd_tendon, cd_hull : float
        Drag coefficients of tendon and hull column [-].
    current_tidal, current_wind : float
        Surface tidal and wind-driven currents [m/s] (signed, along ``+y``).
    profile : {"power", "uniform"}
        Current profile, see :func:`current_speed`.
    wind_speed, wind_reference_height, wind_exponent, cd_wind : float
        Wind ``U_ref`` [m/s], ``h_ref`` [m], ``n`` [-] and drag coefficient [-], see
        :func:`hull_horizontal_load`.
    rho, rho_air : float
        Water and air densities [kg/m^3].
    g : float
        Gravitational acceleration [m/s^2].
    n_points : int
        Number of equally spaced arc-length stations returned in ``s``, ``x``, ``y``.

    Returns
    -------
    dict
        ``surge`` [m]: hull (keel pin) offset ``y(l)``;
        ``setdown`` [m]: ``l - L``;
        ``projected_length`` [m]: ``L``;
        ``tension_top`` [N]: vertical tension component ``V_top``;
        ``tension_top_axial`` [N]: ``sqrt(V^2 + H^2)`` at the top;
        ``tension_bottom``, ``tension_bottom_axial`` [N]: the same at the anchor;
        ``horizontal_top``, ``horizontal_bottom`` [N]: ``H(l)``, ``H(0)``;
        ``hull_current_force``, ``hull_wind_force`` [N]: the parts of ``H(l)``;
        ``angle_top``, ``angle_bottom`` [rad]: tendon angle from the vertical;
        ``s``, ``x``, ``y`` [m]: arc length and tendon shape (``x(0) = y(0) = 0``).

    Raises
    ------
    ValueError
        If the tendon would be slack (non-positive bottom tension) in the vertical position.
    """
    ell = float(length)
    a_o = math.pi * outer_diameter**2 / 4.0
    a_steel = math.pi * (outer_diameter**2 - inner_diameter**2) / 4.0
    a_c = math.pi * hull_diameter**2 / 4.0
    w_e = (steel_density * a_steel - rho * a_o) * g  # effective weight per length [N/m]
    drag_t = 0.5 * rho * cd_tendon * outer_diameter  # [kg/m^2]
    current = {
        "depth": depth,
        "current_tidal": current_tidal,
        "current_wind": current_wind,
        "profile": profile,
    }

    def top_tension(big_l):
        return rho * g * (a_c * (depth - big_l) + pontoon_volume) - hull_mass * g

    def top_load(big_l):
        return hull_horizontal_load(
            big_l,
            hull_diameter=hull_diameter,
            hull_length=hull_length,
            cd_hull=cd_hull,
            wind_speed=wind_speed,
            wind_reference_height=wind_reference_height,
            wind_exponent=wind_exponent,
            cd_wind=cd_wind,
            rho=rho,
            rho_air=rho_air,
            **current,
        )

    if top_tension(ell) - w_e * ell <= 0.0:
        raise ValueError(
            "tendon slack: bottom tension "
            f"{top_tension(ell) - w_e * ell:.4g} N <= 0 in the vertical position"
        )

    def integrate(big_l, dense=False):
        v_top = top_tension(big_l)
        h_top = sum(top_load(big_l))

        def rhs(s, state):
            h, x, _ = state
            v = v_top - w_e * (ell - s)
            t = math.hypot(v, h)
            cos_t, sin_t = v / t, h / t
            u = current_speed(x, **current)
            u_n = u * cos_t
            q_y = drag_t * abs(u_n) * u_n * cos_t
            return [-q_y, cos_t, sin_t]

        h_scale = max(abs(h_top), 1.0)
        sol = solve_ivp(
            rhs,
            (ell, 0.0),
            [h_top, big_l, 0.0],
            method="DOP853",
            rtol=1e-12,
            atol=[1e-12 * h_scale + 1e-9, 1e-12 * ell, 1e-12 * ell],
            dense_output=dense,
        )
        if not sol.success:  # pragma: no cover - solver failure is a bug
            raise RuntimeError(sol.message)
        return sol, v_top, h_top

    def anchor_height(big_l):
        return integrate(big_l)[0].y[1, -1]

    f_hi = anchor_height(ell)  # = l - int cos(theta) ds >= 0
    if f_hi <= 0.0:
        big_l = ell
    else:
        step = 2.0 * f_hi
        lo = ell - step
        while anchor_height(lo) > 0.0:
            step *= 2.0
            lo = ell - step
            if lo <= 0.0:  # pragma: no cover
                raise RuntimeError("could not bracket the projected length")
        big_l = brentq(anchor_height, lo, ell, xtol=1e-13, rtol=4 * np.finfo(float).eps)

    sol, v_top, h_top = integrate(big_l, dense=True)
    s = np.linspace(0.0, ell, n_points)
    _h_s, x_s, y_s = sol.sol(s)
    y_anchor = sol.y[2, -1]
    x_anchor = sol.y[1, -1]
    y_s = y_s - y_anchor
    x_s = x_s - x_anchor  # removes the root residual (~1e-12 m)
    h_bot = sol.y[0, -1]
    v_bot = v_top - w_e * ell
    f_current, f_wind = top_load(big_l)
    return {
        "surge": -y_anchor,
        "setdown": ell - big_l,
        "projected_length": big_l,
        "tension_top": v_top,
        "tension_top_axial": math.hypot(v_top, h_top),
        "tension_bottom": v_bot,
        "tension_bottom_axial": math.hypot(v_bot, h_bot),
        "horizontal_top": h_top,
        "horizontal_bottom": h_bot,
        "hull_current_force": f_current,
        "hull_wind_force": f_wind,
        "angle_top": math.atan2(h_top, v_top),
        "angle_bottom": math.atan2(h_bot, v_bot),
        "s": s,
        "x": x_s,
        "y": y_s,
    }
