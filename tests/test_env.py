"""The Gymnasium environment: API checkers, seeding, the sea-state distribution, the
physics of the tensioner, every termination reason, action handling, vector envs, pickling,
rendering and the logger hooks.

Physics checks compare with closed-form expectations (the tension gained per metre of
stroke is ``rho g A_wp``); statistical checks use fixed seeds, so they are deterministic.
"""

from __future__ import annotations

import json
import pickle
import subprocess
import sys
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import tlp_env  # noqa: E402
from tlp_env import SeaState, TLPEnv, presets  # noqa: E402
from tlp_env.env import (  # noqa: E402
    ENV_ID_PASSIVE,
    ENV_ID_STATION_KEEPING,
    FAILURE_REASONS,
    OBSERVATION,
)
from tlp_env.model.model import Actuator  # noqa: E402
from tlp_env.sea.distribution import SeaStateDistribution, jonswap_gamma_dnv  # noqa: E402

IDS = [ENV_ID_STATION_KEEPING, ENV_ID_PASSIVE]
STILL = SeaState()
CURRENT = SeaState(current_tidal=1.5)
STEP_KEYS = {"reward_alive", "reward_offset", "reward_tension", "reward_effort",
             "reward_failure", "cost", "failure", "time", "surge", "pitch", "setdown",
             "tension_top", "tension_bottom", "tension_min", "tension_max", "stroke",
             "action_clipped", "action_invalid"}


def _hold(env, value: float, n: int, sea: SeaState | None = None):
    """Reset on ``sea`` (if given) and hold the action ``value`` for ``n`` steps; returns
    the infos and the last (terminated, reward)."""
    if sea is not None:
        env.reset(seed=0, options={"sea_state": sea})
    infos, terminated, reward = [], False, 0.0
    a = np.array([value], dtype=np.float32)
    for _ in range(n):
        obs, reward, terminated, truncated, info = env.step(a)
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        assert obs in env.observation_space
        assert truncated is False
        infos.append(info)
        if terminated:
            break
    return infos, terminated, reward


# ------------------------------------------------------------------ API checkers
@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # the render modes are checked below on a bare env: "human" would spawn a viewer
        check_env(env.unwrapped, skip_render_check=True)
    messages = [str(w.message) for w in caught if "gymnasium" in str(w.filename).lower()
                or "env_checker" in str(w.filename)]
    assert messages == []
    env.close()


def test_gymnasium_check_env_rgb_array():
    from gymnasium.utils.env_checker import check_env

    env = TLPEnv(render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*not having a spec")
        check_env(env)  # no spec: checks render() of this render mode only
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env(env_id):
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    env = gym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_checker.check_env(env, warn=True)
    assert [str(w.message) for w in caught if "stable_baselines3" in str(w.filename)] == []


# ------------------------------------------------------------------ registration
def test_registration_and_time_limit():
    assert ENV_ID_STATION_KEEPING in gym.registry and ENV_ID_PASSIVE in gym.registry
    env = gym.make(ENV_ID_STATION_KEEPING)
    assert env.spec.max_episode_steps == 600
    assert env.unwrapped.actuation is True
    assert gym.make(ENV_ID_PASSIVE).unwrapped.actuation is False
    assert gym.spec(ENV_ID_STATION_KEEPING).max_episode_steps == 600  # registered
    env = gym.make(ENV_ID_STATION_KEEPING, control_dt=0.5, episode_seconds=60.0)
    # the kwargs' limit is the env's own (an inner TimeLimit); env.spec shows the
    # registered default of the outer one gymnasium.make adds
    assert env.unwrapped.max_episode_steps == 120
    env.reset(seed=0, options={"sea_state": CURRENT})
    assert env.unwrapped.episode_metadata()["max_episode_steps"] == 120
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)  # given max_episode_steps: no warning
        longer = gym.make(ENV_ID_STATION_KEEPING, episode_seconds=900.0,
                          max_episode_steps=900)
    with pytest.warns(UserWarning, match="pass max_episode_steps=1000 to gymnasium.make"):
        gym.make(ENV_ID_STATION_KEEPING, episode_seconds=1000.0)  # truncated at 600
    assert longer.spec.max_episode_steps == 900
    env = gym.make(ENV_ID_STATION_KEEPING, episode_seconds=5.0)
    env.reset(seed=0, options={"sea_state": CURRENT})
    for k in range(5):
        _, _, terminated, truncated, _ = env.step(np.zeros(1, np.float32))
        assert not terminated
        assert truncated == (k == 4)


