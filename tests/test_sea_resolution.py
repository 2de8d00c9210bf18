"""The time step resolves every wave component of the sea (issue 23).

A sea whose shortest component period is close to (or below) the stability-limited step
gave garbage: PM Hs 1 mm at the default Tp (0.16 s) had 3.4 m of surge standard deviation
against 7.7e-6 m at a fine step. The step now adapts to
``timestep.STEPS_PER_WAVE_PERIOD`` (40) steps per shortest component period; a fixed
``numerics.dt`` that does not is refused in one line (``tests/test_cli_errors.py``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tlp_env import SeaState, presets, simulate
from tlp_env.model.timestep import STEPS_PER_WAVE_PERIOD
from tlp_env.sea import wave_components

DURATION, STATS_FROM = 150.0, 60.0  # statistics after the 60 s wave ramp


def _surge_std(cfg, sea):
    res = simulate(cfg, sea, DURATION)
    return float(np.std(res.surge[res.time >= STATS_FROM])), res.dt


@pytest.mark.parametrize("hs", [0.001, 0.01, 0.1, 1.0, 3.0, 9.0, 20.0])
def test_response_is_converged_in_the_time_step_for_every_hs(hs):
    """Surge standard deviation at the default step against a quarter of it (160 steps per
    shortest period, converged: measured within 1 % of 80 steps). Tolerance 10 % (issue 23):
    measured within 0.6 % at these heights (the worst between them, 8.5 % at Hs 4 cm, is
    the hull's lightly damped pitch resonance, 0.65 s, driven by a few discrete
    components); before, Hs 1 mm was off by a factor 4e5 and Hs 1 cm by 5."""
    cfg = presets.quarter_issc()
    sea = SeaState(hs=hs, seed=2)
    std, dt = _surge_std(cfg, sea)
    shortest = 2.0 * math.pi / float(np.max(wave_components(sea, cfg.site.depth).omega))
    assert dt <= shortest / STEPS_PER_WAVE_PERIOD * (1.0 + 1e-12)
    reference, _ = _surge_std(cfg.replace(**{"numerics.dt": dt / 4.0}), sea)
    assert std == pytest.approx(reference, rel=0.10), (std, reference, dt)


def test_a_fixed_step_that_does_not_resolve_the_sea_is_refused():
    cfg = presets.quarter_issc().replace(**{"numerics.dt": 0.01})
    with pytest.raises(ValueError, match=r"numerics.dt = 0.01 s does not resolve the sea"):
        simulate(cfg, SeaState(hs=0.001), 10.0)
    simulate(cfg, SeaState(hs=0.001, tp=10.0), 10.0)  # the same step resolves longer waves


def test_the_step_of_an_ordinary_sea_is_unchanged():
    """Hs >= 3 m: the stability and drag limits are below the resolution limit."""
    cfg = presets.quarter_issc()
    for hs in (3.0, 9.0, 15.0):
        res = simulate(cfg, SeaState(hs=hs), 1.0)
        shortest = 2.0 * math.pi / SeaState(hs=hs).cutoff_frequency
        assert res.dt < shortest / STEPS_PER_WAVE_PERIOD
