"""Shared fixtures: configurations and adapters from TLPConfig to the independent
references (which take plain floats and never import tlp_env)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tlp_env import TLPConfig, presets


def taut_string_kwargs(cfg: TLPConfig) -> dict:
    """Keyword arguments of ``tests.reference.taut_string.static_offset`` for ``cfg``."""
    td, h, hy = cfg.tendon, cfg.hull, cfg.hydro
    return dict(
        length=td.length, outer_diameter=td.outer_diameter, inner_diameter=td.inner_diameter,
        steel_density=td.density, depth=cfg.site.depth, hull_diameter=h.outer_diameter,
        hull_length=h.length, hull_mass=h.mass, pontoon_volume=h.pontoon_volume,
        cd_tendon=hy.tendon_cd, cd_hull=hy.hull_cd, cd_wind=hy.cd_wind,
        rho=cfg.site.water_density, rho_air=cfg.site.air_density, g=cfg.site.gravity,
    )


def coupled_modes_kwargs(cfg: TLPConfig) -> dict:
    """Keyword arguments of ``tests.reference.coupled_modes.coupled_frequencies``."""
    td, h, hy = cfg.tendon, cfg.hull, cfg.hydro
    return dict(
        length=td.length, outer_diameter=td.outer_diameter, inner_diameter=td.inner_diameter,
        steel_density=td.density, youngs_modulus=td.youngs_modulus, depth=cfg.site.depth,
        hull_mass=h.mass, inertia_cm=h.inertia_cm, cg_height=h.cg_height,
        hull_diameter=h.outer_diameter, pontoon_volume=h.pontoon_volume,
        pontoon_centroid_height=h.pontoon_centroid_height, pitch_stiffness=h.pitch_stiffness,
        cm_tendon=hy.tendon_cm, cm_hull=hy.hull_cm, pontoon_added_mass=hy.pontoon_added_mass,
        rho=cfg.site.water_density, g=cfg.site.gravity,
    )


@pytest.fixture(scope="session")
def issc() -> TLPConfig:
    return presets.quarter_issc()


@pytest.fixture(scope="session")
def tall() -> TLPConfig:
    return presets.tall_tlp()
