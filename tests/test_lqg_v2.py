"""The v2 LQG's target (agents.lqg_target) and the limit cycle it removes (agents.lqg)."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("control")

import tlp_env  # noqa: E402, F401 - registers the ids
from agents.controllers import PassiveV1  # noqa: E402
from agents.episodes import run_episode  # noqa: E402
from agents.lqg import LQGController  # noqa: E402
from agents.lqg_target import move_prices  # noqa: E402
from agents.sea_states import draw_episodes  # noqa: E402
from agents.surge_model import identify_surge_model  # noqa: E402

V2 = "tlp_env/StationKeeping-v2"
#: A validation episode (eddy inside) on which the first v2 LQG design limit-cycled: over
#: 3600 s it returned -8961.8 with 120.6 m of stroke travel where passive returns -7.0
#: (docs/agents.md, "Why the v2 LQG chattered"); over its first 900 s -779.8 and 47.2 m.
CHATTER_SEED = 9_100_057


@pytest.fixture(scope="module")
def v2():
    env = gym.make(V2)
    model = identify_surge_model(env.unwrapped, env_id=V2)
    prices = move_prices(env.unwrapped, model.stroke_max, model.tension, model.stroke_gain,
                         model.rate, float(env.unwrapped.control_dt))
    yield env, model, prices
    env.close()


@functools.cache
def _tendon():
    """The v2 platform's tendon (its diameters)."""
    from tlp_env.env.v2 import v2_platform

    return v2_platform().tendon


def _half_cycle_reward(tension_range: float) -> float:
    """Reward [-] of half a top-tension cycle of ``tension_range`` [N], written from the
    standard and docs/env.md (v2, "Fatigue"), not from the env's code: DNV-RP-C203 curve E
    in seawater with CP (log N = 11.610 - 3 log S above 74.1 MPa, 15.350 - 5 log S below),
    S = SCF (t / 25 mm)^0.2 T / A, the design damage of a 1 s step 1 / (10 x 20 years)."""
    cfg = _tendon()
    area = math.pi * (cfg.outer_diameter ** 2 - cfg.inner_diameter ** 2) / 4.0
    t = (cfg.outer_diameter - cfg.inner_diameter) / 2.0
    scf = 1.0 + 6.0 * 0.05 * math.exp(-math.sqrt(t / cfg.outer_diameter))
    stress = scf * (t / 0.025) ** 0.2 * tension_range / area / 1e6
    log_n = (11.610 - 3.0 * math.log10(stress) if stress >= 10 ** ((11.610 - 6.0) / 3.0)
             else 15.350 - 5.0 * math.log10(stress))
    design_step = 1.0 / (10.0 * 20.0 * 365.25 * 86400.0)
    return 0.5 / 10.0 ** log_n / design_step


def test_the_fatigue_price_is_the_standards_half_cycle(v2):
    """A full +/-3 m stroke cycle (13.5 MN) costs about 3.5e-7 of damage, 2200 in reward
    (docs/env.md): its half is the price of 60 grid steps. Same arithmetic in another order:
    1e-9 relative."""
    _, model, prices = v2
    assert len(prices.grid) == 61 and prices.grid[prices.zero] == 0.0
    for j in (5, 30, 60):
        want = _half_cycle_reward(model.stroke_gain * j * 0.1)
        assert prices.fatigue[j] == pytest.approx(want, rel=1e-9), j
    assert 2 * prices.fatigue[60] == pytest.approx(2200.0, rel=0.05)
    # energy: w_e = 0.1 per step at rated power, 0.2 m/s: 0.5 per metre of pull-in
    assert prices.energy == pytest.approx(0.1 / 0.2, rel=1e-12)


def _reference_target(force: float, model, prices, horizon=3600.0) -> int:
    """Brute force of the documented cost from the neutral stroke (no reversal yet): offset
    over the horizon + energy of the pull-in + the half cycle of its tension range, with
    the fatigue price of the standard (:func:`_half_cycle_reward`)."""
    best, i_best = math.inf, None
    for j, s in enumerate(prices.grid):
        y = force * model.length / (model.tension + model.stroke_gain * s)
        cost = horizon * (y / 22.5) ** 2
        if s > 0:
            cost += 0.5 * s * (1.0 + model.stroke_gain * 0.5 * s / model.tension)
        if j != prices.zero:
            cost += _half_cycle_reward(model.stroke_gain * abs(j - prices.zero) * 0.1)
        if cost < best:
            best, i_best = cost, j
    return i_best


