"""Validation of the physics core against independent references.

References (``tests/reference``) are computed without ``tlp_env``: a taut-string shooting
solution of the static offset, a Chebyshev-collocation eigen-solution of the continuous
coupled tendon-hull equations, and the exact Bessel solution of a string with linearly
varying tension. Tolerances are stated where they are used.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import coupled_modes_kwargs, taut_string_kwargs

import tlp_env
from logging_tools.resimulation import REPRODUCE_RTOL
from tests.reference.coupled_modes import beam_string_hull_frequencies, coupled_frequencies
from tests.reference.string_modes import bessel_frequencies
from tests.reference.taut_string import static_offset
from tlp_env import SeaState, presets, simulate, static_equilibrium
from tlp_env.model.build import build_model
from tlp_env.model.linear import linear_modes
from tlp_env.model.simulate import run_model
from tlp_env.physics import layout as lay
from tlp_env.sea import current_velocity, wave_components
from tlp_env.sea import elevation as wave_elevation_at
from tlp_env.sea import kinematics as wave_kinematics


def _zero_crossing_period(t: np.ndarray, y: np.ndarray) -> float:
    """Mean period from upward zero crossings (linear interpolation) of ``y - mean``."""
    y = y - np.mean(y)
    idx = np.nonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))[0]
    tc = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    return float(np.mean(np.diff(tc)))


# ------------------------------------------------------------------ static offset
STATIC_CASES = [
    ("quarter_issc", dict(current_tidal=1.0), {}),
    ("quarter_issc", dict(current_tidal=2.0, current_profile="uniform"), {}),
    ("quarter_issc", dict(current_tidal=-1.0, current_wind=0.5, wind_speed=-30.0), {}),
    ("tall_tlp", dict(current_tidal=-1.0), {}),
]


@pytest.mark.parametrize(("preset", "sea_kw", "_"), STATIC_CASES)
def test_static_offset_matches_taut_string(preset, sea_kw, _):
    """Static surge, set-down and tensions against the shooting solution of the taut string.

    Tolerances: surge 0.3 % (the reference neglects bending, whose effect on the offset is of
    order EI/(P l^2) ~ 1e-4, and the finite differences at 50 nodes are second order, ~1e-4);
    set-down 1 % (it is second order in the slope, so discretisation errors double); tension
    0.05 % (dominated by buoyancy, which both compute exactly from the set-down).
    """
    cfg = getattr(presets, preset)()
    sea = SeaState(**sea_kw)
    ref = static_offset(
        **taut_string_kwargs(cfg), current_tidal=sea.current_tidal,
        current_wind=sea.current_wind, profile=sea.current_profile, wind_speed=sea.wind_speed,
        wind_reference_height=sea.wind_reference_height, wind_exponent=sea.wind_exponent,
    )
    res = static_equilibrium(cfg, sea)
    np.testing.assert_allclose(res.surge, ref["surge"], rtol=3e-3)
    np.testing.assert_allclose(res.setdown, ref["setdown"], rtol=1e-2)
    np.testing.assert_allclose(res.tension_top, ref["tension_top_axial"], rtol=5e-4)
    np.testing.assert_allclose(res.tension_bottom, ref["tension_bottom_axial"], rtol=5e-4)
    # the shape, not only the top: interpolate the reference to the model's nodes
    y_ref = np.interp(res.x, ref["x"], ref["y"])
    np.testing.assert_allclose(res.tendon, y_ref, atol=5e-3 * abs(ref["surge"]))


def test_static_offset_model_notes_numbers(issc):
    """docs/model.md: 5.40 m / 0.037 m (1 m/s, 1/7 profile); 21.8 m, 36.0 MN (2 m/s uniform).

    The notes give three significant figures; tolerance half a unit of the last digit plus
    0.5 %. (Set-down 0.61 m in the notes is not reproduced to that precision: the exact
    inextensible geometry gives 0.604 m, the taut-string reference 0.6042 m.)
    """
    s1 = static_equilibrium(issc, SeaState(current_tidal=1.0))
    assert abs(s1.surge - 5.40) < 0.005 + 0.005 * 5.40
    assert abs(s1.setdown - 0.037) < 0.0005 + 0.005 * 0.037
    s2 = static_equilibrium(issc, SeaState(current_tidal=2.0, current_profile="uniform"))
    assert abs(s2.surge - 21.8) < 0.05 + 0.005 * 21.8
    assert abs(s2.tension_top / 1e6 - 36.0) < 0.05 + 0.005 * 36.0


def test_static_sign_convention(issc):
    """Current along -y gives negative surge (the paper's figures); set-down is positive."""
    pos = static_equilibrium(issc, SeaState(current_tidal=1.0))
    neg = static_equilibrium(issc, SeaState(current_tidal=-1.0))
    np.testing.assert_allclose(neg.surge, -pos.surge, rtol=1e-9)
    np.testing.assert_allclose(neg.setdown, pos.setdown, rtol=1e-9)
    assert pos.surge > 0 and pos.setdown > 0 and pos.pitch > 0


def test_static_grid_convergence(issc):
    """Offset changes by less than 0.5 % from the default n_nodes to twice it."""
    sea = SeaState(current_tidal=1.0)
    a = static_equilibrium(issc, sea)
    b = static_equilibrium(issc.replace(**{"numerics.n_nodes": 2 * issc.numerics.n_nodes}), sea)
    assert abs(a.surge - b.surge) < 5e-3 * abs(b.surge)
    assert abs(a.setdown - b.setdown) < 5e-3 * abs(b.setdown)


# ------------------------------------------------------------------ natural modes
@pytest.mark.parametrize("preset", ["quarter_issc", "tall_tlp"])
def test_linear_modes_match_chebyshev_reference(preset):
    """Eigen-periods of the discrete model against the continuous Chebyshev solution.

    Surge 0.05 % (a long-wave mode, discretisation error ~(pi h / 2 l)^2 / 24); the next
    three (tendon) modes 0.5 % (error grows like (n pi h / l)^2 / 24, 0.2 % for mode 4).
    """
    cfg = getattr(presets, preset)()
    ref = coupled_frequencies(**coupled_modes_kwargs(cfg), n_modes=6)
    modes = linear_modes(cfg, n_modes=6)
    np.testing.assert_allclose(modes.period[0], ref["period"][0], rtol=5e-4)
    np.testing.assert_allclose(modes.period[1:4], ref["period"][1:4], rtol=5e-3)
    assert modes.surge_period() == modes.period[0]


def test_free_decay_surge_period_matches_eigen_solution(issc):
    """Time-domain free decay (no drag, no waves) against the Chebyshev eigen-solution.

    docs/model.md: about 117 s with C_A = 1 on column + pontoon. Tolerance 0.5 %: the period
    is measured from zero crossings over five cycles of a 1 m decay (nonlinear set-down
    effects on the period are O((1 m / 415 m)^2)).
    """
    cfg = issc.replace(**{"hydro.cd": 0.0})
    ref = coupled_frequencies(**coupled_modes_kwargs(cfg), n_modes=2)["period"][0]
    res = simulate(cfg, SeaState(), 620.0, start="rest", initial_surge=1.0, output_dt=0.5)
    period = _zero_crossing_period(res.time, res.surge)
    assert abs(period - ref) < 5e-3 * ref
    assert abs(ref - 117.0) < 1.0  # the notes' number


def test_free_decay_without_added_mass(issc):
    """C_M = 1 (no added mass): docs/model.md 77.6 s; the pitch mode with the pin free is then
    at 340 rad/s (J_cm of Table 2), which the automatic time step must resolve stably."""
    cfg = issc.replace(**{"hydro.cd": 0.0, "hydro.cm": 1.0})
    ref = coupled_frequencies(**coupled_modes_kwargs(cfg), n_modes=1)["period"][0]
    res = simulate(cfg, SeaState(), 400.0, start="rest", initial_surge=1.0, output_dt=0.5)
    assert res.status == "ok"
    period = _zero_crossing_period(res.time, res.surge)
    assert abs(period - ref) < 5e-3 * ref
    assert abs(ref - 77.6) < 0.1


def test_free_decay_period_grid_convergence(issc):
    """The surge period changes by less than 0.5 % from n_nodes to 2 n_nodes (time domain)."""
    periods = []
    for n in (issc.numerics.n_nodes, 2 * issc.numerics.n_nodes):
        cfg = issc.replace(**{"hydro.cd": 0.0, "numerics.n_nodes": n})
        res = simulate(cfg, SeaState(), 620.0, start="rest", initial_surge=1.0, output_dt=0.5)
        periods.append(_zero_crossing_period(res.time, res.surge))
    assert abs(periods[0] - periods[1]) < 5e-3 * periods[1]


def _string_params(cfg):
    lo, hi = sorted((cfg.tension_bottom_still, cfg.tension_top_still))
    mbar = cfg.tendon_mass_per_length + cfg.tendon_added_mass_per_length
    return lo, hi, mbar


@pytest.mark.parametrize("preset", ["quarter_issc", "tall_tlp"])
def test_tendon_modes_match_bessel(preset):
    """Hull held fixed, bending negligible (E = 1 Pa): the discrete string modes against the
    exact Bessel solution for linearly varying tension (the mode problem is symmetric under
    x -> l - x, so the tall TLP's downward-growing tension is passed mirrored). Tolerance
    0.3 %: central differences at 50 nodes err by (n pi h / l)^2 / 24 = 0.15 % for mode 3."""
    cfg = getattr(presets, preset)().replace(**{"tendon.youngs_modulus": 1.0})
    lo, hi, mbar = _string_params(cfg)
    ref = 2 * np.pi / bessel_frequencies(lo, hi, cfg.tendon.length, mbar, 3)
    modes = linear_modes(cfg, fixed_hull=True, n_modes=3)
    np.testing.assert_allclose(modes.period, ref, rtol=3e-3)
    if preset == "quarter_issc":
        assert abs(ref[0] - 9.4) < 0.05  # docs/model.md: about 9.4 s


def test_tendon_modes_with_bending_match_beam_string(issc):
    """With the real EI, hull fixed: against the Chebyshev pinned-pinned beam-string (0.3 %)."""
    lo, hi, mbar = _string_params(issc)
    ref = beam_string_hull_frequencies(lo, hi, issc.tendon.length, mbar,
                                       issc.tendon.bending_stiffness, top="pinned", n_modes=3)
    modes = linear_modes(issc, fixed_hull=True, n_modes=3)
    np.testing.assert_allclose(modes.period, ref["period"][:3], rtol=3e-3)


def test_tendon_first_mode_time_domain(issc):
    """Time domain: the hull immobilised by a huge added mass (C_M,hull = 1e5, which leaves
    the statics unchanged) and the tendon started in its first mode; the period of the
    mid-length node against the Chebyshev beam-string value (0.5 %)."""
    cfg = issc.replace(**{"hydro.cd": 0.0, "hydro.cm_hull": 1e5})
    lo, hi, mbar = _string_params(cfg)
    ref = beam_string_hull_frequencies(lo, hi, cfg.tendon.length, mbar,
                                       cfg.tendon.bending_stiffness, top="pinned",
                                       n_modes=1)["period"][0]
    modes = linear_modes(cfg, fixed_hull=True, n_modes=1)
    model = build_model(cfg, SeaState(), sync_dt=0.1)
    state = model.new_state("static")
    n = model.n
    state.z[: n - 1] += 0.5 * modes.shapes[0, : n - 1]
    state.refresh()
    res = run_model(model, state, 10 * ref, 0.1)
    mid = res.surge_at(0.5 * cfg.tendon.length)
    assert np.max(np.abs(res.surge)) < 1e-3 * np.max(np.abs(mid))
    assert abs(_zero_crossing_period(res.time, mid) - ref) < 5e-3 * ref


# ------------------------------------------------------------------ conservation
def test_energy_conserved_without_drag_or_waves(issc):
    """Mechanical energy within 1 % of the oscillation energy over 20 surge periods.

    The reference energy is that of the static equilibrium (the minimum); the integrator is
    a symplectic splitting, so the energy error stays bounded (no drift).
    """
    cfg = issc.replace(**{"hydro.cd": 0.0})
    model = build_model(cfg, SeaState(), sync_dt=1.0)
    e_min = model.new_state("static").dg[lay.DG_ENERGY]
    res = run_model(model, model.new_state("rest", 2.0), 20 * 117.5, 1.0)
    e = res.energy
    oscillation = e[0] - e_min
    assert oscillation > 0
    assert np.max(np.abs(e - e[0])) < 0.01 * oscillation


# ------------------------------------------------------------------ kinematics in the kernel
def _frozen_state(cfg, sea, t=0.0):
    """A state at the static equilibrium with the waves switched on (no ramp) at time t."""
    cfg = cfg.replace(**{"numerics.ramp_duration": 0.0})
    model = build_model(cfg, sea, sync_dt=1.0)
    state = model.new_state("static")
    if t:
        step = round(t / model.dt)
        state.st[lay.ST_STEP] = step
        state.st[lay.ST_TIME] = step * model.dt
        state.refresh()
    return model, state


def test_kernel_kinematics_match_numpy_reference(issc):
    """Wave kinematics the kernel uses at the tendon nodes (Hermite between exact
    evaluations) against the numpy Airy reference in ``tlp_env.sea`` at the same points.
    Tolerance: ``numerics.kinematics_tolerance`` (1e-3) of the largest value, plus rounding."""
    sea = SeaState(hs=9.0, seed=4)
    for t in (0.0, 137.3, 500.01):
        model, state = _frozen_state(issc, sea, t)
        comps = model.components
        u, w, du, dw = wave_kinematics(comps, model.x_ref, model.y_ref, state.time,
                                        stretching="none")
        now = state.nows[0]
        for col, ref in ((0, u), (1, du), (2, w), (3, dw)):
            scale = np.max(np.abs(ref))
            np.testing.assert_allclose(now[1:, col], ref[1:], atol=2e-3 * scale)
        eta = wave_elevation_at(comps, model.y_ref[-1], state.time)
        assert abs(state.dg[lay.DG_ETA] - eta) < 2e-3 * 4.0 * np.sqrt(comps.variance)


def test_hull_morison_force_matches_quadrature(issc):
    """Horizontal wave + current force on the still hull against a fine numpy quadrature of
    Morison's equation with Wheeler-stretched kinematics over the instantaneous wetted
    column, plus the pontoon's inertia force. Tolerance 1 %: the kernel integrates over 16
    stretched levels with the trapezoidal rule."""
    sea = SeaState(hs=12.0, current_tidal=0.8, seed=2)
    cfg = issc.replace(**{"hydro.pontoon_added_mass": True})
    for t in (0.0, 41.7, 300.0):
        model, state = _frozen_state(cfg, sea, t)
        comps = model.components
        y = model.y_ref[-1]
        eta = float(wave_elevation_at(comps, y, state.time))
        keel = state.snapshot()["setdown"]
        keel = cfg.tendon.length - keel
        d = cfg.site.depth
        x = np.linspace(keel, d + eta, 4001)
        u, _, du, _ = wave_kinematics(comps, x, y, state.time, stretching="wheeler")
        xs = np.minimum(x * d / (d + eta), d)  # current stretched with the column
        uc = current_velocity(sea, xs, d)
        rho, dh, a = cfg.site.water_density, cfg.hull.outer_diameter, cfg.hull.waterplane_area
        f = 0.5 * rho * cfg.hydro.hull_cd * dh * np.abs(u + uc) * (u + uc)
        f += cfg.hydro.hull_cm * rho * a * du
        force = np.trapezoid(f, x)
        xp = keel + cfg.hull.pontoon_centroid_height
        _, _, dup, _ = wave_kinematics(comps, np.array([xp]), y, state.time,
                                        stretching="wheeler")
        force += cfg.hydro.hull_cm * rho * cfg.hull.pontoon_volume * dup[0]
        assert abs(state.dg[lay.DG_F_HULL] - force) < 1e-2 * np.max(np.abs(f)) * (d + eta - keel)


def test_wave_ramp(issc):
    """The elevation at the hull ramps in with the documented half-cosine."""
    sea = SeaState(hs=9.0, seed=5)
    res = simulate(issc, sea, 120.0, output_dt=0.5)
    comps = wave_components(sea, issc.site.depth)
    model = build_model(issc, sea)
    exact = wave_elevation_at(comps, model.y_ref[-1], res.time)
    tr = issc.numerics.ramp_duration
    r = np.where(res.time < tr, 0.5 * (1 - np.cos(np.pi * res.time / tr)), 1.0)
    np.testing.assert_allclose(res.wave_elevation, r * exact, atol=5e-3 * np.max(np.abs(exact)))


# ------------------------------------------------------------------ determinism
def test_same_seed_bit_identical_different_seed_differs(issc):
    sea = SeaState(hs=15.0, current_tidal=1.0, seed=11)
    a = simulate(issc, sea, 300.0)
    b = simulate(issc, sea, 300.0)
    c = simulate(issc, sea.replace(seed=12), 300.0)
    for name in ("surge", "pitch", "setdown", "tension_top", "wave_elevation", "tendon"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert not np.array_equal(a.wave_elevation, c.wave_elevation)
    assert not np.array_equal(a.surge, c.surge)


# ------------------------------------------------------------------ robustness
def test_slack_is_reported_not_fatal(issc):
    """Quasi-static buoyancy in Hs 15 m (docs/model.md 'two behaviours'): compression at the
    anchor in deep troughs is reported with one warning; the run completes."""
    sea = SeaState(hs=15.0, current_tidal=-1.0, seed=2)
    with pytest.warns(tlp_env.TendonSlackWarning) as record:
        res = simulate(issc, sea, 1200.0)
    assert len(record) == 1
    assert res.status == "ok" and res.time[-1] == 1200.0
    slack = [e for e in res.events if e["kind"] == "slack"]
    assert slack and res.min_tension <= 0.0
    assert res.event_durations["slack"] > 0.0
    assert res.event_counts["slack"] == len(slack)
    assert np.all(np.isfinite(res.surge))


def test_froude_krylov_keeps_tendon_taut(issc):
    """The Froude-Krylov keel pressure (attenuated with depth) removes the slack of the
    quasi-static model in the same sea, and reduces the tension range."""
    sea = SeaState(hs=15.0, current_tidal=-1.0, seed=2)
    fk = issc.replace(**{"hydro.vertical_wave_force": "froude_krylov"})
    with pytest.warns(tlp_env.TendonSlackWarning):
        qs = simulate(issc, sea, 1200.0)
    res = simulate(fk, sea, 1200.0)
    assert res.min_tension > 0.0 and not res.events
    assert np.ptp(res.tension_top) < 0.8 * np.ptp(qs.tension_top)


def test_diverging_run_keeps_what_it_recorded(issc):
    """A physically impossible load (a 25 m/s current tilts the tendon past horizontal)
    stops the static solver with a clear error rather than returning garbage."""
    with pytest.raises((RuntimeError, ValueError)):
        static_equilibrium(issc, SeaState(current_tidal=25.0, current_profile="uniform"))


def test_response_api(issc):
    res = simulate(issc, SeaState(hs=9.0, current_tidal=1.0, seed=1), 100.0, output_dt=0.5)
    n = res.time.shape[0]
    assert n == 201 and res.time[0] == 0.0 and math.isclose(res.time[-1], 100.0)
    assert res.tendon.shape == (n, issc.numerics.n_nodes)
    assert res.x.shape == (issc.numerics.n_nodes,) and res.x[0] == 0.0
    np.testing.assert_allclose(res.surge_at(res.x[-1]), res.surge)
    np.testing.assert_allclose(res.surge_at(0.0), 0.0)
    with pytest.raises(ValueError, match="height"):
        res.surge_at(1e4)
    ds = res.to_xarray()
    assert ds["surge"].attrs["units"] == "m" and ds["tendon"].shape == res.tendon.shape
    summary = res.summary()
    assert summary["surge_mean"] > 0.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(duration=-1.0), "duration"),
        (dict(duration=float("nan")), "duration"),
        (dict(tendon_loads="tendon"), "tendon_loads"),
        (dict(tendon_loads=80), "tendon_loads"),
        (dict(start="moving"), "start"),
        (dict(output_dt=0.0), "output_dt"),
        (dict(start="rest", initial_surge=1e4), "initial_surge"),
    ],
)
def test_simulate_argument_errors(issc, kwargs, match):
    args = dict(duration=10.0)
    args.update(kwargs)
    duration = args.pop("duration")
    with pytest.raises(ValueError, match=match):
        simulate(issc, SeaState(), duration, **args)


