"""Tests of ``tlp_env.sea.current_variation``: OU variation and eddy ramp of the tidal current.

The process statistics are compared with the Ornstein-Uhlenbeck closed forms (mean 0,
standard deviation sigma, autocorrelation exp(-lag / tau)) over a long record; every
tolerance is a multiple of the estimator's standard error for that record.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tlp_env.sea import SeaState, current_profile_parts, current_velocity
from tlp_env.sea import current_variation as CV

SIGMA, TAU = 0.2, 100.0  # [m/s], [s]
RECORD = 2000 * TAU  # 2000 correlation times [s]


@pytest.fixture(scope="module")
def ou():
    sea = SeaState(current_tidal=1.0, current_std=SIGMA, current_timescale=TAU, seed=21)
    cv = CV.CurrentVariation(sea)
    return sea, cv, cv.knots(RECORD)


def test_knot_interval():
    assert CV.knot_interval(SeaState(current_timescale=3600.0)) == 1.0
    assert CV.knot_interval(SeaState(current_timescale=10.0)) == pytest.approx(0.2)
    assert CV.knot_interval(SeaState(current_timescale=TAU)) == 1.0


def test_ou_mean_std_and_correlation_time(ou):
    """Sample statistics of 2000 tau of knots against sigma and tau.

    Standard errors for an OU record of length T = 2000 tau (n = T / D knots):
    mean sigma sqrt(2 tau / T) = 0.032 sigma; sample variance sigma^2 sqrt(2 tau / T)
    = 3.2 % (so 1.6 % on sigma); autocorrelation at lag tau sqrt(0.59 tau / T) = 0.017
    (Bartlett's formula for an AR(1) with coefficient exp(-D / tau)); the lag-one estimate
    of tau, -D / ln(r_1), has relative error sqrt(2 tau / T) = 3.2 %. Four standard errors
    are allowed.
    """
    _, cv, x = ou
    se = math.sqrt(2 * TAU / RECORD)
    assert abs(x.mean()) <= 4 * SIGMA * se
    assert x.std() == pytest.approx(SIGMA, rel=4 * se / 2)
    lag = round(TAU / cv.interval)
    xc = x - x.mean()
    r_tau = np.dot(xc[:-lag], xc[lag:]) / np.dot(xc, xc)
    assert abs(r_tau - math.exp(-1.0)) <= 4 * math.sqrt(0.59 * TAU / RECORD)
    r1 = np.dot(xc[:-1], xc[1:]) / np.dot(xc, xc)
    assert -cv.interval / math.log(r1) == pytest.approx(TAU, rel=4 * se)


def test_stationary_start():
    """x(0) ~ N(0, sigma^2): over 400 seeds the start values have std sigma (SE 3.5 %)."""
    starts = np.array([CV.CurrentVariation(SeaState(current_std=SIGMA, seed=s)).knots(0.0)[0]
                       for s in range(400)])
    assert starts.std() == pytest.approx(SIGMA, rel=4 * 0.5 / math.sqrt(400) * math.sqrt(2))
    assert abs(starts.mean()) <= 4 * SIGMA / math.sqrt(400)


def test_chunk_independence(ou):
    """Knots of [0, T] are identical whatever T and whatever order they are asked in."""
    sea, _, x = ou
    a = CV.CurrentVariation(sea)
    first = a.knots(5_000.0)
    later = a.knots(20_000.0)
    b = CV.CurrentVariation(sea)
    big = b.knots(20_000.0)
    assert np.array_equal(first, big[: first.size]) and np.array_equal(later, big)
    assert np.array_equal(big, x[: big.size])
    c = CV.CurrentVariation(sea)
    t = np.array([19_000.0, 3.3, 7_777.7, 0.0])
    np.testing.assert_array_equal(c.value(t), CV.CurrentVariation(sea).value(t[::-1])[::-1])
    # interpolation reproduces the knots at knot times and is linear between them
    k = np.arange(0, 50)
    np.testing.assert_array_equal(c.value(k * c.interval), x[:50])
    mid = c.value((k[:-1] + 0.5) * c.interval)
    np.testing.assert_allclose(mid, 0.5 * (x[:49] + x[1:50]), rtol=0, atol=1e-15)


def test_defaults_constant_current_no_randomness(monkeypatch):
    sea = SeaState(current_tidal=0.7)
    assert not sea.has_current_variation

    def no_rng(*_a, **_k):  # pragma: no cover - must not be called
        raise AssertionError("random numbers drawn")

    monkeypatch.setattr(np.random, "default_rng", no_rng)
    t = np.linspace(0.0, 10_000.0, 101)
    u = CV.surface_current(sea, t)
    assert u.dtype == float and np.all(u == 0.7)
    assert CV.surface_current_at_start(sea) == 0.7
    assert np.all(CV.CurrentVariation(sea).knots(1000.0) == 0.0)
    x = np.linspace(0.0, 415.0, 30)
    np.testing.assert_array_equal(CV.current_velocity_at(sea, x, 415.0, 0.0),
                                  current_velocity(sea, x, 415.0))


def test_profile_parts_are_the_terms_of_eq_102():
    d, x = 415.0, np.linspace(0.0, 500.0, 41)
    xi = np.minimum(x / d, 1.0)  # eq 102 below the surface, the surface value above it
    terms = {"power": (xi ** (1 / 7), xi * 0.13),
             "uniform": (np.ones(x.size), np.full(x.size, 0.13))}
    for profile, (tidal_ref, wind_ref) in terms.items():
        sea = SeaState(current_tidal=-1.1, current_wind=0.13, current_profile=profile)
        factor, wind = current_profile_parts(sea, x, d)
        # closed form against the same closed form: rounding only (1e-15)
        np.testing.assert_allclose(factor, tidal_ref, rtol=1e-15, atol=0.0)
        np.testing.assert_allclose(wind, wind_ref, rtol=1e-15, atol=0.0)
        # the kernel's split gives the steady profile bit for bit (same process)
        np.testing.assert_array_equal(factor * sea.current_tidal + wind,
                                      current_velocity(sea, x, d))


def test_ramp_half_cosine():
    sea = SeaState(current_tidal=0.2, current_ramp_to=1.4, current_ramp_start=100.0,
                   current_ramp_duration=400.0)
    t = np.array([0.0, 99.9, 100.0, 200.0, 300.0, 400.0, 500.0, 501.0, 1e5])
    expected = 0.2 + 1.2 * 0.5 * (1 - np.cos(np.pi * np.clip((t - 100.0) / 400.0, 0, 1)))
    np.testing.assert_allclose(CV.surface_current(sea, t), expected, rtol=0, atol=1e-15)
    assert CV.surface_current(sea, 500.0) == 1.4 and CV.surface_current(sea, 1e5) == 1.4
    assert CV.surface_current(sea, 300.0) == pytest.approx(0.8, abs=1e-15)  # midpoint
    # zero slope at both ends (half cosine): one-sided differences O(dt)
    dt = 1e-3
    assert abs(float(CV.surface_current(sea, 100.0 + dt)) - 0.2) < 1e-5
    assert abs(float(CV.surface_current(sea, 500.0 - dt)) - 1.4) < 1e-5
    step = sea.replace(current_ramp_duration=0.0)
    np.testing.assert_array_equal(CV.surface_current(step, [99.0, 100.0]), [0.2, 1.4])
    ramp = CV.current_ramp(sea)
    assert ramp == CV.CurrentRamp(0.2, 1.4, 100.0, 400.0)
    # ramp plus OU: the variation rides on the ramp
    both = sea.replace(current_std=0.1, current_timescale=60.0, seed=3)
    cv = CV.CurrentVariation(both)
    np.testing.assert_allclose(CV.surface_current(both, t, cv),
                               expected + cv.value(t), rtol=0, atol=1e-15)
    assert CV.surface_current_at_start(both) == pytest.approx(0.2 + cv.knots(0.0)[0])


def test_check_ramp_within():
    sea = SeaState(current_ramp_to=1.0, current_ramp_start=500.0, current_ramp_duration=200.0)
    CV.check_ramp_within(sea, 700.0)
    with pytest.raises(ValueError, match=r"current_ramp_start \+ SeaState\.current_ramp_"
                                         r"duration must be <= the run duration 600 s"):
        CV.check_ramp_within(sea, 600.0)
    CV.check_ramp_within(SeaState(current_ramp_start=1e6), 10.0)  # no ramp: nothing to check


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"current_std": -0.1}, r"^SeaState\.current_std must be in \[0, 5\] m/s"),
        ({"current_std": math.nan}, r"^SeaState\.current_std must be"),
        ({"current_timescale": 0.0}, r"^SeaState\.current_timescale must be in \[10, 1e\+07\] s"),
        ({"current_timescale": -5.0}, r"^SeaState\.current_timescale must be"),
        ({"current_ramp_start": -1.0}, r"^SeaState\.current_ramp_start must be >= 0 s"),
        ({"current_ramp_duration": -1.0}, r"^SeaState\.current_ramp_duration must be >= 0 s"),
        ({"current_ramp_to": math.inf}, r"^SeaState\.current_ramp_to must be a finite speed"),
    ],
)
def test_current_field_validation(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SeaState(**kwargs)


def test_current_fields_round_trip():
    sea = SeaState(current_std=0.1, current_timescale=900.0, current_ramp_to=-0.5,
                   current_ramp_start=60.0, current_ramp_duration=0.0)
    assert SeaState.from_dict(sea.to_dict()) == sea
