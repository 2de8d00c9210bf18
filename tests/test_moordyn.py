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
* Regular waves (H 5 m T 12 s +-1 m/s at 20 MoorDyn segments, H 8 m T 9 s +1 m/s at 40;
  1/7-power tidal current, pontoon inertia off in both: MoorDyn's points carry no wave
  inertia; 600 s from the current's straight-tendon estimate, waves on from t = 0 in both,
  harmonic fit over the whole wave periods from 360 s, when the start-up transient has
  decayed): wave-frequency surge amplitude 0.5 % [0.25-0.3 %] in H 5 m, 2.5 % [1.8 %] in
  H 8 m; phase 0.05 rad [0.004-0.035 rad]. Mean surge: with the kinematics at the static
  position tlp-env lies 0.2-0.9 m below MoorDyn (which evaluates them at the instantaneous
  node positions); with ``numerics.kinematics_at = "instantaneous"`` within 0.05 m
  [-0.027 / -0.013 m in H 5 m, +0.011 m in H 8 m]. (Two earlier versions were off: ends of
  each kinematics interval at two positions with the local time derivatives as Hermite
  slopes, 0.05 m the wrong way; one position held over the interval and evaluated half a
  step ahead, +0.07 m in H 8 m at the default tolerance and +0.19 m at 1e-7.) Mean top
  tension within 1.5 % [instantaneous +0.11 MN in H 5 m, +0.43 MN (1.2 %) in H 8 m; static
  0.00 MN].