def test_dt_above_stability_limit_is_refused(issc):
    with pytest.raises(ValueError, match=r"numerics\.dt"):
        build_model(issc.replace(**{"numerics.dt": 1.0}), SeaState())


# ------------------------------------------------------------------ time step with explicit drag
# The automatic time steps [s] (build_model(...).dt, no sync interval) of the default presets
# before the explicit-drag limit was added, as commit f321954 (which added it) recorded them,
# computed by
#   for p in presets.NAMES: for hs in (0, 9, 15): for uc in (0, 1, 2):
#       build_model(getattr(presets, p)(), SeaState(hs=hs, current_tidal=uc, seed=1)).dt
# The drag limit must not bind for any default preset: these stay. They are committed numbers
# from another process, so they are compared within REPRODUCE_RTOL (1e-8: another build's
# rounding of the eigenvalue solver); a binding limit would change them by percents.
_DT_TODAY = {
    "quarter_issc": (0.06972482815331282, 0.05162406568135777, 0.045256278617214395),
    "tall_tlp": (0.14011867715476, 0.10385355945825994, 0.09107046685468863),
    "light_hull": (0.051655899850313755, 0.05159882263696983, 0.051560828170407344),
    "heavy_hull": (0.019636271645862707, 0.012950407695452486, 0.011037349208192368),
}