def test_core_imports_without_gymnasium():
    code = ("import sys; sys.modules['gymnasium'] = None; import tlp_env; "
            "assert not hasattr(tlp_env, 'TLPEnv'); print(tlp_env.presets.quarter_issc().draft)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "35.0"


# ------------------------------------------------------------------ seeding and options
def test_reset_determinism_and_seeds():
    env = TLPEnv()
    obs1, info1 = env.reset(seed=42)
    steps1 = [env.step(np.array([0.3], np.float32))[0] for _ in range(3)]
    obs2, info2 = env.reset(seed=42)
    steps2 = [env.step(np.array([0.3], np.float32))[0] for _ in range(3)]
    assert info1["sea_state"] == info2["sea_state"]
    np.testing.assert_array_equal(obs1, obs2)
    np.testing.assert_array_equal(np.array(steps1), np.array(steps2))
    seas = [env.reset(seed=s)[1]["sea_state"] for s in range(8)]
    assert len({json.dumps(s, sort_keys=True) for s in seas}) == 8
    assert len({s["seed"] for s in seas}) == 8


def test_reset_draws_from_the_distribution():
    """``reset(seed)`` draws ``sea_distribution.sample`` from the seeded ``np_random``."""
    from gymnasium.utils import seeding

    dist = SeaStateDistribution(eddy_probability=0.9)
    env = TLPEnv(sea_distribution=dist)
    for seed in (0, 7):
        _, info = env.reset(seed=seed)
        rng, _ = seeding.np_random(seed)
        assert info["sea_state"] == dist.sample(rng).to_dict()


def test_options_pin_the_sea_state():
    env = TLPEnv()
    sea = SeaState(hs=3.0, tp=8.0, spectrum="jonswap", current_tidal=-0.7, seed=5)
    _, info = env.reset(seed=1, options={"sea_state": sea})
    assert info["sea_state"] == sea.to_dict() and env.sea_state == sea
    _, info = env.reset(options={"sea_state": {"hs": 2.0, "current_tidal": 0.4}})
    assert info["sea_state"] == SeaState(hs=2.0, current_tidal=0.4).to_dict()
    assert info["surge"] > 0.0  # the static offset of a +y current
    _, info_neg = env.reset(options={"sea_state": {"current_tidal": -0.4}})
    assert info_neg["surge"] == pytest.approx(-info["surge"], rel=0.05)
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"seastate": sea})
    with pytest.raises(ValueError, match="sea_state"):
        env.reset(options={"sea_state": 3.0})
    with pytest.raises(ValueError, match="hs"):
        env.reset(options={"sea_state": {"hs": -1.0}})


