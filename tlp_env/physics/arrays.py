"""The kernels' arguments, grouped: the arrays of a model and of an integration state.

:class:`ModelArrays` (read-only for the kernels: parameters, wave tables, loads, the mass
and stiffness of the scheme) and :class:`StateArrays` (written by the kernels: positions,
velocities, kinematics buffers, events, diagnostics) are named tuples; Python passes their
fields, in order, as the arguments of :func:`tlp_env.physics.kernels.integrate`
(``*state, *model, ..., *output``: numba types plain array arguments in its fast C path,
a named tuple of arrays field by field in Python).
"""

from __future__ import annotations

from collections import namedtuple

__all__ = ["GROUPED", "ModelArrays", "Output", "StateArrays", "flat"]

ModelArrays = namedtuple("ModelArrays", [
    "fp",  # float parameters (FP_*)
    "ip",  # int parameters (IP_*)
    "omega",  # wave frequencies [rad/s], then wave numbers [rad/m]
    "tabs",  # kinematics coefficient tables: tendon, hull levels, surface, drift sums
    "nacts",  # active components per table row
    "uc_node",  # current at the tendon nodes [m/s] (steady, or at t = 0)
    "uc_lev",  # current at the hull levels [m/s]
    "mask",  # 1.0 where a tendon node carries the environmental loads
    "mdiag",  # diagonal of the mass matrix [kg, kg m^2]
    "moff",  # hull surge-pitch mass coupling [kg m]
    "kband",  # bending stiffness band
    "chol",  # Cholesky factor of the Crank-Nicolson matrix (reciprocal diagonal)
    "gust_omega",  # gust component frequencies [rad/s]
    "gust_acos",  # gust amplitudes times cos(phase) [m/s]
    "gust_asin",  # gust amplitudes times sin(phase) [m/s]
    "gust_cstep",  # cos(omega dt_g) of the gust components (one interval's rotation)
    "gust_sstep",  # sin(omega dt_g)
    "knots",  # Ornstein-Uhlenbeck current variation at FP_CUR_DT intervals [m/s]
    "tf_node",  # tidal profile factor at the tendon nodes [-]
    "wp_node",  # wind-driven current at the tendon nodes [m/s]
    "tf_lev",  # tidal profile factor at the hull levels [-]
    "wp_lev",  # wind-driven current at the hull levels [m/s]
])
"""The arrays of a :class:`~tlp_env.physics.model.Model` that the kernels read."""

StateArrays = namedtuple("StateArrays", [
    "z",  # generalised coordinates [m, rad]
    "zv",  # their rates
    "acc",  # accelerations of the current state
    "st",  # integration scalars (ST_*)
    "kas",  # exact kinematics at the interval start, per table
    "kbs",  # ... at the interval end
    "nows",  # interpolated (ramped) kinematics now
    "ev_active",  # slack / keel-dry / deck-wet flags of the last step
    "ev_count",  # episodes of each
    "ev_times",  # their start times [s]
    "ev_duration",  # their total durations [s]
    "extremes",  # min vertical tension [N], its time [s], max top tension [N]
    "dg",  # diagnostics of the last force evaluation (DG_*)
    "seg",  # segment slopes and heights
    "force",  # generalised forces (work array)
    "uc_node_now",  # current at the tendon nodes this step [m/s] (varying current)
    "uc_lev_now",  # current at the hull levels this step [m/s]
    "gust_c",  # cos(omega t) of the gust components at the held interval's end
    "gust_s",  # sin(omega t)
])
"""The arrays of a :class:`~tlp_env.physics.model.SimState` that the kernels write."""

Output = namedtuple("Output", ["out_sc", "out_shape", "sources"])
"""Output rows of the quantities ``sources`` (:func:`~tlp_env.physics.quantities.read_state`)
and the tendon shape."""

#: The fields that hold one array per kinematics table group (tendon, hull levels, surface
#: point, wave-drift sums): :func:`flat` passes them as four arguments each.
GROUPED = ("tabs", "nacts", "kas", "kbs", "nows")


def flat(arrays: tuple) -> tuple:
    """The fields of ``arrays`` (a :class:`ModelArrays` or :class:`StateArrays`) as the
    arguments of :func:`tlp_env.physics.kernels.integrate`: the groups of :data:`GROUPED`
    expanded (numba's dispatcher types a plain array argument in its fast C path, a tuple
    of arrays several times slower: a large part of a control step's dispatch)."""
    out: list = []
    for name, value in zip(arrays._fields, arrays, strict=True):
        if name in GROUPED:
            out.extend(value)
        else:
            out.append(value)
    return tuple(out)
