"""Second-order wave drift on the hull in surge: mean and slowly varying (numpy only).

Newman's (1974) approximation from the hull's mean drift coefficients ``D(omega)`` [N/m^2]
(the mean surge force in regular waves of amplitude ``a`` is ``D a^2``), in the O(N) form

    F(t) = Re[ (sum_i a_i D_i e^{i theta_i}) conj(sum_j a_j e^{i theta_j}) ],

``theta_i = k_i y - omega_i t + eps_i``, plus the constant mean drift of the waves above the
components' cut-off (:func:`spectral_tail_drift_force`). The coefficients of the preset hulls
are computed once by :mod:`tlp_env.sea.drift_bem` (Capytaine BEM) and committed as
``tlp_env/sea/data/drift_coefficients.json``; this module reads and interpolates that table.
``docs/drift.md`` gives the model ((N1)-(N4)), its sources, checks and what it neglects.
"""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import quad

from .spectra import spectral_density

__all__ = [
    "TABLE_PATH",
    "DriftCoefficients",
    "DriftTable",
    "component_drift_coefficients",
    "config_geometry",
    "drift_force",
    "drift_table",
    "load_drift_tables",
    "mean_drift_force",
    "spectral_tail_drift_force",
]

#: The committed table of mean surge drift coefficients (made by
#: ``python -m tlp_env.sea.drift_bem``).
TABLE_PATH = Path(__file__).resolve().parent / "data" / "drift_coefficients.json"

#: Relative tolerance when matching a configuration's hull to a table entry.
MATCH_RTOL = 1e-6

_GEOMETRY_FIELDS = ("outer_diameter", "draft", "pontoon_volume", "pontoon_centroid_height",
                    "water_density")


@dataclass(frozen=True, eq=False)
class DriftTable:
    """Mean surge drift coefficients ``D(omega)`` of one hull (one entry of the table).

    Attributes
    ----------
    name : str
        Name of the entry (the presets that share the hull, e.g. ``"issc_quarter"``).
    geometry : dict
        ``outer_diameter`` [m], ``draft`` [m], ``pontoon_volume`` [m^3],
        ``pontoon_centroid_height`` [m] above the keel, ``water_density`` [kg/m^3].
    omega : numpy.ndarray
        Increasing angular frequencies [rad/s].
    coefficient : numpy.ndarray
        ``D`` [N/m^2] at ``omega`` (positive: along the direction of wave propagation).
    """

    name: str
    geometry: dict[str, float]
    omega: NDArray[np.float64]
    coefficient: NDArray[np.float64]

    def __call__(self, omega: ArrayLike) -> NDArray[np.float64]:
        """``D(omega)`` [N/m^2] at angular frequencies ``omega`` [rad/s], ``>= 0``.

        Linear interpolation inside the table; below its first frequency ``omega_0`` the
        coefficient falls linearly to ``D(0) = 0`` (the drift vanishes in long waves); above
        its last frequency it is held at the last value (the short-wave limit of a
        surface-piercing column is a constant, ``(2/3) rho g R`` for a vertical cylinder).
        """
        w = np.asarray(omega, dtype=float)
        if np.any(~np.isfinite(w)) or np.any(w < 0.0):
            raise ValueError(f"omega must be finite and >= 0 rad/s, got {omega!r}")
        grid = np.concatenate(([0.0], self.omega))
        values = np.concatenate(([0.0], self.coefficient))
        return np.interp(w, grid, values)

    def matches(self, geometry: dict[str, float]) -> bool:
        """True when every field of ``geometry`` equals this entry's within ``MATCH_RTOL``."""
        return all(math.isclose(float(geometry[f]), float(self.geometry[f]),
                                rel_tol=MATCH_RTOL, abs_tol=1e-9) for f in _GEOMETRY_FIELDS)