# ------------------------------------------------------------------ the distribution
def test_sea_state_distribution_statistics():
    """4000 draws against the documented distribution (Kolmogorov-Smirnov and binomial
    tests at a fixed seed; thresholds are far from the observed values)."""
    stats = pytest.importorskip("scipy.stats")
    dist = SeaStateDistribution()
    rng = np.random.default_rng(2024)
    seas = [dist.sample(rng) for _ in range(4000)]
    hs = np.array([s.hs for s in seas])
    tp = np.array([s.tp for s in seas])
    assert stats.kstest(hs, dist.hs_cdf).pvalue > 1e-3
    z = (np.log(tp) - dist.tp_log_mean(hs)) / dist.tp_log_std(hs)
    free = tp > dist.tp_min(hs) * (1 + 1e-12)  # not raised by the steepness limit
    assert free.mean() > 0.99
    assert stats.kstest(z[free], "norm").pvalue > 1e-3
    assert np.all(2 * np.pi * hs / (9.81 * tp**2) <= dist.max_steepness * (1 + 1e-9))
    assert 0.8 < np.median(hs) < 1.2 and 0.005 < np.mean(hs > 3.0) < 0.03
    speed = np.array([abs(s.current_tidal) for s in seas])
    in_eddy = speed > dist.background_speed[1]
    assert stats.binomtest(int(in_eddy.sum()), len(seas), dist.eddy_probability).pvalue > 1e-3
    assert np.all(speed <= dist.eddy_speed[1])
    opposing = np.array([s.current_tidal < 0 for s in seas])
    assert stats.binomtest(int(opposing.sum()), len(seas), 0.5).pvalue > 1e-3
    for s in seas[:50]:
        assert s.current_wind == pytest.approx(dist.wind_current_factor * s.wind_speed)
        assert s.gamma == pytest.approx(jonswap_gamma_dnv(s.hs, s.tp))
        assert s.spectrum == "jonswap" and s.wind_speed > 0
    # the tabulated scatter diagram agrees with the draws (chi-square on the main cells)
    he, te = np.arange(0.0, 5.5, 0.5), np.arange(2.0, 14.0, 1.0)
    table = dist.scatter_diagram(he, te)
    assert 0.99 < table.sum() <= 1.0 + 1e-9
    counts, _, _ = np.histogram2d(hs, tp, bins=(he, te))
    expected = table * len(seas)
    big = expected > 20
    chi2 = np.sum((counts[big] - expected[big]) ** 2 / expected[big])
    assert stats.chi2.sf(chi2, big.sum() - 1) > 1e-3


def test_env_resets_follow_the_distribution():
    """Sea states drawn by 150 seeded resets follow the Hs marginal (KS test)."""
    stats = pytest.importorskip("scipy.stats")
    env = TLPEnv()
    hs = [env.reset(seed=1000 + k)[1]["sea_state"]["hs"] for k in range(150)]
    assert stats.kstest(hs, env.sea_distribution.hs_cdf).pvalue > 1e-3


def test_distribution_round_trip_and_validation():
    dist = SeaStateDistribution(eddy_speed=(0.4, 1.2), gamma=2.0)
    again = SeaStateDistribution.from_dict(json.loads(json.dumps(dist.to_dict())))
    assert again == dist
    with pytest.raises(ValueError, match="eddy_probability"):
        SeaStateDistribution(eddy_probability=1.5)
    with pytest.raises(ValueError, match="eddy_speed"):
        SeaStateDistribution(eddy_speed=(2.0, 1.0))
    with pytest.raises(ValueError, match="no field"):
        SeaStateDistribution.from_dict({"hs_scael": 1.0})


# ------------------------------------------------------------------ physics of the tensioner
def test_pulling_in_raises_tension_and_lowers_offset():
    """Steady 1.5 m/s current: holding +1 gives a higher mean top tension and a smaller
    mean offset than holding -1 (the stiffer inverted pendulum)."""
    env = TLPEnv()
    means = {}
    for a in (1.0, -1.0):
        infos, terminated, _ = _hold(env, a, 300, CURRENT)
        assert not terminated
        late = infos[100:]
        means[a] = (np.mean([i["tension_top"] for i in late]),
                    np.mean([abs(i["surge"]) for i in late]))
    assert means[1.0][0] > means[-1.0][0] + 10e6
    assert means[1.0][1] < means[-1.0][1] - 2.0


def test_stroke_acts_through_buoyancy():
    """Still water: the full stroke deepens the draft by 3 m; the top tension rises by
    ``rho g A_wp * 3 m`` (buoyancy of the column) and the set-down by 3 m, within 1 %."""
    env = TLPEnv()
    cfg = env.config
    infos, _, _ = _hold(env, 1.0, 60, STILL)
    last = infos[-1]
    assert last["stroke"] == pytest.approx(3.0, abs=1e-6)
    gain = cfg.site.water_density * cfg.site.gravity * cfg.hull.waterplane_area * 3.0
    assert last["tension_top"] - cfg.tension_top_still == pytest.approx(gain, rel=0.01)
    assert last["setdown"] == pytest.approx(3.0, abs=0.03)


