"""Tests of ``tlp_env.sea``: dispersion, spectra, partition, kinematics, current, wind.

Every reference value is computed here independently of the code under test (closed forms,
``scipy.optimize.brentq``, ``scipy.integrate.quad``, ``scipy.signal.welch``, or hand-written
formulas); each tolerance is justified where it is used.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.signal import welch

from tlp_env.sea import (
    G_DEFAULT,
    SeaState,
    WaveComponents,
    current_velocity,
    depth_factors,
    dispersion,
    elevation,
    kinematics,
    pressure_factor,
    spectral_density,
    spectral_moment0,
    wave_components,
    wind_velocity,
)

G = 9.81
DEPTH = 415.0  # the paper's 415 m TLP site [m]


# --------------------------------------------------------------------------------------------
# independent spectrum formulas (written from the paper / textbook, not from the module)
# --------------------------------------------------------------------------------------------
def pm1(w: float, hs: float) -> float:
    """Paper's one-parameter PM, eqs 93-95 [m^2 s/rad]."""
    return 0.0081 * G**2 / w**5 * math.exp(-3.11 / hs**2 / w**4) if w > 0 else 0.0


def pm2(w: float, hs: float, tp: float) -> float:
    """Two-parameter (Bretschneider / ISSC) PM [m^2 s/rad]."""
    wp = 2 * math.pi / tp
    return 5 / 16 * hs**2 * wp**4 / w**5 * math.exp(-1.25 * (wp / w) ** 4) if w > 0 else 0.0


def jonswap_unnormalised(w: float, hs: float, tp: float, gamma: float) -> float:
    wp = 2 * math.pi / tp
    sigma = 0.07 if w <= wp else 0.09
    return pm2(w, hs, tp) * gamma ** math.exp(-((w - wp) ** 2) / (2 * sigma**2 * wp**2))


def reference_spectrum(sea: SeaState):
    """Return the hand-written spectrum of ``sea`` as a scalar function of omega."""
    if sea.spectrum == "pm":
        if sea.tp is None:
            return lambda w: pm1(w, sea.hs)
        return lambda w: pm2(w, sea.hs, sea.tp)
    tp, wp = sea.peak_period, sea.peak_frequency
    norm = (
        sea.hs**2
        / 16
        / integrate(lambda w: jonswap_unnormalised(w, sea.hs, tp, sea.gamma), 0.0, np.inf, wp)
    )
    return lambda w: norm * jonswap_unnormalised(w, sea.hs, tp, sea.gamma)


def integrate(f, a: float, b: float, peak: float) -> float:
    """Integrate ``f`` with quad, the spectral peak as a break point (tight tolerances)."""
    pieces = [(a, min(peak, b)), (max(peak, a), b)]
    return sum(
        quad(f, lo, hi, epsabs=0.0, epsrel=1e-12, limit=200)[0] for lo, hi in pieces if hi > lo
    )


# --------------------------------------------------------------------------------------------
# dispersion
# --------------------------------------------------------------------------------------------
def test_dispersion_deep_water():
    # k/k0 - 1 = coth(kd) - 1 = 2 e^{-2kd} / (1 - e^{-2kd}) <= 2.1 e^{-2 k0 d} since kd >= k0 d.
    # For k0 d >= 12 this is < 1e-10, so 1e-9 relative is a safe deep-water tolerance
    # (k0 d from 12 to 20 runs the Newton branch, above 20 the exact shortcut).
    d = 100.0
    w = np.sqrt(G * np.array([12.0, 15.0, 19.9, 20.1, 40.0, 400.0]) / d)
    np.testing.assert_allclose(dispersion(w, d), w**2 / G, rtol=1e-9, atol=0)
    # between kd = pi and 12 the deviation is positive and below that same bound
    k0d = np.linspace(math.pi, 12.0, 30)
    w = np.sqrt(G * k0d / d)
    rel = dispersion(w, d) / (w**2 / G) - 1.0
    assert np.all(rel > 0)
    # (+1e-15: rounding of k/k0 - 1; at k0 d = 12 the bound is attained to ~2e-9 relative)
    assert np.all(rel <= 2 * np.exp(-2 * k0d) / (1 - np.exp(-2 * k0d)) + 1e-15)
    # infinite depth is exactly deep water
    assert dispersion(0.7, np.inf) == 0.7**2 / G


def test_dispersion_shallow_water():
    # X tanh X = a gives X = sqrt(a) (1 + a/6 + ...); a = w^2 d / g = 1.0e-5 here, so the
    # shallow-water value w / sqrt(g d) is within 2e-6 relative; 1e-5 is the brief's bound.
    k = dispersion(0.01, 1.0)
    assert k == pytest.approx(0.01 / math.sqrt(G * 1.0), rel=1e-5)