def load_drift_tables(path: str | Path | None = None) -> tuple[DriftTable, ...]:
    """Read the drift-coefficient table (JSON data, never code).

    Parameters
    ----------
    path : str or Path, optional
        The JSON file; default :data:`TABLE_PATH`.

    Returns
    -------
    tuple of DriftTable
        One entry per hull.

    Raises
    ------
    ValueError
        If the file is not a table of the expected format (``format`` ``"tlp-env drift
        coefficients"``, version 1) or an entry is inconsistent.
    """
    file = Path(path) if path is not None else TABLE_PATH
    data: Any = json.loads(file.read_text(encoding="utf-8"))
    if not isinstance(data, dict) or data.get("format") != "tlp-env drift coefficients" \
            or data.get("version") != 1:
        raise ValueError(f"{file} is not a tlp-env drift coefficient table (format, version 1)")
    tables = []
    for entry in data["hulls"]:
        omega = np.array(entry["omega"], dtype=float)
        coeff = np.array(entry["drift_coefficient"], dtype=float)
        if omega.ndim != 1 or omega.shape != coeff.shape or omega.size < 2 \
                or np.any(np.diff(omega) <= 0.0) or omega[0] <= 0.0 \
                or not np.all(np.isfinite(coeff)):
            raise ValueError(f"drift table entry {entry.get('name')!r} in {file} needs "
                             "increasing omega > 0 and finite coefficients of the same length")
        omega.setflags(write=False)
        coeff.setflags(write=False)
        geometry = {f: float(entry["geometry"][f]) for f in _GEOMETRY_FIELDS}
        tables.append(DriftTable(str(entry["name"]), geometry, omega, coeff))
    return tuple(tables)


def config_geometry(config: Any) -> dict[str, float]:
    """The fields of a ``TLPConfig`` a table entry is matched on (units of ``DriftTable``)."""
    hull = config.hull
    return {
        "outer_diameter": hull.outer_diameter,
        "draft": config.draft,
        "pontoon_volume": hull.pontoon_volume,
        "pontoon_centroid_height": hull.pontoon_centroid_height,
        "water_density": config.site.water_density,
    }


def drift_table(config: Any, path: str | Path | None = None) -> DriftTable:
    """The table entry whose hull matches a configuration's.

    Parameters
    ----------
    config : TLPConfig
        Matched on ``hull.outer_diameter``, ``draft``, ``hull.pontoon_volume``,
        ``hull.pontoon_centroid_height`` and ``site.water_density`` (relative tolerance
        :data:`MATCH_RTOL`).
    path : str or Path, optional
        The table file; default :data:`TABLE_PATH`.

    Raises
    ------
    ValueError
        If no entry matches (the message gives the hull and how to make its coefficients).
    """
    geometry = config_geometry(config)
    for table in load_drift_tables(path):
        if table.matches(geometry):
            return table
    described = ", ".join(f"{k} = {v:g}" for k, v in geometry.items())
    raise ValueError(
        f"hydro.wave_drift: no drift coefficients for the hull ({described}) in "
        f"{path or TABLE_PATH}; compute them with `python -m tlp_env.sea.drift_bem --config "
        "FILE.json` (needs the bem extra: pip install tlp-env[bem]) and commit the table"
    )


class DriftCoefficients(NamedTuple):
    """Per-component coefficients of Newman's drift force for a plain kernel.

    Attributes
    ----------
    amplitude : numpy.ndarray
        ``a_i`` [m], the component amplitudes.
    weighted : numpy.ndarray
        ``a_i D(omega_i)`` [N/m], the amplitudes times the mean drift coefficients.
    tail : float
        Constant mean force [N] of the waves above the components' cut-off
        (:func:`spectral_tail_drift_force`; 0 without a sea state), along ``+y``.
    """

    amplitude: NDArray[np.float64]
    weighted: NDArray[np.float64]
    tail: float = 0.0


def component_drift_coefficients(components: Any, table: DriftTable,
                                 sea: Any = None) -> DriftCoefficients:
    """``a_i``, ``a_i D(omega_i)`` and the spectral tail's mean force for wave components.

    Parameters
    ----------
    components : WaveComponents
        Anything with 1-D arrays ``omega`` [rad/s] and ``amplitude`` [m] (and ``g``
        [m/s^2] when ``sea`` is given).
    table : DriftTable
        The hull's coefficients.
    sea : SeaState, optional
        The sea state the components partition: with it, ``tail`` is
        :func:`spectral_tail_drift_force`; without it (a regular wave, hand-made
        components), 0.
    """
    a = np.array(components.amplitude, dtype=float)
    tail = 0.0
    if sea is not None and sea.has_waves and a.size:
        tail = spectral_tail_drift_force(sea, table, float(components.g))
    return DriftCoefficients(a, a * table(np.asarray(components.omega, dtype=float)), tail)