def test_tensioner_rate_and_lag():
    env = TLPEnv()
    infos, _, _ = _hold(env, 1.0, 30, STILL)
    strokes = np.array([i["stroke"] for i in infos])
    assert np.all(np.diff(np.concatenate([[0.0], strokes])) <= 0.2 * 1.0 + 1e-9)
    assert strokes[4] == pytest.approx(1.0, abs=0.02)  # rate-limited ramp, 0.2 m/s
    assert 2.9 < strokes[-1] <= 3.0
    infos, _, _ = _hold(env, -0.5, 30, STILL)
    assert infos[-1]["stroke"] == pytest.approx(-1.5, abs=0.01)


def test_passive_action_has_no_effect():
    env = gym.make(ENV_ID_PASSIVE).unwrapped
    runs = []
    for a in (1.0, -1.0):
        infos, _, _ = _hold(env, a, 20, CURRENT)
        runs.append([(i["surge"], i["tension_top"], i["stroke"]) for i in infos])
    assert runs[0] == runs[1]
    assert all(r[2] == 0.0 for r in runs[0])


# ------------------------------------------------------------------ termination
def _assert_failure(env, value, n, sea, reason):
    infos, terminated, reward = _hold(env, value, n, sea)
    assert terminated, f"expected {reason!r}, episode did not end"
    assert infos[-1]["failure"] == reason and env.failure == reason
    assert reward < 0.0
    assert infos[-1]["reward_failure"] == -env.reward_weights["failure"]
    assert all(i["failure"] == "" for i in infos[:-1])
    return infos


def test_terminates_on_slack():
    """Paying out 15 m in still water loses 34 MN of buoyancy > 23.7 MN bottom tension;
    the cost turns positive (below 10 % of T0) before the tendon goes slack."""
    env = TLPEnv(tensioner=Actuator(stroke_min=-15.0, stroke_max=3.0, rate_max=2.0,
                                    time_constant=0.5))
    infos = _assert_failure(env, -1.0, 60, STILL, "slack")
    assert infos[-1]["tension_min"] <= 0.0
    assert any(i["cost"] > 0.0 for i in infos[:-1])
    assert all(i["cost"] == 0.0 for i in infos[:2])


def test_terminates_on_tension_max():
    env = TLPEnv(tension_limits=(0.1, 1.1))
    infos = _assert_failure(env, 1.0, 60, STILL, "tension_max")
    assert infos[-1]["tension_max"] > 1.1 * env.config.tension_top_still
    assert infos[-1]["cost"] > 0.0


def test_terminates_on_keel_out_of_water():
    """A light hull on an 8 m draft in a regular 9 m-amplitude wave (one component of
    amplitude ``sqrt(2) Hs / 4``): the keel comes out of the water while the tendon stays
    taut."""
    cfg = presets.quarter_issc().replace(**{"tendon.length": 442.0, "hull.mass": 2.0e6})
    env = TLPEnv(config=cfg, actuation=False, wave_ramp=10.0)
    _assert_failure(env, 0.0, 200, SeaState(hs=26.0, n_components=1), "keel_out_of_water")


def test_terminates_on_deck_under_water():
    """A 3 m freeboard in a regular wave of 4.2 m amplitude."""
    cfg = presets.quarter_issc().replace(**{"hull.length": 38.0, "hull.cg_height": 19.0})
    env = TLPEnv(config=cfg, actuation=False, wave_ramp=10.0)
    _assert_failure(env, 0.0, 200, SeaState(hs=12.0, n_components=1), "deck_under_water")


def test_terminates_on_non_finite_state():
    env = TLPEnv()
    _, info0 = env.reset(seed=0, options={"sea_state": CURRENT})
    env.sim_state.z[5] = np.nan  # a corrupted state, as an unstable integration would give
    obs, reward, terminated, truncated, info = env.step(np.zeros(1, np.float32))
    assert terminated and not truncated and info["failure"] == "non_finite"
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    assert all(np.isfinite(v) for v in info.values() if isinstance(v, float))
    assert info["surge"] == pytest.approx(info0["surge"])  # the last finite state
    # stepping on does not touch the broken state
    obs2, reward2, terminated2, _, _ = env.step(np.zeros(1, np.float32))
    assert terminated2 and reward2 == 0.0
    np.testing.assert_array_equal(obs, obs2)


