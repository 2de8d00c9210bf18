"""The kernels' arguments, grouped: the arrays of a model and of an integration state.

:class:`ModelArrays` (read-only for the kernels: parameters, wave tables, loads, the mass
and stiffness of the scheme) and :class:`StateArrays` (written by the kernels: positions,
velocities, kinematics buffers, events, diagnostics) are named tuples of arrays; Python
passes their fields, in order, as the arguments of
:func:`tlp_env.physics.kernels.integrate` (``*state, *model, ..., *output``).

numba's dispatcher types every argument on every call (some 0.15 us an array, about 1 us
a tuple of arrays): a control step of the environment pays for each. Arrays of one kind are
therefore packed: the four kinematics table groups (tendon nodes, hull levels, surface
point, wave-drift sums) are consecutive rows of one array (``groups``: the first row of
each, then the total), the gust components' coefficient vectors (per gust level) are the rows
of one array, and so on; the kernel takes the rows and row ranges apart (C-contiguous views, the
types its callees always had).
"""

from __future__ import annotations

from collections import namedtuple

__all__ = ["ModelArrays", "Output", "StateArrays"]

ModelArrays = namedtuple("ModelArrays", [
    "fp",  # float parameters (FP_*)
    "ip",  # int parameters (IP_*)
    "omega",  # wave frequencies [rad/s], then wave numbers [rad/m]
    "tab",  # kinematics coefficient tables, the groups' rows: tendon, hull levels,
    #         surface, drift sums (model.tabs concatenated)
    "nact",  # active components per table row (model.nacts concatenated)
    "groups",  # int64 (5,): first row of each group in tab, then the number of rows
    "uc_node",  # current at the tendon nodes [m/s] (steady, or at t = 0)
    "uc_lev",  # current at the hull levels [m/s]
    "mask",  # 1.0 where a tendon node carries the environmental loads
    "mdiag",  # diagonal of the mass matrix [kg, kg m^2]
    "moff",  # hull surge-pitch mass coupling [kg m]
    "kband",  # bending stiffness band
    "chol",  # Cholesky factor of the Crank-Nicolson matrix (reciprocal diagonal)
    "gust",  # (3 + 2 levels, gust components): frequencies [rad/s], amplitudes times
    #          cos(phase) at each gust level [m/s], times sin(phase), cos and sin of
    #          omega dt_g (one interval's rotation)
    "knots",  # Ornstein-Uhlenbeck current variation at FP_CUR_DT intervals [m/s]
    "tfwp_node",  # (2, nodes): tidal profile factor [-], wind-driven current [m/s]
    "tfwp_lev",  # (2, hull levels): the same at the hull levels
])
"""The arrays of a :class:`~tlp_env.model.model.Model` that the kernels read."""

StateArrays = namedtuple("StateArrays", [
    "z",  # generalised coordinates [m, rad]
    "zv",  # their rates
    "acc",  # accelerations of the current state
    "st",  # integration scalars (ST_*)
    "kin_a",  # exact kinematics at the interval start (rows as ModelArrays.tab)
    "kin_b",  # ... at the interval end
    "kin_now",  # interpolated (ramped) kinematics now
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
    "gust_cs",  # (7, max(gust components, levels)): cos and sin of omega t at the held
    #             interval's end, then per gust level the gust [m/s] and its rate [m/s^2]
    #             at the interval's start and end, and the ramped gust now [m/s]
])
"""The arrays of a :class:`~tlp_env.model.model.SimState` that the kernels write."""

Output = namedtuple("Output", ["out_sc", "out_shape", "sources"])
"""Output rows of the quantities ``sources`` (:func:`~tlp_env.physics.quantities.read_state`)
and the tendon shape."""
