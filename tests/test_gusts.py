"""Tests of ``tlp_env.sea.gusts`` and ``.wind_spectra``: NPD and API spectra, profiles, gusts.

References are written here from the standards' formulas (ISO 19901-1 / DNV-RP-C205
sec. 2.3 for NPD, API RP 2A for API) and integrated with ``scipy.integrate.quad``; the
generated wind is checked with its sample statistics and ``scipy.signal.welch``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import welch
from scipy.special import beta

from tlp_env.sea import SeaState, wave_components
from tlp_env.sea import gusts as G
from tlp_env.sea import wind_spectra as W

RECORD = 36_000.0  # 10 h record [s]
DT = 0.5  # sampling interval [s]: Nyquist 1 Hz, twice the highest gust frequency (0.5 Hz)


# --------------------------------------------------------------------------------------------
# independent formulas
# --------------------------------------------------------------------------------------------
def npd_ref(f: float, u0: float, z: float) -> float:
    """NPD spectrum as written in DNV-RP-C205 eq. 2.22 [m^2/s^2/Hz]."""
    ft = 172.0 * f * (z / 10.0) ** (2.0 / 3.0) * (u0 / 10.0) ** -0.75
    return 320.0 * (u0 / 10.0) ** 2 * (z / 10.0) ** 0.45 / (1.0 + ft**0.468) ** (5.0 / (3 * 0.468))


def api_ref(f: float, u10: float, z: float) -> float:
    """API RP 2A spectrum with the 1/8 power-law profile and I(z) [m^2/s^2/Hz]."""
    uz = u10 * (z / 10.0) ** 0.125
    i = 0.15 * (z / 20.0) ** (-0.125 if z <= 20.0 else -0.275)
    fp = 0.025 * uz / z
    return (i * uz) ** 2 / fp / (1.0 + 1.5 * f / fp) ** (5.0 / 3.0)


def record(comps: G.GustComponents, t_end: float = RECORD) -> np.ndarray:
    """u'(t) sampled every DT over [0, t_end), in chunks (numpy reference sum)."""
    t = np.arange(0.0, t_end, DT)
    u = np.empty_like(t)
    for k in range(0, t.size, 8000):
        u[k:k + 8000] = (np.cos(np.outer(t[k:k + 8000], comps.omega) + comps.phase)
                         @ comps.amplitude[0])
    return u


def sample_variance_rms(comps: G.GustComponents, t_end: float) -> float:
    """RMS deviation [m^2/s^2] of the sample variance of a fixed-amplitude random-phase sum.

    Over a record of length T the sample variance differs from sum a^2/2 only by the beats
    of component pairs, a_i a_j <cos((w_i - w_j) t + dphi)>, whose time average has
    RMS |sinc((w_i - w_j) T / 2)| / sqrt(2) over random phases.
    """
    a, w = comps.amplitude[0], comps.omega
    x = (w[:, None] - w[None, :]) * t_end / 2.0
    sinc = np.sinc(x / np.pi)
    iu = np.triu_indices(a.size, 1)
    return float(np.sqrt(np.sum(((a[:, None] * a[None, :]) * sinc)[iu] ** 2 / 2.0)))


# --------------------------------------------------------------------------------------------
# the standards' relations
# --------------------------------------------------------------------------------------------
def test_npd_relations_closed_form():
    """Profile, intensity, averaging factor and spectrum against the written formulas."""
    u0, z = 20.0, 35.0
    c = 0.0573 * math.sqrt(1 + 0.148 * u0)
    assert W.npd_mean_profile(u0, z) == pytest.approx(u0 * (1 + c * math.log(3.5)), rel=1e-14)
    assert W.npd_turbulence_intensity(u0, 10.0) == pytest.approx(0.06 * (1 + 0.043 * 20))
    iu = 0.06 * (1 + 0.043 * u0) * 3.5**-0.22
    assert W.npd_turbulence_intensity(u0, z) == pytest.approx(iu, rel=1e-14)
    assert W.npd_averaging_factor(u0, z, 600.0) == pytest.approx(
        1 - 0.41 * iu * math.log(600 / 3600), rel=1e-14)
    assert W.npd_averaging_factor(u0, z, 3600.0) == 1.0
    for f in (1e-4, 3e-3, 0.05, 0.7):
        assert W.npd_spectrum(f, u0, z) == pytest.approx(npd_ref(f, u0, z), rel=1e-13)
        assert W.api_spectrum(f, 20.0 * 3.5**0.125, z) == pytest.approx(api_ref(f, 20.0, z),
                                                                          rel=1e-13)
    # the whole NPD spectrum integrates to the beta-function closed form used for the gust scale
    n = 0.468
    closed = (320 * (u0 / 10) ** 2.75 * (z / 10) ** (0.45 - 2 / 3) / 172
              * beta(1 / n, 2 / (3 * n)) / n)
    integral = quad(npd_ref, 0, np.inf, args=(u0, z), limit=400)[0]
    assert integral == pytest.approx(closed, rel=1e-6)  # quad's own accuracy