@pytest.mark.parametrize("preset", list(_DT_TODAY))
@pytest.mark.parametrize("current", [0.0, 1.0, 2.0])
def test_default_presets_time_step_unchanged_by_drag_limit(preset, current):
    cfg = getattr(presets, preset)()
    for hs, dt in zip((0.0, 9.0, 15.0), _DT_TODAY[preset], strict=True):
        model = build_model(cfg, SeaState(hs=hs, current_tidal=current, seed=1))
        assert model.dt == pytest.approx(dt, rel=REPRODUCE_RTOL), (preset, hs, current)


def test_explicit_drag_stability_bound_of_the_scheme():
    """The scheme (half kick, CN drift, force at the predicted velocity) applied to
    ``x'' = -omega^2 x - lambda x'`` is stable iff ``omega^2 dt^2 / 4 + lambda dt <= 1``
    (Jury test of its amplification matrix), i.e. ``dt <= 2 / (lambda + sqrt(lambda^2 +
    omega^2))``: ``1 / lambda`` for drag alone, half of forward Euler's ``2 / lambda``.
    Checked here by running the scheme itself on the linear oscillator at 0.98 and 1.02 of
    the bound (growth over 3000 steps: < 1 inside, > 1e3 outside)."""
    from tlp_env.model.timestep import damped_mode_dt

    def growth(omega, lam, dt):
        x, v = 1.0, 0.0
        a = -omega**2 * x - lam * v
        for _ in range(3000):
            v += 0.5 * dt * a
            x += dt * v
            a = -omega**2 * x - lam * (v + 0.5 * dt * a)
            v += 0.5 * dt * a
        return math.hypot(omega * x, v) / omega

    for omega, lam in ((10.0, 0.0), (10.0, 3.0), (1.0, 50.0), (160.0, 55.0)):
        bound = damped_mode_dt(omega, lam)
        assert bound == pytest.approx(2.0 / (lam + math.hypot(lam, omega)), rel=1e-12)
        assert growth(omega, lam, 0.98 * bound) < 1.0 + 1e-9
        assert not growth(omega, lam, 1.02 * bound) < 1e3  # overflow (nan) counts as growth


