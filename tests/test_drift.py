"""Second-order wave drift in surge: references first, then behaviour, then interfaces.

References: the MacCamy–Fuchs / Havelock mean drift on a bottom-mounted vertical cylinder
(tests/reference/cylinder_drift.py, imports nothing of tlp_env), Newman's (1974) mean and
Pinkster's slow-drift force spectrum for the arithmetic-mean approximation. The BEM tests
need the ``bem`` extra (Capytaine) and are marked slow.
"""

from __future__ import annotations

import itertools
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from tests.reference.cylinder_drift import (
    drift_closed_form,
    drift_series,
    group_velocity_ratio,
    kochin_elevation,
    wavenumber,
)
from tlp_env import presets
from tlp_env.sea.drift import (
    TABLE_PATH,
    DriftCoefficients,
    component_drift_coefficients,
    drift_force,
    drift_table,
    load_drift_tables,
    mean_drift_force,
)
from tlp_env.sea.drift_bem import far_field_surge_drift

RHO, G = 1025.0, 9.81


# ------------------------------------------------------------------ the independent reference
@pytest.mark.parametrize("kr", [0.3, 1.0, 2.0, 5.0, 20.0])
@pytest.mark.parametrize("kh", [0.5, 1.0, 3.0, np.inf])
def test_reference_series_equals_closed_form(kr, kh):
    # two evaluations of the same sum via the cross-product identity of Bessel functions
    assert drift_series(kr, kh) == pytest.approx(drift_closed_form(kr, kh), rel=1e-10)


def test_reference_short_wave_limit_is_two_thirds():
    # total reflection of the front half-circle: (2/3) rho g a^2 R in deep water; the
    # approach is slow (creeping waves), 0.3 % at kR = 80, 0.1 % at kR = 300
    assert drift_closed_form(80.0) == pytest.approx(2.0 / 3.0, rel=3e-3)
    assert drift_closed_form(300.0) == pytest.approx(2.0 / 3.0, rel=1.5e-3)
    # finite depth multiplies by 2 n = 1 + 2kh / sinh 2kh
    assert drift_closed_form(2.0, 1.0) == pytest.approx(
        drift_closed_form(2.0) * 2.0 * group_velocity_ratio(1.0), rel=1e-12)


def test_unknown_far_field_form_is_refused():
    with pytest.raises(ValueError, match="form"):
        far_field_surge_drift(np.ones(8, complex), np.arange(8) * np.pi / 4, 1.0, 0.1, np.inf,
                              RHO, "near")


def test_reference_optical_theorem():
    # energy conservation of the fixed cylinder: Re f(0) = -(1 / 2 pi) int |f|^2
    theta = 2.0 * np.pi * np.arange(720) / 720
    f = kochin_elevation(1.3, theta)
    assert f[0].real == pytest.approx(-np.mean(np.abs(f) ** 2), rel=1e-10)


@pytest.mark.parametrize("form", ["energy", "momentum"])
@pytest.mark.parametrize("kr, h", [(0.5, 20.0), (1.0, 10.0), (2.0, 40.0), (1.5, np.inf)])
def test_far_field_formula_on_exact_kochin(kr, h, form):
    """The table's far-field formula, fed the exact MacCamy–Fuchs far field, gives the
    closed form. Capytaine's Kochin function of the scattered sources relates to the
    elevation amplitude by f = (2 pi omega / g) (k / C) H, C = tanh kh + kh / cosh^2 kh
    (John's finite-depth Green function far field, docs/drift.md)."""
    radius = 10.0
    k = kr / radius
    kh = k * h
    if np.isfinite(h):
        omega = math.sqrt(G * k * math.tanh(kh))
        c = math.tanh(kh) + kh / math.cosh(kh) ** 2
    else:
        omega, c = math.sqrt(G * k), 1.0
    theta = 2.0 * np.pi * np.arange(360) / 360
    kochin = kochin_elevation(kr, theta) * G * c / (2.0 * np.pi * omega * k)
    d = far_field_surge_drift(kochin, theta, omega, k, h, RHO, form)
    assert d / (RHO * G * radius) == pytest.approx(drift_closed_form(kr, kh), rel=1e-9)


