"""The parameter groups of the single-tendon TLP model, in SI units (frozen, validated).

:class:`TendonParams`, :class:`HullParams`, :class:`SiteParams`, :class:`HydroParams` and
:class:`NumericsParams` are collected in :class:`tlp_env.params.config.TLPConfig` (frame, signs
and error wording there). Each field documents its unit and sign convention; invalid
values raise :class:`ValueError` with the dotted name of the field and the allowed range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..base.validation import (
    ValidationError,
    check_bool,
    check_choice,
    check_real,
    is_integer,
    is_real,
)

__all__ = [
    "HullParams",
    "HydroParams",
    "NumericsParams",
    "SiteParams",
    "TendonParams",
]

_VERTICAL_WAVE_FORCE = ("quasi_static", "froude_krylov")
_HULL_LEVEL_SPAN = ("wetted", "legacy")
_KINEMATICS_AT = ("static", "instantaneous")


def _number(name: str, value: Any, **bounds: Any) -> float:
    """``value`` as a float: a real number, finite, then within ``bounds`` (those of
    :func:`~tlp_env.base.validation.check_real`), each failure with its own wording."""
    if not is_real(value):
        check_real(name, value, rule="a real number")
    check_real(name, value, rule="finite")
    return check_real(name, value, **bounds)


def _positive(params: Any, group: str, **units: str) -> None:
    """Each field named by a keyword of ``units`` (its value: the unit) > 0."""
    for name, unit in units.items():
        _number(f"{group}.{name}", getattr(params, name), gt=0.0, unit=unit)


def _non_negative(params: Any, group: str, **units: str) -> None:
    """Each field named by a keyword of ``units`` (its value: the unit) >= 0."""
    for name, unit in units.items():
        _number(f"{group}.{name}", getattr(params, name), ge=0.0, unit=unit)


def _integer(name: str, value: Any, lo: int, hi: int) -> None:
    if not is_integer(value):
        raise ValidationError(name, f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    check_real(name, value, ge=lo, le=hi)


@dataclass(frozen=True, kw_only=True)
class TendonParams:
    """The tendon: a hollow steel pipe pinned to the anchor and to the hull keel.

    Attributes
    ----------
    length : float
        Unstretched length ``l`` [m] (the tendon is inextensible); ``0 < length < site.depth``.
    outer_diameter : float
        Outer diameter ``D_o`` [m], > 0. Used for buoyancy, added mass and Morison loads.
    inner_diameter : float
        Inner diameter ``D_i`` [m], ``0 <= D_i < D_o``.
    density : float
        Steel density ``rho_T`` [kg/m^3], > 0.
    youngs_modulus : float
        Young's modulus ``E`` [Pa], > 0.
    flooded : bool
        ``False`` (default, the paper's case): sealed and air-filled, so the whole outer
        volume is buoyant. ``True``: free-flooding, the bore carries sea water (its mass
        moves with the tendon and only the steel is buoyant).
    """

    length: float
    outer_diameter: float
    inner_diameter: float
    density: float = 7800.0
    youngs_modulus: float = 204e9
    flooded: bool = False

    def __post_init__(self) -> None:
        _positive(self, "tendon", length="m", outer_diameter="m", density="kg/m^3",
                  youngs_modulus="Pa")
        _non_negative(self, "tendon", inner_diameter="m")
        check_real("tendon.inner_diameter", self.inner_diameter, lt=self.outer_diameter,
                   rule=f"< tendon.outer_diameter ({self.outer_diameter} m)")
        check_bool("tendon.flooded", self.flooded)

    @property
    def outer_area(self) -> float:
        """Solid outer cross-section ``A_o = pi D_o^2 / 4`` [m^2]."""
        return math.pi * self.outer_diameter**2 / 4.0

    @property
    def steel_area(self) -> float:
        """Steel cross-section ``A = pi (D_o^2 - D_i^2) / 4`` [m^2]."""
        return math.pi * (self.outer_diameter**2 - self.inner_diameter**2) / 4.0

    @property
    def second_moment(self) -> float:
        """Area moment of inertia ``I = pi (D_o^4 - D_i^4) / 64`` [m^4] (eq 36)."""
        return math.pi * (self.outer_diameter**4 - self.inner_diameter**4) / 64.0

    @property
    def bending_stiffness(self) -> float:
        """``E I`` [N m^2]."""
        return self.youngs_modulus * self.second_moment

    @property
    def steel_mass_per_length(self) -> float:
        """Steel mass per unit length ``rho_T A`` [kg/m]."""
        return self.density * self.steel_area


@dataclass(frozen=True, kw_only=True)
class HullParams:
    """The rigid hull: one surface-piercing column plus a submerged pontoon volume.

    The hull is pinned at its keel to the tendon top; it surges with the tendon top, rises and
    falls only through set-down, and pitches about the pin.

    Attributes
    ----------
    length : float
        Hull length ``L_H`` [m] from keel to deck, > 0. Keel below and deck above the mean
        water level (``tendon.length < site.depth < tendon.length + length``).
    outer_diameter : float
        Column outer diameter ``D_H`` [m], > 0: water-plane area, drag width, added mass.
    inner_diameter : float
        Column inner diameter ``D_Hi`` [m] (Table 2), ``0 <= D_Hi < D_H``. Documentary: the
        column is sealed, so it does not enter buoyancy or loads.
    mass : float
        Hull mass ``M`` [kg] including payload, > 0 (no added mass).
    inertia_cm : float
        Pitch moment of inertia about the centre of gravity ``J_cm`` [kg m^2], > 0 (no added
        mass; see docs/model.md, errata (4), for the paper's value).
    cg_height : float
        Height ``z_G`` [m] of the centre of gravity above the keel, ``0 <= z_G <= L_H``
        (the paper: ``L_H / 2``).
    pontoon_volume : float
        Submerged pontoon volume ``V_P`` [m^3], >= 0 (buoyancy and, if
        ``hydro.pontoon_added_mass``, added mass and wave inertia; no drag, as in the paper).
    pontoon_centroid_height : float
        Height ``z_P`` [m] of the pontoon centroid above the keel, ``0 <= z_P <`` draft.
    pitch_stiffness : float
        Rotational spring ``k_phi`` [N m/rad] at the pin, >= 0, standing for the pitch
        restoring of the other tendon groups of a real TLP (docs/model.md, errata (1)).
    topsides_area : float
        Projected area [m^2] of the topsides (deck, modules, derrick) facing the wind, >= 0
        (0: none, as in the paper's presets). Wind drag on it is
        ``0.5 rho_air topsides_cd topsides_area |U - v| (U - v)`` with ``U`` the wind at the
        centre of the area and ``v`` the hull's velocity there.
    topsides_height : float
        Height [m] of the centre of the topsides area above the mean water level in the
        still-water position, >= 0 (it moves with the hull's set-down and pitch).
    topsides_cd : float
        Drag (shape) coefficient [-] of the topsides, >= 0 (DNV-RP-C205 sec. 5: about 1.0
        for deck houses and modules).
    """

    length: float
    outer_diameter: float
    mass: float
    inertia_cm: float
    cg_height: float
    pontoon_volume: float = 0.0
    pontoon_centroid_height: float = 0.0
    pitch_stiffness: float = 0.0
    inner_diameter: float = 0.0
    topsides_area: float = 0.0
    topsides_height: float = 0.0
    topsides_cd: float = 1.0

    def __post_init__(self) -> None:
        _positive(self, "hull", length="m", outer_diameter="m", mass="kg",
                  inertia_cm="kg m^2")
        _non_negative(self, "hull", inner_diameter="m", cg_height="m", pontoon_volume="m^3",
                      pontoon_centroid_height="m", pitch_stiffness="N m/rad",
                      topsides_area="m^2", topsides_height="m", topsides_cd="")
        check_real("hull.inner_diameter", self.inner_diameter, lt=self.outer_diameter,
                   rule=f"< hull.outer_diameter ({self.outer_diameter} m)")
        check_real("hull.cg_height", self.cg_height, le=self.length,
                   rule=f"in [0, hull.length = {self.length}] m")

    @property
    def waterplane_area(self) -> float:
        """Column cross-section ``A_wp = pi D_H^2 / 4`` [m^2]."""
        return math.pi * self.outer_diameter**2 / 4.0

    @property
    def waterplane_inertia(self) -> float:
        """Second moment of the water-plane area ``pi D_H^4 / 64`` [m^4]."""
        return math.pi * self.outer_diameter**4 / 64.0


@dataclass(frozen=True, kw_only=True)
class SiteParams:
    """The site.

    Attributes
    ----------
    depth : float
        Water depth ``d`` [m] (mean water level above the anchor), > 0.
    water_density : float
        Sea-water density ``rho`` [kg/m^3], > 0.
    gravity : float
        Gravitational acceleration ``g`` [m/s^2], > 0 (the paper's 9.81).
    air_density : float
        Air density [kg/m^3], > 0, for wind drag on the hull above water.
    """

    depth: float
    water_density: float = 1025.0
    gravity: float = 9.81
    air_density: float = 1.225

    def __post_init__(self) -> None:
        _positive(self, "site", depth="m", water_density="kg/m^3", gravity="m/s^2",
                  air_density="kg/m^3")


@dataclass(frozen=True, kw_only=True)
class HydroParams:
    """Hydrodynamic and aerodynamic coefficients.

    Morison's equation (eq 103) on the tendon and on the hull column, with the relative
    velocity in the drag term. ``cd`` and ``cm`` apply to tendon and hull unless the
    per-member override (``cd_tendon``, ``cm_tendon``, ``cd_hull``, ``cm_hull``) is set. The
    added-mass coefficient is ``C_A = C_M - 1`` (eq 23) unless ``ca`` decouples it.

    Attributes
    ----------
    cd : float
        Drag coefficient ``C_D`` [-], >= 0.
    cm : float
        Inertia coefficient ``C_M`` [-] of the wave inertia force (eq 103), >= 1 while
        ``C_A = C_M - 1`` (so that ``C_A >= 0``); >= 0 when ``ca`` is set.
    ca : float or None
        Added-mass coefficient ``C_A`` [-] of tendon and hull, >= 0. ``None`` (default) ties
        it to the inertia coefficient, ``C_A = C_M - 1`` (eq 23); a value decouples the
        structure's added mass from the wave inertia force (as offshore codes allow), e.g.
        for a Monte Carlo over ``C_M`` in [0.6, 2.0] with the slender-cylinder ``C_A = 1``.
    cd_tendon, cm_tendon, cd_hull, cm_hull : float or None
        Per-member overrides [-]; ``None`` uses ``cd`` / ``cm``.
    cd_wind : float
        Air drag coefficient of the column above the water line [-], >= 0.
    vertical_wave_force : {"quasi_static", "froude_krylov"}
        How waves change the vertical force on the hull. ``"quasi_static"`` (the paper,
        eq 64): buoyancy follows the instantaneous elevation at the hull and is the only
        vertical wave force. ``"froude_krylov"``: the dynamic pressure of linear waves on the
        keel, attenuated with depth by ``cosh(k x_keel) / cosh(k d)`` for each component,
        plus the pontoon's vertical wave inertia ``C_M rho V_P dw/dt`` (what offshore codes
        do).
    pontoon_added_mass : bool
        Whether the pontoon volume carries horizontal added mass ``C_A rho V_P`` and the
        horizontal wave inertia force ``C_M rho V_P du/dt`` at its centroid (no drag either
        way).
    wave_drift : bool
        Whether the hull feels the second-order (potential-flow) wave drift force in surge:
        mean and slowly varying, by Newman's approximation from the hull's mean drift
        coefficients ``D(omega)`` [N/m^2] (:mod:`tlp_env.sea.drift`, a committed BEM table).
        Default False: the paper's model.
    """

    cd: float = 1.0
    cm: float = 2.0
    ca: float | None = None
    cd_tendon: float | None = None
    cm_tendon: float | None = None
    cd_hull: float | None = None
    cm_hull: float | None = None
    cd_wind: float = 1.0
    vertical_wave_force: str = "quasi_static"
    pontoon_added_mass: bool = True
    wave_drift: bool = False

    def __post_init__(self) -> None:
        for name in ("cd", "cd_wind", "cd_tendon", "cd_hull", "ca"):
            if getattr(self, name) is not None or name in ("cd", "cd_wind"):
                _number(f"hydro.{name}", getattr(self, name), ge=0.0, unit="")
        for name in ("cm", "cm_tendon", "cm_hull"):
            value = getattr(self, name)
            if value is None:
                continue
            if self.ca is None:
                _number(f"hydro.{name}", value, ge=1.0, rule=(
                    ">= 1 while hydro.ca is None (C_A = C_M - 1 >= 0); set hydro.ca to "
                    "decouple the added mass"))
            _number(f"hydro.{name}", value, ge=0.0, unit="")
        check_choice("hydro.vertical_wave_force", self.vertical_wave_force,
                     _VERTICAL_WAVE_FORCE)
        check_bool("hydro.pontoon_added_mass", self.pontoon_added_mass)
        check_bool("hydro.wave_drift", self.wave_drift)

    @property
    def tendon_cd(self) -> float:
        """Effective tendon drag coefficient [-]."""
        return self.cd if self.cd_tendon is None else float(self.cd_tendon)

    @property
    def tendon_cm(self) -> float:
        """Effective tendon inertia coefficient [-]."""
        return self.cm if self.cm_tendon is None else float(self.cm_tendon)

    @property
    def tendon_ca(self) -> float:
        """Effective tendon added-mass coefficient [-]."""
        return self.tendon_cm - 1.0 if self.ca is None else float(self.ca)

    @property
    def hull_ca(self) -> float:
        """Effective hull added-mass coefficient [-]."""
        return self.hull_cm - 1.0 if self.ca is None else float(self.ca)

    @property
    def hull_cd(self) -> float:
        """Effective hull drag coefficient [-]."""
        return self.cd if self.cd_hull is None else float(self.cd_hull)

    @property
    def hull_cm(self) -> float:
        """Effective hull inertia coefficient [-]."""
        return self.cm if self.cm_hull is None else float(self.cm_hull)


@dataclass(frozen=True, kw_only=True)
class NumericsParams:
    """Discretisation and time integration.

    Attributes
    ----------
    n_nodes : int
        Tendon nodes from anchor to keel pin, both included (``n_nodes - 1`` equal segments
        of arc length), 3..2000.
    dt : float or None
        Time step [s]; ``None`` picks ``cfl`` times the explicit stability limit.
    cfl : float
        Fraction of the stability limit used when ``dt`` is ``None``, in (0, 0.95].
    kinematics_tolerance : float
        Bound on the relative amplitude error of the cubic-Hermite interpolation in time of
        wave kinematics between exact evaluations, in (0, 0.1]. It sets the evaluation
        interval ``dt_k = (384 tol)^(1/4) / omega_max``.
    ramp_duration : float
        Waves ramp in over this time [s] with a half-cosine (``0`` switches the ramp off),
        >= 0. Statistics should leave it out.
    output_dt : float
        Default output sampling interval of :func:`tlp_env.simulate` [s], > 0.
    hull_levels : int
        Quadrature levels of the Morison integral over the wetted column, 4..200.
    hull_level_span : {"wetted", "legacy"}
        Hull levels from the lowest keel the run can reach (static set-down, full stroke,
        the set-down of 5 % of the tendon length more surge; stretched by the largest crest)
        to the stretched surface (``"wetted"``, every preset), or from 5 % of the tendon
        length below the keel (``"legacy"``, the earlier placement, 0.16 m off the converged
        mean surge of the tall TLP in Hs 15 m: kept only so that recordings made before the
        option existed re-simulate). See docs/model.md.
    kinematics_at : {"static", "instantaneous"}
        Wave phase of the hull levels and the surface point at the static-equilibrium
        surge (``"static"``, bit for bit as before) or at the hull's instantaneous surge
        (``omega t - k (y_hull - y_static)``); the tendon stays at its static position.
    """

    n_nodes: int = 50
    dt: float | None = None
    cfl: float = 0.9
    kinematics_tolerance: float = 1e-3
    ramp_duration: float = 60.0
    output_dt: float = 0.25
    hull_levels: int = 16
    hull_level_span: str = "wetted"
    kinematics_at: str = "static"

    def __post_init__(self) -> None:
        _integer("numerics.n_nodes", self.n_nodes, 3, 2000)
        _integer("numerics.hull_levels", self.hull_levels, 4, 200)
        if self.dt is not None:
            _positive(self, "numerics", dt="s")
        _number("numerics.cfl", self.cfl, gt=0.0, le=0.95)
        _number("numerics.kinematics_tolerance", self.kinematics_tolerance, gt=0.0, le=0.1)
        _non_negative(self, "numerics", ramp_duration="s")
        _positive(self, "numerics", output_dt="s")
        check_choice("numerics.hull_level_span", self.hull_level_span, _HULL_LEVEL_SPAN)
        check_choice("numerics.kinematics_at", self.kinematics_at, _KINEMATICS_AT)
