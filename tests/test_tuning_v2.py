"""The tuning procedure of the v2 controllers (agents.tuning_v2) and its committed records."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents.baselines import ScheduledGains
from agents.controllers import V2_CONTROLLERS, DampingGains
from agents.sea_states import seed_set
from agents.tuned_params import TUNED_NAMES, tuned_parameters, tuned_record
from logging_tools.resimulation import REPRODUCE_RTOL

optuna = pytest.importorskip("optuna")
tuning = pytest.importorskip("agents.tuning_v2")


def _in_space(controller: str, sampled: dict[str, float]) -> None:
    for d in tuning.SEARCH_SPACES[controller]:
        assert d.low <= sampled[d.name] <= d.high, (controller, d.name, sampled[d.name])


def test_the_tuning_re_runs_and_writes_a_valid_record(tmp_path):
    out = tmp_path / "tuned" / "v2_damping.json"
    rec = tuning.tune("damping", trials=2, episodes=1, validation_episodes=1,
                      episode_seconds=300.0, out=out, verbose=False)
    assert json.loads(out.read_text()) == json.loads(json.dumps(rec))
    assert [t["number"] for t in rec["trials"]] == [0, 1]
    assert rec["trials"][0]["params"] == tuning.UNTUNED["damping"]  # the untuned start
    for t in rec["trials"]:
        _in_space("damping", t["params"])
    best = rec["trials"][rec["best_trial"]]
    assert best["value"] == max(t["value"] for t in rec["trials"])
    assert rec["parameters"] == tuning.parameters_of("damping", best["params"])
    assert rec["training"]["tuned"]["mean"] == best["value"]  # re-scored: the same episodes
    assert all(seed_set(s) == "training" for s in rec["training"]["seeds"])
    assert all(seed_set(s) == "validation" for s in rec["validation"]["seeds"])
    assert rec["budget"] == {"trials": 2, "episodes": 1, "episode_seconds": 300.0,
                             "validation_episodes": 1, "per_regime": None}
    assert rec["sampler"]["seed"] == tuning.SAMPLER_SEED and rec["metadata"]["commit"]
    # the same seed, the same process: the same search
    again = tuning.tune("damping", trials=2, episodes=1, validation_episodes=1,
                        episode_seconds=300.0, out=tmp_path / "again.json", verbose=False)
    assert again["trials"] == rec["trials"]


def test_regime_seeds_hold_every_regime_of_the_scorecard():
    """The stratified training set: the first K training seeds of each of the six regimes,
    in the scorecard's order, each drawing the regime it is listed under (checked on the
    env's own reset info, independently of the draw the function uses)."""
    import gymnasium as gym

    import tlp_env  # noqa: F401
    from agents.scorecard import REGIMES, regime_label
    from agents.sea_states import draw_episodes

    env = gym.make("tlp_env/StationKeeping-v2", episode_seconds=10.0)
    try:
        seeds = tuning.regime_seeds(2, env)
        assert seeds == tuning.regime_seeds(2, env)  # reproducible
        assert len(seeds) == 12 == len(set(seeds))
        assert all(seed_set(s) == "training" for s in seeds)
        # the env's own reset draws the listed regime (one seed of each: resets are dear)
        labels = [regime_label(env.reset(seed=s)[1]["regime"]) for s in seeds[::2]]
        assert labels == list(REGIMES)
        # the first of each: no earlier seed draws that regime
        drawn = [regime_label(r) for _, r in
                 draw_episodes(max(seeds) + 1, 0, env.unwrapped.sea_distribution)]
        for g in REGIMES:
            k = 2 * REGIMES.index(g)
            assert [i for i, d in enumerate(drawn) if d == g][:2] == seeds[k:k + 2], g
        with pytest.raises(ValueError, match="per_regime"):
            tuning.regime_seeds(2, env, scan=3)
    finally:
        env.close()


@pytest.mark.parametrize("kwargs, field", [
    ({"trials": 0}, "trials"), ({"seed": 8_999_999, "episodes": 2}, "seed"),
    ({"validation_seed": 10_000_000}, "validation_seed"), ({"episodes": 1.5}, "episodes"),
    ({"per_regime": 0}, "per_regime")])
def test_the_tuning_refuses_seeds_outside_their_sets_and_bad_budgets(kwargs, field, tmp_path):
    args = {"trials": 1, "episodes": 1, "validation_episodes": 1, **kwargs}
    with pytest.raises(ValueError, match=field):
        tuning.tune("baseline", out=tmp_path / "x.json", verbose=False, **args)
    assert not (tmp_path / "x.json").exists()


def test_the_tuning_command_stops_in_one_line_on_bad_input(capsys):
    with pytest.raises(SystemExit) as exc:
        tuning.main(["--controller", "lqg", "--trials", "1", "--episodes", "1",
                     "--validation-seed", "10000000"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("python -m agents.tuning_v2: error: validation_seed")


@pytest.mark.parametrize("name", TUNED_NAMES)
def test_the_committed_parameters_are_what_the_v2_controllers_use(name):
    rec = tuned_record(name)
    params = tuned_parameters(name)
    assert rec["controller"] == name and rec["env_id"] == "tlp_env/StationKeeping-v2"
    assert rec["search_space"] == [
        {"name": d.name, "low": d.low, "high": d.high, "log": d.log, "unit": d.unit,
         "why": d.why} for d in tuning.SEARCH_SPACES[name]]
    best = rec["trials"][rec["best_trial"]]
    _in_space(name, best["params"])
    assert params == tuning.parameters_of(name, best["params"])  # the best trial's
    assert all(seed_set(s) == "training" for s in rec["training"]["seeds"])
    assert all(seed_set(s) == "validation" for s in rec["validation"]["seeds"])
    ctrl = V2_CONTROLLERS[name](1.0)
    if name == "baseline":
        assert ctrl.gains == ScheduledGains(**params)
    elif name == "damping":
        assert ctrl.gains == DampingGains(**params)
    else:
        got = {k: getattr(ctrl, k)
               for k in ("force_noise", "q_y", "r_u", "offset_margin", "target_time")}
        assert got == params


@pytest.mark.slow
@pytest.mark.parametrize("name", TUNED_NAMES)
def test_the_committed_training_score_reproduces(name):
    """The committed tuned controller re-scored on the record's first training episode
    gives the recorded return within REPRODUCE_RTOL (another build's rounding; the record
    was computed on another machine or process)."""
    import gymnasium as gym

    import tlp_env  # noqa: F401

    rec = tuned_record(name)
    seed = rec["training"]["seeds"][0]
    env = gym.make(rec["env_id"], **rec["env_kwargs"])
    try:
        episodes = tuning._draw(1, seed, env)
        got = tuning.score(V2_CONTROLLERS[name](1.0), episodes, env)[0]
    finally:
        env.close()
    want = rec["training"]["tuned"]["returns"][0]
    np.testing.assert_allclose(got, want, rtol=REPRODUCE_RTOL)