@pytest.mark.parametrize(("period", "depth"), [(10.0, 50.0), (6.0, 20.0), (15.0, 120.0)])
def test_dispersion_mid_depth_brentq(period, depth):
    w = 2 * math.pi / period
    k_ref = brentq(
        lambda k: G * k * math.tanh(k * depth) - w**2,
        1e-12,
        10 * (w**2 / G + w / math.sqrt(G * depth)),
        xtol=1e-300,
        rtol=4 * np.finfo(float).eps,
        maxiter=500,
    )
    # brentq converges to a few ulp; 1e-10 relative leaves room for both solvers' rounding
    assert dispersion(w, depth) == pytest.approx(k_ref, rel=1e-10)


def test_dispersion_residual_over_wide_range():
    # Newton converged: residual of eq 98 at rounding level (1e-12 relative) from
    # w^2 d / g = 1e-10 (very shallow) to 1e3 (very deep)
    d = 10.0
    alpha = np.logspace(-10, 3, 200)
    w = np.sqrt(alpha * G / d)
    k = dispersion(w, d)
    np.testing.assert_allclose(G * k * np.tanh(k * d), w**2, rtol=1e-12, atol=0)


def test_dispersion_vectorised_and_broadcast():
    w = np.array([[0.0, 0.3, 0.6], [0.9, 1.2, 2.0]])
    k = dispersion(w, 50.0)
    assert k.shape == w.shape
    assert k[0, 0] == 0.0
    assert np.array_equal(k.ravel()[1:], [dispersion(v, 50.0) for v in w.ravel()[1:]])
    kd = dispersion(0.5, np.array([10.0, 100.0, 1000.0]))
    assert kd.shape == (3,)
    assert np.all(np.diff(kd) < 0)  # deeper water, longer waves
    assert isinstance(dispersion(0.5, 10.0), float)


@pytest.mark.parametrize(
    ("omega", "depth"),
    [
        (-0.1, 10.0),
        (np.nan, 10.0),
        (np.inf, 10.0),
        (0.5, 0.0),
        (0.5, -3.0),
        (0.5, np.nan),
        ([0.5, -1.0], 10.0),
    ],
)
def test_dispersion_errors(omega, depth):
    with pytest.raises(ValueError, match=r"omega|depth"):
        dispersion(omega, depth)


# --------------------------------------------------------------------------------------------
# SeaState basics
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("hs", [9.0, 15.0])
def test_pm_peak_period(hs):
    # Tp = 2 pi / (4B/5)^(1/4) = 5.00285 sqrt(Hs); 5.003 is rounded to 4 digits (<= 1e-4 rel)
    sea = SeaState(hs=hs)
    assert sea.peak_period == pytest.approx(5.003 * math.sqrt(hs), rel=1e-4)
    assert sea.peak_frequency == pytest.approx((0.8 * 3.11 / hs**2) ** 0.25, rel=1e-14)
    assert sea.cutoff_frequency == pytest.approx(3 * sea.peak_frequency, rel=1e-14)
    # JONSWAP without tp uses the same Tp(Hs)
    assert SeaState(hs=hs, spectrum="jonswap").peak_period == sea.peak_period
    assert SeaState(hs=hs, tp=12.0).peak_period == 12.0


def test_calm_sea():
    sea = SeaState()
    assert not sea.has_waves
    assert math.isnan(sea.peak_frequency) and math.isnan(sea.peak_period)
    comps = wave_components(sea, DEPTH)
    assert comps.n_components == 0 and comps.omega.shape == (0,)
    assert spectral_moment0(sea) == 0.0
    assert np.all(spectral_density(sea, np.linspace(0, 3, 7)) == 0.0)
    t = np.linspace(0, 10, 5)
    assert np.array_equal(elevation(comps, 0.0, t), np.zeros(5))
    for q in kinematics(comps, DEPTH / 2, 0.0, t):
        assert np.array_equal(q, np.zeros(5))


def test_spectral_density_matches_paper_pm_and_zero_below():
    sea = SeaState(hs=9.0)
    w = np.linspace(0.05, 3.0, 50)
    # the module and pm1 are both closed forms: agreement to rounding (1e-12)
    np.testing.assert_allclose(spectral_density(sea, w), [pm1(v, 9.0) for v in w], rtol=1e-12)
    np.testing.assert_allclose(
        spectral_density(sea.replace(tp=11.0), w), [pm2(v, 9.0, 11.0) for v in w], rtol=1e-12
    )
    assert np.array_equal(spectral_density(sea, [-1.0, 0.0, 1e-300]), [0.0, 0.0, 0.0])


