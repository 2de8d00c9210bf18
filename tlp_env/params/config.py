"""Parameters of the single-tendon TLP model, in SI units.

Every parameter group is a frozen, keyword-only dataclass validated on construction; the
groups are collected in :class:`TLPConfig`. Derived quantities (areas, weights, natural
restoring coefficients) are properties, never stored twice.

Frame and signs (the same everywhere in the package)
----------------------------------------------------
* ``x`` is vertical, positive up, measured from the anchor on the seabed (``x = 0``); the mean
  water level is at ``x = site.depth``.
* ``y`` is horizontal (surge), positive in the direction of wave propagation. Currents and wind
  are signed speeds along ``+y``.
* Hull pitch ``phi`` [rad] is the rotation of the hull axis from the vertical towards ``+y``.

Invalid values raise :class:`ValueError` with the dotted name of the field and the allowed
range, e.g. ``"tendon.inner_diameter must be < tendon.outer_diameter (0.8 m), got 0.9"``.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field, fields
from typing import Any

from .groups import HullParams, HydroParams, NumericsParams, SiteParams, TendonParams

__all__ = [
    "HullParams",
    "HydroParams",
    "NumericsParams",
    "SiteParams",
    "TLPConfig",
    "TendonParams",
]


_GROUPS: dict[str, type] = {
    "tendon": TendonParams,
    "hull": HullParams,
    "site": SiteParams,
    "hydro": HydroParams,
    "numerics": NumericsParams,
}
#: The field names of each group.
_FIELDS = {group: frozenset(f.name for f in fields(cls)) for group, cls in _GROUPS.items()}


@dataclass(frozen=True, kw_only=True)
class TLPConfig:
    """The whole model: ``tendon``, ``hull``, ``site``, ``hydro``, ``numerics``.

    Construction checks the assembly as a whole: keel under and deck above the mean water
    level, a taut tendon in still water (bottom tension > 0) and a positive linearised pitch
    restoring (docs/model.md, errata (1)).

    Examples
    --------
    >>> from tlp_env import presets
    >>> cfg = presets.quarter_issc().replace(**{"hydro.cd": 1.5, "hull.mass": 9e6})
    """

    tendon: TendonParams
    hull: HullParams
    site: SiteParams
    hydro: HydroParams = field(default_factory=HydroParams)
    numerics: NumericsParams = field(default_factory=NumericsParams)

    def __post_init__(self) -> None:
        for name, cls in _GROUPS.items():
            if not isinstance(getattr(self, name), cls):
                raise ValueError(f"TLPConfig.{name} must be a {cls.__name__}")
        d, length, lh = self.site.depth, self.tendon.length, self.hull.length
        if length >= d:
            raise ValueError(
                f"tendon.length must be < site.depth ({d} m) so that the hull keel is under "
                f"water, got {length!r}"
            )
        if length + lh <= d:
            raise ValueError(
                f"hull.length must be > site.depth - tendon.length ({d - length} m) so that the "
                f"deck is above the water, got {lh!r}"
            )
        if self.hull.pontoon_centroid_height >= self.draft:
            raise ValueError(
                f"hull.pontoon_centroid_height must be in [0, draft = {self.draft} m) so "
                f"that the pontoon is submerged, got {self.hull.pontoon_centroid_height!r}"
            )
        if self.tension_bottom_still <= 0.0:
            raise ValueError(
                "hull buoyancy minus hull and tendon weight must be > 0 (taut tendon): the "
                f"still-water bottom tension is {self.tension_bottom_still:.6g} N; raise the "
                "buoyancy (hull.pontoon_volume, hull.outer_diameter) or lower hull.mass"
            )
        if self.pitch_restoring <= 0.0:
            raise ValueError(
                "the linearised pitch restoring k_phi + rho g (V z_B + I_wp) - M g z_G must be "
                f"> 0, got {self.pitch_restoring:.6g} N m/rad; raise hull.pitch_stiffness "
                "(a single column is unstable in pitch, docs/model.md, errata (1))"
            )
        if self.hydro.wave_drift and self.numerics.kinematics_at == "instantaneous":
            raise ValueError(
                "hydro.wave_drift = True with numerics.kinematics_at = 'instantaneous' counts "
                "the motion-induced mean wave force twice (the BEM drift table of the moving "
                "hull already holds it; Morison at the instantaneous position adds 37 kN more "
                "to D a^2 = 62 kN in H 8 m T 9 s, docs/drift.md): use "
                "numerics.kinematics_at = 'static' with the drift, or the instantaneous "
                "kinematics without it"
            )

    # ---------------------------------------------------------------- derived quantities
    @property
    def draft(self) -> float:
        """Still-water draft ``T = d - l`` [m] of the keel below the mean water level."""
        return self.site.depth - self.tendon.length

    @property
    def freeboard(self) -> float:
        """Still-water freeboard ``l + L_H - d`` [m] of the deck above the mean water level."""
        return self.tendon.length + self.hull.length - self.site.depth

    @property
    def displaced_volume(self) -> float:
        """Still-water submerged hull volume ``A_wp T + V_P`` [m^3]."""
        return self.hull.waterplane_area * self.draft + self.hull.pontoon_volume

    @property
    def buoyancy_still(self) -> float:
        """Still-water hull buoyancy ``rho g V_HS`` [N]."""
        return self.site.water_density * self.site.gravity * self.displaced_volume

    @property
    def tendon_mass_per_length(self) -> float:
        """Structural mass per length moving with the tendon [kg/m] (water in the bore
        included when flooded)."""
        m = self.tendon.steel_mass_per_length
        if self.tendon.flooded:
            m += self.site.water_density * math.pi * self.tendon.inner_diameter**2 / 4.0
        return m

    @property
    def tendon_added_mass_per_length(self) -> float:
        """``C_A rho A_o`` [kg/m] (eq 22)."""
        return self.hydro.tendon_ca * self.site.water_density * self.tendon.outer_area

    @property
    def tendon_wet_weight_per_length(self) -> float:
        """Effective (submerged) weight per length ``w_e`` [N/m] (eq 71); > 0 sinks."""
        rho, g = self.site.water_density, self.site.gravity
        if self.tendon.flooded:
            return (self.tendon.density - rho) * self.tendon.steel_area * g
        return (self.tendon.steel_mass_per_length - rho * self.tendon.outer_area) * g

    @property
    def tension_top_still(self) -> float:
        """Still-water top tension, buoyancy minus hull weight [N] (eq 71 at x = L)."""
        return self.buoyancy_still - self.hull.mass * self.site.gravity

    @property
    def tension_bottom_still(self) -> float:
        """Still-water tension at the anchor [N] (eq 71 at x = 0)."""
        return self.tension_top_still - self.tendon_wet_weight_per_length * self.tendon.length

    @property
    def pitch_restoring(self) -> float:
        """Linearised pitch restoring about the pin [N m/rad]:
        ``k_phi + rho g (A_wp T^2/2 + I_wp + V_P z_P) - M g z_G``."""
        h, rho, g, t = self.hull, self.site.water_density, self.site.gravity, self.draft
        hydrostatic = rho * g * (
            h.waterplane_area * t * t / 2.0 + h.waterplane_inertia
            + h.pontoon_volume * h.pontoon_centroid_height
        )
        return h.pitch_stiffness + hydrostatic - h.mass * g * h.cg_height

    # ---------------------------------------------------------------- copies and I/O
    def replace(self, **changes: Any) -> TLPConfig:
        """Return a validated copy with dotted-path changes.

        Parameters
        ----------
        **changes
            ``"group.field": value`` pairs, e.g. ``{"hydro.cd": 1.5, "hull.mass": 9e6}``;
            a whole group may be given as ``group=GroupParams(...)``.

        Raises
        ------
        ValueError
            For an unknown path (named in the message) or an invalid value.
        """
        per_group: dict[str, dict[str, Any]] = {}
        whole: dict[str, Any] = {}
        for path, value in changes.items():
            group, _, name = path.partition(".")
            if group not in _GROUPS:
                raise ValueError(f"unknown TLPConfig path {path!r}: group must be one of "
                                 f"{sorted(_GROUPS)}")
            if not name:
                whole[group] = value
                continue
            if name not in _FIELDS[group]:
                raise ValueError(f"unknown TLPConfig path {path!r}: {group} has fields "
                                 f"{sorted(_FIELDS[group])}")
            per_group.setdefault(group, {})[name] = value
        kwargs = {g: whole.get(g, getattr(self, g)) for g in _GROUPS}
        for group, values in per_group.items():
            kwargs[group] = dataclasses.replace(kwargs[group], **values)
        return TLPConfig(**kwargs)

    def get(self, path: str) -> Any:
        """Value at a dotted path such as ``"hydro.cd"``."""
        group, _, name = path.partition(".")
        if name not in _FIELDS.get(group, ()):
            raise ValueError(f"unknown TLPConfig path {path!r}")
        return getattr(getattr(self, group), name)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Plain, JSON-serialisable nested dict ``{group: {field: value}}``."""
        return {g: dataclasses.asdict(getattr(self, g)) for g in _GROUPS}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TLPConfig:
        """Inverse of :meth:`to_dict`; unknown groups or fields are errors naming them.

        A field missing from a group takes its default, except where the default changed
        after dicts were first written: a ``numerics`` dict without ``hull_level_span`` was
        written when the levels had the ``"legacy"`` placement (recordings and result files
        of earlier versions re-simulate as they were made).
        """
        if not isinstance(data, dict):
            raise ValueError("TLPConfig.from_dict expects a dict of groups")
        unknown = set(data) - set(_GROUPS)
        if unknown:
            raise ValueError(f"unknown TLPConfig group(s) {sorted(unknown)}")
        kwargs = {}
        for group, cls_ in _GROUPS.items():
            if group not in data:
                if group in ("hydro", "numerics"):
                    continue
                raise ValueError(f"TLPConfig.from_dict: missing group {group!r}")
            values = data[group]
            bad = set(values) - _FIELDS[group]
            if bad:
                raise ValueError(f"unknown TLPConfig path(s) {sorted(f'{group}.{b}' for b in bad)}")
            if group == "numerics" and "hull_level_span" not in values:
                values = {**values, "hull_level_span": "legacy"}
            kwargs[group] = cls_(**values)
        return cls(**kwargs)

    def to_json(self) -> str:
        """JSON text of :meth:`to_dict`."""
        return json.dumps(self.to_dict(), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> TLPConfig:
        """Inverse of :meth:`to_json`."""
        return cls.from_dict(json.loads(text))
