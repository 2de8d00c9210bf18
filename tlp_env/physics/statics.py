"""Static equilibrium under the mean loads (current and mean wind, no waves).

Newton's method on the same generalised forces that the time integration uses (so a
``start="static"`` simulation begins exactly at rest), with a finite-difference Jacobian and a
backtracking line search. The residual is the explicit force minus the bending force.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import kernels
from .layout import DG_L, DG_P_TOP, DG_SIZE, DG_T_BOTTOM, DG_T_TOP, DG_V_MIN, FP_GUST_LEVELS

#: A :class:`~tlp_env.model.model.Model` (duck-typed: the model set-up is the layer above,
#: which this package does not import).
Model = Any

__all__ = ["EquilibriumError", "solve_static", "static_residual"]


class EquilibriumError(ValueError):
    """No static equilibrium: the mean loads (current, wind) exceed what the tendon can hold
    (or the configuration makes the equations singular). A ``ValueError``: it is the input
    that is out of range."""


def static_residual(model: Model, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Generalised force residual [N, N m] at rest in the mean loads, diagnostics, segments."""
    m = model.n + 1
    zero_v = np.zeros(m)
    kin = tuple(np.zeros((t.shape[0], 4)) for t in model.tabs)
    f = np.zeros(m)
    dg = np.zeros(DG_SIZE + 3)
    seg = np.zeros((2, m))
    no_gust = np.zeros(int(model.fp[FP_GUST_LEVELS]))
    kernels.forces(z, zero_v, 0.0, model.fp, model.ip, kin[0], kin[1], kin[2], kin[3],
                   model.uc_node, model.uc_lev, model.mask, no_gust, 0.0, f, dg, seg)
    kz = np.zeros(m)
    kernels.band_matvec(model.kband, z, kz)
    return f - kz, dg, seg


def solve_static(model: Model, z0: np.ndarray | None = None, *, tol: float = 1e-10,
                 max_iter: int = 60) -> tuple[np.ndarray, dict]:
    """Solve for the static state of ``model`` under current and mean wind.

    Parameters
    ----------
    model : Model
        Built by :func:`tlp_env.model.build.build_model`.
    z0 : ndarray, optional
        Starting guess (default: the vertical position).
    tol : float
        Convergence tolerance on the update [m, rad].

    Returns
    -------
    z : ndarray
        Generalised coordinates of the equilibrium.
    info : dict
        ``L`` projected length [m], ``setdown`` [m], ``P_top`` vertical top tension [N],
        ``T_top`` / ``T_bottom`` axial tensions [N], ``V_min`` [N], ``dx`` segment heights
        [m], ``iterations``, ``residual`` (largest residual force [N]).

    Raises
    ------
    EquilibriumError
        If Newton's method does not converge or meets a singular Jacobian (e.g. the current
        tilts the tendon beyond a physical equilibrium).
    """
    m = model.n + 1
    z = np.zeros(m) if z0 is None else np.array(z0, dtype=float)
    r, dg, seg = static_residual(model, z)
    scale = max(abs(model.cfg.tension_top_still), 1.0)
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007
        jac = np.empty((m, m))
        for j in range(m):
            step = 1e-6 * (1.0 if j < m - 1 else 1e-3)
            zp = z.copy()
            zp[j] += step
            jac[:, j] = (static_residual(model, zp)[0] - r) / step
        try:
            dz = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            dz = np.full(m, np.nan)
        if not np.all(np.isfinite(dz)):
            raise EquilibriumError(
                "no static equilibrium: the equations became singular (the mean loads or "
                "coefficients are beyond what the platform can hold: check the current, the "
                "wind and hydro.cd)")
        lam = 1.0
        norm0 = np.linalg.norm(r)
        while True:
            z_try = z + lam * dz
            r_try, dg_try, seg_try = static_residual(model, z_try)
            if np.linalg.norm(r_try) <= norm0 or lam < 1e-4:
                break
            lam *= 0.5
        z, r, dg, seg = z_try, r_try, dg_try, seg_try
        if np.max(np.abs(lam * dz)) < tol and np.max(np.abs(r[:-1])) < 1e-6 * scale:
            break
    else:
        raise EquilibriumError(
            f"no static equilibrium: Newton's method did not converge in {max_iter} iterations "
            f"(largest residual {np.max(np.abs(r)):.3g} N); the current and wind are beyond "
            "what the platform can hold"
        )
    info = {
        "L": float(dg[DG_L]),
        "setdown": float(model.cfg.tendon.length - dg[DG_L]),
        "P_top": float(dg[DG_P_TOP]),
        "T_top": float(dg[DG_T_TOP]),
        "T_bottom": float(dg[DG_T_BOTTOM]),
        "V_min": float(dg[DG_V_MIN]),
        "dx": seg[1].copy(),
        "iterations": it,
        "residual": float(np.max(np.abs(r))),
    }
    return z, info
