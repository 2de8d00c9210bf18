"""The low-frequency loads in the time integration: gusty wind on the column and the
topsides, the slowly varying current, the wave drift force (issue: low-frequency loads).

The compiled kernels are compared with the numpy references of :mod:`tlp_env.sea.gusts`,
:mod:`tlp_env.sea.current_variation` and :mod:`tlp_env.sea.drift` (tolerances from the cubic
Hermite interpolation between exact evaluations, ``numerics.kinematics_tolerance``), then
the physics they must produce.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from tlp_env import SeaState, presets, simulate, static_equilibrium
from tlp_env.physics.kinematics import ramp_factor
from tlp_env.sea import WaveComponents, current_variation, dispersion, gusts, wave_components
from tlp_env.sea import drift as drift_mod

DECK = {"hull.topsides_area": 1500.0, "hull.topsides_height": 40.0, "hull.topsides_cd": 1.0}


def _ramp(res: object) -> np.ndarray:
    return np.array([ramp_factor(t, res.ramp_duration)[0] for t in res.time])


def test_wind_speed_follows_the_gust_series():
    """Response.wind_speed = U_mean(h) + r(t) u'(h, t) of the numpy reference, the band the
    hull sees (the reference height is a gust level; Hermite error
    of (omega dt)^4 / 384 with the 1e-3 kinematics tolerance: 1e-3 of the gust std)."""
    sea = SeaState(wind_speed=20.0, wind_spectrum="npd", seed=4)
    res = simulate(presets.quarter_issc().replace(**DECK), sea, 600.0, output_dt=0.5)
    h = sea.wind_reference_height
    mean = float(gusts.mean_wind_speed(sea, h))
    gust = np.asarray(gusts.wind_speed_at(sea, h, res.time, tail=False)) - mean
    expected = mean + _ramp(res) * gust
    assert np.max(np.abs(res.wind_speed - expected)) < 1e-3 * np.std(gust)
    assert abs(mean - 20.0) < 1e-9  # the 1-hour mean at the reference height


def test_steady_wind_force_on_the_topsides_is_the_drag_formula():
    """Steady wind, no waves, at rest in the static equilibrium: the wind force is the
    column's part plus 0.5 rho_air C_d A U(z_T)^2 at the topsides centre's height."""
    cfg = presets.quarter_issc().replace(**DECK)
    sea = SeaState(wind_speed=20.0)
    res = simulate(cfg, sea, 5.0)
    bare = simulate(presets.quarter_issc(), sea, 5.0)
    static = static_equilibrium(cfg, sea)
    z_t = (cfg.tendon.length - static.setdown) + (40.0 + cfg.draft) * np.cos(static.pitch) \
        - cfg.site.depth
    u_t = float(gusts.mean_wind_speed(sea, z_t))
    topsides = 0.5 * cfg.site.air_density * 1.0 * 1500.0 * (u_t * np.cos(static.pitch)) ** 2
    # the column part depends on the (slightly different) static offset only through pitch
    assert res.wind_force[0] - bare.wind_force[0] == pytest.approx(topsides, rel=2e-3)
    assert topsides == pytest.approx(0.5 * 1.225 * 1500.0 * u_t**2, rel=1e-6)
    assert res.surge[0] > bare.surge[0] + 1.0  # about F L / T = 0.5 MN x 415 m / 35 MN


def test_gusts_raise_the_low_frequency_surge():
    """NPD gusts at 20 m/s on a 1,500 m^2 deck: the surge below 0.02 Hz varies more than in
    the steady wind of the same mean (the 117 s surge mode is excited)."""
    cfg = presets.quarter_issc().replace(**DECK)
    stds = {}
    for spectrum in ("steady", "npd"):
        sea = SeaState(wind_speed=20.0, wind_spectrum=spectrum, seed=2)
        res = simulate(cfg, sea, 2400.0, output_dt=1.0)
        sos = butter(4, 0.02, fs=1.0, output="sos")
        slow = sosfiltfilt(sos, res.surge[res.time >= 300.0])
        stds[spectrum] = float(np.std(slow))
    assert stds["steady"] < 0.05 and stds["npd"] > 10.0 * stds["steady"] + 0.1


def test_current_follows_the_process_and_the_offset_follows_an_eddy_onset():
    """Response.current_surface is u_t(t) + u_w of the numpy reference; an eddy onset from
    0.5 to 1.5 m/s moves the mean offset from the static offset at 0.5 m/s to the one at
    1.5 m/s (within 3 %: the surge mode rings at its 117 s period, drag-damped)."""
    cfg = presets.quarter_issc()
    sea = SeaState(current_tidal=0.5, current_ramp_to=1.5, current_ramp_start=600.0,
                   current_ramp_duration=600.0, current_std=0.02, current_timescale=600.0,
                   seed=5)
    res = simulate(cfg, sea, 3000.0, output_dt=1.0)
    expected = np.asarray(current_variation.surface_current(sea, res.time)) + sea.current_wind
    assert np.max(np.abs(res.current_surface - expected)) < 1e-12
    # the static offsets at the window's mean current (the OU part varies it by a few %)
    windows = ((res.time > 200.0) & (res.time < 600.0), res.time > 2000.0)
    u_early, u_late = (float(np.mean(res.current_surface[w])) for w in windows)
    before = static_equilibrium(cfg, SeaState(current_tidal=u_early)).surge
    after = static_equilibrium(cfg, SeaState(current_tidal=u_late)).surge
    early, late = (float(np.mean(res.surge[w])) for w in windows)
    assert abs(u_early - 0.5) < 0.1 and abs(u_late - 1.5) < 0.1
    assert early == pytest.approx(before, rel=0.05)
    assert late == pytest.approx(after, rel=0.03)
    assert late > 3.0 * early


def test_a_ramp_past_the_run_is_refused():
    sea = SeaState(current_tidal=0.5, current_ramp_to=1.5, current_ramp_start=600.0,
                   current_ramp_duration=600.0)
    with pytest.raises(ValueError, match="current_ramp"):
        simulate(presets.quarter_issc(), sea, 900.0)


def test_static_start_uses_the_current_at_t0():
    sea = SeaState(current_tidal=1.0, current_std=0.2, current_timescale=900.0, seed=11)
    u0 = current_variation.surface_current_at_start(sea)
    assert u0 != 1.0
    res = simulate(presets.quarter_issc(), sea, 1.0)
    ref = static_equilibrium(presets.quarter_issc(), SeaState(current_tidal=u0))
    assert res.surge[0] == pytest.approx(ref.surge, rel=1e-9)


def test_mean_drift_force_in_regular_waves_is_the_coefficient_times_amplitude_squared():
    """One component: Re(S_D conj S) = D a^2 exactly, plus the constant mean of the spectrum
    above the cut-off; the kernel interpolates the rotating sums (Hermite, relative error
    < (omega dt_k)^4 / 384 = 1e-3 with the default tolerance)."""
    cfg = presets.quarter_issc().replace(**{"hydro.wave_drift": True})
    sea = SeaState(hs=4.0, tp=8.0, n_components=1, seed=1)
    res = simulate(cfg, sea, 300.0)
    comps = wave_components(sea, cfg.site.depth)
    table = drift_mod.drift_table(cfg)
    tail = drift_mod.spectral_tail_drift_force(sea, table, cfg.site.gravity)
    expected = float(table(comps.omega)[0] * comps.amplitude[0] ** 2) + tail
    f = res.drift_force[res.time >= 60.0]
    assert expected > 1e4 and 0.0 < tail < 0.1 * expected
    assert np.max(np.abs(f - expected)) < 2e-3 * expected


def test_slowly_varying_drift_force_matches_newman_reference():
    cfg = presets.quarter_issc().replace(**{"hydro.wave_drift": True})
    sea = SeaState(hs=9.0, seed=3)
    res = simulate(cfg, sea, 600.0, output_dt=0.5)
    comps = wave_components(sea, cfg.site.depth)
    coefficients = drift_mod.component_drift_coefficients(comps, drift_mod.drift_table(cfg),
                                                          sea)
    assert coefficients.tail > 5e3  # the waves above the cut-off: 7.4 kN of 34.9
    y_hull = res.tendon[0, -1]  # the tables hold the phase at the static hull position
    ref = drift_mod.drift_force(comps, coefficients, res.time, y=y_hull) * _ramp(res) ** 2
    steady = res.time >= 60.0
    scale = np.std(ref[steady])
    assert np.max(np.abs(res.drift_force[steady] - ref[steady])) < 0.02 * scale
    assert np.mean(ref[steady]) > 0.0  # along the waves


def test_drift_off_by_default_and_no_load_without_waves():
    res = simulate(presets.quarter_issc(), SeaState(hs=9.0, seed=1), 100.0)
    assert np.all(res.drift_force == 0.0)
    calm = simulate(presets.quarter_issc().replace(**{"hydro.wave_drift": True}),
                    SeaState(current_tidal=1.0), 10.0)
    assert np.all(calm.drift_force == 0.0)


def test_loads_are_reproducible_and_gusts_independent_of_wave_components():
    cfg = presets.quarter_issc().replace(**DECK)
    sea = SeaState(hs=6.0, wind_speed=15.0, wind_spectrum="api", current_std=0.05, seed=9)
    a = simulate(cfg, sea, 200.0)
    b = simulate(cfg, sea, 200.0)
    assert all(np.array_equal(a.series[k], b.series[k]) for k in a.series)
    c = simulate(cfg, sea.replace(n_components=50), 200.0)
    assert np.array_equal(a.wind_speed, c.wind_speed)
    assert np.array_equal(a.current_surface, c.current_surface)


def test_a_recording_with_the_new_loads_re_simulates_identically(tmp_path):
    """The new sea-state and hull fields travel in the recording's metadata (exact
    re-simulation); the new telemetry fields are recorded."""
    gym = pytest.importorskip("gymnasium")
    pytest.importorskip("mcap")
    import tlp_env  # noqa: F401 - registers the ids
    from logging_tools import McapRecorder, read_recording, resimulate

    cfg = presets.station_keeping_platform().replace(**{"hydro.wave_drift": True})
    env = McapRecorder(gym.make("tlp_env/StationKeeping-v0", config=cfg,
                                episode_seconds=120.0), tmp_path)
    sea = SeaState(hs=6.0, wind_speed=18.0, wind_spectrum="npd", current_tidal=0.8,
                   current_std=0.05, current_timescale=300.0, current_ramp_to=1.2,
                   current_ramp_start=20.0, current_ramp_duration=60.0, seed=2)
    env.reset(seed=1, options={"sea_state": sea.to_dict()})
    rng = np.random.default_rng(0)
    while True:
        *_, terminated, truncated, _ = env.step(rng.uniform(-1, 1, (1,)).astype(np.float32))
        if terminated or truncated:
            break
    env.close()
    rec = read_recording(env.paths[0])
    for name in ("wind_speed", "wind_force", "current_surface", "drift_force"):
        assert np.std(rec.telemetry[name]) > 0.0, name
    report = resimulate(env.paths[0])
    assert report.identical and report.steps == 120, report.summary()


def test_second_order_mean_force_is_counted_once():
    """Regular H 8 m T 9 s, no current, no hull drag, drift on (kinematics at the static
    position, the BEM table's assumption): the mean force the drift adds, from the mean
    surge shift times the taut-string surge stiffness ``k = w_e / ln(P_top / P_bottom)``
    (``1 / int dx / P(x)`` with the tension falling linearly by the wet weight; 69.4 kN/m
    against ``P_top / l`` = 83.4 kN/m), is the BEM ``D a^2`` within 10 % (issue 19; measured
    +0.3 %). Morison at the instantaneous position would add 37 kN of the same
    motion-induced mean force (+59 %), so that combination is refused."""
    import math

    from benchmarks._moordyn_reference import harmonic_fit

    cfg = presets.quarter_issc().replace(**{"hydro.cd_hull": 0.0, "numerics.ramp_duration": 0.0,
                                            "hydro.pontoon_added_mass": False})
    omega, amplitude, depth = 2.0 * math.pi / 9.0, 4.0, cfg.site.depth
    comps = WaveComponents(
        omega=np.array([omega]), k=np.array([float(dispersion(omega, depth))]),
        amplitude=np.array([amplitude]), phase=np.array([0.3]), depth=depth)
    # the regular wave stands for the sea's components; a cut-off at 10 omega_p leaves no
    # spectral tail (0.05 N) to add
    sea = SeaState(hs=2.0 * amplitude, cutoff=10.0 * SeaState(hs=8.0).peak_frequency)
    means = {}
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr("tlp_env.model.build.wave_components", lambda s, d, g: comps)
        for on in (False, True):
            res = simulate(cfg.replace(**{"hydro.wave_drift": on}), sea, 600.0)
            means[on] = harmonic_fit(res.time, res.surge, omega, 360.0, 360.0 + 26 * 9.0)[0]
    p_top, p_bottom = cfg.tension_top_still, cfg.tension_bottom_still
    stiffness = (p_top - p_bottom) / cfg.tendon.length / math.log(p_top / p_bottom)
    expected = float(drift_mod.drift_table(cfg)(omega)) * amplitude**2
    assert stiffness * (means[True] - means[False]) == pytest.approx(expected, rel=0.10)
    with pytest.raises(ValueError, match="counts the motion-induced mean wave force twice"):
        cfg.replace(**{"hydro.wave_drift": True, "numerics.kinematics_at": "instantaneous"})
