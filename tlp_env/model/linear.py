"""Natural modes of the discrete model, linearised about its static equilibrium.

The stiffness is the finite-difference Jacobian of the very force function the time
integration uses (tension, hydrostatics, bending), at rest and without waves; the mass is
the integrator's mass matrix (structure + added mass). The drag at zero velocity does not
enter (it damps, it does not stiffen). The current's drag changes with the tendon's slope (a
small, non-symmetric "follower" term); the stiffness is symmetrised, ``(K + K^T) / 2``, so
that the problem stays a symmetric generalised eigenproblem.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from ..base.validation import check_int
from ..params.config import TLPConfig
from ..physics.statics import static_residual
from ..sea import SeaState
from .build import build_model

__all__ = ["Modes", "linear_modes"]


@dataclass(frozen=True)
class Modes:
    """Natural modes, slowest first.

    Attributes
    ----------
    omega : ndarray
        Circular frequencies [rad/s].
    period : ndarray
        Periods ``2 pi / omega`` [s].
    shapes : ndarray (n_modes, n_dof)
        Mode shapes over the generalised coordinates (tendon nodes 1..N, then pitch when the
        hull is free), normalised to unit largest lateral displacement.
    x : ndarray
        Node heights above the anchor [m] (anchor first).
    fixed_hull : bool
        Whether the hull (keel pin and pitch) was held fixed.
    """

    omega: np.ndarray
    period: np.ndarray
    shapes: np.ndarray
    x: np.ndarray
    fixed_hull: bool

    def surge_period(self) -> float:
        """Period [s] of the mode with the largest hull-surge participation (free hull)."""
        if self.fixed_hull:
            raise ValueError("surge_period needs a free hull (fixed_hull=False)")
        n = self.x.shape[0] - 1
        share = np.abs(self.shapes[:, n - 1]) / np.max(np.abs(self.shapes[:, :n]), axis=1)
        return float(self.period[int(np.argmax(share))])


def linear_modes(cfg: TLPConfig, sea: SeaState | None = None, *, fixed_hull: bool = False,
                 n_modes: int = 8, tendon_loads: Any = "all") -> Modes:
    """Natural frequencies and shapes of the model about its static state.

    Parameters
    ----------
    cfg : TLPConfig
        The platform.
    sea : SeaState, optional
        Only its current and wind matter (they set the static state); default still water.
    fixed_hull : bool
        Hold the hull still (keel pin and pitch fixed): the tendon's own transverse modes,
        pinned at both ends.
    n_modes : int
        How many modes to return (slowest first), >= 1; at most the model's degrees of
        freedom are returned.

    Returns
    -------
    Modes
    """
    n_modes = check_int("n_modes", n_modes, lo=1)
    still = None if sea is None else sea.replace(hs=0.0)
    model = build_model(cfg, still, tendon_loads=tendon_loads)
    z0 = model.z_static
    m = model.n + 1
    k = np.empty((m, m))
    for j in range(m):
        step = 1e-5 if j < m - 1 else 1e-8
        zp = z0.copy()
        zm = z0.copy()
        zp[j] += step
        zm[j] -= step
        k[:, j] = -(static_residual(model, zp)[0] - static_residual(model, zm)[0]) / (2 * step)
    k = 0.5 * (k + k.T)
    mass = np.diag(model.mdiag)
    mass[m - 2, m - 1] = mass[m - 1, m - 2] = model.moff
    keep = np.arange(m - 2) if fixed_hull else np.arange(m)
    kk = k[np.ix_(keep, keep)]
    mm = mass[np.ix_(keep, keep)]
    w2, vec = scipy.linalg.eigh(kk, mm)
    order = np.argsort(w2)
    w2 = w2[order][:n_modes]
    vec = vec[:, order][:, :n_modes].T
    if np.any(w2 <= 0.0):
        raise ValueError("the linearised model has a non-positive stiffness mode (unstable)")
    lateral = vec[:, : min(vec.shape[1], m - 1)]
    vec = vec / np.max(np.abs(lateral), axis=1, keepdims=True)
    omega = np.sqrt(w2)
    return Modes(omega=omega, period=2.0 * np.pi / omega, shapes=vec, x=model.x_ref.copy(),
                 fixed_hull=fixed_hull)
