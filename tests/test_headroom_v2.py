"""The tools of ``benchmarks/headroom_v2.py`` (the v2 dynamic headroom in docs/agents.md):
the surge's band split against a signal of known bands, and the hindsight damping law
against the energy argument it rests on (a tension modulation in phase with ``y v`` takes
energy out of the surge mode; in anti-phase it puts energy in)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from benchmarks.headroom_v2 import band_std, constant, feedback, run_episode
from tlp_env.env import ENV_ID_STATION_KEEPING_V2


def test_band_std_separates_three_sines_of_known_amplitude():
    # 3600 s at 1 s: 3, 30 and 360 whole periods, so each sine sits on one FFT bin and the
    # split is exact; a sine's standard deviation is amplitude / sqrt(2) (closed form).
    # Tolerance 1e-9 m: floating-point round-off of a 3600-point FFT.
    t = np.arange(3600.0)
    x = (7.0 + 2.0 * np.sin(2 * np.pi * t / 1200.0) + 1.0 * np.sin(2 * np.pi * t / 120.0)
         + 0.5 * np.sin(2 * np.pi * t / 10.0))
    trend, slow, wave = band_std(x, 1.0, 30.0, 600.0)
    np.testing.assert_allclose([trend, slow, wave], np.array([2.0, 1.0, 0.5]) / np.sqrt(2.0),
                               atol=1e-9)


@pytest.fixture(scope="module")
def storm_runs():
    """Test seed 10000004 (a storm without an eddy, mean offset 8 m, slow surge std
    1.6-1.8 m): the constant stroke 0.75 and the law with k_v = +4 and -4 s/m around it."""
    env = gym.make(ENV_ID_STATION_KEEPING_V2)
    seed, u0 = 10_000_004, 0.75
    base = run_episode(env, seed, constant(u0))
    mean_abs = float(np.abs(base.surge).mean())
    runs = {k_v: run_episode(env, seed, feedback(u0, k_v, 0.0, mean_abs), 15.0)
            for k_v in (4.0, -4.0)}
    env.close()
    return base, runs


def test_damping_law_damps_the_slow_surge_and_its_reverse_excites_it(storm_runs):
    # The modulation dT ~ k_v sign(y) v does the work -dT y v / L on the surge: with
    # k_v > 0 it removes energy, with k_v < 0 it adds it. Measured (v2 at this commit):
    # slow-band std 1.66 m at the constant stroke, 1.27 m with +4 s/m (-23 %), 3.45 m with
    # -4 s/m (+108 %); the 5 % margins are well inside either effect (the runs are
    # deterministic, so no run-to-run spread to allow for).
    base, runs = storm_runs
    slow = {k: band_std(r.surge, 1.0, 30.0, 600.0)[1] for k, r in runs.items()}
    slow_base = band_std(base.surge, 1.0, 30.0, 600.0)[1]
    assert slow[4.0] < 0.95 * slow_base
    assert slow[-4.0] > 1.05 * slow_base


def test_damping_pays_more_fatigue_and_energy_than_it_saves_in_offset(storm_runs):
    # The finding of docs/agents.md (v2 headroom): in this storm the damper's offset gain
    # is smaller than its extra fatigue plus energy (every term <= 0; larger is better).
    # Measured: offset +8.8, fatigue -697, energy -56 (the price is 80 x the gain, so the
    # inequality does not hang on a tolerance).
    base, runs = storm_runs
    d = {k: runs[4.0].terms[k] - base.terms[k]
         for k in ("reward_offset", "reward_fatigue", "reward_energy")}
    assert d["reward_offset"] > 0.0
    assert d["reward_fatigue"] + d["reward_energy"] < -d["reward_offset"]