def test_terminates_on_geometry():
    env = TLPEnv()
    env.reset(seed=0, options={"sea_state": CURRENT})
    seg = env.config.tendon.length / env.model.n
    env.sim_state.z[0] = 1.5 * seg  # the first segment would be horizontal
    obs, reward, terminated, _, info = env.step(np.zeros(1, np.float32))
    assert terminated and info["failure"] == "geometry"
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)


def test_failure_reasons_are_documented():
    assert set(FAILURE_REASONS) == {"non_finite", "geometry", "slack", "tension_max",
                                    "keel_out_of_water", "deck_under_water"}
    for reason in FAILURE_REASONS:
        assert f'"{reason}"' in TLPEnv.__doc__


# ------------------------------------------------------------------ actions
def test_nan_and_out_of_range_actions():
    env = TLPEnv()
    ref, _, _ = _hold(env, 0.0, 3, CURRENT)
    env.reset(seed=0, options={"sea_state": CURRENT})
    for _ in range(3):
        _, reward, _, _, info = env.step(np.array([np.nan], np.float32))
        assert info["action_invalid"] and not info["action_clipped"]
        assert np.isfinite(reward)
    assert info["surge"] == ref[-1]["surge"] and info["stroke"] == ref[-1]["stroke"]
    ref1, _, _ = _hold(env, 1.0, 3, CURRENT)
    env.reset(seed=0, options={"sea_state": CURRENT})
    for big in (5.0, np.inf, [7.0]):
        _, _, _, _, info = env.step(big if isinstance(big, list) else np.array([big]))
        assert info["action_clipped"] and not info["action_invalid"]
    assert info["stroke"] == ref1[-1]["stroke"]
    assert env.telemetry()["action"] == 1.0
    env.step(-0.25)  # a plain float is accepted
    assert env.telemetry()["action"] == -0.25
    with pytest.raises(ValueError, match="one number"):
        env.step(np.zeros(2))
    with pytest.raises(gym.error.ResetNeeded):
        TLPEnv().step(np.zeros(1))


# ------------------------------------------------------------------ reward and info
def test_reward_terms_and_info():
    env = TLPEnv()
    _, info = env.reset(seed=0, options={"sea_state": CURRENT})
    assert STEP_KEYS <= set(info) and "sea_state" in info
    _, reward, _, _, info = env.step(np.array([1.0], np.float32))
    assert set(info) == STEP_KEYS
    terms = [info[k] for k in ("reward_alive", "reward_offset", "reward_tension",
                               "reward_effort", "reward_failure")]
    assert reward == pytest.approx(sum(terms))
    assert info["reward_offset"] == pytest.approx(-(info["surge"] / env.watch_circle) ** 2)
    t0 = env.config.tension_top_still
    assert info["reward_tension"] == pytest.approx(-((info["tension_top"] - t0) / t0) ** 2)
    assert info["reward_effort"] == pytest.approx(-0.1 * (info["stroke"] / 0.2) ** 2)
    assert env.watch_circle == pytest.approx(0.05 * 450.0)
    assert info["cost"] == 0.0 and info["failure"] == ""
    env2 = TLPEnv(reward_weights={"offset": 2.0, "effort": 0.0})
    env2.reset(seed=0, options={"sea_state": CURRENT})
    _, _, _, _, info2 = env2.step(np.array([1.0], np.float32))
    assert info2["reward_offset"] == pytest.approx(2 * info["reward_offset"])
    assert info2["reward_effort"] == 0.0


def test_observation_scaling():
    env = TLPEnv()
    obs, info = env.reset(seed=0, options={"sea_state": CURRENT})
    assert obs.dtype == np.float32 and obs.shape == (len(OBSERVATION),)
    assert obs[0] == pytest.approx(info["surge"] / env.watch_circle, rel=1e-6)
    assert obs[11] == pytest.approx(env.model.current_hull / 2.0, rel=1e-6)
    assert obs[10] == pytest.approx(obs[11], rel=1e-4)  # no waves: the flow is the current
    env.step(np.array([1.0], np.float32))
    obs = env.step(np.array([1.0], np.float32))[0]
    assert obs[7] == pytest.approx(1.0) and 0.0 < obs[6] < 1.0