# ------------------------------------------------------------------ BEM against the reference
@pytest.mark.slow
def test_bem_bottom_mounted_cylinder_against_maccamy_fuchs():
    """Capytaine + the far-field formula for a bottom-mounted cylinder in finite depth
    (R = 10 m, h = 20 m, kR = 0.73-2.0, kh = 1.5-4). Tolerance 4 %: the panel error
    measured at panel sizes 2.0 and 1.4 m falls from 2.9 / 0.9 / 1.9 % to 2.3 / 0.9 / 0.9 %
    (about first order in the panel size). Capytaine 3.0.0's own finite-depth coefficients
    (k^2 tanh^2 kh, no 1 / tanh kh) would be 5-40 % off here."""
    pytest.importorskip("capytaine")
    from tlp_env.sea.drift_bem import bottom_mounted_cylinder_drift

    radius, depth = 10.0, 20.0
    omegas = [0.8, 1.0, 1.4]
    d = bottom_mounted_cylinder_drift(radius, depth, omegas, panel=1.4)
    for w, value in zip(omegas, d, strict=True):
        k = wavenumber(w, depth)
        ref = drift_closed_form(k * radius, k * depth)
        assert value / (RHO * G * radius) == pytest.approx(ref, rel=0.04), w


@pytest.mark.slow
def test_far_field_formula_matches_capytaine_in_deep_water():
    """In deep water our far-field momentum form is Capytaine's far_field_mean_drift_force
    (same Kochin functions, arbitrary surge motion X): agreement to 1e-6."""
    cpt = pytest.importorskip("capytaine")
    import xarray as xr
    from capytaine.post_pro.mean_drift_force import far_field_mean_drift_force

    from tlp_env.sea.drift_bem import _column_mesh

    mesh, lid = _column_mesh(3.0, 6.0, 0.8, bottom=True)
    body = cpt.FloatingBody(mesh=mesh, lid_mesh=lid, dofs=cpt.rigid_body_dofs(only=["Surge"]))
    step = 2.0 * np.pi / 180
    theta = step * np.arange(-10, 191)
    ds = cpt.BEMSolver().fill_dataset(
        xr.Dataset(coords={"omega": [0.9, 1.5], "wave_direction": [0.0], "theta": theta,
                           "radiating_dof": ["Surge"], "water_depth": [np.inf],
                           "rho": [RHO]}), body, progress_bar=False)
    motion = xr.DataArray(np.array([[[0.3 + 0.2j]], [[-0.1 + 0.05j]]]),
                          dims=("omega", "wave_direction", "radiating_dof"),
                          coords={"omega": ds.omega, "wave_direction": [0.0],
                                  "radiating_dof": ["Surge"]})
    theirs = far_field_mean_drift_force(motion, ds)["drift_force_surge"].values[:, 0, 0].real
    periodic = theta[(theta >= -1e-12) & (theta < 2.0 * np.pi - 1e-9)]
    ours = []
    for i, w in enumerate(ds.omega.values):
        h = (ds.kochin_diffraction.isel(omega=i, wave_direction=0).sel(theta=periodic).values
             + motion.values[i, 0, 0]
             * ds.kochin_radiation.isel(omega=i).sel(radiating_dof="Surge", theta=periodic).values)
        ours.append(far_field_surge_drift(h, periodic, w, w * w / G, np.inf, RHO, "momentum"))
    np.testing.assert_allclose(ours, theirs, rtol=1e-6)


# ------------------------------------------------------------------ the committed table
def _entry(name):
    data = json.loads(TABLE_PATH.read_text(encoding="utf-8"))
    return next(h for h in data["hulls"] if h["name"] == name)


