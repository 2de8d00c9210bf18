"""Parameters: validation (every error names the field and the range), dotted-path copies,
JSON round trips, presets."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from tlp_env import (
    HullParams,
    HydroParams,
    NumericsParams,
    SiteParams,
    TendonParams,
    TLPConfig,
    presets,
)


@pytest.mark.parametrize(
    ("path", "value", "match"),
    [
        ("tendon.length", 0.0, r"tendon\.length must be > 0"),
        ("tendon.length", -5.0, r"tendon\.length must be > 0"),
        ("tendon.outer_diameter", 0.0, r"tendon\.outer_diameter must be > 0"),
        ("tendon.inner_diameter", -0.1, r"tendon\.inner_diameter must be >= 0"),
        ("tendon.inner_diameter", 0.8, r"tendon\.inner_diameter must be < tendon\.outer_diameter"),
        ("tendon.inner_diameter", 0.9, r"tendon\.inner_diameter must be < tendon\.outer_diameter"),
        ("tendon.density", 0.0, r"tendon\.density must be > 0"),
        ("tendon.youngs_modulus", -1.0, r"tendon\.youngs_modulus must be > 0"),
        ("tendon.length", float("nan"), r"tendon\.length must be finite"),
        ("tendon.length", "415", r"tendon\.length must be a real number"),
        ("hull.length", 0.0, r"hull\.length must be > 0"),
        ("hull.outer_diameter", -1.0, r"hull\.outer_diameter must be > 0"),
        ("hull.inner_diameter", 17.0, r"hull\.inner_diameter must be < hull\.outer_diameter"),
        ("hull.mass", 0.0, r"hull\.mass must be > 0"),
        ("hull.inertia_cm", 0.0, r"hull\.inertia_cm must be > 0"),
        ("hull.cg_height", -1.0, r"hull\.cg_height must be >= 0"),
        ("hull.cg_height", 70.0, r"hull\.cg_height must be in \[0, hull\.length"),
        ("hull.pontoon_volume", -1.0, r"hull\.pontoon_volume must be >= 0"),
        ("hull.pitch_stiffness", -1.0, r"hull\.pitch_stiffness must be >= 0"),
        ("site.depth", 0.0, r"site\.depth must be > 0"),
        ("site.water_density", 0.0, r"site\.water_density must be > 0"),
        ("site.gravity", -9.81, r"site\.gravity must be > 0"),
        ("hydro.cd", -0.1, r"hydro\.cd must be >= 0"),
        ("hydro.cm", 0.5, r"hydro\.cm must be >= 1 while hydro\.ca is None"),
        ("hydro.ca", -0.5, r"hydro\.ca must be >= 0"),
        ("hydro.vertical_wave_force", "exact", r"hydro\.vertical_wave_force must be one of"),
        ("numerics.n_nodes", 2, r"numerics\.n_nodes must be in \[3, 2000\]"),
        ("numerics.n_nodes", 50.0, r"numerics\.n_nodes must be an integer"),
        ("numerics.cfl", 1.5, r"numerics\.cfl must be in \(0, 0\.95\]"),
        ("numerics.dt", 0.0, r"numerics\.dt must be > 0"),
        ("numerics.ramp_duration", -1.0, r"numerics\.ramp_duration must be >= 0"),
        ("numerics.kinematics_tolerance", 0.5, r"numerics\.kinematics_tolerance"),
    ],
)
def test_field_validation_names_field_and_range(issc, path, value, match):
    with pytest.raises(ValueError, match=match):
        issc.replace(**{path: value})


def test_tendon_longer_than_depth_keel_out_of_water(issc):
    with pytest.raises(ValueError, match=r"tendon\.length must be < site\.depth"):
        issc.replace(**{"tendon.length": 460.0})
    with pytest.raises(ValueError, match=r"tendon\.length must be < site\.depth"):
        issc.replace(**{"site.depth": 415.0})


def test_deck_under_water(issc):
    with pytest.raises(ValueError, match=r"hull\.length must be > site\.depth - tendon\.length"):
        issc.replace(**{"hull.length": 30.0, "hull.cg_height": 15.0})


def test_slack_tendon_refused(issc):
    with pytest.raises(ValueError, match="bottom tension"):
        issc.replace(**{"hull.mass": 13.0e6})


def test_unstable_pitch_refused(issc):
    """docs/model.md erratum 1: without the pitch spring the single column is unstable."""
    with pytest.raises(ValueError, match="pitch restoring"):
        issc.replace(**{"hull.pitch_stiffness": 0.0})


def test_pontoon_must_be_submerged(issc):
    with pytest.raises(ValueError, match=r"hull\.pontoon_centroid_height"):
        issc.replace(**{"hull.pontoon_centroid_height": 40.0})


def test_unknown_paths_are_named(issc):
    with pytest.raises(ValueError, match=r"'hydro\.cdd'"):
        issc.replace(**{"hydro.cdd": 1.0})
    with pytest.raises(ValueError, match=r"'hul\.mass'"):
        issc.replace(**{"hul.mass": 1.0})
    with pytest.raises(ValueError, match="unknown TLPConfig path"):
        issc.get("tendon.colour")


def test_replace_returns_validated_copy(issc):
    cfg = issc.replace(**{"hydro.cd": 1.5, "hull.mass": 9e6})
    assert cfg.hydro.cd == 1.5 and cfg.hull.mass == 9e6
    assert issc.hydro.cd == 1.0 and issc.hull.mass == 10.1e6
    assert cfg.get("hydro.cd") == 1.5
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.hydro.cd = 2.0  # type: ignore[misc]


def test_keyword_only():
    with pytest.raises(TypeError):
        SiteParams(450.0)  # type: ignore[misc]


def test_json_round_trip(issc):
    for cfg in (issc, presets.tall_tlp(), presets.light_hull(), presets.heavy_hull(),
                issc.replace(**{"hydro.ca": 1.0, "hydro.cm": 0.6, "numerics.dt": 0.02})):
        text = json.dumps(cfg.to_dict())
        back = TLPConfig.from_dict(json.loads(text))
        assert back == cfg
        assert TLPConfig.from_json(cfg.to_json()) == cfg


def test_from_dict_errors(issc):
    d = issc.to_dict()
    d["hydro"]["colour"] = "red"
    with pytest.raises(ValueError, match=r"hydro\.colour"):
        TLPConfig.from_dict(d)
    with pytest.raises(ValueError, match="group"):
        TLPConfig.from_dict({"tendon": {}, "planet": {}})


def test_member_overrides(issc):
    cfg = issc.replace(**{"hydro.cd_tendon": 1.2, "hydro.cm_hull": 1.5})
    assert cfg.hydro.tendon_cd == 1.2 and cfg.hydro.hull_cd == 1.0
    assert cfg.hydro.hull_cm == 1.5 and cfg.hydro.tendon_cm == 2.0
    assert cfg.hydro.hull_ca == 0.5 and cfg.hydro.tendon_ca == 1.0
    assert issc.replace(**{"hydro.ca": 0.8}).hydro.tendon_ca == 0.8


def test_quarter_issc_reference_numbers(issc):
    """Tables 2-3 and docs/model.md's arithmetic (3 significant figures)."""
    assert issc.tendon.length == 415.0 and issc.site.depth == 450.0
    assert issc.draft == 35.0
    assert math.isclose(issc.buoyancy_still / 1e6, 133.7, abs_tol=0.05)
    assert math.isclose(issc.hull.mass * issc.site.gravity / 1e6, 99.1, abs_tol=0.05)
    assert math.isclose(issc.tension_top_still / 1e6, 34.6, abs_tol=0.05)
    assert math.isclose(issc.tension_bottom_still / 1e6, 23.7, abs_tol=0.05)
    assert math.isclose(issc.tendon.bending_stiffness, 3.96e9, rel_tol=2e-3)
    ea_l = issc.tendon.youngs_modulus * issc.tendon.steel_area / issc.tendon.length
    assert math.isclose(ea_l, 2.0e8, rel_tol=5e-3)
    assert math.isclose(issc.hull.pitch_stiffness, 3.7e11, rel_tol=1e-2)