def test_kwarg_validation():
    bad = [dict(control_dt=0.0), dict(control_dt=float("nan")), dict(episode_seconds=0.5),
           dict(actuation="yes"), dict(reward_weights={"ofset": 1.0}),
           dict(reward_weights={"offset": -1.0}), dict(watch_circle=-5.0),
           dict(tension_limits=(0.5, 0.9)), dict(tension_limits=3.0), dict(wave_ramp=-1.0),
           dict(render_mode="ascii"), dict(config={"a": 1}), dict(tendon_loads="most"),
           dict(actuation=False, tensioner=Actuator()), dict(tensioner=3.0),
           dict(sea_distribution=[1, 2])]
    for kwargs in bad:
        with pytest.raises(ValueError):
            TLPEnv(**kwargs)
    env = TLPEnv(tensioner={"stroke_min": -1.0, "stroke_max": 2.0, "rate_max": 0.1,
                            "time_constant": 1.0}, wave_ramp=None)
    assert env.tensioner.stroke_max == 2.0
    assert env.config.numerics.ramp_duration == presets.quarter_issc().numerics.ramp_duration


# ------------------------------------------------------------------ vector envs, pickling
def test_sync_and_async_vector_envs():
    fns = [lambda: gym.make(ENV_ID_STATION_KEEPING) for _ in range(2)]
    for cls in (gym.vector.SyncVectorEnv, gym.vector.AsyncVectorEnv):
        venv = cls(fns)
        obs, info = venv.reset(seed=3)
        assert obs.shape == (2, len(OBSERVATION))
        hs = info["sea_state"]["hs"]
        assert hs[0] != hs[1]  # seeded per sub-env (3 and 4)
        for _ in range(3):
            obs, reward, _, _, info = venv.step(np.zeros((2, 1), np.float32))
        assert np.all(np.isfinite(obs)) and reward.shape == (2,)
        venv.close()
    venv = gym.make_vec(ENV_ID_STATION_KEEPING, num_envs=2, vectorization_mode="sync")
    venv.reset(seed=0)
    venv.step(np.zeros((2, 1), np.float32))
    venv.close()


@pytest.mark.slow
def test_sb3_vec_envs():
    env_util = pytest.importorskip("stable_baselines3.common.env_util")
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    venv = env_util.make_vec_env(ENV_ID_STATION_KEEPING, n_envs=2, seed=0,
                                 vec_env_cls=DummyVecEnv)
    obs = venv.reset()
    assert obs.shape == (2, len(OBSERVATION)) and not np.allclose(obs[0], obs[1])
    venv.step(np.zeros((2, 1), np.float32))
    venv.close()
    # "module:id" makes the subprocesses import tlp_env (and so register the ids)
    venv = env_util.make_vec_env("tlp_env:" + ENV_ID_STATION_KEEPING, n_envs=2, seed=0,
                                 vec_env_cls=SubprocVecEnv)
    obs2 = venv.reset()
    np.testing.assert_array_equal(obs, obs2)
    obs, reward, _, _ = venv.step(np.zeros((2, 1), np.float32))
    assert np.all(np.isfinite(obs)) and reward.shape == (2,)
    venv.close()


def test_pickle_mid_episode():
    env = TLPEnv(render_mode="rgb_array")
    env.reset(seed=11)
    for _ in range(5):
        env.step(np.array([0.5], np.float32))
    env.render()
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(5):
        a = np.array([-0.3], np.float32)
        o1, r1, *_ = env.step(a)
        o2, r2, *_ = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2
    assert clone.render().shape == env.render().shape
    fresh = pickle.loads(pickle.dumps(TLPEnv()))
    fresh.reset(seed=0)


# ------------------------------------------------------------------ rendering
def test_render_rgb_array():
    pytest.importorskip("matplotlib")
    env = TLPEnv(render_mode="rgb_array")
    env.reset(seed=0, options={"sea_state": SeaState(hs=6.0, current_tidal=1.0)})
    for _ in range(40):
        env.step(np.array([1.0], np.float32))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (480, 640, 3)
    assert frame.std() > 10  # not a blank image
    assert env.metadata["render_fps"] == 1.0
    env.close()
    env.close()
    with pytest.warns(UserWarning, match="without a render_mode"):
        assert TLPEnv().render() is None


