"""The named physical quantities of the model: one table, one compiled reader.

Every quantity that leaves the solver (the simulation's :class:`~tlp_env.Response`, the
environment's telemetry and ``info``, the recorder's ``tlp_env.telemetry.Step`` fields, the
campaigns' outputs) is a row of :data:`QUANTITIES`: its name, SI
unit, meaning and sign, and how it is read from the solver state (:class:`Source`).
:func:`read_state` is the one compiled function that reads them, in the table's order,
from the state arrays of :class:`~tlp_env.model.model.SimState`.

Adding a quantity is one entry here (plus, for a new physical value, the kernel code that
stores it in a diagnostics slot ``DG_*``): the consumers iterate over the table.

This module imports only numpy and numba.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from .layout import (
    DG_CURRENT_HULL,
    DG_CURRENT_SURFACE,
    DG_DECK_WET,
    DG_DRIFT_FORCE,
    DG_ENERGY,
    DG_ETA,
    DG_F_HULL,
    DG_KEEL_DRY,
    DG_L,
    DG_T_BOTTOM,
    DG_T_TOP,
    DG_U_HULL,
    DG_V_MIN,
    DG_WIND_FORCE,
    DG_WIND_SPEED,
    FP_LENGTH,
    ST_STROKE,
    ST_STROKE_CMD,
    ST_STROKE_RATE,
    ST_TIME,
)

__all__ = [
    "INDEX",
    "QUANTITIES",
    "RESPONSE",
    "SOURCES",
    "TELEMETRY",
    "Quantity",
    "Source",
    "read_state",
]

# ---------------------------------------------------------------- how a value is read
#: ``st[a]`` (integration scalars, ``ST_*``).
FROM_ST = 0
#: ``dg[a]`` (diagnostics of the last force evaluation, ``DG_*``).
FROM_DG = 1
#: ``fp[a]`` (a constant of the model, ``FP_*``).
FROM_FP = 2
#: ``z[n - 1 + a]``: ``a = 0`` the hull surge (keel-pin node), ``a = 1`` the pitch.
FROM_Z = 3
#: ``zv[n - 1 + a]``: their rates.
FROM_ZV = 4
#: ``fp[a] - dg[b]`` (e.g. set-down: tendon length minus projected length).
FP_MINUS_DG = 5
#: ``1.0 if dg[a] > 0.5 else 0.0`` (a flag).
DG_FLAG = 6


@dataclass(frozen=True)
class Source:
    """Where :func:`read_state` finds a quantity: ``kind`` (one of the ``FROM_*`` codes
    above, ``FP_MINUS_DG`` or ``DG_FLAG``) and its slots ``a``, ``b``."""

    kind: int
    a: int
    b: int = 0


@dataclass(frozen=True)
class Quantity:
    """One named quantity of the solver state.

    Attributes
    ----------
    name : str
        Key in responses, telemetry, ``info`` and recordings.
    unit : str
        SI unit (``"-"``: dimensionless or a flag).
    description : str
        Meaning and sign convention.
    source : Source
        How :func:`read_state` reads it.
    kind : {"float", "bool"}
        ``"bool"`` quantities are flags (read as 0.0 / 1.0).
    response : bool
        Recorded by :func:`tlp_env.simulate` as an attribute of the ``Response``.
    telemetry : bool
        Reported by the environment's telemetry (and so recorded by the recorder).
    info : bool
        Reported in the environment's step ``info``.
    field : int or None
        The quantity's permanent field number in the recorder's ``tlp_env.telemetry.Step``
        message (never reused; None: it goes to the message's ``extra`` map).
    """

    name: str
    unit: str
    description: str
    source: Source
    kind: str = "float"
    response: bool = True
    telemetry: bool = True
    info: bool = False
    field: int | None = None


#: The table, in the order of :func:`read_state`'s output (``time`` first).
QUANTITIES: tuple[Quantity, ...] = (
    Quantity("time", "s", "simulated time from the start", Source(FROM_ST, ST_TIME),
             info=True, field=1),
    Quantity("surge", "m", "hull (keel pin) surge along +y (the wave direction)",
             Source(FROM_Z, 0), info=True, field=4),
    Quantity("surge_velocity", "m/s", "hull surge rate", Source(FROM_ZV, 0), field=5),
    Quantity("pitch", "rad", "hull pitch, axis from vertical towards +y", Source(FROM_Z, 1),
             info=True, field=6),
    Quantity("pitch_rate", "rad/s", "hull pitch rate", Source(FROM_ZV, 1), field=7),
    Quantity("setdown", "m", "set-down l - L, > 0 when the hull is lowered (includes the "
             "tensioner stroke)", Source(FP_MINUS_DG, FP_LENGTH, DG_L), info=True, field=8),
    Quantity("tension_top", "N", "axial tendon tension at the keel pin",
             Source(FROM_DG, DG_T_TOP), info=True, field=9),
    Quantity("tension_bottom", "N", "axial tendon tension at the anchor",
             Source(FROM_DG, DG_T_BOTTOM), info=True, field=10),
    Quantity("tension_min", "N", "smallest vertical tension along the tendon (<= 0: slack or "
             "compression)", Source(FROM_DG, DG_V_MIN), field=11),
    Quantity("wave_elevation", "m", "ramped wave elevation at the hull",
             Source(FROM_DG, DG_ETA), field=12),
    Quantity("current_hull", "m/s", "current at mid-draft without the waves, along +y (what a "
             "current meter averages to)", Source(FROM_DG, DG_CURRENT_HULL), response=False,
             field=13),
    Quantity("flow_hull", "m/s", "current + wave velocity at mid-draft, along +y",
             Source(FROM_DG, DG_U_HULL), response=False, field=14),
    Quantity("hull_force", "N", "horizontal fluid and wind force on the hull, along +y",
             Source(FROM_DG, DG_F_HULL), field=15),
    Quantity("stroke", "m", "tensioner stroke (> 0 pulls the tendon in)",
             Source(FROM_ST, ST_STROKE), response=False, info=True, field=16),
    Quantity("stroke_command", "m", "commanded tensioner stroke",
             Source(FROM_ST, ST_STROKE_CMD), response=False, field=17),
    Quantity("stroke_rate", "m/s", "tensioner stroke rate", Source(FROM_ST, ST_STROKE_RATE),
             response=False, field=18),
    Quantity("keel_dry", "-", "the keel is out of the water", Source(DG_FLAG, DG_KEEL_DRY),
             kind="bool", response=False, field=19),
    Quantity("deck_wet", "-", "the deck is under water", Source(DG_FLAG, DG_DECK_WET),
             kind="bool", response=False, field=20),
    Quantity("wind_speed", "m/s", "wind speed at the reference height above the hull (mean + "
             "gust), along +y", Source(FROM_DG, DG_WIND_SPEED), field=31),
    Quantity("wind_force", "N", "surge force of the wind on the hull (column above the water "
             "line + topsides), along +y", Source(FROM_DG, DG_WIND_FORCE), field=32),
    Quantity("current_surface", "m/s", "surface current at the hull (tidal + wind-driven), "
             "along +y", Source(FROM_DG, DG_CURRENT_SURFACE), field=33),
    Quantity("drift_force", "N", "second-order wave drift force on the hull (mean + slowly "
             "varying, Newman), along +y", Source(FROM_DG, DG_DRIFT_FORCE), field=34),
    Quantity("energy", "J", "mechanical energy about the still-water level (conserved without "
             "drag and waves; a diagnostic with waves)", Source(FROM_DG, DG_ENERGY),
             telemetry=False),
)

#: Name -> position in :data:`QUANTITIES` (and in :func:`read_state`'s output).
INDEX: dict[str, int] = {q.name: i for i, q in enumerate(QUANTITIES)}
#: The quantities of :func:`tlp_env.simulate`'s response, in table order.
RESPONSE: tuple[Quantity, ...] = tuple(q for q in QUANTITIES if q.response)
#: The quantities of the environment's telemetry, in table order.
TELEMETRY: tuple[Quantity, ...] = tuple(q for q in QUANTITIES if q.telemetry)
#: The sources as the int64 array ``(len(QUANTITIES), 3)`` that :func:`read_state` takes.
SOURCES: np.ndarray = np.array([(q.source.kind, q.source.a, q.source.b) for q in QUANTITIES],
                               dtype=np.int64)
SOURCES.setflags(write=False)

if len({q.name for q in QUANTITIES}) != len(QUANTITIES) or QUANTITIES[0].name != "time":
    raise RuntimeError("QUANTITIES: names must be unique and start with 'time'")
if len({q.field for q in QUANTITIES if q.field is not None}) != \
        sum(q.field is not None for q in QUANTITIES):
    raise RuntimeError("QUANTITIES: Step field numbers must be unique")


@njit(cache=True)
def read_state(z, zv, st, dg, fp, n, sources, out, offset):
    """Read every quantity of ``sources`` (rows ``(kind, a, b)``, :data:`SOURCES` or a
    selection of its rows) into ``out[offset:offset + len(sources)]``.

    Parameters
    ----------
    z, zv : ndarray
        Generalised coordinates and rates of the state (``z[n - 1]`` the hull surge [m],
        ``z[n]`` the pitch [rad]).
    st, dg, fp : ndarray
        Integration scalars, diagnostics and model constants (``ST_*``, ``DG_*``, ``FP_*``).
    n : int
        Number of tendon segments.
    sources : ndarray (m, 3) of int64
        What to read.
    out : ndarray of float64
        Receives the values (flags as 0.0 / 1.0).
    offset : int
        Position of the first value in ``out``.
    """
    for i in range(sources.shape[0]):
        kind = sources[i, 0]
        a = sources[i, 1]
        if kind == FROM_ST:
            v = st[a]
        elif kind == FROM_DG:
            v = dg[a]
        elif kind == FROM_FP:
            v = fp[a]
        elif kind == FROM_Z:
            v = z[n - 1 + a]
        elif kind == FROM_ZV:
            v = zv[n - 1 + a]
        elif kind == FP_MINUS_DG:
            v = fp[a] - dg[sources[i, 2]]
        else:  # DG_FLAG
            v = 1.0 if dg[a] > 0.5 else 0.0
        out[offset + i] = v