@pytest.mark.parametrize("hs", [0.0, 15.0])
def test_drag_without_added_mass_stays_stable(hs):
    """Tall TLP with C_D 2, C_M 1 (C_A 0) in 1 m/s current: the hull's pitch about its CG has
    a tiny inertia (J_cm 3.19e6 kg m^2 << M z_G^2) and the explicit drag moment about the CG
    made the automatic step unstable (stopped at 0.75 s; with Hs 15 m at 0.25 s)."""
    cfg = presets.tall_tlp().replace(**{"hydro.cd": 2.0, "hydro.cm": 1.0})
    res = simulate(cfg, SeaState(hs=hs, current_tidal=1.0, seed=3), 600.0, output_dt=1.0)
    assert res.status == "ok"
    assert res.time[-1] == pytest.approx(600.0)
    assert np.all(np.isfinite(res.surge)) and np.max(np.abs(res.pitch)) < 0.05


# ------------------------------------------------------------------ hull levels, legacy results
def test_hull_levels_on_the_wetted_column_converge():
    """Tall TLP, Hs 15 m + 1 m/s, 1200 s, seed 1: with the levels on the wetted column the
    default 16 levels give the mean surge of 64 levels within 0.05 m (measured 0.035 m; the
    legacy placement, 5 % of the tendon length below the keel, is 0.16 m off)."""
    sea = SeaState(hs=15.0, current_tidal=1.0, seed=1)
    means = {}
    for span, nlev in (("wetted", 16), ("wetted", 64), ("legacy", 16)):
        cfg = presets.tall_tlp().replace(**{"numerics.hull_levels": nlev,
                                            "numerics.hull_level_span": span})
        res = simulate(cfg, sea, 1200.0)
        means[span, nlev] = float(np.mean(res.surge[res.steady()]))
    assert abs(means["wetted", 16] - means["wetted", 64]) < 0.05
    assert abs(means["legacy", 16] - means["wetted", 64]) > 0.1  # what the fix removed