@pytest.mark.parametrize("name", ["quarter_issc", "light_hull"])
def test_table_columns_follow_the_cylinder_trend(name):
    """Fixed hull, waves short against the draft (k T > 3.5; the pontoon at e^{-2 k z}
    < 1e-3): the column reflects like a bottom-mounted one, so D / (rho g R) is the
    deep-water Havelock value. Tolerance 6 %: the BEM's own error against the exact
    bottom-mounted cylinder is +3.6 to +4.8 % at kR = 0.5 and falls below 2 % from kR = 1
    (test above); the table's panels resolve the wave to 1.6 rad/s (>= 11 per wavelength)."""
    entry = _entry(name)
    radius = entry["geometry"]["outer_diameter"] / 2.0
    draft = entry["geometry"]["draft"]
    omega = np.array(entry["omega"])
    fixed = np.array(entry["drift_coefficient_fixed"]) / (RHO * G * radius)
    k = omega**2 / G
    havelock = np.array([drift_closed_form(x) for x in k * radius])
    short = (k * draft > 3.5) & (omega <= 1.6 + 1e-9)
    assert short.sum() >= 8
    np.testing.assert_allclose(fixed[short], havelock[short], rtol=0.06)


@pytest.mark.parametrize("name", ["quarter_issc", "light_hull", "heavy_hull"])
def test_table_mesh_convergence(name):
    """Refining the panels by 1.4 changes D by less than 3 % of the short-wave scale
    (2/3) rho g R (the coefficient itself is near zero in long waves)."""
    entry = _entry(name)
    scale = 2.0 / 3.0 * RHO * G * entry["geometry"]["outer_diameter"] / 2.0
    conv = entry["convergence"]
    diff = np.abs(np.subtract(conv["drift_coefficient"], conv["drift_coefficient_main_mesh"]))
    assert np.all(diff < 0.03 * scale), diff / scale


# ------------------------------------------------------------------ Newman's approximation
def _components(omega, amplitude, phase, depth=np.inf):
    omega = np.asarray(omega, dtype=float)
    return SimpleNamespace(omega=omega, k=omega**2 / G, amplitude=np.asarray(amplitude, float),
                           phase=np.asarray(phase, float))


def test_regular_wave_mean_is_d_a_squared():
    table = drift_table(presets.quarter_issc())
    for w, a in [(0.5, 1.0), (0.8, 2.5), (1.3, 0.7)]:
        comps = _components([w], [a], [0.4])
        coeffs = component_drift_coefficients(comps, table)
        t = np.linspace(0.0, 100.0, 37)
        f = drift_force(comps, coeffs, t, y=3.0)
        # one component: the force is constant, exactly D a^2
        np.testing.assert_allclose(f, float(table(w)) * a * a, rtol=1e-12)
        assert mean_drift_force(coeffs) == pytest.approx(float(table(w)) * a * a, rel=1e-12)


def test_bichromatic_force_is_newman_sum():
    table = drift_table(presets.quarter_issc())
    w, a, eps = np.array([0.6, 0.75]), np.array([1.2, 0.8]), np.array([0.3, 2.0])
    comps = _components(w, a, eps)
    coeffs = component_drift_coefficients(comps, table)
    t = np.linspace(0.0, 2.0 * np.pi / 0.15, 200, endpoint=False)  # one beat period
    f = drift_force(comps, coeffs, t)
    d = table(w)
    expected = (a[0] ** 2 * d[0] + a[1] ** 2 * d[1]
                + 2.0 * a[0] * a[1] * (d[0] + d[1]) / 2.0
                * np.cos((w[1] - w[0]) * t + eps[0] - eps[1]))
    np.testing.assert_allclose(f, expected, rtol=1e-10, atol=1e-6 * np.abs(expected).max())
    assert f.mean() == pytest.approx(a[0] ** 2 * d[0] + a[1] ** 2 * d[1], rel=1e-10)


def _pm(omega, hs):
    a, b = 0.0081 * G**2, 3.11 / hs**2
    return a / omega**5 * np.exp(-b / omega**4)


