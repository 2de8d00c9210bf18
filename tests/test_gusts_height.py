"""Gusts at height (issue 19): the standard's spectrum at the topsides, the point wind's
standard deviation and 3-s gust factor.

The references are the standards' formulas written out here (DNV-RP-C205 eq. 2.22 for NPD,
API RP 2A-WSD sec. 2.3.2 for API), integrated with ``scipy.integrate.quad``; nothing of
:mod:`tlp_env.sea.gusts` is called to make them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import beta

from tlp_env import presets
from tlp_env.model.build import build_model
from tlp_env.physics.layout import FP_GUST_LEVELS, FP_GUST_LN_RATIO, FP_GUST_Z0
from tlp_env.physics.loads import gust_at
from tlp_env.sea import SeaState
from tlp_env.sea import gusts as G

F_SURGE = 0.0085  # surge frequency of the quarter-ISSC TLP [Hz] (117.5 s)
Z_TOP = 40.0  # presets.TOPSIDES["topsides_height"] [m]


def npd_ref(f, u0: float, z: float):
    """NPD (Froya) spectrum, DNV-RP-C205 eq. 2.22 [m^2/s^2/Hz]; ``u0`` the 1-h mean at 10 m."""
    ft = 172.0 * f * (z / 10.0) ** (2.0 / 3.0) * (u0 / 10.0) ** -0.75
    return 320.0 * (u0 / 10.0) ** 2 * (z / 10.0) ** 0.45 / (1.0 + ft**0.468) ** (5.0 / (3 * 0.468))


def api_sigma(u10: float, z: float) -> float:
    """API ``I(z) U(z)`` [m/s] with the 1/8 power-law profile."""
    i = 0.15 * (z / 20.0) ** (-0.125 if z <= 20.0 else -0.275)
    return i * u10 * (z / 10.0) ** 0.125


def api_ref(f, u10: float, z: float):
    """API RP 2A spectrum at ``z`` [m^2/s^2/Hz]: sigma^2 / f_p / (1 + 1.5 f/f_p)^(5/3)."""
    fp = 0.025 * u10 * (z / 10.0) ** 0.125 / z
    return api_sigma(u10, z) ** 2 / fp / (1.0 + 1.5 * f / fp) ** (5.0 / 3.0)


def _kernel_level_amplitudes(sea: SeaState):
    """The station-keeping platform's model: gust levels' heights and amplitudes [m/s]."""
    model = build_model(presets.station_keeping_platform(), sea)
    fp = model.fp
    n = int(fp[FP_GUST_LEVELS])
    heights = fp[FP_GUST_Z0] * np.exp(fp[FP_GUST_LN_RATIO] * np.arange(n))
    amp = np.hypot(model.gust_acos, model.gust_asin)
    return model, heights, amp


def _density_at(f0: float, omega: np.ndarray, amp: np.ndarray, sea: SeaState) -> float:
    """One-sided density a^2 / (2 df) of the log bins, interpolated log-log to ``f0``."""
    edges = np.geomspace(sea.wind_frequency_min, sea.wind_frequency_max, omega.size + 1)
    s = amp**2 / (2.0 * np.diff(edges))
    return float(np.exp(np.interp(math.log(f0), np.log(omega / (2 * math.pi)), np.log(s))))


@pytest.mark.parametrize("spectrum", ["npd", "api"])
@pytest.mark.parametrize("u10", [20.0, 40.0])
def test_gust_density_at_the_topsides_is_the_standards(spectrum, u10):
    """At the topsides' 40 m and 0.0085 Hz the kernel's gust has the standard's spectral
    density within 10 % (issue 19; measured within 0.5 %: the level is on the grid, the
    log-log interpolation between bins of 1.6 % width is exact to < 0.1 %), where the
    10 m series rescaled by sigma(z) gave 1.10-1.21x (NPD) and 1.75-2.27x (API) less."""
    sea = SeaState(wind_speed=u10, wind_spectrum=spectrum, seed=3)
    model, heights, amp = _kernel_level_amplitudes(sea)
    lev = int(np.argmin(abs(heights - Z_TOP)))
    assert heights[lev] == pytest.approx(Z_TOP, rel=1e-12)
    got = _density_at(F_SURGE, model.gust_omega, amp[lev], sea)
    ref = npd_ref(F_SURGE, u10, Z_TOP) if spectrum == "npd" else api_ref(F_SURGE, u10, Z_TOP)
    assert got == pytest.approx(ref, rel=0.10)
    assert got == pytest.approx(ref, rel=0.005)  # what it is (docs/sea.md)


@pytest.mark.parametrize("spectrum", ["npd", "api"])
def test_interpolated_gust_between_levels_follows_the_standard(spectrum):
    """Between the levels the kernel interpolates the gust linearly in ln z: the spectral
    density of the interpolated series is within 3 % of the standard's at every band
    frequency and column height (measured: 2.3 % API, 0.7 % NPD; docs/sea.md)."""
    u10 = 40.0
    sea = SeaState(wind_speed=u10, wind_spectrum=spectrum, seed=3)
    model, _, _ = _kernel_level_amplitudes(sea)
    fp = model.fp
    n = int(fp[FP_GUST_LEVELS])
    f = model.gust_omega / (2 * math.pi)
    edges = np.geomspace(sea.wind_frequency_min, sea.wind_frequency_max, f.size + 1)
    df = np.diff(edges)
    for z in np.geomspace(1.0, 39.0, 23):
        # the kernel's gust at z for unit cos / sin phasors: the interpolated coefficients
        a_c = np.array([gust_at(z, 1.0, fp[FP_GUST_Z0], fp[FP_GUST_LN_RATIO], n,
                                model.gust_acos[:, k].copy()) for k in range(f.size)])
        a_s = np.array([gust_at(z, 1.0, fp[FP_GUST_Z0], fp[FP_GUST_LN_RATIO], n,
                                model.gust_asin[:, k].copy()) for k in range(f.size)])
        s = (a_c**2 + a_s**2) / (2 * df)
        ref = npd_ref(f, u10, z) if spectrum == "npd" else api_ref(f, u10, z)
        np.testing.assert_allclose(s, ref, rtol=0.03, err_msg=f"z = {z:.2f} m")


def test_api_point_wind_std_is_i_times_u():
    """API at 40 m/s, 10 m: the point wind's (band + tail) standard deviation is I U within
    3 % (issue 19; the 0.5 Hz band alone: 5.69 against 6.54 m/s, -13 %). The variance of a
    random-phase sum is sum a^2 / 2 exactly; a 1 h sampled record agrees within its own
    beat scatter."""
    sea = SeaState(wind_speed=40.0, wind_spectrum="api", seed=8)
    band, tail = G.gust_components(sea, 10.0), G.tail_components(sea, 10.0)
    var = 0.5 * (np.sum(band.amplitude[0] ** 2) + np.sum(tail.amplitude[0] ** 2))
    ref = api_sigma(40.0, 10.0)
    assert ref == pytest.approx(6.543, abs=1e-3)
    assert math.sqrt(var) == pytest.approx(ref, rel=0.03)
    # the band + tail hold all of it but the 0.3 % below the band's 1/3600 Hz (1-h mean)
    above = ref**2 - quad(api_ref, 0.0, sea.wind_frequency_min, args=(40.0, 10.0))[0]
    assert var == pytest.approx(above, rel=2e-3)
    assert math.sqrt(0.5 * np.sum(band.amplitude[0] ** 2)) < 0.88 * ref  # the band alone


def test_npd_point_wind_variance_is_the_whole_spectrum():
    """NPD at 20 and 40 m/s, 10 m and 40 m: the point wind's variance is the spectrum's
    integral over all frequencies, ``320 (U0/10)^2.75 (z/10)^(-13/60) B(1/n, 2/(3n)) /
    (172 n)``, less the part below the band's 1/3600 Hz (slower variations belong to the
    1-hour mean: 3 % here), within 0.2 % (log-midpoint rule of band and tail: 0.1 %)."""
    n = 0.468
    for u10 in (20.0, 40.0):
        sea = SeaState(wind_speed=u10, wind_spectrum="npd", seed=8)
        for z in (10.0, 40.0):
            band, tail = G.gust_components(sea, z), G.tail_components(sea, z)
            var = 0.5 * (np.sum(band.amplitude[0] ** 2) + np.sum(tail.amplitude[0] ** 2))
            whole = (320.0 * (u10 / 10) ** 2.75 * (z / 10) ** (-13 / 60)
                     * beta(1 / n, 2 / (3 * n)) / (172.0 * n))
            whole -= quad(npd_ref, 0.0, sea.wind_frequency_min, args=(u10, z))[0]
            assert var == pytest.approx(whole, rel=2e-3), (u10, z)


def _gust_factor_ref(spectrum_fn, u_mean: float, t_avg: float = 3.0,
                     duration: float = 3600.0) -> float:
    """Expected largest ``t_avg`` moving average over ``duration`` divided by the mean, from
    the spectrum (Davenport's peak factor ``g = sqrt(2 ln nu T) + 0.5772 / sqrt(2 ln nu
    T)`` of the averaged process: spectrum times sinc^2(pi f t_avg))."""
    def filt(f):
        x = math.pi * f * t_avg
        return (math.sin(x) / x) ** 2 if x > 0 else 1.0

    pts = [k / t_avg for k in range(1, 40)]
    lo = 1.0 / duration
    m0 = quad(lambda f: spectrum_fn(f) * filt(f), lo, 1e3, limit=2000, points=pts)[0]
    m2 = quad(lambda f: f * f * spectrum_fn(f) * filt(f), lo, 1e3, limit=2000, points=pts)[0]
    x = math.sqrt(2.0 * math.log(math.sqrt(m2 / m0) * duration))
    return 1.0 + (x + 0.5772 / x) * math.sqrt(m0) / u_mean


@pytest.mark.slow
@pytest.mark.parametrize("spectrum", ["npd", "api"])
def test_three_second_gust_factor_of_the_point_wind(spectrum):
    """The largest 3-s mean of the point wind at 10 m, 40 m/s, over 1 h, divided by the
    1-h mean (average of 24 hours): the standard's spectrum's value within 1.5 % (the
    mean of 24 Gumbel maxima scatters 0.6 % RMS, the peak-factor formula is asymptotic)
    and, for NPD, the standard's gust relation ``1 - 0.41 I_u ln(3/3600)`` within 1.5 %.
    The 3-s mean of each component is exact: ``a sinc(omega T/2) cos(omega (t - T/2) +
    phi)``."""
    u10, t_avg = 40.0, 3.0
    t = np.arange(0.0, 3600.0, 0.25)
    peaks = []
    for seed in range(24):
        sea = SeaState(wind_speed=u10, wind_spectrum=spectrum, seed=seed)
        u = np.full(t.size, u10)
        for c in (G.gust_components(sea, 10.0), G.tail_components(sea, 10.0)):
            a = c.amplitude[0] * np.sinc(c.omega * t_avg / 2 / np.pi)
            keep = np.abs(a) > 1e-6 * np.max(np.abs(a))
            arg = np.outer(t - t_avg / 2, c.omega[keep]) + c.phase[keep]
            u += np.cos(arg) @ a[keep]
        peaks.append(u.max() / u10)
    got = float(np.mean(peaks))
    fn = (lambda f: npd_ref(f, u10, 10.0)) if spectrum == "npd" else \
        (lambda f: api_ref(f, u10, 10.0))
    assert got == pytest.approx(_gust_factor_ref(fn, u10, t_avg), rel=0.015)
    if spectrum == "npd":
        i_u = 0.06 * (1 + 0.043 * u10)
        assert got == pytest.approx(1 - 0.41 * i_u * math.log(3 / 3600), rel=0.015)
