"""Ready-made configurations from Adrezin & Benaroya (1999).

Every preset is pitch-stable: a single column pinned at its keel is statically unstable in
pitch as published (docs/model.md erratum 1), so each carries ``hull.pitch_stiffness`` standing
for the pitch restoring that the tendon group of a real TLP provides,
``k_phi = (E A / l) (s / 2)^2`` with the ISSC column spacing ``s = 86.25 m``.

The paper presets keep the paper's quasi-static buoyancy (``hydro.vertical_wave_force =
"quasi_static"``, eq 64) and its ``J_cm = 3.19e6 kg m^2`` (erratum 4). Their natural periods
are listed in ``docs/model.md`` (computed by :func:`tlp_env.linear_modes`).
"""

from __future__ import annotations

import math

from .config import HullParams, HydroParams, NumericsParams, SiteParams, TendonParams, TLPConfig

__all__ = [
    "ISSC_COLUMN_SPACING",
    "NAMES",
    "TOPSIDES",
    "by_name",
    "heavy_hull",
    "light_hull",
    "quarter_issc",
    "station_keeping_platform",
    "tall_tlp",
    "tendon_group_pitch_stiffness",
]

#: Column spacing of the ISSC TLP [m]; its half is the lever arm of the tendon group in pitch.
ISSC_COLUMN_SPACING = 86.25

#: Names of the presets (the functions of this module), in the order of the paper.
NAMES = ("quarter_issc", "tall_tlp", "light_hull", "heavy_hull")


def tendon_group_pitch_stiffness(tendon: TendonParams,
                                 spacing: float = ISSC_COLUMN_SPACING) -> float:
    """Pitch stiffness ``(E A / l) (s/2)^2`` [N m/rad] of a tendon group of lever arm ``s/2``.

    Parameters
    ----------
    tendon : TendonParams
        The tendon whose axial stiffness ``E A / l`` [N/m] is used.
    spacing : float
        Column spacing ``s`` [m].
    """
    axial = tendon.youngs_modulus * tendon.steel_area / tendon.length
    return axial * (spacing / 2.0) ** 2


def _paper_config(tendon: TendonParams, hull: HullParams, depth: float,
                  numerics: dict[str, object]) -> TLPConfig:
    """``tendon`` and ``hull`` in ``depth`` [m] of sea water (1025 kg/m^3, g = 9.81 m/s^2)
    with the paper's Morison coefficients (C_D = 1, C_M = 2) and the ``numerics`` overrides
    of the :class:`~tlp_env.params.config.NumericsParams` defaults."""
    return TLPConfig(tendon=tendon, hull=hull, site=SiteParams(depth=depth, water_density=1025.0),
                     hydro=HydroParams(cd=1.0, cm=2.0),
                     numerics=NumericsParams(**numerics))  # type: ignore[arg-type]


def _issc_hull(pitch_stiffness: float) -> HullParams:
    return HullParams(
        length=67.5,
        outer_diameter=16.88,
        inner_diameter=16.2,
        mass=10.1e6,
        inertia_cm=3.19e6,
        cg_height=67.5 / 2.0,
        pontoon_volume=10.5 * 7.5 * 69.37,
        pontoon_centroid_height=10.5 / 2.0,
        pitch_stiffness=pitch_stiffness,
    )


def quarter_issc(**numerics: object) -> TLPConfig:
    """The quarter-ISSC TLP of Tables 2 and 3: a 415 m tendon in 450 m of water.

    One column (67.5 m long, 16.88 m diameter, 35 m draft) and one pontoon
    (10.5 x 7.5 x 69.37 m = 5463 m^3, centroid 5.25 m above the keel), hull mass 10.1e6 kg
    (a quarter of the ISSC hull), tendon 0.8 / 0.3464 m steel pipe, C_D = 1, C_M = 2.
    Pitch spring ``2.0e8 N/m x 43.125^2 m^2 = 3.7e11 N m/rad``. Still-water tensions: top
    34.6 MN, bottom 23.7 MN.

    Parameters
    ----------
    **numerics
        Overrides of :class:`~tlp_env.params.config.NumericsParams` fields, e.g. ``n_nodes=80``.
    """
    tendon = TendonParams(
        length=415.0, outer_diameter=0.8, inner_diameter=0.3464, density=7800.0,
        youngs_modulus=204e9,
    )
    return _paper_config(tendon, _issc_hull(tendon_group_pitch_stiffness(tendon)), 450.0,
                         numerics)


def tall_tlp(**numerics: object) -> TLPConfig:
    """The tall TLP of Tables 4 and 5: a 1415 m tendon in 1450 m of water.

    The quarter-ISSC hull on a thin-walled 0.9 / 0.84 m tendon (slightly buoyant: its
    effective weight per length is negative, so the tension grows towards the anchor).
    The paper lowered ``J_cm`` "to raise the pitch frequency to a realistic level ... well
    above the forcing frequencies"; we keep the quarter-ISSC pitch spring (3.7e11 N m/rad),
    which puts the pitch period at 0.65 s (pin free to surge), well above the wave band.

    Parameters
    ----------
    **numerics
        Overrides of :class:`~tlp_env.params.config.NumericsParams` fields.
    """
    tendon = TendonParams(
        length=1415.0, outer_diameter=0.9, inner_diameter=0.84, density=7800.0,
        youngs_modulus=204e9,
    )
    return _paper_config(tendon, quarter_issc().hull, 1450.0, numerics)