def test_moment0_and_amplitudes():
    sea = SeaState(hs=9.0)
    m0_quad = integrate(lambda w: pm1(w, 9.0), 0.0, np.inf, sea.peak_frequency)
    # closed form A/(4B) against quad of the hand-written spectrum (quad accurate to ~1e-10)
    assert spectral_moment0(sea) == pytest.approx(m0_quad, rel=1e-8)
    # paper's PM: 4 sqrt(m0) = 2 sqrt(A0 / B) = 1.0013 Hs (4 significant digits: +-5e-5)
    assert 4 * math.sqrt(spectral_moment0(sea)) / 9.0 == pytest.approx(1.0013, abs=5e-5)
    for s in (sea, sea.replace(hs=15.0, n_components=37), sea.replace(spectrum="jonswap")):
        comps = wave_components(s, DEPTH)
        # sum of N equal squares: only rounding error (1e-12)
        assert 4 * math.sqrt(np.sum(comps.amplitude**2) / 2) == pytest.approx(
            4 * math.sqrt(spectral_moment0(s)), rel=1e-12
        )
        assert comps.significant_height == pytest.approx(4 * math.sqrt(spectral_moment0(s)))
        assert np.all(comps.amplitude == comps.amplitude[0])


# --------------------------------------------------------------------------------------------
# partition
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "sea",
    [
        SeaState(hs=9.0, n_components=1),
        SeaState(hs=9.0, n_components=7),
        SeaState(hs=15.0, n_components=100),
        SeaState(hs=9.0, n_components=50, cutoff=2.0),
        SeaState(hs=6.0, tp=10.0, n_components=40),
        SeaState(hs=6.0, tp=10.0, n_components=40, spectrum="jonswap", gamma=3.3),
        SeaState(hs=9.0, n_components=25, spectrum="jonswap", gamma=7.0, cutoff=1.0),
    ],
    ids=["pm1-N1", "pm1-N7", "pm1-hs15", "pm1-cutoff", "pm2", "jonswap", "jonswap-g7"],
)
def test_partition_equal_energy(sea):
    comps = wave_components(sea, DEPTH)
    n, f, wp = sea.n_components, sea.cutoff_frequency, sea.peak_frequency
    w = comps.omega
    assert comps.n_components == n and w.shape == (n,)
    assert np.all(np.diff(w) > 0) and np.all(w < f) and np.all(w > 0)
    spec = reference_spectrum(sea)
    m0_trunc = integrate(spec, 0.0, f, wp)
    # each component at the energy midpoint of its band: energy m0_trunc/(2N) below the first,
    # m0_trunc/N between consecutive components, m0_trunc/(2N) above the last up to F.
    # quad is good to ~1e-10; the module's JONSWAP cumulative energy (trapezoid on a
    # 20001-point grid) to ~1e-8: 1e-6 of a band's energy is a safe bound.
    edges = np.concatenate([[0.0], w, [f]])
    band = np.array([integrate(spec, a, b, wp) for a, b in itertools.pairwise(edges)])
    expected = np.full(n + 1, m0_trunc / n)
    expected[[0, -1]] = m0_trunc / (2 * n)
    np.testing.assert_allclose(band, expected, rtol=1e-6, atol=0)


def test_partition_interleaves_paper_eq97_edges():
    # eq 97 gives the band edges (upper edge of band n); our components lie strictly inside
    sea = SeaState(hs=9.0, n_components=30)
    b, f, n = 3.11 / 9.0**2, sea.cutoff_frequency, 30
    m = np.arange(1, n + 1)
    upper = (b / (np.log(n / m) + b / f**4)) ** 0.25
    lower = np.concatenate([[0.0], upper[:-1]])
    w = wave_components(sea, DEPTH).omega
    assert np.all(lower < w) and np.all(w < upper)
    assert upper[-1] == pytest.approx(f, rel=1e-14)