def test_instantaneous_kinematics_mean_converged_in_dt_and_tolerance(issc):
    """PM Hs 9 m + 1 m/s, hull kinematics at the instantaneous surge: the mean surge at dt and
    dt/2 within 0.005 m (issue 19; the kinematics evaluated half a step ahead of the steps
    that used them gave 6.536 / 6.502 m, an O(dt) bias), and at the default tolerance within
    0.005 m of tolerance 1e-6 (holding one extrapolated position over each 0.6 s interval
    gave 6.521 m against 6.467 m). Measured now: 6.4730 m at dt, dt/2, dt/4 and dt/8,
    6.4725 m at tolerance 1e-5 and 1e-7."""
    cfg = issc.replace(**{"numerics.kinematics_at": "instantaneous"})
    sea = SeaState(hs=9.0, current_tidal=1.0, seed=1)

    def mean_surge(c):
        res = simulate(c, sea, 1200.0)
        return float(np.mean(res.surge[res.steady()])), res.dt

    base, dt = mean_surge(cfg)
    half, _ = mean_surge(cfg.replace(**{"numerics.dt": dt / 2.0}))
    fine_tol, _ = mean_surge(cfg.replace(**{"numerics.kinematics_tolerance": 1e-6}))
    static, _ = mean_surge(issc)
    assert abs(base - half) < 0.005, (base, half)
    assert abs(base - fine_tol) < 0.005, (base, fine_tol)
    assert base - static > 0.2  # the effect itself (static: 6.14 m)