def _mass_ratio_case(ratio: float, numerics: dict[str, object]) -> TLPConfig:
    """A 470 m quarter-ISSC tendon in 505 m of water under a hull of ``ratio`` x its mass.

    The column diameter is sized so that the still-water top tension is ``0.35 M g`` plus
    twice the tendon's wet weight (a taut tendon either way); no pontoon; the centre of
    gravity at mid-hull; ``J_cm`` of a solid cylinder of the hull's size. The pitch spring
    is the larger of the tendon-group value and the one that puts the pitch period about
    the (fixed) pin at 2 s, above the wave band as in a real TLP (the heavy hull's
    tendon-group value alone would leave its pitch resonance at 6.6 s, inside the band).
    """
    rho, g, depth, length, hull_length = 1025.0, 9.81, 505.0, 470.0, 67.5
    tendon = TendonParams(
        length=length, outer_diameter=0.8, inner_diameter=0.3464, density=7800.0,
        youngs_modulus=204e9,
    )
    wet_weight = (tendon.steel_mass_per_length - rho * tendon.outer_area) * g * length
    mass = ratio * tendon.steel_mass_per_length * length
    top_tension = 0.35 * mass * g + 2.0 * wet_weight
    draft = depth - length
    area = (mass * g + top_tension) / (rho * g * draft)
    diameter = math.sqrt(4.0 * area / math.pi)
    inertia_cm = mass * (3.0 * (diameter / 2.0) ** 2 + hull_length**2) / 12.0
    added = rho * area * draft**3 / 3.0  # C_A = 1 over the draft, about the pin
    inertia_pin = inertia_cm + mass * (hull_length / 2.0) ** 2 + added
    pitch_stiffness = max(tendon_group_pitch_stiffness(tendon),
                          inertia_pin * (2.0 * math.pi / 2.0) ** 2)
    hull = HullParams(
        length=hull_length,
        outer_diameter=diameter,
        mass=mass,
        inertia_cm=inertia_cm,
        cg_height=hull_length / 2.0,
        pitch_stiffness=pitch_stiffness,
    )
    return _paper_config(tendon, hull, depth, numerics)  # the site of rho and g above


def light_hull(**numerics: object) -> TLPConfig:
    """Section 14, case 1: the hull is 100 x lighter than the tendon (470 m tendon).

    A buoy-like 15 t hull (about 7.5 m diameter column) on the 470 m quarter-ISSC tendon:
    fluid forces on the tendon should raise the surge amplitude strongly.
    """
    return _mass_ratio_case(0.01, numerics)


def heavy_hull(**numerics: object) -> TLPConfig:
    """Section 14, case 2: the hull is 100 x heavier than the tendon (470 m tendon).

    A 150 000 t hull (about 83 m diameter column) on the 470 m quarter-ISSC tendon: fluid
    forces on the tendon should barely change the surge amplitude.
    """
    return _mass_ratio_case(100.0, numerics)


def by_name(name: str, **numerics: object) -> TLPConfig:
    """The preset called ``name`` (one of :data:`NAMES`).

    Raises
    ------
    ValueError
        For an unknown name (the message lists :data:`NAMES`).
    """
    if name not in NAMES:
        raise ValueError(f"preset must be one of {list(NAMES)}, got {name!r}")
    return globals()[name](**numerics)


#: The topsides of :func:`station_keeping_platform` (representative, not one platform's data):
#: a projected side area of 1,500 m^2, a quarter of the roughly 6,000 m^2 that the deck,
#: modules and derrick of a 50,000 t four-column TLP present to the wind (the quarter-ISSC
#: hull is a quarter of the ISSC TLP); its centre 40 m above the mean water level (the
#: column's 32.5 m freeboard plus half of a 15 m module stack); shape coefficient 1.0, the
#: value DNV-RP-C205 (sec. 5) gives for deck houses and box-like modules. With the NPD gust
#: spectrum at 20 m/s it gives a gust force of about 80 kN standard deviation.
TOPSIDES = {"topsides_area": 1500.0, "topsides_height": 40.0, "topsides_cd": 1.0}


def station_keeping_platform(**numerics: object) -> TLPConfig:
    """The quarter-ISSC TLP with topsides (:data:`TOPSIDES`) for station-keeping studies.

    The paper's presets carry no topsides (their wind acts on the column only); this one
    adds a realistic deck so that gusty wind loads the hull as on a production TLP. The v0
    environment keeps the paper's :func:`quarter_issc`.

    Parameters
    ----------
    **numerics
        Overrides of :class:`~tlp_env.params.config.NumericsParams` fields.
    """
    cfg = quarter_issc(**numerics)
    return cfg.replace(**{f"hull.{k}": v for k, v in TOPSIDES.items()})