def test_jonswap_variance_and_gamma_one():
    for gamma in (1.0, 2.0, 3.3, 10.0):
        sea = SeaState(hs=9.0, tp=13.0, spectrum="jonswap", gamma=gamma)
        m0 = integrate(
            lambda v, s=sea: float(spectral_density(s, v)), 0.0, np.inf, sea.peak_frequency
        )
        # normalised to Hs^2/16; quad error ~1e-10, module's Gauss-Legendre ~1e-14
        assert m0 == pytest.approx(9.0**2 / 16, rel=1e-6)
        assert spectral_moment0(sea) == 9.0**2 / 16
    # gamma = 1 is the two-parameter PM with the same tp (density to rounding; components:
    # the numerical cumulative energy is exactly linear in q for gamma = 1, so the
    # interpolated frequencies agree with the closed form to rounding, 1e-10)
    j1 = SeaState(hs=9.0, tp=13.0, spectrum="jonswap", gamma=1.0, n_components=64)
    p2 = j1.replace(spectrum="pm")
    w = np.linspace(0.1, 2.0, 40)
    np.testing.assert_allclose(spectral_density(j1, w), spectral_density(p2, w), rtol=1e-12)
    np.testing.assert_allclose(
        wave_components(j1, DEPTH).omega, wave_components(p2, DEPTH).omega, rtol=1e-10
    )
    # JONSWAP density against the hand-written formula normalised with quad (quad: ~1e-10)
    sea = SeaState(hs=9.0, tp=13.0, spectrum="jonswap", gamma=3.3)
    wp = sea.peak_frequency
    ref = [reference_spectrum(sea)(v) for v in w]
    np.testing.assert_allclose(spectral_density(sea, w), ref, rtol=1e-8)
    # the peak is at omega_p (both factors are stationary there): within the grid step
    grid = np.linspace(0.5 * wp, 2 * wp, 30001)
    assert grid[np.argmax(spectral_density(sea, grid))] == pytest.approx(wp, abs=1e-4 * wp)


# --------------------------------------------------------------------------------------------
# time series
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "sea",
    [
        SeaState(hs=9.0, seed=1),
        SeaState(hs=15.0, seed=2),
        SeaState(hs=9.0, spectrum="jonswap", gamma=3.3, seed=3),
    ],
    ids=["pm-9", "pm-15", "jonswap-9"],
)
def test_record_significant_height(sea):
    # 3-hour record at 0.5 s at one point. With equal amplitudes the sample variance differs
    # from sum a^2/2 only by cross terms ~ 1/(delta_omega T) between components, well below
    # 1 %; 5 % also absorbs the paper's 1.0013 factor.
    comps = wave_components(sea, DEPTH)
    t = np.arange(0.0, 3 * 3600.0, 0.5)
    eta = elevation(comps, 0.0, t)
    assert 4 * np.std(eta) == pytest.approx(sea.hs, rel=0.05)


@pytest.mark.parametrize("hs", [9.0, 15.0])
def test_record_spectral_peak(hs):
    # Welch PSD of 4 seeds x 8192 s (dt 0.5 s, 512-sample Hann segments), averaged; peak by
    # parabolic interpolation of the argmax. Tolerance 10 %: one Welch bin is 2 pi / 256 s =
    # 0.0245 rad/s = 6-8 % of omega_p, and the PM peak is flat (S within 8 % of its maximum over
    # +-10 % of omega_p), so estimate noise moves the argmax; over 20 such 4-seed averages the
    # estimate stayed within 5 % (std ~1.5 %).
    wp = (0.8 * 3.11 / hs**2) ** 0.25
    psd = []
    for seed in range(4):
        comps = wave_components(SeaState(hs=hs, n_components=200, seed=seed), DEPTH)
        eta = elevation(comps, 0.0, np.arange(0.0, 8192.0, 0.5))
        f, p = welch(eta, fs=2.0, nperseg=512)
        psd.append(p)
    p = np.mean(psd, axis=0)
    om = 2 * np.pi * f
    i = int(np.argmax(p))
    shift = 0.5 * (p[i - 1] - p[i + 1]) / (p[i - 1] - 2 * p[i] + p[i + 1])
    assert om[i] + shift * (om[1] - om[0]) == pytest.approx(wp, rel=0.10)


def test_elevation_matches_direct_sum():
    comps = wave_components(SeaState(hs=5.0, n_components=5, seed=4), DEPTH)
    y = np.array([0.0, 10.0, -35.0])[:, None]
    t = np.array([0.0, 1.3, 77.0, 500.0])[None, :]
    eta = elevation(comps, y, t)
    assert eta.shape == (3, 4)
    ref = np.zeros((3, 4))
    for a, k, w, e in zip(comps.amplitude, comps.k, comps.omega, comps.phase, strict=True):
        ref += a * np.cos(k * y - w * t + e)
    np.testing.assert_allclose(eta, ref, rtol=1e-12, atol=1e-14)  # same sum, other order
    assert isinstance(elevation(comps, 0.0, 0.0), float)


