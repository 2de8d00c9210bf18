"""MoorDyn model of the single-tendon TLP: an independent time-domain peer of ``tlp_env``
(shared by ``benchmarks/bench_moordyn.py`` and ``tests/test_moordyn.py``).

MoorDyn (MoorDyn-C v2, PyPI ``moordyn``) is a lumped-mass mooring-line code with axial
elasticity, bending stiffness, Morison drag and added mass, steady currents and rigid bodies.
This module builds a MoorDyn model of the tendon and hull from plain floats and runs it. It does
not import ``tlp_env``; it needs ``numpy`` and ``moordyn`` (imported lazily, so the module can be
imported without MoorDyn).

Model (MoorDyn frame: ``z`` up from the mean water level, seabed at ``z = -depth``; MoorDyn's
``x`` is the surge direction)
-------------------------------------------------------------------------------------------
* **Tendon**: one MoorDyn *line* from a fixed point on the seabed to a point on the hull keel
  (both ends pinned: a line end attached to a point carries no moment), ``n_segments`` equal
  segments. Outer diameter ``D_o`` (buoyancy of the sealed, air-filled pipe and drag width),
  steel mass per length, ``EA = E A_steel`` (MoorDyn's line is extensible), ``EI = E I``,
  transverse ``Cd``/``Ca`` of the tendon, no tangential drag or added mass (``CdAx = CaAx = 0``).
  The unstretched length is shortened by the still-water elongation so that the *stretched*
  tendon is exactly ``length`` long in still water, i.e. the still-water draft is
  ``depth - length`` as in the inextensible model. Internal (axial) damping: a fraction
  ``axial_damping`` of critical for the segment axial mode (MoorDyn's negative ``BA``); it
  damps the axial ringing of the stiff segments and, through the tendon spring, the hull heave;
  it does not act on the bending/surge motion to first order.
* **Hull**: a free 6-DOF MoorDyn *body* with the hull mass at ``cg_height`` above its reference
  point, the keel. Its rotational inertia is set huge (``1e18 kg m^2``) so that pitch stays
  frozen (below 1e-5 rad over the runs used here): this stands for the stiff pitch spring of
  ``tlp_env`` (docs/model.md erratum 1; the free column is unstable in pitch and MoorDyn-C has no
  rotational spring). Rigidly attached to the body:

  - a vertical *rod* for the column, keel to deck (diameter ``D_H``, no mass of its own,
    ``Cd = cd_hull``, ``Ca = ca_hull``, no end drag or end added mass). MoorDyn computes the
    rod's buoyancy, added mass and drag on the **instantaneous wetted length** (it splits the
    rod at the water line), so the waterplane stiffness ``rho g A_wp`` and the hull current
    drag ``0.5 rho C_D D_H int u_c(z)^2 dz`` over the wetted column are modelled by MoorDyn
    itself; no external force is applied. :func:`hull_drag_formula` gives the same drag by
    quadrature for checking.
  - a *point* at the pontoon centroid with the pontoon volume (buoyancy) and ``Ca = ca_hull``
    (added mass ``C_A rho V_P``), no drag (as in the paper).
  - the *point* at the keel (the pin) to which the tendon is attached.
* **Current**: MoorDyn's steady current grid (``Currents = 1``, file ``current_profile.txt``:
  piecewise-linear in depth): the 1/7-power tidal profile ``u = (h / d)^(1/7) u_t`` (``h``
  height above the seabed, paper eq 102) on ``current_rows`` (100) depths refined towards the
  seabed (static surge within 0.002 % of a 400-row table, 0.035 % with 25 rows), or a uniform
  current. MoorDyn searches the table linearly at every node and evaluation: with 400 rows a
  run is about 3 x slower than in still water, with 100 rows about 2 x.
* **Time integration**: MoorDyn's default explicit RK2 with ``dt = courant * l_seg / c``,
  ``c = sqrt(EA / m)`` the axial wave speed. MoorDyn's own CFL-based choice (``CFL = 0.5``)
  gives about 0.013 s here, which is unstable, so ``dtM`` is always set. With
  ``axial_damping = 0.5`` the measured stability limit is 0.005-0.006 s at 20 segments and
  0.0016-0.002 s at 50 segments (``courant`` about 1.3 and 1.1).

Static results are found by dynamic relaxation in MoorDyn itself (its initial-condition
solver did not converge with a free body): start at rest near a straight-tendon estimate and
integrate until the hull surge varies by less than a tolerance over a window.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

__all__ = [
    "MoorDynTLP",
    "harmonic_fit",
    "hull_drag_formula",
    "regular_wave_response",
    "static_offset",
    "surge_decay",
    "zero_crossing_period",
]

#: Rotational inertia of the hull body [kg m^2], large enough to freeze pitch.
FROZEN_INERTIA = 1e18


@dataclass(frozen=True)
class MoorDynTLP:
    """Plain-float description of the tendon + hull and of the MoorDyn discretisation.

    Attributes
    ----------
    length : float
        Tendon length ``l`` [m] in still water (stretched).
    outer_diameter, inner_diameter : float
        Tendon diameters [m]; sealed, air-filled pipe.
    steel_density, youngs_modulus : float
        [kg/m^3], [Pa].
    depth : float
        Water depth [m].
    hull_diameter, hull_length : float
        Column diameter ``D_H`` and length keel-to-deck [m].
    hull_mass : float
        Hull mass [kg] (no added mass).
    cg_height : float
        Centre of gravity above the keel [m] (pitch is frozen, so it only places the mass).
    pontoon_volume, pontoon_centroid_height : float
        Pontoon volume [m^3] and centroid height above the keel [m].
    cd_tendon, ca_tendon, cd_hull, ca_hull : float
        Drag and added-mass coefficients [-].
    rho, g : float
        Water density [kg/m^3], gravity [m/s^2].
    n_segments : int
        Tendon segments.
    courant : float
        Time step as a fraction of the axial travel time of one segment.
    dt : float or None
        Explicit time step [s] (overrides ``courant``).
    rod_segments : int
        Segments of the column rod.
    axial_damping : float
        Tendon internal damping as a fraction of critical of the segment axial mode.
    current_rows : int
        Rows of MoorDyn's steady current table (MoorDyn searches it linearly at every node and
        evaluation, so its cost grows with the rows; see :func:`current_profile_table`).
    ea_scale : float
        Factor on the axial stiffness ``EA`` only (``EI`` unchanged), for sensitivity studies
        of the tendon's extensibility (the time step follows the axial wave speed).
    wave_amplitude, wave_omega, wave_phase : float
        One regular Airy wave along ``+x`` (0 amplitude: none): amplitude ``a`` [m], angular
        frequency [rad/s] and phase ``eps`` [rad] of ``eta = a cos(k x - omega t + eps)``
        (``tlp_env``'s convention). MoorDyn's summed components (``WaveKin = 7``,
        ``wave_frequencies.txt``) give ``eta = |A| sin(omega t - k x + arg A)``, so
        ``A = a (sin eps + i cos eps)``; MoorDyn evaluates the kinematics at the
        instantaneous node positions, with Wheeler stretching, every ``dt_wave`` [s].
    pontoon_ca : float or None
        Added-mass coefficient of the pontoon point (``None``: ``ca_hull``). MoorDyn's points
        carry no wave inertia force, so ``0`` switches the pontoon's inertia off entirely.
    """

    length: float
    outer_diameter: float
    inner_diameter: float
    steel_density: float
    youngs_modulus: float
    depth: float
    hull_diameter: float
    hull_length: float
    hull_mass: float
    cg_height: float
    pontoon_volume: float
    pontoon_centroid_height: float
    cd_tendon: float = 1.0
    ca_tendon: float = 1.0
    cd_hull: float = 1.0
    ca_hull: float = 1.0
    rho: float = 1025.0
    g: float = 9.81
    n_segments: int = 20
    courant: float = 0.9
    dt: float | None = None
    rod_segments: int = 27
    axial_damping: float = 0.5
    current_rows: int = 100
    ea_scale: float = 1.0
    wave_amplitude: float = 0.0
    wave_omega: float = 0.0
    wave_phase: float = 0.0
    dt_wave: float = 0.05
    pontoon_ca: float | None = None

    # ------------------------------------------------------------------ derived
    @property
    def steel_area(self) -> float:
        return math.pi * (self.outer_diameter**2 - self.inner_diameter**2) / 4.0

    @property
    def outer_area(self) -> float:
        return math.pi * self.outer_diameter**2 / 4.0

    @property
    def mass_per_length(self) -> float:
        return self.steel_density * self.steel_area

    @property
    def ea(self) -> float:
        return self.ea_scale * self.youngs_modulus * self.steel_area

    @property
    def ei(self) -> float:
        return self.youngs_modulus * math.pi * (
            self.outer_diameter**4 - self.inner_diameter**4) / 64.0

    @property
    def wet_weight(self) -> float:
        """Effective weight per length of the sealed tendon [N/m]."""
        return (self.mass_per_length - self.rho * self.outer_area) * self.g

    @property
    def draft(self) -> float:
        return self.depth - self.length

    @property
    def waterplane_area(self) -> float:
        return math.pi * self.hull_diameter**2 / 4.0

    @property
    def tension_top_still(self) -> float:
        """Still-water top tension, buoyancy minus hull weight [N]."""
        return (self.rho * self.g * (self.waterplane_area * self.draft + self.pontoon_volume)
                - self.hull_mass * self.g)

    @property
    def pontoon_ca_value(self) -> float:
        return self.ca_hull if self.pontoon_ca is None else float(self.pontoon_ca)

    @property
    def unstretched_length(self) -> float:
        """Unstretched length whose still-water stretched length is ``length`` [m].

        Elongation ``int_0^L0 T(s)/EA ds`` with ``T = T_top - w_e (L0 - s)`` (fixed point).
        """
        t_top, w_e, ea = self.tension_top_still, self.wet_weight, self.ea
        l0 = self.length
        for _ in range(60):
            l0 = self.length - (t_top * l0 - 0.5 * w_e * l0 * l0) / ea
        return l0

    @property
    def axial_wave_speed(self) -> float:
        return math.sqrt(self.ea / self.mass_per_length)

    @property
    def time_step(self) -> float:
        if self.dt is not None:
            return float(self.dt)
        return self.courant * (self.length / self.n_segments) / self.axial_wave_speed

    def with_(self, **changes) -> MoorDynTLP:
        """Copy with changed fields."""
        return replace(self, **changes)

    # ------------------------------------------------------------------ input file
    def input_text(self, *, current: bool, surge0: float = 0.0, heave0: float = 0.0) -> str:
        """The MoorDyn v2 input file.

        Parameters
        ----------
        current : bool
            Whether to read ``current_profile.txt`` (``Currents = 1``).
        surge0, heave0 : float
            Initial keel position relative to the still-water keel [m] (body starts at rest;
            the tendon starts straight).
        """
        z_keel = float(-self.draft + heave0)
        surge0 = float(surge0)
        return f"""--------------------- MoorDyn Input File ------------------------------------
Single-tendon TLP (quarter ISSC), benchmarks/_moordyn_reference.py
---------------------- LINE TYPES ----------------------------------------------------------
TypeName  Diam  Mass/m  EA  BA/-zeta  EI  Cd  Ca  CdAx  CaAx
(name)    (m)   (kg/m)  (N) (N-s/-)   (N-m^2) (-) (-) (-) (-)
tendon {self.outer_diameter!r} {self.mass_per_length!r} {self.ea!r} {-self.axial_damping!r} \
{self.ei!r} {self.cd_tendon!r} {self.ca_tendon!r} 0.0 0.0
---------------------- ROD TYPES -----------------------------------------------------------
TypeName  Diam  Mass/m  Cd  Ca  CdEnd  CaEnd
(name)    (m)   (kg/m)  (-) (-) (-)    (-)
column {self.hull_diameter!r} 0.0 {self.cd_hull!r} {self.ca_hull!r} 0.0 0.0
---------------------- BODIES --------------------------------------------------------------
ID Attachment X0 Y0 Z0 r0 p0 y0 Mass CG* I* Volume CdA* Ca*
(#) (word) (m) (m) (m) (deg) (deg) (deg) (kg) (m) (kg-m^2) (m^3) (m^2) (-)
1 free {surge0!r} 0.0 {z_keel!r} 0 0 0 {self.hull_mass!r} {self.cg_height!r} \
{FROZEN_INERTIA!r} 0 0 0
---------------------- RODS ----------------------------------------------------------------
ID RodType Attachment Xa Ya Za Xb Yb Zb NumSegs RodOutputs
(#) (name) (word/ID) (m) (m) (m) (m) (m) (m) (-) (-)
1 column Body1 0 0 0 0 0 {self.hull_length!r} {self.rod_segments} -
---------------------- POINTS --------------------------------------------------------------
ID Attachment X Y Z Mass Volume CdA Ca
(#) (word/ID) (m) (m) (m) (kg) (m^3) (m^2) (-)
1 Fixed 0 0 {-self.depth!r} 0 0 0 0
2 Body1 0 0 0 0 0 0 0
3 Body1 0 0 {self.pontoon_centroid_height!r} 0 {self.pontoon_volume!r} 0 {self.pontoon_ca_value!r}
---------------------- LINES ---------------------------------------------------------------
ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs
(#) (name) (ID) (ID) (m) (-) (-)
1 tendon 1 2 {self.unstretched_length!r} {self.n_segments} -
---------------------- OPTIONS -------------------------------------------------------------
0 writeLog
{self.time_step!r} dtM
{self.g!r} g
{self.rho!r} rho
{self.depth!r} WtrDpth
0 TmaxIC
{1 if current else 0} Currents
{7 if self.wave_amplitude > 0.0 else 0} WaveKin
{self.dt_wave!r} dtWave
1 disableOutput
1 disableOutTime
--------------------------------------------------------------------------------------------
"""


def current_profile_table(depth: float, current_tidal: float, profile: str = "power",
                          n: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """Depths ``z`` (MoorDyn frame, <= 0 in the water, plus one row above) and speeds [m/s].

    ``"power"``: ``u = (1 + z/d)^(1/7) u_t`` on a grid refined like ``s^3`` towards the seabed
    (where the 1/7 power has its infinite slope); ``"uniform"``: ``u = u_t``.
    """
    s = np.linspace(0.0, 1.0, n + 1)
    z = np.concatenate([-depth + depth * s**3, [10.0]])
    if profile == "power":
        u = np.clip(1.0 + z / depth, 0.0, 1.0) ** (1.0 / 7.0) * current_tidal
    elif profile == "uniform":
        u = np.full_like(z, current_tidal)
    else:
        raise ValueError(f"unknown current profile {profile!r} (use 'power' or 'uniform')")
    return z, u


def hull_drag_formula(model: MoorDynTLP, keel_z: float, current_tidal: float,
                      profile: str = "power", n: int = 2001) -> float:
    """``0.5 rho C_D D_H int_{keel}^{0} u_c(z)^2 dz`` [N] over the wetted column (Simpson)."""
    z = np.linspace(keel_z, 0.0, n)
    if profile == "power":
        u = np.clip(1.0 + z / model.depth, 0.0, 1.0) ** (1.0 / 7.0) * current_tidal
    else:
        u = np.full_like(z, current_tidal)
    f = u * np.abs(u)
    h = (z[-1] - z[0]) / (n - 1)
    integral = h / 3.0 * (f[0] + f[-1] + 4.0 * f[1:-1:2].sum() + 2.0 * f[2:-1:2].sum())
    return 0.5 * model.rho * model.cd_hull * model.hull_diameter * integral


@contextlib.contextmanager
def _quiet_stdout():
    """Silence MoorDyn's C-level console banner (fd 1) while creating the system."""
    try:
        fd = os.dup(1)
    except OSError:  # pragma: no cover
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            try:
                yield
            finally:
                os.dup2(fd, 1)
    finally:
        os.close(fd)


class Run:
    """A live MoorDyn system of ``model`` (use as a context manager).

    Parameters
    ----------
    model : MoorDynTLP
    current_tidal : float
        Surface current [m/s] along MoorDyn's ``x`` (0: no current).
    profile : {"power", "uniform"}
    surge0, heave0 : float
        Initial keel offset from the still-water keel [m].
    """

    def __init__(self, model: MoorDynTLP, current_tidal: float = 0.0, profile: str = "power",
                 surge0: float = 0.0, heave0: float = 0.0, quiet: bool = True):
        import moordyn

        self.md = moordyn
        self.model = model
        self._dir = tempfile.TemporaryDirectory(prefix="moordyn_tlp_")
        path = os.path.join(self._dir.name, "tlp.txt")
        current = current_tidal != 0.0
        with open(path, "w") as f:
            f.write(model.input_text(current=current, surge0=surge0, heave0=heave0))
        if current:
            z, u = current_profile_table(model.depth, current_tidal, profile,
                                         n=model.current_rows)
            with open(os.path.join(self._dir.name, "current_profile.txt"), "w") as f:
                f.write("--- MoorDyn steady current ---\nz ux uy uz\n(m) (m/s) (m/s) (m/s)\n")
                for zi, ui in zip(z, u, strict=True):
                    f.write(f"{float(zi)!r} {float(ui)!r} 0.0 0.0\n")
        if model.wave_amplitude > 0.0:
            a, eps = model.wave_amplitude, model.wave_phase
            with open(os.path.join(self._dir.name, "wave_frequencies.txt"), "w") as f:
                f.write("0.0 0.0 0.0\n")
                f.write(f"{model.wave_omega!r} {a * math.sin(eps)!r} {a * math.cos(eps)!r}\n")
        ctx = _quiet_stdout() if quiet else contextlib.nullcontext()
        with ctx:
            self.system = moordyn.Create(path)
            if self.system is None:  # pragma: no cover
                raise RuntimeError("moordyn.Create failed")
            moordyn.SetVerbosity(self.system, moordyn.LEVEL_ERR)
            err = moordyn.Init(self.system, [], [])
        if err != 0:  # pragma: no cover
            raise RuntimeError(f"moordyn.Init failed with error code {err}")
        self.body = moordyn.GetBody(self.system, 1)
        self.line = moordyn.GetLine(self.system, 1)
        self.rod = moordyn.GetRod(self.system, 1)
        self.pin = moordyn.GetPoint(self.system, 2)
        self.t = 0.0

    # -- stepping
    def step(self, dt: float) -> None:
        self.md.Step(self.system, [], [], self.t, dt)
        self.t += dt

    # -- state
    def keel(self) -> np.ndarray:
        """Keel (pin) position ``(x, y, z)`` [m]."""
        return np.array(self.md.GetPointPos(self.pin))

    def keel_velocity(self) -> np.ndarray:
        return np.array(self.md.GetPointVel(self.pin))

    def pin_force(self) -> np.ndarray:
        """Force of the tendon on the hull at the pin [N]: the net force on the tendon's end
        node, i.e. the top-segment tension plus the loads of the top half segment (the
        continuous tendon's tension at its top end)."""
        return np.array(self.md.GetLineNodeForce(self.line, self.model.n_segments))

    def anchor_force(self) -> np.ndarray:
        return np.array(self.md.GetLineNodeForce(self.line, 0))

    def nodes(self) -> np.ndarray:
        return np.array([self.md.GetLineNodePos(self.line, i)
                         for i in range(self.model.n_segments + 1)])

    def tendon_drag(self) -> np.ndarray:
        """Drag force on every tendon node [N], shape ``(n_segments + 1, 3)``."""
        return np.array([self.md.GetLineNodeDrag(self.line, i)
                         for i in range(self.model.n_segments + 1)])

    def rod_force(self) -> np.ndarray:
        """Net hydrostatic + hydrodynamic force on the column rod [N] (6 components)."""
        return np.array(self.md.GetRodForce(self.rod))

    def body_angles(self) -> np.ndarray:
        return np.array(self.md.GetBodyAngle(self.body))

    def close(self) -> None:
        if self.system is not None:
            self.md.Close(self.system)
            self.system = None
        self._dir.cleanup()

    def __enter__(self) -> Run:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _straight_estimate(model: MoorDynTLP, current_tidal: float, profile: str) -> float:
    """Hull surge of a straight tendon from moments about the anchor (initial guess only)."""
    z, u = current_profile_table(model.depth, current_tidal, profile)
    x = z + model.depth  # height above the seabed
    keep = x <= model.length
    q = 0.5 * model.rho * model.cd_tendon * model.outer_diameter * u[keep] ** 2
    moment = float(np.sum(0.5 * (q[1:] * x[keep][1:] + q[:-1] * x[keep][:-1])
                          * np.diff(x[keep])))
    f_hull = hull_drag_formula(model, -model.draft, current_tidal, profile)
    v_top = model.tension_top_still
    return float((model.length * f_hull + moment)
                 / (v_top - 0.5 * model.wet_weight * model.length))


def static_offset(model: MoorDynTLP, current_tidal: float, profile: str = "power", *,
                  sample_dt: float = 0.5, window: float = 60.0, tol: float = 1e-4,
                  t_max: float = 3000.0, average: float = 10.0, average_dt: float = 0.05,
                  still_keel_z: float | None = None) -> dict:
    """Static equilibrium under a steady current, by dynamic relaxation in MoorDyn.

    Starts at rest with the hull at a straight-tendon estimate of the offset and integrates
    until the keel surge varies by less than ``tol`` [m] over ``window`` [s] (drag is the only
    damping of the surge mode; heave is damped by the tendon's internal damping). The results
    are then averaged over a further ``average`` [s] sampled every ``average_dt`` [s], which
    removes the residual axial ringing of the tendon (a few hundred N in the pin force).

    Parameters
    ----------
    model : MoorDynTLP
    current_tidal : float
        Surface current [m/s].
    profile : {"power", "uniform"}
    still_keel_z : float, optional
        Still-water keel height of the same discretisation [m] for ``setdown_keel`` (default
        ``-(depth - length)``, the continuous value).

    Returns
    -------
    dict
        ``surge`` [m]; ``setdown_geometric`` [m] = stretched arc length of the tendon minus its
        projected height (the inextensible model's ``l - L``); ``setdown_keel`` [m] = drop of
        the keel from ``still_keel_z`` (smaller by the extra stretch); ``stretch_increase`` [m]
        = arc length minus ``length``; ``tension_top`` [N] = magnitude of the force on the pin,
        with ``tension_top_vertical``/``tension_top_horizontal``; ``tension_bottom`` [N];
        ``hull_drag`` [N] = horizontal force on the column rod from MoorDyn, and
        ``hull_drag_formula`` [N] the quadrature at the final keel height;
        ``tendon_vertical_drag`` [N]: vertical component of the normal drag on the tendon
        (MoorDyn's drag is normal to the tendon axis; ``tlp_env`` keeps only its horizontal
        component); ``tension_top_std`` [N]: residual ringing; ``pitch`` [rad];
        ``sim_time`` [s], ``wall_time`` [s], ``converged`` (bool).
    """
    y0 = _straight_estimate(model, current_tidal, profile)
    # straight tendon of the still-water stretched length to the offset keel
    z0 = math.sqrt(model.length**2 - y0**2) - model.length
    t0 = time.perf_counter()
    with Run(model, current_tidal, profile, surge0=y0, heave0=z0) as run:
        per_window = max(1, round(window / sample_dt))
        hist: list[float] = []
        converged = False
        while run.t < t_max:
            run.step(sample_dt)
            hist.append(float(run.keel()[0]))
            if len(hist) >= 2 * per_window and len(hist) % per_window == 0:
                last = np.asarray(hist[-per_window:])
                if last.max() - last.min() < tol:
                    converged = True
                    break
        acc = {"keel": [], "nodes": [], "pin": [], "anchor": [], "rod": [], "vdrag": []}
        pitch = 0.0
        for _ in range(max(1, round(average / average_dt))):
            run.step(average_dt)
            acc["keel"].append(run.keel())
            acc["nodes"].append(run.nodes())
            acc["pin"].append(run.pin_force())
            acc["anchor"].append(run.anchor_force())
            acc["rod"].append(run.rod_force())
            acc["vdrag"].append(run.tendon_drag()[:, 2].sum())
            pitch = max(pitch, float(np.max(np.abs(run.body_angles()))))
        mean = {k: np.mean(np.asarray(v), axis=0) for k, v in acc.items()}
        keel, nodes, f_pin = mean["keel"], mean["nodes"], mean["pin"]
        f_anchor, rod = mean["anchor"], mean["rod"]
        pin_std = float(np.std([np.linalg.norm(f) for f in acc["pin"]]))
        sim_time = run.t
    arc = float(np.sum(np.linalg.norm(np.diff(nodes, axis=0), axis=1)))
    projected = float(nodes[-1, 2] - nodes[0, 2])
    still = -model.draft if still_keel_z is None else still_keel_z
    return {
        "surge": float(keel[0]),
        "setdown_geometric": arc - projected,
        "setdown_keel": float(still - keel[2]),
        "stretch_increase": arc - model.length,
        "tension_top": float(np.linalg.norm(f_pin)),
        "tension_top_vertical": float(-f_pin[2]),
        "tension_top_horizontal": float(-f_pin[0]),
        "tension_bottom": float(np.linalg.norm(f_anchor)),
        "hull_drag": float(rod[0]),
        "hull_drag_formula": float(hull_drag_formula(model, float(keel[2]), current_tidal,
                                                     profile)),
        "tension_top_std": pin_std,
        "tendon_vertical_drag": float(mean["vdrag"]),
        "pitch": pitch,
        "sim_time": sim_time,
        "wall_time": time.perf_counter() - t0,
        "converged": converged,
    }


def still_keel_height(model: MoorDynTLP, duration: float = 120.0) -> float:
    """Mean keel height [m] in still water over the second half of ``duration``, starting
    from the continuous still-water position (checks the stretch compensation)."""
    with Run(model) as run:
        zs = []
        while run.t < duration - 1e-9:
            run.step(0.5)
            if run.t >= duration / 2:
                zs.append(run.keel()[2])
    return float(np.mean(zs))


def surge_decay(model: MoorDynTLP, initial_surge: float, duration: float,
                sample_dt: float = 0.25) -> dict:
    """Free surge decay in still water from rest with a straight tendon.

    Returns ``time``, ``surge``, ``heave`` (keel z minus the still-water keel) arrays,
    ``wall_time`` [s] and ``max_pitch`` [rad].
    """
    z0 = math.sqrt(model.length**2 - initial_surge**2) - model.length
    t0 = time.perf_counter()
    n = round(duration / sample_dt)
    ts, ys, zs = [0.0], [initial_surge], [z0]
    max_pitch = 0.0
    with Run(model, surge0=initial_surge, heave0=z0) as run:
        for _ in range(n):
            run.step(sample_dt)
            k = run.keel()
            ts.append(run.t)
            ys.append(float(k[0]))
            zs.append(float(k[2] + model.draft))
            max_pitch = max(max_pitch, float(np.max(np.abs(run.body_angles()))))
    return {
        "time": np.asarray(ts),
        "surge": np.asarray(ys),
        "heave": np.asarray(zs),
        "wall_time": time.perf_counter() - t0,
        "max_pitch": max_pitch,
    }


def regular_wave_response(model: MoorDynTLP, current_tidal: float, duration: float,
                          profile: str = "power", sample_dt: float = 0.25) -> dict:
    """Response to the regular wave of ``model`` (``wave_amplitude > 0``) and a current,
    from rest at the straight-tendon estimate of the current's offset, waves on from
    ``t = 0`` (no ramp: MoorDyn has none).

    Returns ``time`` [s], ``surge`` [m] (keel), ``tension_top`` [N] (magnitude of the pin
    force), ``eta`` [m] (MoorDyn's elevation at ``x = 0``), ``wall_time`` [s] and
    ``max_pitch`` [rad].
    """
    import moordyn

    y0 = _straight_estimate(model, current_tidal, profile) if current_tidal else 0.0
    z0 = math.sqrt(model.length**2 - y0**2) - model.length
    n = round(duration / sample_dt)
    ts, ys, tens, etas = [], [], [], []
    max_pitch = 0.0
    t0 = time.perf_counter()
    with Run(model, current_tidal, profile, surge0=y0, heave0=z0) as run:
        w = moordyn.GetWaves(run.system)
        for _ in range(n):
            run.step(sample_dt)
            ts.append(run.t)
            ys.append(float(run.keel()[0]))
            tens.append(float(np.linalg.norm(run.pin_force())))
            etas.append(float(moordyn.GetWavesKin(w, 0.0, 0.0, 0.0)[2]))
            max_pitch = max(max_pitch, float(np.max(np.abs(run.body_angles()))))
    return {
        "time": np.asarray(ts),
        "surge": np.asarray(ys),
        "tension_top": np.asarray(tens),
        "eta": np.asarray(etas),
        "wall_time": time.perf_counter() - t0,
        "max_pitch": max_pitch,
    }


def harmonic_fit(t: np.ndarray, y: np.ndarray, omega: float, t_min: float,
                 t_max: float) -> tuple[float, float, float]:
    """Least-squares ``y = mean + amp cos(omega t - phase)`` over ``t_min <= t < t_max``:
    ``(mean, amp, phase)`` [units of y, units of y, rad]."""
    keep = (t >= t_min) & (t < t_max)
    tt = t[keep]
    basis = np.column_stack([np.ones_like(tt), np.cos(omega * tt), np.sin(omega * tt)])
    (mean, c, s), *_ = np.linalg.lstsq(basis, y[keep], rcond=None)
    return float(mean), float(math.hypot(c, s)), float(math.atan2(s, c))


def zero_crossing_period(t: np.ndarray, y: np.ndarray, t_min: float = 0.0) -> tuple[float, int]:
    """Mean period [s] between successive downward zero crossings of ``y`` after ``t_min``
    (linear interpolation of the crossing times), and the number of periods averaged."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    i = np.where((y[:-1] > 0.0) & (y[1:] <= 0.0) & (t[:-1] >= t_min))[0]
    tc = t[i] + (t[i + 1] - t[i]) * y[i] / (y[i] - y[i + 1])
    if tc.size < 2:
        raise ValueError("fewer than two downward zero crossings")
    return float(np.mean(np.diff(tc))), int(tc.size - 1)


def moordyn_kwargs(cfg: Any) -> dict:
    """Keyword arguments of :class:`MoorDynTLP` for ``cfg`` (a ``tlp_env.TLPConfig``: its
    attributes are read, nothing of ``tlp_env`` is imported)."""
    td, h, hy, site = cfg.tendon, cfg.hull, cfg.hydro, cfg.site
    return dict(
        length=td.length, outer_diameter=td.outer_diameter, inner_diameter=td.inner_diameter,
        steel_density=td.density, youngs_modulus=td.youngs_modulus, depth=site.depth,
        hull_diameter=h.outer_diameter, hull_length=h.length, hull_mass=h.mass,
        cg_height=h.cg_height, pontoon_volume=h.pontoon_volume,
        pontoon_centroid_height=h.pontoon_centroid_height,
        cd_tendon=hy.tendon_cd, ca_tendon=hy.tendon_ca, cd_hull=hy.hull_cd,
        ca_hull=hy.hull_ca, rho=site.water_density, g=site.gravity,
    )
