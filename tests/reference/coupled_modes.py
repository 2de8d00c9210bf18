"""Linear free vibration of the coupled tendon (beam-string) + rigid hull, by Chebyshev collocation.

Independent reference (numpy/scipy only, no ``tlp_env``) for the simulator's natural periods.
It discretises the *continuous* equations with a global Chebyshev spectral method, which is a
different method from the simulator's finite differences.

Model (harmonic motion ``e^{i omega t}``, linearised about the still-water vertical equilibrium)
-------------------------------------------------------------------------------------------------
* Tendon, ``x in [0, l]``: ``-omega^2 m_bar v = (P v')' - EI v''''`` with
  ``P(x) = V_top - w_e (l - x)``, ``V_top = rho g (A_c T + V_P) - M g``, ``T = d - l``.
* Ends: ``v(0) = 0``, ``v''(0) = 0`` (anchor pin); ``v''(l) = 0`` (keel pin, no moment);
  ``v(l) = y_H`` (hull surge at the pin).
* Hull, generalised coordinates ``q = (y_H, phi)`` (surge at the pin, pitch about the pin):
  ``-omega^2 M_h q = [-(P v' - EI v''')(l), -K_phi phi]``, where ``M_h`` is the structural
  mass matrix about the pin plus strip-theory added mass of the column over the draft and,
  optionally, of the pontoon; ``K_phi = k_phi + rho g (A_c T^2/2 + I_wp + V_P z_P) - M g z_G``.

Discretisation
--------------
``v`` is represented by its values at the ``N + 1`` Chebyshev-Gauss-Lobatto points mapped to
``[0, l]``; derivatives are exact for the interpolating polynomial. The beam-string equation
is collocated at the interior points; the rows of the two points next to each end are replaced
by the boundary conditions (row replacement): ``v(0) = 0``, ``v''(0) = 0``, ``v''(l) = 0`` and the
hull surge equation (with ``v_N = y_H``). The pitch equation is an extra row and ``phi`` an
extra unknown. The top shear in the surge equation is written through the tendon's moment
balance about the anchor, ``l Q(l) = int P v' dx - omega^2 m_bar int x v dx`` (exact for the
continuous problem since ``v''(0) = v''(l) = 0``; Clenshaw-Curtis quadrature), which avoids the
badly conditioned ``EI v'''(l)`` row. The inertia-free boundary rows are eliminated by a
null-space (static condensation) step and the square pencil ``A u = omega^2 B u`` is solved
with :func:`scipy.linalg.eig`; only real, positive ``omega^2`` are kept. Without bending the
equation is second order and only ``v(0) = 0`` and the surge row replace rows. Polynomial
degree 40-100 gives the low modes to ~1e-9 relative (checked in the tests).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import eig, null_space

__all__ = [
    "beam_string_hull_frequencies",
    "chebyshev_matrix",
    "clenshaw_curtis_weights",
    "coupled_frequencies",
]


def chebyshev_matrix(n):
    """Chebyshev-Gauss-Lobatto points and first-derivative matrix on ``[-1, 1]``.

    Parameters
    ----------
    n : int
        Polynomial degree (``n + 1`` points).

    Returns
    -------
    xi : ndarray, shape (n + 1,)
        Points ``-cos(pi j / n)``, ascending from -1 to 1 [-].
    d : ndarray, shape (n + 1, n + 1)
        Differentiation matrix, ``(d @ f)_i = f'(xi_i)`` for polynomials of degree ``<= n``.
    """
    j = np.arange(n + 1)
    xi = -np.cos(np.pi * j / n)
    c = np.where((j == 0) | (j == n), 2.0, 1.0) * (-1.0) ** j
    dx = xi[:, None] - xi[None, :]
    d = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    d -= np.diag(d.sum(axis=1))  # negative-sum trick for the diagonal
    return xi, d


def clenshaw_curtis_weights(n):
    """Clenshaw-Curtis quadrature weights for the points of :func:`chebyshev_matrix`.

    Parameters
    ----------
    n : int
        Polynomial degree (``n + 1`` points).

    Returns
    -------
    ndarray, shape (n + 1,)
        Weights ``w`` with ``w @ f(xi) = int_{-1}^{1} f dxi``, exact for degree ``<= n`` [-].
        They are symmetric, so the ordering of the points does not matter.
    """
    theta = np.pi * np.arange(n + 1) / n
    w = np.zeros(n + 1)
    v = np.ones(n - 1)
    inner = theta[1:-1]
    if n % 2 == 0:
        w[0] = w[n] = 1.0 / (n**2 - 1)
        for k in range(1, n // 2):
            v -= 2.0 * np.cos(2 * k * inner) / (4 * k**2 - 1)
        v -= np.cos(n * inner) / (n**2 - 1)
    else:
        w[0] = w[n] = 1.0 / n**2
        for k in range(1, (n - 1) // 2 + 1):
            v -= 2.0 * np.cos(2 * k * inner) / (4 * k**2 - 1)
    w[1:-1] = 2.0 * v / n
    return w


def beam_string_hull_frequencies(
    P_bottom,
    P_top,
    length,
    m_bar,
    bending_stiffness,
    *,
    hull_mass_matrix=None,
    pitch_restoring=None,
    top="hull",
    n_points=64,
    n_modes=6,
):
    """Natural frequencies of a beam-string pinned at the bottom and carrying a rigid hull.

    Parameters
    ----------
    P_bottom, P_top : float
        Axial tension at ``x = 0`` and ``x = l`` [N]; ``P`` varies linearly in between.
    length : float
        Tendon length ``l`` [m].
    m_bar : float
        Tendon mass per length including added mass [kg/m].
    bending_stiffness : float
        ``E I`` [N m^2]. ``0`` gives a pure string (second-order problem, no ``v''`` conditions).
    hull_mass_matrix : array_like, shape (2, 2), optional
        Hull mass matrix for ``(y_H [m], phi [rad])`` about the pin, entries in
        ``[[kg, kg m], [kg m, kg m^2]]``. Required for ``top="hull"``; may be all zeros
        (massless hull: the top slides freely, ``P v' - EI v''' = 0``).
    pitch_restoring : float, optional
        Linearised pitch restoring ``K_phi`` about the pin [N m/rad], > 0.
    top : {"hull", "pinned"}
        ``"hull"``: the top moves with the hull; ``"pinned"``: ``v(l) = 0`` (hull fixed).
    n_points : int
        Chebyshev polynomial degree ``N`` (``N + 1`` collocation points).
    n_modes : int
        Number of modes returned.

    Returns
    -------
    dict
        ``omega`` [rad/s] (ascending), ``period`` [s], ``x`` [m] (collocation points),
        ``shapes`` (``(n_modes, N + 1)`` tendon shapes, scaled to max ``|v| = 1``, sign so
        that the largest entry is positive), ``surge`` (``v(l)`` of each shape [-]) and
        ``pitch`` (``phi`` of each shape, [rad] per unit shape amplitude; 0 for
        ``top="pinned"``).
    """
    if top not in ("hull", "pinned"):
        raise ValueError(f"unknown top condition {top!r}")
    n = int(n_points)
    ell = float(length)
    xi, d1 = chebyshev_matrix(n)
    x = 0.5 * ell * (xi + 1.0)
    d1 = d1 * (2.0 / ell)
    d2 = d1 @ d1
    w = (P_top - P_bottom) / ell
    p = P_bottom + w * x
    bending = bending_stiffness > 0.0
    op = -(p[:, None] * d2 + w * d1)  # -(P v')'
    if bending:
        d4 = d2 @ d2
        op = op + bending_stiffness * d4

    with_hull = top == "hull"
    nu = n + 1 + (1 if with_hull else 0)  # unknowns: v_0..v_N (+ phi)
    a = np.zeros((nu, nu))
    b = np.zeros((nu, nu))
    a[: n + 1, : n + 1] = op
    b[: n + 1, : n + 1] = m_bar * np.eye(n + 1)

    def set_row(i, a_row, b_row=None):
        a[i, :] = 0.0
        b[i, :] = 0.0
        a[i, : a_row.size] = a_row
        if b_row is not None:
            b[i, :] = b_row

    e = np.eye(nu)
    set_row(0, e[0])  # v(0) = 0
    if bending:
        set_row(1, d2[0])  # v''(0) = 0
        set_row(n - 1, d2[n])  # v''(l) = 0
    if with_hull:
        mh = np.asarray(hull_mass_matrix, dtype=float)
        if mh.shape != (2, 2):
            raise ValueError("hull_mass_matrix must be 2 x 2")
        if pitch_restoring is None or not pitch_restoring > 0.0:
            raise ValueError(f"pitch restoring must be positive, got {pitch_restoring!r}")
        # Top shear Q(l) = (P v' - EI v''')(l) from the tendon's moment balance about the
        # anchor: int_0^l x (Q' + omega^2 m v) dx = 0 with v''(0) = v''(l) = 0 gives
        # l Q(l) = int_0^l P v' dx - omega^2 m_bar int_0^l x v dx (first derivatives only;
        # the direct D^3 row has a norm ~N^6 and costs ~1e-6 in the surge period).
        # Hull: Q(l) = omega^2 (M11 y_H + M12 phi), y_H = v_N.
        wq = clenshaw_curtis_weights(n) * (0.5 * ell)
        shear_a = (wq * p) @ d1 / ell
        shear_b = mh[0, 0] * e[n] + mh[0, 1] * e[n + 1]
        shear_b[: n + 1] += m_bar * wq * x / ell
        set_row(n, shear_a, shear_b)
        # K_phi phi = omega^2 (M21 y_H + M22 phi)
        set_row(n + 1, pitch_restoring * e[n + 1], mh[1, 0] * e[n] + mh[1, 1] * e[n + 1])
    else:
        set_row(n, e[n])  # v(l) = 0

    # Static condensation: the rows without inertia (v(0) = 0, v''(0) = 0, v''(l) = 0, and
    # v(l) = 0 or a massless-hull pitch row) are homogeneous constraints C u = 0. With
    # u = Z w, Z an orthonormal basis of null(C), the remaining rows form a square pencil
    # with non-singular B: no infinite eigenvalues, and ~1e-9 relative round-off in omega.
    constraint = ~b.any(axis=1)
    z = null_space(a[constraint])
    lam, w_vecs = eig(a[~constraint] @ z, b[~constraint] @ z)
    vecs = z @ w_vecs
    ok = np.isfinite(lam) & (np.abs(lam.imag) <= 1e-8 * np.abs(lam.real)) & (lam.real > 0.0)
    lam, vecs = lam[ok].real, vecs[:, ok].real
    order = np.argsort(lam)[:n_modes]
    if order.size < n_modes:  # pragma: no cover
        raise RuntimeError("too few physical eigenvalues; raise n_points")
    lam, vecs = lam[order], vecs[:, order]
    shapes = vecs[: n + 1].T.copy()
    pitch = vecs[n + 1].copy() if with_hull else np.zeros(n_modes)
    for k in range(n_modes):
        imax = np.argmax(np.abs(shapes[k]))
        scale = shapes[k, imax]
        shapes[k] /= scale
        pitch[k] /= scale
    omega = np.sqrt(lam)
    return {
        "omega": omega,
        "period": 2.0 * np.pi / omega,
        "x": x,
        "shapes": shapes,
        "surge": shapes[:, n].copy(),
        "pitch": pitch,
    }


def coupled_frequencies(
    *,
    length,
    outer_diameter,
    inner_diameter,
    steel_density,
    youngs_modulus,
    depth,
    hull_mass,
    inertia_cm,
    cg_height,
    hull_diameter,
    pontoon_volume,
    pontoon_centroid_height,
    pitch_stiffness,
    cm_tendon,
    cm_hull,
    pontoon_added_mass=True,
    rho=1025.0,
    g=9.81,
    n_modes=6,
    bending=True,
    n_points=64,
):
    """Natural frequencies of the coupled tendon + hull TLP about still-water equilibrium.

    Parameters
    ----------
    length : float
        Tendon length ``l`` [m].
    outer_diameter, inner_diameter : float
        Tendon diameters ``D_o``, ``D_i`` [m] (sealed, air-filled).
    steel_density : float
        Tendon steel density [kg/m^3].
    youngs_modulus : float
        Tendon Young's modulus ``E`` [Pa].
    depth : float
        Water depth ``d`` [m]; the still-water draft is ``T = d - l``.
    hull_mass : float
        Hull mass ``M`` [kg].
    inertia_cm : float
        Hull pitch moment of inertia about its centre of gravity ``J_cm`` [kg m^2].
    cg_height : float
        Centre-of-gravity height above the keel ``z_G`` [m].
    hull_diameter : float
        Column diameter ``D_H`` [m].
    pontoon_volume : float
        Pontoon volume ``V_P`` [m^3].
    pontoon_centroid_height : float
        Pontoon centroid height above the keel ``z_P`` [m].
    pitch_stiffness : float
        Rotational spring at the pin ``k_phi`` [N m/rad].
    cm_tendon, cm_hull : float
        Morison inertia coefficients ``C_M`` of tendon and hull [-]; added mass uses
        ``C_A = C_M - 1``.
    pontoon_added_mass : bool
        Include the pontoon added mass ``(C_M,h - 1) rho V_P`` at height ``z_P``.
    rho : float
        Water density [kg/m^3].
    g : float
        Gravitational acceleration [m/s^2].
    n_modes : int
        Number of modes returned.
    bending : bool
        Include the tendon bending stiffness ``E I``.
    n_points : int
        Chebyshev polynomial degree.

    Returns
    -------
    dict
        As :func:`beam_string_hull_frequencies` (``omega`` [rad/s], ``period`` [s], ``x``,
        ``shapes``, ``surge``, ``pitch``) plus the derived inputs ``tension_top``,
        ``tension_bottom`` [N], ``m_bar`` [kg/m], ``bending_stiffness`` [N m^2],
        ``mass_matrix`` (2 x 2, [[kg, kg m], [kg m, kg m^2]]) and ``pitch_restoring``
        [N m/rad].

    Raises
    ------
    ValueError
        If the bottom tension is not positive (slack tendon) or the linearised pitch
        restoring ``K_phi`` is not positive (statically unstable pitch).
    """
    a_o = math.pi * outer_diameter**2 / 4.0
    a_steel = math.pi * (outer_diameter**2 - inner_diameter**2) / 4.0
    i_tendon = math.pi * (outer_diameter**4 - inner_diameter**4) / 64.0
    a_c = math.pi * hull_diameter**2 / 4.0
    i_wp = math.pi * hull_diameter**4 / 64.0
    m_s = steel_density * a_steel
    w_e = (m_s - rho * a_o) * g
    m_bar = m_s + (cm_tendon - 1.0) * rho * a_o
    draft = depth - length
    if draft <= 0.0:
        raise ValueError("the keel must be submerged (depth > length)")
    v_top = rho * g * (a_c * draft + pontoon_volume) - hull_mass * g
    v_bot = v_top - w_e * length
    if v_bot <= 0.0:
        raise ValueError(f"tendon slack: bottom tension {v_bot:.4g} N <= 0")
    k_phi = (
        pitch_stiffness
        + rho * g * (a_c * draft**2 / 2.0 + i_wp + pontoon_volume * pontoon_centroid_height)
        - hull_mass * g * cg_height
    )
    if k_phi <= 0.0:
        raise ValueError(f"linearised pitch restoring {k_phi:.4g} N m/rad <= 0: pitch unstable")
    zg, zp, t = cg_height, pontoon_centroid_height, draft
    mh = np.array([[hull_mass, hull_mass * zg], [hull_mass * zg, inertia_cm + hull_mass * zg**2]])
    ca = cm_hull - 1.0
    mh += ca * rho * a_c * np.array([[t, t**2 / 2.0], [t**2 / 2.0, t**3 / 3.0]])
    if pontoon_added_mass:
        mh += ca * rho * pontoon_volume * np.array([[1.0, zp], [zp, zp**2]])
    ei = youngs_modulus * i_tendon if bending else 0.0
    out = beam_string_hull_frequencies(
        v_bot,
        v_top,
        length,
        m_bar,
        ei,
        hull_mass_matrix=mh,
        pitch_restoring=k_phi,
        top="hull",
        n_points=n_points,
        n_modes=n_modes,
    )
    out.update(
        tension_top=v_top,
        tension_bottom=v_bot,
        m_bar=m_bar,
        bending_stiffness=ei,
        mass_matrix=mh,
        pitch_restoring=k_phi,
    )
    return out