def test_api_spectrum_integrates_to_sigma_squared():
    for z in (5.0, 20.0, 60.0):
        uz = 25.0 * (z / 10.0) ** 0.125
        sigma = float(W.api_turbulence_intensity(z)) * uz
        total = quad(lambda f, z=z, uz=uz: float(W.api_spectrum(f, uz, z)), 0, np.inf,
                     limit=400)[0]
        assert total == pytest.approx(sigma**2, rel=1e-6)


def test_npd_u0_from_reference_inverts_the_profile():
    for speed, h in ((20.0, 10.0), (20.0, 40.0), (-15.0, 3.0), (35.0, 100.0)):
        u0 = W.npd_u0_from_reference(speed, h)
        assert W.npd_mean_profile(u0, h) == pytest.approx(speed, rel=1e-13)
    assert W.npd_u0_from_reference(20.0, 10.0) == 20.0


# --------------------------------------------------------------------------------------------
# profiles and gust scale (kernel parameters)
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("spectrum", ["steady", "npd", "api"])
@pytest.mark.parametrize("h", [10.0, 40.0])
def test_mean_profile_passes_through_wind_speed(spectrum, h):
    """The mean at the reference height is ``wind_speed`` (the 1-hour mean stays the input)."""
    sea = SeaState(wind_speed=20.0, wind_spectrum=spectrum, wind_reference_height=h)
    assert G.mean_wind_speed(sea, h) == pytest.approx(20.0, rel=1e-14)
    assert G.mean_wind_speed(sea, -1.0) == 0.0 and G.mean_wind_speed(sea, 0.0) == 0.0


def test_steady_profile_is_eq_101_bit_for_bit():
    from tlp_env.sea import wind_velocity

    sea = SeaState(wind_speed=-17.0, wind_reference_height=12.0, wind_exponent=9.0)
    z = np.linspace(-3.0, 80.0, 57)
    assert np.array_equal(G.mean_wind_speed(sea, z), wind_velocity(sea, z))


def test_profile_parameters_against_independent_formulas():
    """The plain-float kernel parameters reproduce each standard's mean profile."""
    z = np.array([1.0, 5.0, 10.0, 20.0, 35.0, 70.0])
    npd = SeaState(wind_speed=20.0, wind_spectrum="npd", wind_reference_height=10.0)
    c = 0.0573 * math.sqrt(1 + 0.148 * 20.0)
    np.testing.assert_allclose(G.mean_wind_speed(npd, z), 20.0 * (1 + c * np.log(z / 10)),
                               rtol=1e-14)
    api = SeaState(wind_speed=20.0, wind_spectrum="api")
    np.testing.assert_allclose(G.mean_wind_speed(api, z), 20.0 * (z / 10) ** 0.125, rtol=1e-14)
    p = G.wind_profile(api)
    assert all(isinstance(v, (int, float)) for v in p)


# --------------------------------------------------------------------------------------------
# generated gusts
# --------------------------------------------------------------------------------------------
def test_npd_generated_wind_variance_spectrum_and_mean():
    """NPD at 20 m/s, 10 m: sample variance, Welch spectrum and mean of a 10 h record.

    Tolerances: the sample variance of a sum of fixed-amplitude random-phase cosines deviates
    from ``sum a^2 / 2`` only through the beats of component pairs, RMS computed by
    :func:`sample_variance_rms` (0.8 % here); 4 RMS is allowed (a Gaussian process would
    scatter more: about 800 independent samples of 2 T_L = 90 s, 5 % RMS). The discrete sum
    itself matches the band integral of the spectrum to 0.1 % (log-midpoint rule). Welch:
    octave bands from 0.01 to 0.32 Hz hold >= 41 Welch bins and >= 18 components: Hann
    leakage across band edges (<= 2 bins: 5 %) plus line discreteness (half a line: 3 %) give
    8 %. Mean: RMS of the time average of the components, sqrt(sum a^2 sinc^2 / 2), 8 mm/s
    here; 5 RMS allowed.
    """
    sea = SeaState(wind_speed=20.0, wind_spectrum="npd", seed=11)
    comps = G.gust_components(sea)
    assert comps.omega.size == sea.wind_components == 200
    f_lo, f_hi = sea.wind_frequency_min, sea.wind_frequency_max
    band = quad(npd_ref, f_lo, f_hi, args=(20.0, 10.0), limit=400, points=[1e-3, 1e-2, 1e-1])[0]
    target = 0.5 * float(np.sum(comps.amplitude[0] ** 2))
    assert target == pytest.approx(band, rel=1e-3)
    u = record(comps)
    tol = 4.0 * sample_variance_rms(comps, RECORD)
    assert abs(u.var() - target) <= tol, (u.var(), target, tol)
    # turbulence intensity at 10 m: the in-band NPD value; ISO 19901-1's I_u relation is lower
    ti = u.std() / 20.0
    iso = 0.06 * (1 + 0.043 * 20.0)
    assert iso == pytest.approx(0.1116)
    assert ti == pytest.approx(math.sqrt(band) / 20.0, rel=0.02)
    assert 1.04 < ti / iso < 1.13  # documented inconsistency of the two relations (sea.md)
    f, p = welch(u, fs=1.0 / DT, nperseg=8192)
    df = f[1] - f[0]
    for lo in 0.01 * 2.0 ** np.arange(5):
        m = (f >= lo) & (f < 2 * lo)
        ref = quad(npd_ref, f[m][0] - df / 2, f[m][-1] + df / 2, args=(20.0, 10.0))[0]
        assert np.sum(p[m]) * df == pytest.approx(ref, rel=0.08), lo
    a, w = comps.amplitude[0], comps.omega
    mean_rms = math.sqrt(np.sum(a**2 * np.sinc(w * RECORD / 2 / np.pi) ** 2 / 2))
    assert abs(u.mean()) <= 5 * mean_rms
    # the hull's wind at the reference height is mean + band gust
    t = np.arange(0.0, 200.0, DT)
    np.testing.assert_allclose(G.wind_speed_at(sea, 10.0, t, tail=False),
                               20.0 + record(comps, 200.0),
                               rtol=0, atol=1e-12)


