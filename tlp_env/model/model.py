"""The model and its integration state: :class:`Model` (what the kernels read, built by
:func:`tlp_env.model.build.build_model`) and :class:`SimState` (the mutable state the
kernels advance: the one state that :func:`tlp_env.simulate`, the environment and the
campaigns step), the tensioner's limits (:class:`Actuator`) and the load cases.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..params.config import TLPConfig
from ..physics import kernels
from ..physics.arrays import ModelArrays, Output, StateArrays
from ..physics.layout import (
    DG_SIZE,
    DG_T_TOP,
    DG_V_MIN,
    EX_SIZE,
    EX_T_TOP_MAX,
    EX_V_MIN,
    EX_V_MIN_TIME,
    FP_CURRENT_HULL,
    FP_GUST_LEVELS,
    ST_GUST_J,
    ST_KIN_INTERVAL,
    ST_SIZE,
    ST_STEP,
    ST_STROKE,
    ST_STROKE_CMD,
    STATUS_OK,
)
from ..physics.quantities import QUANTITIES, SOURCES, read_state
from ..sea import SeaState, WaveComponents

__all__ = ["Actuator", "Model", "SimState", "parse_tendon_loads"]

_MAX_EVENTS = 4096


@dataclass(frozen=True, kw_only=True)
class Actuator:
    """Top tensioner limits (all zero: locked, the passive platform).

    Attributes
    ----------
    stroke_min, stroke_max : float
        Stroke range [m]; positive stroke pulls the tendon in (shorter effective tendon,
        deeper draft, more buoyancy, more tension).
    rate_max : float
        Largest stroke rate [m/s], >= 0.
    time_constant : float
        First-order lag between commanded and actual stroke [s], >= 0.
    """

    stroke_min: float = 0.0
    stroke_max: float = 0.0
    rate_max: float = 0.0
    time_constant: float = 0.0

    def __post_init__(self) -> None:
        if not self.stroke_min <= 0.0 <= self.stroke_max:
            raise ValueError("Actuator stroke range must contain 0: stroke_min <= 0 <= stroke_max")
        if self.rate_max < 0.0 or self.time_constant < 0.0:
            raise ValueError("Actuator.rate_max and Actuator.time_constant must be >= 0")


def parse_tendon_loads(tendon_loads: Any, n_segments: int) -> np.ndarray:
    """Node mask of the load case: ``"all"``, ``"hull"`` or an int ``k`` (hull + top k nodes).

    Returns an array of length ``n_segments + 1`` with 1.0 on the tendon nodes that carry
    the environmental (wave and current) loads. The pin node (the top of the tendon,
    connected to the hull) is loaded in every case, as in the paper ("the hull (and the top
    of the tendon since they are connected)"). Unloaded nodes keep their added mass and the
    drag on their own velocity through still water (the tendon's only damping).
    """
    mask = np.zeros(n_segments + 1)
    if isinstance(tendon_loads, str):
        if tendon_loads == "all":
            mask[1:] = 1.0
        elif tendon_loads == "hull":
            mask[n_segments] = 1.0
        else:
            raise ValueError(
                f"tendon_loads must be 'all', 'hull' or an int k in [0, {n_segments - 1}], "
                f"got {tendon_loads!r}"
            )
    elif isinstance(tendon_loads, (int, np.integer)) and not isinstance(tendon_loads, bool):
        k = int(tendon_loads)
        if not 0 <= k <= n_segments - 1:
            raise ValueError(
                f"tendon_loads must be an int k in [0, {n_segments - 1}] (top k tendon nodes), "
                f"got {k}"
            )
        mask[n_segments - k:] = 1.0
    else:
        raise ValueError(
            f"tendon_loads must be 'all', 'hull' or an int k, got {tendon_loads!r}"
        )
    return mask


@dataclass
class Model:
    """Everything the kernels need for one configuration, sea state and load case.

    Attributes of note: ``dt`` [s] the time step, ``kin_every`` the steps per kinematics
    interval, ``x_ref`` / ``y_ref`` [m] the node heights and lateral positions of the static
    equilibrium (where wave kinematics are evaluated), ``z_static`` the static state.
    """

    cfg: TLPConfig
    sea: SeaState
    tendon_loads: Any
    n: int
    fp: np.ndarray
    ip: np.ndarray
    omega: np.ndarray
    tabs: tuple
    nacts: tuple
    uc_node: np.ndarray
    uc_lev: np.ndarray
    mask: np.ndarray
    mdiag: np.ndarray
    moff: float
    kband: np.ndarray
    chol: np.ndarray
    dt: float
    dt_stable: float
    kin_every: int
    z_static: np.ndarray
    x_ref: np.ndarray
    y_ref: np.ndarray
    actuator: Actuator
    components: WaveComponents | None = None
    static_info: dict = field(default_factory=dict)
    gust_omega: np.ndarray = field(default_factory=lambda: np.zeros(0))
    gust_acos: np.ndarray = field(default_factory=lambda: np.zeros(0))
    gust_asin: np.ndarray = field(default_factory=lambda: np.zeros(0))
    gust_cstep: np.ndarray = field(default_factory=lambda: np.zeros(0))
    gust_sstep: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tf_node: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wp_node: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tf_lev: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wp_lev: np.ndarray = field(default_factory=lambda: np.zeros(0))
    current_variation: Any = None
    knots: np.ndarray = field(default_factory=lambda: np.zeros(0))
    _arrays: Any = None

    # -------------------------------------------------------------- kernels
    def arrays(self) -> ModelArrays:
        """The arrays the kernels read (:class:`~tlp_env.physics.arrays.ModelArrays`)."""
        if self._arrays is None:
            self._arrays = ModelArrays(
                fp=self.fp, ip=self.ip, omega=self.omega,
                tab=np.ascontiguousarray(np.concatenate(self.tabs, axis=0)),
                nact=np.ascontiguousarray(np.concatenate(self.nacts), dtype=np.int64),
                groups=self.group_rows(), uc_node=self.uc_node, uc_lev=self.uc_lev,
                mask=self.mask, mdiag=self.mdiag, moff=float(self.moff), kband=self.kband,
                chol=self.chol,
                gust=np.ascontiguousarray(np.vstack([self.gust_omega, self.gust_acos,
                                                     self.gust_asin, self.gust_cstep,
                                                     self.gust_sstep])),
                knots=self.knots,
                tfwp_node=np.ascontiguousarray(np.stack([self.tf_node, self.wp_node])),
                tfwp_lev=np.ascontiguousarray(np.stack([self.tf_lev, self.wp_lev])))
            # one compiled integrate for every model: numba types a read-only or strided
            # array apart from a writable C-contiguous one (the current variation's knots
            # come read-only), and each new type is a compile of its own
            self._arrays = ModelArrays(*(np.require(a, requirements="CW")
                                         if isinstance(a, np.ndarray) else a
                                         for a in self._arrays))
        return self._arrays

    def group_rows(self) -> np.ndarray:
        """First row of each kinematics table group in the packed arrays, then the number
        of rows (int64, 5)."""
        return np.cumsum([0, *(t.shape[0] for t in self.tabs)]).astype(np.int64)

    def ensure_current_until(self, t_end: float) -> None:
        """Extend the Ornstein-Uhlenbeck knots of a varying current to cover ``t_end`` [s]
        (knots already made never change:
        :class:`tlp_env.sea.current_variation.CurrentVariation`)."""
        cv = self.current_variation
        if cv is None:
            return
        interval = cv.interval
        if (self.knots.shape[0] - 2) * interval >= t_end:
            return
        horizon = max(t_end, 2.0 * (self.knots.shape[0] * interval)) + 64.0 * interval
        self.knots = np.ascontiguousarray(cv.knots(horizon), dtype=float)
        self._arrays = None

    # -------------------------------------------------------------- state
    def new_state(self, start: str = "static", initial_surge: float = 0.0) -> SimState:
        """A fresh integration state at ``t = 0``.

        Parameters
        ----------
        start : {"static", "rest"}
            ``"static"``: the static equilibrium under the mean loads (no start-up transient
            from current or wind); ``"rest"``: a straight tendon at rest, its top displaced
            by ``initial_surge``.
        initial_surge : float
            Hull surge [m] of the straight start (``"rest"`` only; with ``"static"`` it is
            added as a straight-line perturbation on top of the equilibrium).
        """
        if start not in ("static", "rest"):
            raise ValueError(f"start must be 'static' or 'rest', got {start!r}")
        initial_surge = float(initial_surge)
        if not math.isfinite(initial_surge):
            raise ValueError(f"initial_surge must be finite, got {initial_surge!r}")
        limit = 0.5 * self.cfg.tendon.length
        if abs(initial_surge) > limit:
            raise ValueError(
                f"initial_surge must be within +/-{limit} m (half the tendon length), "
                f"got {initial_surge}"
            )
        m = self.n + 1
        z = np.zeros(m)
        if start == "static":
            z[:] = self.z_static
        frac = np.arange(1, self.n + 1) / self.n
        z[: self.n] += initial_surge * frac
        return SimState(self, z)

    @property
    def current_hull(self) -> float:
        """Steady current at the hull's mid-draft [m/s] (what a current meter averages to)."""
        return float(self.fp[FP_CURRENT_HULL])

    @property
    def n_nodes(self) -> int:
        """Tendon nodes including anchor and pin."""
        return self.n + 1


class SimState:
    """Mutable state of one integration (positions, velocities, kinematics buffers, events).

    The ``step`` method advances it; ``snapshot`` reports the quantities of interest.
    """

    def __init__(self, model: Model, z: np.ndarray) -> None:
        self.model = model
        m = model.n + 1
        self.z = np.array(z, dtype=float)
        self.zv = np.zeros(m)
        self.acc = np.zeros(m)
        self.st = np.zeros(ST_SIZE)
        self.st[ST_KIN_INTERVAL] = -1.0
        self.st[ST_GUST_J] = -1.0
        rows = model.group_rows()
        kin_a, kin_b, kin_now = np.zeros((rows[-1], 12)), np.zeros((rows[-1], 12)), \
            np.zeros((rows[-1], 4))
        #: Per table group: views of the packed kinematics buffers (arrays.StateArrays).
        self.kas = tuple(kin_a[rows[g]:rows[g + 1]] for g in range(4))
        self.kbs = tuple(kin_b[rows[g]:rows[g + 1]] for g in range(4))
        self.nows = tuple(kin_now[rows[g]:rows[g + 1]] for g in range(4))
        self.ev_active = np.zeros(3, dtype=np.int64)
        self.ev_count = np.zeros(3, dtype=np.int64)
        self.ev_times = np.full((3, _MAX_EVENTS), np.nan)
        self.ev_duration = np.zeros(3)
        self.extremes = np.zeros(EX_SIZE)  # slots EX_* (layout): running extremes since reset
        self.extremes[EX_V_MIN] = np.inf
        self.extremes[EX_T_TOP_MAX] = -np.inf
        self.dg = np.zeros(DG_SIZE + 3)
        self.status = STATUS_OK
        self._f = np.zeros(m)
        self._seg = np.zeros((2, m))
        self._no_output = Output(np.zeros((0, len(QUANTITIES))), np.zeros((0, m)), SOURCES)
        self.arrays = StateArrays(
            z=self.z, zv=self.zv, acc=self.acc, st=self.st, kin_a=kin_a, kin_b=kin_b,
            kin_now=kin_now, ev_active=self.ev_active, ev_count=self.ev_count,
            ev_times=self.ev_times, ev_duration=self.ev_duration, extremes=self.extremes,
            dg=self.dg, seg=self._seg, force=self._f, uc_node_now=model.uc_node.copy(),
            uc_lev_now=model.uc_lev.copy(), gust_cs=np.zeros((7, max(model.gust_omega.shape[0],
                                            int(model.fp[FP_GUST_LEVELS])))))
        """The arrays the kernels write (:class:`~tlp_env.physics.arrays.StateArrays`)."""
        self._model_arrays: ModelArrays | None = None  # the model arrays of _args
        self._args: tuple = ()
        self._kernel_args()  # sets both (step() checks model._arrays against the first)
        self.refresh()

    def _kernel_args(self) -> tuple:
        """``integrate``'s state and model arguments (rebuilt when the model's arrays are:
        a varying current's knots grow)."""
        ma = self.model.arrays()
        if ma is not self._model_arrays:
            self._model_arrays = ma
            self._args = (*self.arrays, *ma)
        return self._args

    def refresh(self) -> None:
        """Recompute kinematics, forces, accelerations and energy at the current state."""
        self.status = int(kernels.integrate(*self._kernel_args(), kernels.REFRESH, 0,
                                            *self._no_output, 0, False)[0])
        if self.dg[DG_V_MIN] < self.extremes[EX_V_MIN]:
            self.extremes[EX_V_MIN] = self.dg[DG_V_MIN]
            self.extremes[EX_V_MIN_TIME] = self.time
        self.extremes[EX_T_TOP_MAX] = max(self.extremes[EX_T_TOP_MAX], self.dg[DG_T_TOP])

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.st[0])

    @property
    def segment_heights(self) -> np.ndarray:
        """Vertical extent ``dx_k`` [m] of each tendon segment at the current state (index 0
        unused; a view, updated in place by every step)."""
        return self._seg[1]

    @property
    def stroke(self) -> float:
        """Tensioner stroke [m]."""
        return float(self.st[ST_STROKE])

    def command_stroke(self, stroke: float) -> None:
        """Set the tensioner's commanded stroke [m] (clipped to the actuator's range)."""
        act = self.model.actuator
        self.st[ST_STROKE_CMD] = min(max(float(stroke), act.stroke_min), act.stroke_max)

    def step(self, n_steps: int, out_every: int = 0, out_sc: np.ndarray | None = None,
             out_shape: np.ndarray | None = None, row0: int = 0,
             with_energy: bool = False) -> tuple[int, int, int]:
        """Advance ``n_steps`` time steps; returns ``(status, rows_written, steps_done)``."""
        md = self.model
        if out_sc is None:
            output = self._no_output
            out_every = 0
        else:
            output = Output(out_sc, out_shape, SOURCES)
        if md.current_variation is not None:
            md.ensure_current_until((self.st[ST_STEP] + n_steps + 1) * md.dt)
        args = self._args if md._arrays is self._model_arrays else self._kernel_args()
        # the kernel returns Python ints (numba boxes its int64 results)
        status, rows, done = kernels.integrate(*args, int(n_steps), int(out_every), *output,
                                               int(row0), bool(with_energy))
        self.status = status
        return status, rows, done

    def quantities(self, out: np.ndarray | None = None) -> np.ndarray:
        """The values of :data:`~tlp_env.physics.quantities.QUANTITIES` at the current state
        (float64, table order; flags as 0.0 / 1.0), read by the compiled
        :func:`~tlp_env.physics.quantities.read_state`."""
        if out is None:
            out = np.empty(len(QUANTITIES))
        read_state(self.z, self.zv, self.st, self.dg, self.model.fp, self.model.n, SOURCES,
                   out, 0)
        return out

    def snapshot(self) -> dict[str, Any]:
        """The physical quantities of the current state (SI units, signs as in
        :mod:`tlp_env.params.config`).

        Keys: every name of :data:`~tlp_env.physics.quantities.QUANTITIES` (floats; the
        ``"bool"`` quantities ``keel_dry`` and ``deck_wet`` as bool), plus ``tendon_x`` node
        heights and ``tendon_y`` lateral displacements [m] (anchor first) and
        ``tendon_velocity`` [m/s].
        """
        values = self.quantities()
        snap: dict[str, Any] = {
            q.name: (bool(v) if q.kind == "bool" else float(v))
            for q, v in zip(QUANTITIES, values.tolist(), strict=True)
        }
        snap["tendon_x"], snap["tendon_y"], snap["tendon_velocity"] = self.tendon_arrays()
        return snap

    def tendon_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """New arrays ``(tendon_x, tendon_y, tendon_velocity)``: node heights above the
        anchor (the sums of the segments' heights) and lateral displacements [m], lateral
        velocities [m/s], anchor first."""
        n = self.model.n
        x, y, v = np.empty(n + 1), np.empty(n + 1), np.empty(n + 1)
        x[0] = y[0] = v[0] = 0.0  # the anchor
        np.add.accumulate(self._seg[1, 1:], out=x[1:])  # np.cumsum, with less call overhead
        y[1:] = self.z[:n]
        v[1:] = self.zv[:n]
        return x, y, v

    def record(self, row: int, out_sc: np.ndarray, out_shape: np.ndarray) -> None:
        """Write the current state (after :meth:`refresh`) into output row ``row``."""
        n = self.model.n
        read_state(self.z, self.zv, self.st, self.dg, self.model.fp, n, SOURCES, out_sc[row], 0)
        out_shape[row, 0] = 0.0
        out_shape[row, 1:n + 1] = self.z[:n]


