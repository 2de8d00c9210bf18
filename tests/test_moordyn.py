"""Cross-validation of ``tlp_env`` against MoorDyn, an independent lumped-mass time-domain code.

The MoorDyn model (``benchmarks/_moordyn_reference.py``) is built from plain floats: the tendon
is an extensible MoorDyn line with bending stiffness (20 segments), the hull a free MoorDyn
body with pitch frozen, a surface-piercing rod for the column (MoorDyn computes its buoyancy,
added mass and current drag on the instantaneous wetted length) and a point for the pontoon.

Tolerances (observed differences in brackets, 20 segments, see the module docstring):

* Static surge, 0.3 % [-0.008 % at 1 m/s tidal, +0.076 % at 2 m/s uniform]. Known modelling
  differences: MoorDyn's tendon drag is normal to the axis, and its vertical component
  (36 kN down at 2 m/s, which ``tlp_env`` neglects, docs/model.md) adds +0.07 % (a taut-string
  run with that load added to the weight gives +0.067 %); the tendon's stretch changes it by
  0.01-0.02 % (MoorDyn with 10 x EA); 20 -> 50 segments by < 0.005 %; the 100-row current
  table (vs 400) by 0.002 %; the relaxation stops at a 1e-4 m surge range. 0.3 % is about
  4 x the largest of these and still catches a 1 % error
  (e.g. hull drag on the fixed 35 m draft instead of the wetted length: about 1.3 % at 2 m/s).
* Set-down, 0.6 % [-0.025 %, +0.157 %] on the geometric set-down (stretched arc length minus
  projected height, the inextensible model's ``l - L``): it scales as the square of the
  surge, so twice the surge tolerance. The keel itself drops less, by the extra stretch
  (6.8 mm at 2 m/s, about 1 % of the set-down), which is checked as an identity.
* Top tension, 0.15 % [-0.003 %, -0.039 %]: the extra stretch raises the keel and so lowers
  the buoyancy by ``rho g A_wp`` x 6.8 mm = 15 kN (0.04 %) at 2 m/s; 10 x EA brings the
  difference to 0.002 %.
* Surge period, 0.1 % [-0.004 %]: five periods of a 620 s free decay sampled at 0.25 s
  (crossing-time error < 1 ms), discretisation (20 vs 50 segments: < 0.001 %), frozen pitch
  against the 3.7e11 N m/rad spring (a coupling of order (T_pitch/T_surge)^2 ~ 1e-4).
  0.1 % still catches a missing tendon added mass (about 0.15 %).
* Regular waves (H 5 m, T 12 s, +-1 m/s tidal current, pontoon inertia off in both: MoorDyn's
  points carry no wave inertia; 600 s from the current's straight-tendon estimate, waves on
  from t = 0 in both, harmonic fit over 20 wave periods from 360 s, when the start-up
  transient has decayed: the 1500-s fit agrees to 1e-3 m): wave-frequency surge amplitude
  0.5 % [0.25-0.3 %], phase 0.05 rad [static 0.027-0.035, instantaneous 0.015 rad]. Mean
  surge: with the kinematics at the static position tlp-env lies 0.22 / 0.20 m below
  MoorDyn (which evaluates them at the instantaneous node positions), with
  ``numerics.kinematics_at = "instantaneous"`` 0.031 / 0.011 m: the test asks for < 0.06 m
  and for the gap to shrink at least threefold (a first version that evaluated the two ends
  of each kinematics interval at two different positions, with the local time derivatives
  as Hermite slopes, moved the mean 0.05 m the wrong way: measured).

The module takes about 2 minutes on this machine (2 cores, shared; MoorDyn's wave
kinematics at 0.05 s dominate).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("moordyn")

import tlp_env
from benchmarks._moordyn_reference import (
    MoorDynTLP,
    harmonic_fit,
    moordyn_kwargs,
    regular_wave_response,
    static_offset,
    still_keel_height,
    surge_decay,
    zero_crossing_period,
)
from tlp_env import SeaState, TLPConfig, presets, waves

pytestmark = pytest.mark.slow

SURGE_TOL = 3e-3
SETDOWN_TOL = 6e-3
TENSION_TOL = 1.5e-3
PERIOD_TOL = 1e-3

CASES = {
    "tidal_1ms": (1.0, "power"),
    "uniform_2ms": (2.0, "uniform"),
}


def moordyn_model(cfg: TLPConfig, **numerics) -> MoorDynTLP:
    """The MoorDyn description of ``cfg`` (plain floats only)."""
    return MoorDynTLP(**moordyn_kwargs(cfg), **numerics)


def rel(a: float, b: float) -> float:
    return (a - b) / b


@pytest.fixture(scope="module")
def issc_cfg() -> TLPConfig:
    cfg = presets.quarter_issc()
    assert cfg.hydro.pontoon_added_mass  # the MoorDyn pontoon point carries C_A rho V_P
    assert not cfg.tendon.flooded
    return cfg


@pytest.fixture(scope="module")
def statics(issc_cfg):
    model = moordyn_model(issc_cfg)
    still = still_keel_height(model)
    out = {}
    for name, (u, profile) in CASES.items():
        md = static_offset(model, u, profile, still_keel_z=still)
        tl = tlp_env.static_equilibrium(
            issc_cfg, SeaState(current_tidal=u, current_profile=profile))
        out[name] = (md, tl)
    return still, out


def test_still_water_draft(issc_cfg, statics):
    # the unstretched length is shortened by the still-water elongation (0.145 m), so the
    # stretched tendon puts the keel at the inextensible model's draft
    still, _ = statics
    assert still == pytest.approx(-issc_cfg.draft, abs=1e-4)


@pytest.mark.parametrize("case", list(CASES))
def test_static_offset(statics, case):
    md, tl = statics[1][case]
    assert md["converged"]
    assert abs(rel(md["surge"], tl.surge)) < SURGE_TOL, (md["surge"], tl.surge)
    assert abs(rel(md["setdown_geometric"], tl.setdown)) < SETDOWN_TOL, (
        md["setdown_geometric"], tl.setdown)
    assert abs(rel(md["tension_top"], tl.tension_top)) < TENSION_TOL, (
        md["tension_top"], tl.tension_top)
    # the keel drops by the geometric set-down less the extra stretch
    assert md["setdown_keel"] == pytest.approx(
        md["setdown_geometric"] - md["stretch_increase"], abs=1e-4)
    # pitch stays frozen (it stands for tlp_env's stiff pitch spring)
    assert md["pitch"] < 1e-5


@pytest.mark.parametrize("case", list(CASES))
def test_moordyn_hull_drag_is_the_wetted_column_integral(statics, case):
    # MoorDyn's surface-piercing rod gives 0.5 rho C_D D_H int u_c^2 dz over the wetted
    # length: no external force is needed for the hull's current drag
    md, _ = statics[1][case]
    assert md["hull_drag"] == pytest.approx(md["hull_drag_formula"], rel=1e-4)
    assert md["tension_top_horizontal"] == pytest.approx(md["hull_drag"], rel=1e-4)


def test_surge_period_without_drag(issc_cfg):
    cfg = issc_cfg.replace(**{"hydro.cd": 0.0})
    tl = tlp_env.simulate(cfg, SeaState(), 620.0, start="rest", initial_surge=1.0)
    t_tl, n_tl = zero_crossing_period(tl.time, tl.surge)
    md = surge_decay(moordyn_model(cfg), 1.0, 620.0)
    t_md, n_md = zero_crossing_period(md["time"], md["surge"])
    assert n_tl >= 4 and n_md >= 4
    assert abs(rel(t_md, t_tl)) < PERIOD_TOL, (t_md, t_tl)
    assert md["max_pitch"] < 1e-6


# ------------------------------------------------------------------ regular waves
WAVE_H, WAVE_T, WAVE_EPS = 5.0, 12.0, 0.3
WAVE_DURATION, WAVE_FIT_START = 600.0, 360.0


@pytest.fixture(scope="module")
def regular_waves(issc_cfg):
    """MoorDyn and tlp-env (kinematics at the static and at the instantaneous position) in
    the same regular wave, +-1 m/s: harmonic fits ``(mean, amplitude, phase)`` of the surge."""
    omega = 2.0 * math.pi / WAVE_T
    cfg = issc_cfg.replace(**{"hydro.pontoon_added_mass": False, "numerics.ramp_duration": 0.0})
    k = float(waves.dispersion(omega, cfg.site.depth, cfg.site.gravity))
    comps = waves.WaveComponents(
        omega=np.array([omega]), k=np.array([k]), amplitude=np.array([WAVE_H / 2.0]),
        phase=np.array([WAVE_EPS]), depth=cfg.site.depth, g=cfg.site.gravity)
    t_end = WAVE_FIT_START + WAVE_T * math.floor((WAVE_DURATION - WAVE_FIT_START) / WAVE_T)
    out = {}
    for current in (1.0, -1.0):
        md = regular_wave_response(
            moordyn_model(cfg, wave_amplitude=WAVE_H / 2.0, wave_omega=omega,
                          wave_phase=WAVE_EPS, pontoon_ca=0.0), current, WAVE_DURATION)
        fits = {"moordyn": harmonic_fit(md["time"], md["surge"], omega, WAVE_FIT_START, t_end),
                "eta": harmonic_fit(md["time"], md["eta"], omega, WAVE_FIT_START, t_end)}
        with pytest.MonkeyPatch.context() as mp:  # one regular component instead of a spectrum
            mp.setattr(waves, "wave_components", lambda sea, depth, g: comps)
            for where in ("static", "instantaneous"):
                res = tlp_env.simulate(cfg.replace(**{"numerics.kinematics_at": where}),
                                       SeaState(hs=WAVE_H, current_tidal=current),
                                       WAVE_DURATION)
                fits[where] = harmonic_fit(res.time, res.surge, omega, WAVE_FIT_START, t_end)
        out[current] = fits
    return out


@pytest.mark.parametrize("current", [1.0, -1.0])
def test_regular_wave_amplitude_and_phase(regular_waves, current):
    fits = regular_waves[current]
    # the same wave: MoorDyn's elevation at x = 0 is tlp-env's a cos(eps - omega t)
    assert fits["eta"][1] == pytest.approx(WAVE_H / 2.0, rel=1e-9)
    assert fits["eta"][2] == pytest.approx(WAVE_EPS, abs=1e-6)
    _, amp_md, ph_md = fits["moordyn"]
    for where in ("static", "instantaneous"):
        _, amp, ph = fits[where]
        assert abs(rel(amp, amp_md)) < 5e-3, (where, amp, amp_md)
        assert abs(ph - ph_md) < 0.05, (where, ph, ph_md)


@pytest.mark.parametrize("current", [1.0, -1.0])
def test_instantaneous_kinematics_match_moordyn_mean_offset(regular_waves, current):
    fits = regular_waves[current]
    mean_md = fits["moordyn"][0]
    gap_static = fits["static"][0] - mean_md
    gap_inst = fits["instantaneous"][0] - mean_md
    assert 0.1 < -gap_static < 0.3, gap_static  # the known gap (wave drift at the hull)
    assert abs(gap_inst) < 0.06, gap_inst
    assert abs(gap_inst) < abs(gap_static) / 3.0, (gap_inst, gap_static)