The module takes about 3-4 minutes on this machine (2 cores, shared; MoorDyn's wave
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
from tlp_env import SeaState, TLPConfig, presets
from tlp_env.sea import WaveComponents, dispersion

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
WAVE_EPS = 0.3
WAVE_DURATION, WAVE_FIT_START = 600.0, 360.0
#: (height [m], period [s], tidal current [m/s], MoorDyn tendon segments)
WAVE_CASES = {
    "H5_T12_+1": (5.0, 12.0, 1.0, 20),
    "H5_T12_-1": (5.0, 12.0, -1.0, 20),
    "H8_T9_+1": (8.0, 9.0, 1.0, 40),
}


def _regular_wave_fits(cfg, height, period, current, segments):
    """MoorDyn and tlp-env (kinematics at the static and at the instantaneous position) in
    one regular wave: harmonic fits ``(mean, amplitude, phase)`` of the surge and the mean top
    tension over the fit window."""
    omega = 2.0 * math.pi / period
    k = float(dispersion(omega, cfg.site.depth, cfg.site.gravity))
    comps = WaveComponents(
        omega=np.array([omega]), k=np.array([k]), amplitude=np.array([height / 2.0]),
        phase=np.array([WAVE_EPS]), depth=cfg.site.depth, g=cfg.site.gravity)
    t_end = WAVE_FIT_START + period * math.floor((WAVE_DURATION - WAVE_FIT_START) / period)
    window = (WAVE_FIT_START, t_end)
    md = regular_wave_response(
        moordyn_model(cfg, n_segments=segments, wave_amplitude=height / 2.0, wave_omega=omega,
                      wave_phase=WAVE_EPS, pontoon_ca=0.0), current, WAVE_DURATION)

    def tension(t, f):
        return float(np.mean(f[(t >= window[0]) & (t < window[1])]))

    fits = {"moordyn": harmonic_fit(md["time"], md["surge"], omega, *window),
            "eta": harmonic_fit(md["time"], md["eta"], omega, *window),
            "tension_moordyn": tension(md["time"], md["tension_top"])}
    with pytest.MonkeyPatch.context() as mp:  # one regular component instead of a spectrum
        mp.setattr("tlp_env.model.build.wave_components", lambda sea, depth, g: comps)
        for where in ("static", "instantaneous"):
            res = tlp_env.simulate(cfg.replace(**{"numerics.kinematics_at": where}),
                                   SeaState(hs=height, current_tidal=current),
                                   WAVE_DURATION)
            fits[where] = harmonic_fit(res.time, res.surge, omega, *window)
            fits["tension_" + where] = tension(res.time, res.tension_top)
    return fits


@pytest.fixture(scope="module")
def regular_waves(issc_cfg):
    """The regular-wave cases of :data:`WAVE_CASES` (pontoon inertia off in both codes, no
    wave ramp: MoorDyn has none)."""
    cfg = issc_cfg.replace(**{"hydro.pontoon_added_mass": False, "numerics.ramp_duration": 0.0})
    return {name: _regular_wave_fits(cfg, *case) for name, case in WAVE_CASES.items()}


@pytest.mark.parametrize("case", list(WAVE_CASES))
def test_regular_wave_amplitude_and_phase(regular_waves, case):
    fits = regular_waves[case]
    height = WAVE_CASES[case][0]
    # the same wave: MoorDyn's elevation at x = 0 is tlp-env's a cos(eps - omega t)
    assert fits["eta"][1] == pytest.approx(height / 2.0, rel=1e-9)
    assert fits["eta"][2] == pytest.approx(WAVE_EPS, abs=1e-6)
    _, amp_md, ph_md = fits["moordyn"]
    for where in ("static", "instantaneous"):
        _, amp, ph = fits[where]
        # H 8 m T 9 s: the amplitude 1.8 % above MoorDyn's (both kinematics; 20 vs 40
        # segments change MoorDyn's by 0.01 %), H 5 m T 12 s 0.25-0.3 %
        tol = 2.5e-2 if height > 6.0 else 5e-3
        assert abs(rel(amp, amp_md)) < tol, (where, amp, amp_md)
        # the static position's phase lags by k dy: H 8 m T 9 s, 3 m of wave-induced mean
        # offset beyond the current's static one, 0.15 rad (instantaneous: 0.004 rad)
        ph_tol = 0.2 if (where == "static" and height > 6.0) else 0.05
        assert abs(ph - ph_md) < ph_tol, (where, ph, ph_md)


@pytest.mark.parametrize("case", list(WAVE_CASES))
def test_instantaneous_kinematics_match_moordyn_mean_offset(regular_waves, case):
    """Mean surge within 0.05 m of MoorDyn's with the kinematics at the instantaneous hull
    position (measured -0.027 / -0.013 m in H 5 m T 12 s +-1 m/s, +0.011 m in H 8 m T 9 s
    +1 m/s against MoorDyn at 40 segments, whose mean moves 0.017 m from 20 segments);
    at the static position tlp-env lies 0.2-0.9 m below MoorDyn."""
    fits = regular_waves[case]
    mean_md = fits["moordyn"][0]
    gap_static = fits["static"][0] - mean_md
    gap_inst = fits["instantaneous"][0] - mean_md
    assert 0.1 < -gap_static < 1.0, gap_static  # the known gap (wave drift at the hull)
    assert abs(gap_inst) < 0.05, gap_inst
    assert abs(gap_inst) < abs(gap_static) / 3.0, (gap_inst, gap_static)


@pytest.mark.parametrize("case", list(WAVE_CASES))
def test_regular_wave_mean_top_tension(regular_waves, case):
    """Mean top tension above MoorDyn's by 0.11-0.12 MN in H 5 m T 12 s and 0.43 MN in
    H 8 m T 9 s with instantaneous kinematics (1.2 %; static: 0.00 / 0.00 MN): the
    instantaneous wetted length and buoyancy at the moving hull (docs/model.md). The
    tolerance 1.5 % is 1.25 x the largest; a sign error in the buoyancy is 10 %."""
    fits = regular_waves[case]
    for where in ("static", "instantaneous"):
        assert abs(rel(fits["tension_" + where], fits["tension_moordyn"])) < 1.5e-2, (
            where, fits["tension_" + where], fits["tension_moordyn"])