def test_determinism_and_phases():
    sea = SeaState(hs=9.0, seed=11)
    c1, c2 = wave_components(sea, DEPTH), wave_components(sea, DEPTH)
    for name in ("omega", "k", "amplitude", "phase"):
        assert np.array_equal(getattr(c1, name), getattr(c2, name))
    c3 = wave_components(sea.replace(seed=12), DEPTH)
    assert not np.array_equal(c1.phase, c3.phase)
    assert np.array_equal(c1.omega, c3.omega)
    assert np.all((c1.phase >= 0) & (c1.phase < 2 * np.pi))
    np.testing.assert_array_equal(
        c1.phase, np.random.default_rng(11).uniform(0.0, 2 * np.pi, sea.n_components)
    )
    np.testing.assert_allclose(c1.k, dispersion(c1.omega, DEPTH), rtol=0)
    with pytest.raises(ValueError):
        c1.phase[0] = 0.0  # read-only arrays


# --------------------------------------------------------------------------------------------
# kinematics
# --------------------------------------------------------------------------------------------
def one_component(a=2.0, period=12.0, depth=100.0, phase=0.3) -> WaveComponents:
    w = 2 * math.pi / period
    return WaveComponents(
        omega=[w], k=[dispersion(w, depth)], amplitude=[a], phase=[phase], depth=depth
    )