def _integral(f: Any, lo: float, hi: float, knots: NDArray[np.float64]) -> float:
    """``int_lo^hi f`` by adaptive quadrature on the pieces between the table's knots (the
    integrand has a kink at each) and, for ``hi = inf``, beyond the last one."""
    edges = [lo, *[w for w in knots if lo < w < hi], hi]
    total = 0.0
    for a, b in itertools.pairwise(edges):
        total += quad(f, a, b, limit=200, epsabs=0.0, epsrel=1e-10)[0]
    return total


def spectral_tail_drift_force(sea: Any, table: DriftTable, g: float = 9.81) -> float:
    """Mean drift force [N] of the spectrum above the components' cut-off.

    The equal-energy components (:func:`tlp_env.sea.wave_components`) lie below the cut-off
    ``F = sea.cutoff_frequency`` but carry the variance ``m0`` of the whole spectrum, so
    their mean force ``sum a_i^2 D_i`` is about ``(m0 / m_F) 2 int_0^F S D dw``, with
    ``m_F = int_0^F S dw``: the energy above ``F`` is counted at the mean coefficient
    ``D_F = int_0^F S D dw / m_F`` of the waves below it. The tail puts that energy at its
    own coefficients,

        F_tail = 2 int_F^inf S (D - D_F) dw,

    so that the total mean is ``2 int_0^inf S D dw`` up to the partition's discretisation
    (checked against an independent quadrature in ``tests/test_drift.py``). The integrals
    are adaptive quadratures between the table's knots (relative tolerance 1e-10).

    Parameters
    ----------
    sea : SeaState
        The sea state (its untruncated spectrum and ``cutoff_frequency``).
    table : DriftTable
        The hull's coefficients.
    g : float
        Gravitational acceleration [m/s^2] (enters the one-parameter PM spectrum).

    Returns
    -------
    float
        The force along ``+y`` [N]; 0 without waves.
    """
    if not sea.has_waves:
        return 0.0
    cut = float(sea.cutoff_frequency)
    knots = np.asarray(table.omega, dtype=float)

    def s(w: float) -> float:
        return float(spectral_density(sea, w, g))

    def sd(w: float) -> float:
        return s(w) * float(table(w))

    m_below = _integral(s, 0.0, cut, knots)
    d_below = _integral(sd, 0.0, cut, knots) / m_below if m_below > 0.0 else 0.0
    return 2.0 * _integral(lambda w: sd(w) - d_below * s(w), cut, math.inf, knots)


def drift_force(components: Any, coefficients: DriftCoefficients, t: ArrayLike,
                y: ArrayLike = 0.0) -> NDArray[np.float64]:
    """Mean plus slowly varying surge drift force by Newman's approximation [N].

    ``F(t) = Re[(sum_i a_i D_i e^{i theta_i}) conj(sum_j a_j e^{i theta_j})] + tail`` with
    ``theta_i = k_i y - omega_i t + eps_i`` (the phases of :mod:`tlp_env.sea`) and the
    constant mean of the spectral tail above the cut-off (``coefficients.tail``).

    Parameters
    ----------
    components : WaveComponents
        Anything with 1-D arrays ``omega`` [rad/s], ``k`` [rad/m], ``phase`` [rad].
    coefficients : DriftCoefficients
        From :func:`component_drift_coefficients` for the same components.
    t : float or array_like
        Times [s].
    y : float or array_like
        Surge position of the hull [m] (broadcast with ``t``).

    Returns
    -------
    numpy.ndarray
        Force along +y [N], the broadcast shape of ``t`` and ``y``.
    """
    t_arr, y_arr = np.broadcast_arrays(np.asarray(t, dtype=float), np.asarray(y, dtype=float))
    theta = (np.multiply.outer(y_arr, np.asarray(components.k, dtype=float))
             - np.multiply.outer(t_arr, np.asarray(components.omega, dtype=float))
             + np.asarray(components.phase, dtype=float))
    phasor = np.exp(1j * theta)
    weighted = phasor @ coefficients.weighted
    plain = phasor @ coefficients.amplitude
    return np.real(weighted * np.conj(plain)) + coefficients.tail


def mean_drift_force(coefficients: DriftCoefficients) -> float:
    """Mean of :func:`drift_force` over time, ``sum_i a_i^2 D_i + tail`` [N]."""
    return float(np.dot(coefficients.amplitude, coefficients.weighted)) + coefficients.tail