@pytest.mark.parametrize("offset", [0.0, 0.5, 2.0, 5.0, 10.0, 20.0, -5.0])
def test_the_target_from_neutral_is_the_cheapest_stroke(v2, offset):
    """From the neutral stroke the target is the brute-force minimum of offset + energy +
    fatigue (a discrete argmin: exact); it never pays out (a pay-out raises the offset and
    costs fatigue: the first design paid out to -3 m whenever the margin made its cost
    flat)."""
    _, model, prices = v2
    force = model.tension * offset / model.length
    z = prices.zero
    i, i_rev = prices.choose(force * model.length / 22.5, z, z, 3600.0, 0.0, 1.0)
    assert i == _reference_target(force, model, prices), offset
    assert i_rev == z and prices.grid[i] >= 0.0
    # a margin below which the offset is free: the target stays (the old design: -3 m)
    assert prices.choose(force * model.length / 22.5, z, z, 3600.0, 0.05, 1.0)[0] >= z
    if offset in (0.0, 0.5):
        assert i == z  # too small an offset to pay for any pull-in


def test_a_force_dithering_at_the_pay_back_threshold_moves_the_target_once(v2):
    """The limit cycle of the first design, synthetically: a force oscillating by +/-10 %
    about an offset at which a pull-in pays back (5 m), for an hour of 1 s steps, as the
    force estimate did on the eddy episodes. The target path may rise (each rise pays) but
    never reverses: a reversal raises the offset and closes a fatigue cycle."""
    _, model, prices = v2
    z = prices.zero
    i, i_rev, path = z, z, []
    for k in range(3600):
        y0 = 5.0 * (1.0 + 0.1 * math.sin(2.0 * math.pi * k / 300.0))
        force = model.tension * y0 / model.length
        i, i_rev = prices.choose(force * model.length / 22.5, i, i_rev, 3600.0, 0.0, 1.0)
        path.append(i)
    steps = np.diff(path)
    assert np.all(steps >= 0) and i_rev == z and path[-1] > z
    assert np.count_nonzero(steps) <= 10  # a few rises, then it holds


def test_the_v2_lqg_does_not_chatter_on_the_eddy_episode():
    """The regression: 900 s of the validation episode on which the first design chattered
    (-779.8, 47.2 m of travel, where passive scores -0.58). The committed v2 LQG must
    stay within 5 of passive's return (a single 0 -> -3 m -> 0 stroke cycle costs 69 in
    fatigue alone; the measured difference is 0.00) and travel less than 3 m (one stroke
    end to neutral; measured 0.0 m)."""
    env = gym.make(V2, episode_seconds=900.0)
    passive_env = gym.make("tlp_env/Passive-v2", episode_seconds=900.0)
    try:
        sea, regime = draw_episodes(1, CHATTER_SEED, env.unwrapped.sea_distribution)[0]
        assert regime == {"storm": False, "eddy": "inside"}
        passive = run_episode(passive_env, PassiveV1(layout="v2"), sea, CHATTER_SEED)
        lqg = run_episode(env, LQGController(layout="v2"), sea, CHATTER_SEED)
    finally:
        env.close()
        passive_env.close()
    assert lqg.steps == passive.steps == 900 and not lqg.failure
    assert lqg.reward > passive.reward - 5.0, (lqg.reward, passive.reward)
    assert lqg.travel < 3.0, lqg.travel


def test_the_v1_lqg_state_and_the_v2_state_have_one_layout():
    """Both layouts keep an (n, STATE_SIZE) state; the v2 target's indices are on the grid
    and the command follows it (a large measured offset pulls in)."""
    from agents.lqg import STATE_SIZE
    from agents.observations import layout

    lay = layout("v2")
    ctrl = LQGController(layout="v2")
    obs = np.zeros(lay.size, np.float32)
    obs[lay.index["surge"]] = 10.0 / lay.unit["surge"]
    obs[lay.index["current"]] = 1.5 / lay.unit["current"]
    a, state = ctrl.predict(obs)
    assert state.shape == (1, STATE_SIZE) and np.isfinite(state).all()
    for _ in range(30):
        a, state = ctrl.predict(obs, state)
    assert a.shape == (1,) and 0.0 < a[0] <= 1.0
    assert 0 <= state[0, 6] < 61 and state[0, 6] == int(state[0, 6])