@pytest.mark.parametrize("where", ["static", "instantaneous"])
def test_hull_kinematics_at_the_instantaneous_surge(issc, where):
    """``numerics.kinematics_at``: with the hull displaced 7 m from its static surge (at rest),
    the elevation and the hull-level kinematics the kernel uses are the numpy Airy values at
    the static surge ("static") or at the displaced one ("instantaneous"); the tendon stays
    at its static position either way. Tolerance as in the kinematics test above."""
    cfg = issc.replace(**{"numerics.kinematics_at": where})
    sea = SeaState(hs=9.0, seed=4)
    model, state = _frozen_state(cfg, sea, 0.0)
    n, dy = model.n, 7.0
    state.z[n - 1] += dy
    step = round(137.3 / model.dt)
    state.st[lay.ST_STEP] = step
    state.st[lay.ST_TIME] = step * model.dt
    state.refresh()
    comps = model.components
    y = model.y_ref[-1] + (dy if where == "instantaneous" else 0.0)
    eta = wave_elevation_at(comps, y, state.time)
    assert abs(state.dg[lay.DG_ETA] - eta) < 2e-3 * 4.0 * np.sqrt(comps.variance)
    other = wave_elevation_at(comps, model.y_ref[-1] + (0.0 if where == "instantaneous" else dy),
                            state.time)
    assert abs(state.dg[lay.DG_ETA] - other) > 0.1  # the two positions are distinguishable
    levels = model.fp[lay.FP_LEV0] + np.arange(model.ip[lay.IP_NLEV]) * model.fp[lay.FP_DLEV]
    u, w, du, dw = wave_kinematics(comps, levels, y, state.time, stretching="none")
    for col, ref in ((0, u), (1, du), (2, w), (3, dw)):
        np.testing.assert_allclose(state.nows[1][:, col], ref, atol=2e-3 * np.max(np.abs(ref)))
    u_t, _, _, _ = wave_kinematics(comps, model.x_ref, model.y_ref, state.time,
                                    stretching="none")
    np.testing.assert_allclose(state.nows[0][1:, 0], u_t[1:], atol=2e-3 * np.max(np.abs(u_t)))