def test_depth_factors_against_hyperbolic_functions():
    k = np.array([0.001, 0.05, 0.3])[:, None]
    x = np.linspace(0.0, 100.0, 11)[None, :]
    fc, fs = depth_factors(k, x, 100.0)
    # moderate k d (<= 30): direct cosh/sinh are accurate, difference is rounding only
    np.testing.assert_allclose(fc, np.cosh(k * x) / np.sinh(k * 100.0), rtol=1e-12)
    np.testing.assert_allclose(fs, np.sinh(k * x) / np.sinh(k * 100.0), rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(
        pressure_factor(k, x, 100.0), np.cosh(k * x) / np.cosh(k * 100.0), rtol=1e-12
    )
    # huge k d: no overflow; at the surface fc = coth(kd) = 1, fs = tanh-like 1, pressure 1
    fc, fs = depth_factors(2.0, np.array([0.0, 1000.0, 1999.0, 2000.0]), 2000.0)
    assert np.all(np.isfinite(fc)) and np.all(np.isfinite(fs))
    assert fc[-1] == pytest.approx(1.0, rel=1e-15) and fs[-1] == pytest.approx(1.0, rel=1e-15)
    assert fc[-2] == pytest.approx(math.exp(-2.0), rel=1e-14)
    assert pressure_factor(2.0, 2000.0, 2000.0) == pytest.approx(1.0, rel=1e-15)
    # tiny k x and k d: sinh(kx)/sinh(kd) -> x/d, correction (k^2)(x^2 - d^2)/6 ~ 2e-11
    fs_small = depth_factors(1e-6, 1e-3, 10.0)[1]
    assert fs_small == pytest.approx(1e-4, rel=1e-10)


def test_kinematics_single_component_formulas():
    comps = one_component()
    k, w, a, d, e = comps.k[0], comps.omega[0], 2.0, 100.0, 0.3
    x, y, t = 40.0, 12.0, np.array([0.0, 2.5, 7.0])
    th = k * y - w * t + e
    u, v, du, dv = kinematics(comps, x, y, t, stretching="none")
    # eqs 99-100 written directly with cosh/sinh (kd ~ 3: no accuracy issue), rounding only
    np.testing.assert_allclose(u, a * w * np.cosh(k * x) / np.sinh(k * d) * np.cos(th), rtol=1e-12)
    np.testing.assert_allclose(v, a * w * np.sinh(k * x) / np.sinh(k * d) * np.sin(th), rtol=1e-12)
    np.testing.assert_allclose(
        du, a * w**2 * np.cosh(k * x) / np.sinh(k * d) * np.sin(th), rtol=1e-12
    )
    np.testing.assert_allclose(
        dv, -a * w**2 * np.sinh(k * x) / np.sinh(k * d) * np.cos(th), rtol=1e-12
    )
    # Wheeler: same formulas at x' = d x / (d + eta)
    eta = a * np.cos(th)
    xs = d * x / (d + eta)
    u_w = kinematics(comps, x, y, t).u
    np.testing.assert_allclose(
        u_w, a * w * np.cosh(k * xs) / np.sinh(k * d) * np.cos(th), rtol=1e-12
    )


def test_kinematics_accelerations_are_time_derivatives():
    comps = wave_components(SeaState(hs=9.0, n_components=30, seed=5), DEPTH)
    x, y, t, h = np.array([100.0, 300.0, 400.0]), 5.0, 123.4, 1e-3
    k0 = kinematics(comps, x, y, t, stretching="none")
    kp = kinematics(comps, x, y, t + h, stretching="none")
    km = kinematics(comps, x, y, t - h, stretching="none")
    # central difference: truncation (h w)^2/6 ~ 2e-7 relative, rounding ~1e-13/h
    np.testing.assert_allclose(k0.du_dt, (kp.u - km.u) / (2 * h), rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(k0.dw_dt, (kp.w - km.w) / (2 * h), rtol=1e-5, atol=1e-9)


def test_wheeler_at_crest_equals_linear_at_mean_level():
    comps = wave_components(SeaState(hs=9.0, n_components=50, seed=6), DEPTH)
    t = np.linspace(0.0, 300.0, 61)
    eta = elevation(comps, 0.0, t)
    assert eta.max() > 2.0 and eta.min() < -2.0  # crests and troughs are both tested
    stretched = kinematics(comps, DEPTH + eta, 0.0, t)
    # linear theory at the mean water level, written out: fc = coth(kd), fs = 1
    th = comps.k * 0.0 - comps.omega * t[:, None] + comps.phase
    aw, aw2, coth = (
        comps.amplitude * comps.omega,
        comps.amplitude * comps.omega**2,
        1 / np.tanh(comps.k * DEPTH),
    )
    linear = (
        (np.cos(th) * coth) @ aw,
        np.sin(th) @ aw,
        (np.sin(th) * coth) @ aw2,
        -np.cos(th) @ aw2,
    )
    # x' = d (d + eta) / (d + eta) = d up to one ulp: agreement to ~1e-13 relative
    for qs, ql in zip(stretched, linear, strict=True):
        np.testing.assert_allclose(qs, ql, rtol=1e-10, atol=1e-12)
    # and where the crest is above the mean level, it equals the module's linear theory at d
    crest = eta > 0
    for qs, ql in zip(stretched, kinematics(comps, DEPTH, 0.0, t, stretching="none"), strict=True):
        np.testing.assert_allclose(qs[crest], ql[crest], rtol=1e-10, atol=1e-12)


def test_wheeler_tends_to_linear_deep_below():
    comps = one_component(a=3.0, period=10.0, depth=100.0)
    k, d = comps.k[0], 100.0
    t = np.linspace(0.0, 10.0, 21)
    eta = elevation(comps, 0.0, t)
    # at the seabed the two agree exactly (fc(0) = 1/sinh(kd) either way, fs(0) = 0)
    for qs, ql in zip(
        kinematics(comps, 0.0, 0.0, t),
        kinematics(comps, 0.0, 0.0, t, stretching="none"),
        strict=True,
    ):
        np.testing.assert_allclose(qs, ql, rtol=1e-14, atol=0)
    rel_prev = np.inf
    for x in (30.0, 10.0, 3.0):
        u_s = kinematics(comps, x, 0.0, t).u
        u_l = kinematics(comps, x, 0.0, t, stretching="none").u
        # mean value theorem: |cosh(kx') - cosh(kx)| <= sinh(k max(x, x')) k |x - x'|, with
        # |x - x'| = x |eta| / (d + eta)
        xmax = np.maximum(x, d * x / (d + eta))
        bound = (
            np.tanh(k * xmax) * np.cosh(k * xmax) / np.cosh(k * x) * k * x * np.abs(eta) / (d + eta)
        )
        assert np.all(np.abs(u_s - u_l) <= bound * np.abs(u_l) * (1 + 1e-9) + 1e-15)
        rel = np.max(np.abs(u_s - u_l)) / np.max(np.abs(u_l))
        assert rel < rel_prev
        rel_prev = rel
    assert rel_prev < 1e-3


def test_kinematics_zero_above_surface():
    comps = wave_components(SeaState(hs=9.0, n_components=50, seed=7), DEPTH)
    t = np.linspace(0.0, 200.0, 41)
    eta = elevation(comps, 0.0, t)
    for method in ("wheeler", "none"):
        for q in kinematics(comps, DEPTH + eta + 0.01, 0.0, t, stretching=method):
            assert np.all(q == 0.0)
    # linear theory stops at the mean water level, even under a crest
    crest = eta > 0.5
    x = np.where(crest, DEPTH + 0.5 * eta, DEPTH)
    k_none = kinematics(comps, x, 0.0, t, stretching="none", eta=eta)
    assert np.all(k_none.u[crest] == 0.0)
    k_wh = kinematics(comps, x, 0.0, t, stretching="wheeler", eta=eta)
    assert np.all(k_wh.u[crest] != 0.0)
    # eta passed in equals eta computed inside
    for q1, q2 in zip(k_wh, kinematics(comps, x, 0.0, t), strict=True):
        np.testing.assert_array_equal(q1, q2)


def test_kinematics_shapes_and_errors():
    comps = wave_components(SeaState(hs=5.0, n_components=10), DEPTH)
    x = np.linspace(0.0, DEPTH, 6)[:, None]
    t = np.linspace(0.0, 60.0, 4)[None, :]
    out = kinematics(comps, x, 3.0, t)
    assert all(q.shape == (6, 4) for q in out)
    assert isinstance(kinematics(comps, 10.0, 0.0, 0.0).u, float)
    with pytest.raises(ValueError, match="stretching"):
        kinematics(comps, 10.0, 0.0, 0.0, stretching="linear")
    with pytest.raises(ValueError, match="x"):
        kinematics(comps, -1.0, 0.0, 0.0)


# --------------------------------------------------------------------------------------------
# current and wind
# --------------------------------------------------------------------------------------------
def test_current_profiles():
    sea = SeaState(current_tidal=1.2, current_wind=-0.4)
    d = 400.0
    u = current_velocity(sea, np.array([0.0, d / 2, d, d + 20.0]), d)
    # eq 102 in closed form: rounding only
    np.testing.assert_allclose(
        u, [0.0, 0.5 ** (1 / 7) * 1.2 + 0.5 * -0.4, 0.8, 0.8], rtol=1e-14, atol=1e-15
    )
    uni = current_velocity(sea.replace(current_profile="uniform"), np.array([0.0, 100.0, d]), d)
    np.testing.assert_allclose(uni, [0.8, 0.8, 0.8], rtol=1e-15)
    assert isinstance(current_velocity(sea, 10.0, d), float)
    with pytest.raises(ValueError, match="x"):
        current_velocity(sea, [-1.0, 3.0], d)


def test_wind_profile():
    sea = SeaState(wind_speed=-25.0, wind_reference_height=10.0, wind_exponent=7.5)
    z = np.array([-5.0, 0.0, 10.0, 20.0])
    np.testing.assert_allclose(
        wind_velocity(sea, z), [0.0, 0.0, -25.0, -25.0 * 2 ** (1 / 7.5)], rtol=1e-14
    )


# --------------------------------------------------------------------------------------------
# validation and (de)serialisation
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"hs": -1.0}, "hs"),
        ({"hs": math.nan}, "hs"),
        ({"hs": math.inf}, "hs"),
        ({"hs": "9"}, "hs"),
        ({"tp": 0.0}, "tp"),
        ({"tp": -3.0}, "tp"),
        ({"tp": math.nan}, "tp"),
        ({"spectrum": "bretschneider"}, "spectrum"),
        ({"spectrum": None}, "spectrum"),
        ({"gamma": 0.9}, "gamma"),
        ({"gamma": 10.5}, "gamma"),
        ({"n_components": 0}, "n_components"),
        ({"n_components": 10001}, "n_components"),
        ({"n_components": 50.0}, "n_components"),
        ({"n_components": True}, "n_components"),
        ({"hs": 9.0, "cutoff": 0.3}, "cutoff"),  # omega_p = 0.4186 rad/s
        ({"hs": 9.0, "tp": 10.0, "cutoff": 2 * math.pi / 10.0}, "cutoff"),
        ({"cutoff": -1.0}, "cutoff"),
        ({"current_tidal": math.nan}, "current_tidal"),
        ({"current_wind": math.inf}, "current_wind"),
        ({"current_profile": "log"}, "current_profile"),
        ({"wind_speed": True}, "wind_speed"),
        ({"wind_reference_height": 0.0}, "wind_reference_height"),
        ({"wind_exponent": 0.0}, "wind_exponent"),
        ({"wind_exponent": -7.0}, "wind_exponent"),
        ({"seed": -1}, "seed"),
        ({"seed": 1.0}, "seed"),
    ],
)
def test_sea_state_validation(kwargs, field):
    with pytest.raises(ValueError, match=rf"SeaState\.{field}\b"):
        SeaState(**kwargs)