def test_api_generated_wind_variance():
    """API at 25 m/s at 30 m: sample variance against the band integral (tolerance as above)."""
    sea = SeaState(wind_speed=25.0, wind_spectrum="api", wind_reference_height=30.0, seed=4)
    comps = G.gust_components(sea)
    u10 = 25.0 * (10.0 / 30.0) ** 0.125
    band = quad(api_ref, sea.wind_frequency_min, sea.wind_frequency_max, args=(u10, 30.0),
                limit=400, points=[1e-3, 1e-2, 1e-1])[0]
    target = 0.5 * float(np.sum(comps.amplitude[0] ** 2))
    assert target == pytest.approx(band, rel=1e-3)
    u = record(comps)
    assert abs(u.var() - target) <= 4.0 * sample_variance_rms(comps, RECORD)


def test_gust_seeding_own_stream():
    """Same seed, same gusts; the waves' n_components does not change them; the waves keep
    ``default_rng(seed)`` exactly."""
    sea = SeaState(hs=9.0, wind_speed=20.0, wind_spectrum="npd", seed=5)
    a = G.gust_components(sea)
    b = G.gust_components(sea.replace(n_components=37, hs=3.0))
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x, y)
    c = G.gust_components(sea.replace(seed=6))
    assert not np.array_equal(a.phase, c.phase)
    expected = np.random.default_rng(np.random.SeedSequence(5, spawn_key=(1,))).uniform(
        0.0, 2 * math.pi, 200)
    assert np.array_equal(a.phase, expected)
    waves = wave_components(sea.replace(wind_spectrum="steady"), 415.0)
    gusty = wave_components(sea, 415.0)
    assert np.array_equal(waves.phase, gusty.phase)
    assert np.array_equal(waves.phase,
                          np.random.default_rng(5).uniform(0.0, 2 * math.pi, sea.n_components))


def test_steady_has_no_gust_components():
    for sea in (SeaState(wind_speed=20.0), SeaState(wind_spectrum="npd"),
                SeaState(wind_spectrum="api", wind_speed=0.0)):
        comps = G.gust_components(sea)
        assert comps.omega.size == comps.amplitude.size == comps.phase.size == 0
        assert not sea.has_gusts
    sea = SeaState(wind_speed=20.0)
    z = np.array([2.0, 10.0, 30.0])
    np.testing.assert_array_equal(G.wind_speed_at(sea, z, 123.0), G.mean_wind_speed(sea, z))


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"wind_spectrum": "kaimal"}, "wind_spectrum"),
        ({"wind_components": 0}, "wind_components"),
        ({"wind_components": 10001}, "wind_components"),
        ({"wind_components": 2.0}, "wind_components"),
        ({"wind_frequency_min": 0.0}, "wind_frequency_min"),
        ({"wind_frequency_min": 1e300}, "wind_frequency_min"),
        ({"wind_frequency_max": 1e-4}, "wind_frequency_max"),
        ({"wind_frequency_max": 11.0}, "wind_frequency_max"),
    ],
)
def test_wind_field_validation(kwargs, field):
    with pytest.raises(ValueError, match=rf"^SeaState\.{field} must be"):
        SeaState(**kwargs)


def test_wind_fields_round_trip():
    sea = SeaState(wind_speed=20.0, wind_spectrum="api", wind_components=64,
                   wind_frequency_min=1e-3, wind_frequency_max=0.2)
    assert SeaState.from_dict(sea.to_dict()) == sea
    assert SeaState().wind_spectrum == "steady" and SeaState().wind_components == 200