@pytest.mark.parametrize("name", ["quarter_issc", "tall_tlp", "light_hull", "heavy_hull"])
def test_presets_are_pitch_stable_and_taut(name):
    cfg = getattr(presets, name)()
    assert cfg.pitch_restoring > 0.0
    assert cfg.tension_bottom_still > 0.0 and cfg.tension_top_still > 0.0
    assert 0.0 < cfg.draft < cfg.hull.length


def test_presets_accept_numerics_overrides():
    cfg = presets.quarter_issc(n_nodes=80, ramp_duration=30.0)
    assert cfg.numerics.n_nodes == 80 and cfg.numerics.ramp_duration == 30.0


def test_groups_must_have_the_right_type(issc):
    with pytest.raises(ValueError, match=r"TLPConfig\.hydro must be a HydroParams"):
        TLPConfig(tendon=issc.tendon, hull=issc.hull, site=issc.site,
                  hydro=NumericsParams())  # type: ignore[arg-type]
    assert isinstance(issc.hull, HullParams) and isinstance(issc.tendon, TendonParams)
    assert isinstance(HydroParams(), HydroParams)


@pytest.mark.parametrize(
    ("path", "value", "match"),
    [
        ("numerics.hull_level_span", "keel", r"numerics\.hull_level_span must be one of "
                                             r"\['wetted', 'legacy'\]"),
        ("numerics.kinematics_at", "moving", r"numerics\.kinematics_at must be one of "
                                             r"\['static', 'instantaneous'\]"),
        ("numerics.kinematics_at", None, r"numerics\.kinematics_at must be one of"),
    ],
)
def test_numerics_options_are_checked(issc, path, value, match):
    with pytest.raises(ValueError, match=match):
        issc.replace(**{path: value})


def test_numerics_option_defaults_and_round_trip(issc):
    from tlp_env.params.config import NumericsParams

    assert NumericsParams().hull_level_span == "wetted"  # the default for new studies
    assert issc.numerics.hull_level_span == "wetted"  # the presets too (issue 19)
    assert issc.numerics.kinematics_at == "static"
    cfg = issc.replace(**{"numerics.hull_level_span": "legacy",
                          "numerics.kinematics_at": "instantaneous"})
    assert TLPConfig.from_json(cfg.to_json()) == cfg