def test_slow_drift_spectrum_matches_newman_formula():
    """Spectrum of F(t) against S_F(mu) = 8 int S(w) S(w + mu) T^2 dw, T = (D(w) + D(w + mu))/2.

    PM, Hs 9 m, 251 components on a uniform grid dw = 0.005 rad/s in [0.25, 1.5] rad/s,
    random phases; each record is one period 2 pi / dw = 1257 s sampled at 1024 points, so
    the DFT at mu_n = n dw is exact. Ensemble of 40 records, estimates averaged over 4
    bands of 20 difference frequencies each: 800 nearly exponential samples per band,
    relative standard error 3.5 %; tolerance 15 % (> 4 sigma). The mean is exact."""
    table = drift_table(presets.quarter_issc())
    dw = 0.005
    omega = 0.25 + dw * np.arange(251)
    s = _pm(omega, 9.0)
    amplitude = np.sqrt(2.0 * s * dw)
    n_t = 1024
    period = 2.0 * np.pi / dw
    t = period * np.arange(n_t) / n_t
    rng = np.random.default_rng(20261216)
    n_records = 40
    power = np.zeros(n_t // 2)
    for _ in range(n_records):
        comps = _components(omega, amplitude, rng.uniform(0.0, 2.0 * np.pi, omega.size))
        coeffs = component_drift_coefficients(comps, table)
        f = drift_force(comps, coeffs, t)
        assert f.mean() == pytest.approx(mean_drift_force(coeffs), rel=1e-9)
        c = np.fft.rfft(f)[: n_t // 2] / n_t
        power += (2.0 * np.abs(c)) ** 2 / 2.0 / dw / n_records  # one-sided S_F(mu_n)
    fine = np.linspace(omega[0], omega[-1], 20001)
    s_fine, d_fine = _pm(fine, 9.0), table(fine)

    def newman(mu):
        w2 = fine + mu
        inside = w2 <= omega[-1]
        tt = 0.5 * (d_fine + table(np.minimum(w2, omega[-1])))
        integrand = np.where(inside, s_fine * _pm(w2, 9.0) * tt**2, 0.0)
        return 8.0 * np.trapezoid(integrand, fine)

    for start in (1, 21, 41, 61):
        n = np.arange(start, start + 20)
        expected = np.mean([newman(m) for m in n * dw])
        assert power[n].mean() == pytest.approx(expected, rel=0.15), start


# ------------------------------------------------------------------ the whole spectrum
def _committed_coefficient(name):
    """``D(omega)`` [N/m^2] straight from the committed JSON (not through tlp_env.sea.drift):
    linear in the table, linear to ``D(0) = 0`` below it, held above it (the documented
    extrapolation)."""
    entry = next(h for h in json.loads(TABLE_PATH.read_text())["hulls"] if h["name"] == name)
    w = np.concatenate([[0.0], entry["omega"]])
    d = np.concatenate([[0.0], entry["drift_coefficient"]])
    return (lambda omega: float(np.interp(omega, w, d))), w


def _reference_spectrum(hs, tp, kind):
    """PM (paper's one-parameter form, eqs 93-95) or JONSWAP (gamma 3.3, widths 0.07/0.09,
    normalised here by quadrature to Hs^2/16), written out independently of tlp_env."""
    from scipy.integrate import quad

    if kind == "pm":
        return lambda w: _pm(w, hs) if w > 0.0 else 0.0
    wp = 2.0 * np.pi / tp

    def shape(w):
        if w <= 0.0:
            return 0.0
        sigma = 0.07 if w <= wp else 0.09
        r = math.exp(-((w - wp) ** 2) / (2.0 * sigma**2 * wp**2))
        return 5.0 / 16.0 * wp**4 / w**5 * math.exp(-1.25 * (wp / w) ** 4) * 3.3**r

    total = sum(quad(shape, a, b, limit=200)[0]
                for a, b in [(0.0, wp), (wp, 3.0 * wp), (3.0 * wp, np.inf)])
    return lambda w: shape(w) * (hs**2 / 16.0) / total


@pytest.mark.parametrize("hs, tp, kind", [(9.0, None, "pm"), (15.0, None, "pm"),
                                          (15.0, 16.0, "jonswap")])
def test_mean_drift_covers_the_whole_spectrum(hs, tp, kind):
    """Mean drift force of the model (components plus the spectral tail above the cut-off)
    against ``2 int_0^inf S D dw`` by scipy quadrature of the committed table and a spectrum
    written out here. Tolerance 3 % (issue 19): the equal-energy partition's 100 components
    leave a discretisation error (measured -0.07 to -0.48 % at 3 omega_p); without the tail
    the model was 21-49 % low. Changing the cut-off from 3 to 5 omega_p moves it by less than
    2 % (measured 0.2-0.4 %; without the tail 24-80 %)."""
    from scipy.integrate import quad

    from tlp_env import SeaState
    from tlp_env.sea import wave_components

    cfg = presets.quarter_issc()
    coefficient, knots = _committed_coefficient("quarter_issc")
    spectrum = _reference_spectrum(hs, tp, kind)
    edges = [*knots, np.inf]
    reference = 2.0 * sum(quad(lambda w: spectrum(w) * coefficient(w), a, b, limit=200)[0]
                          for a, b in itertools.pairwise(edges))
    sea = SeaState(hs=hs, tp=tp, spectrum=kind, seed=4)
    means = {}
    for ratio in (3.0, 5.0):
        s = sea.replace(cutoff=ratio * sea.peak_frequency)
        comps = wave_components(s, cfg.site.depth, cfg.site.gravity)
        means[ratio] = mean_drift_force(component_drift_coefficients(comps, drift_table(cfg), s))
    assert means[3.0] == pytest.approx(reference, rel=0.03), (means, reference)
    assert means[5.0] == pytest.approx(means[3.0], rel=0.02), means
    # the default cut-off is 3 omega_p
    assert sea.cutoff_frequency == pytest.approx(3.0 * sea.peak_frequency)


# ------------------------------------------------------------------ interfaces
def test_presets_find_their_hull():
    q, tall = drift_table(presets.quarter_issc()), drift_table(presets.tall_tlp())
    assert q.name == tall.name == "quarter_issc"
    assert drift_table(presets.light_hull()).name == "light_hull"
    assert drift_table(presets.heavy_hull()).name == "heavy_hull"
    assert len(load_drift_tables()) == 3


def test_unknown_hull_says_how_to_make_a_table():
    config = presets.quarter_issc().replace(**{"hull.outer_diameter": 18.0})
    with pytest.raises(ValueError, match=r"hydro\.wave_drift.*python -m tlp_env\.sea\.drift_bem"):
        drift_table(config)


def test_interpolation_outside_the_table():
    table = drift_table(presets.quarter_issc())
    w0, w1 = table.omega[0], table.omega[-1]
    assert table(0.0) == 0.0
    assert table(w0 / 2.0) == pytest.approx(table.coefficient[0] / 2.0)
    assert table(w1 * 3.0) == table.coefficient[-1]
    with pytest.raises(ValueError, match="omega"):
        table(-0.1)


def test_bad_table_file_is_refused(tmp_path):
    bad = tmp_path / "t.json"
    bad.write_text(json.dumps({"format": "something else", "version": 1, "hulls": []}))
    with pytest.raises(ValueError, match="drift coefficient table"):
        load_drift_tables(bad)


def test_coefficients_are_plain_arrays():
    table = drift_table(presets.quarter_issc())
    comps = _components([0.5, 0.9], [1.0, 2.0], [0.0, 1.0])
    coeffs = component_drift_coefficients(comps, table)
    assert isinstance(coeffs, DriftCoefficients)
    np.testing.assert_array_equal(coeffs.amplitude, [1.0, 2.0])
    np.testing.assert_allclose(coeffs.weighted, [table(0.5), 2.0 * table(0.9)])


def test_runtime_needs_no_capytaine():
    import subprocess
    import sys

    code = ("import sys, tlp_env.sea.drift, tlp_env.sea.drift_bem; "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('capytaine', 'xarray')]; "
            "print(bad); raise SystemExit(1 if bad else 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=False)
    assert done.returncode == 0, done.stdout + done.stderr