def test_sea_state_messages_name_range():
    with pytest.raises(ValueError, match=r"^SeaState\.hs must be >= 0 m, got -1\.0$"):
        SeaState(hs=-1.0)
    with pytest.raises(ValueError, match=r"\['pm', 'jonswap'\]"):
        SeaState(spectrum="PM2")
    with pytest.raises(ValueError, match=r"\[1, 10000\]"):
        SeaState(n_components=0)


def test_sea_state_coercion_frozen_replace():
    sea = SeaState(hs=np.float64(9), tp=12, n_components=np.int64(20))
    assert type(sea.hs) is float and type(sea.tp) is float and type(sea.n_components) is int
    with pytest.raises(dataclasses.FrozenInstanceError):
        sea.hs = 3.0  # type: ignore[misc]
    other = sea.replace(hs=3.0)
    assert other.hs == 3.0 and sea.hs == 9.0
    with pytest.raises(ValueError, match="gamma"):
        sea.replace(gamma=0.0)
    with pytest.raises(ValueError, match="hss"):
        sea.replace(hss=3.0)


def test_sea_state_dict_round_trip():
    sea = SeaState(
        hs=9.0,
        tp=14.0,
        spectrum="jonswap",
        gamma=2.0,
        n_components=64,
        cutoff=1.5,
        current_tidal=1.0,
        current_wind=0.1,
        current_profile="uniform",
        wind_speed=20.0,
        wind_reference_height=15.0,
        wind_exponent=12.0,
        seed=42,
    )
    d = json.loads(json.dumps(sea.to_dict()))
    assert SeaState.from_dict(d) == sea
    assert SeaState.from_dict(SeaState().to_dict()) == SeaState()
    assert SeaState.from_dict({"hs": 3.0}) == SeaState(hs=3.0)
    with pytest.raises(ValueError, match="'Hs'"):
        SeaState.from_dict({"Hs": 9.0})
    with pytest.raises(ValueError, match="mapping"):
        SeaState.from_dict([("hs", 9.0)])  # type: ignore[arg-type]