def test_render_human_without_rerun(monkeypatch):
    monkeypatch.setitem(sys.modules, "rerun", None)
    with pytest.raises(gym.error.DependencyNotInstalled, match="pip install rerun-sdk"):
        TLPEnv(render_mode="human")


def test_render_human_with_rerun(monkeypatch, tmp_path):
    """``render_mode="human"`` logs one frame at reset and one per step: every entity of the
    scene and every telemetry scalar the viewer documents, on the ``sim_time`` timeline (read
    back from the logged stream with rerun's own reader)."""
    pytest.importorskip("rerun")
    from rerun.chunk import RrdReader

    from tlp_env.env import render

    def memory_sink(self):  # what connect() does headless, without its warning
        self.headless = True
        self.memory = self.rec.memory_recording()

    monkeypatch.setattr(render.RerunViewer, "connect", memory_sink)
    env = TLPEnv(render_mode="human")
    env.reset(seed=0)
    steps = 3
    for _ in range(steps):
        env.step(np.zeros(1, np.float32))
    path = tmp_path / "human.rrd"
    path.write_bytes(env._renderer.memory.drain_as_bytes())
    env.close()
    rows: dict[str, int] = {}
    timelines = set()
    for chunk in RrdReader(path).stream():
        if not chunk.is_static:
            rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
            timelines.update(chunk.to_record_batch().schema.names)
    expected = {f"/scene/{k}" for k in ("tendon", "hull", "water", "current")} | {
        f"/telemetry/{k}" for k in ("surge", "pitch", "tension_top", "tension_bottom",
                                    "stroke", "wave_elevation")}
    assert rows == dict.fromkeys(expected, steps + 1)
    assert "sim_time" in timelines


# ------------------------------------------------------------------ logger hooks
def test_telemetry_and_episode_metadata_replay():
    env = gym.make(ENV_ID_STATION_KEEPING)
    base = env.unwrapped
    env.reset(seed=5)
    actions = [np.array([a], np.float32) for a in (1.0, 0.5, -0.2, 0.0, 0.8)]
    rewards = [env.step(a)[1] for a in actions]
    tel = base.telemetry()
    for key in ("time", "surge", "tension_top", "tension_min", "tendon_x", "stroke",
                "action", "reward_offset", "reward_effort", "cost", "failure", "sea_state",
                "episode_min_tension"):
        assert key in tel
    assert tel["action"] == pytest.approx(0.8) and tel["failure"] == ""
    assert tel["reward"] == pytest.approx(rewards[-1])
    meta = base.episode_metadata()
    meta = json.loads(json.dumps(meta))  # JSON-safe
    assert meta["seed"] == 5 and meta["env_id"] == ENV_ID_STATION_KEEPING
    assert meta["config"]["numerics"]["ramp_duration"] == 30.0
    replay = TLPEnv.from_episode_metadata(meta)
    replay.reset(options={"sea_state": meta["sea_state"]})
    replayed = [replay.step(a)[1] for a in actions]
    assert replayed == rewards
    assert replay.telemetry()["surge"] == tel["surge"]


def test_tlp_env_exports():
    assert tlp_env.TLPEnv is TLPEnv
    assert issubclass(TLPEnv, gym.Env)


def test_sb3_ppo_smoke():
    """A few PPO updates run end to end on the registered id (not a learning test)."""
    sb3 = pytest.importorskip("stable_baselines3")
    env_util = pytest.importorskip("stable_baselines3.common.env_util")
    venv = env_util.make_vec_env(ENV_ID_STATION_KEEPING, n_envs=2, seed=0)
    model = sb3.PPO("MlpPolicy", venv, n_steps=32, batch_size=32, n_epochs=1, seed=0,
                    device="cpu")
    model.learn(total_timesteps=128)
    action, _ = model.predict(venv.reset(), deterministic=True)
    assert action.shape == (2, 1) and np.all(np.abs(action) <= 1.0)
    venv.close()