def test_wave_components_validation():
    with pytest.raises(ValueError, match="depth"):
        wave_components(SeaState(hs=3.0), 0.0)
    with pytest.raises(ValueError, match="depth"):
        wave_components(SeaState(hs=3.0), math.inf)
    with pytest.raises(ValueError, match="equal lengths"):
        WaveComponents(omega=[1.0, 2.0], k=[0.1], amplitude=[1.0], phase=[0.0], depth=10.0)
    assert G_DEFAULT == 9.81


# --------------------------------------------------------------------------------------------
# physical bounds of the wave fields (issue 11)
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"hs": 1e300}, r"^SeaState\.hs must be 0 \(calm\) or in \[0\.001, 30\] m, got 1e\+300$"),
        ({"hs": 30.5}, r"^SeaState\.hs must be 0 \(calm\) or in \[0\.001, 30\] m"),
        ({"hs": 1e-300}, r"^SeaState\.hs must be 0 \(calm\) or in \[0\.001, 30\] m"),
        ({"tp": 1e300}, r"^SeaState\.tp must be in \[0\.05, 40\] s or None, got 1e\+300$"),
        ({"hs": 9.0, "tp": 1e300}, r"^SeaState\.tp must be in \[0\.05, 40\] s"),
        ({"hs": 3.0, "tp": 1e-300}, r"^SeaState\.tp must be in \[0\.05, 40\] s"),
        ({"cutoff": 1e300}, r"^SeaState\.cutoff must be <= 1256\.64 rad/s"),
        ({"hs": 9.0, "cutoff": 1e300}, r"^SeaState\.cutoff must be <= 10 omega_p = 4\.18\d* rad/s"),
        ({"hs": 9.0, "tp": 10.0, "cutoff": 6.3}, r"^SeaState\.cutoff must be <= 10 omega_p"),
    ],
)
def test_sea_state_physical_bounds(kwargs, message):
    """Values that overflowed (OverflowError, ZeroDivisionError) are refused by name."""
    with pytest.raises(ValueError, match=message):
        SeaState(**kwargs)


def test_sea_state_bounds_edges_accepted():
    """The bounds themselves are allowed and give finite components."""
    for sea in (SeaState(hs=30.0), SeaState(hs=1e-3), SeaState(hs=9.0, tp=40.0),
                SeaState(hs=1e-3, tp=0.05), SeaState(hs=9.0, cutoff=10 * SeaState(hs=9.0)
                                                     .peak_frequency)):
        comps = wave_components(sea, DEPTH)
        assert np.all(np.isfinite(comps.omega)) and np.all(np.isfinite(comps.k))
        assert comps.significant_height == pytest.approx(4 * math.sqrt(spectral_moment0(sea)))
    assert SeaState(cutoff=1256.0).cutoff == 1256.0  # no waves: only the absolute bound
