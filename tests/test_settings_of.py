"""``tlp_env.env.settings_of``: the settings of a registered id without making the env, and
``tlp evaluate``'s path on it (no probe environments, one check of the env's keywords)."""

from __future__ import annotations

import warnings

import pytest

gym = pytest.importorskip("gymnasium")

import tlp_env  # noqa: E402,F401 - registers the ids
from tlp_env.env import settings_of  # noqa: E402

IDS = ("tlp_env/StationKeeping-v0", "tlp_env/Passive-v0", "tlp_env/StationKeeping-v1",
       "tlp_env/Passive-v1", "tlp_env/StationKeeping-v2", "tlp_env/Passive-v2")


@pytest.mark.parametrize("env_id", IDS)
def test_settings_of_an_id_are_those_of_the_env_it_makes(env_id):
    kwargs = {"episode_seconds": 60.0, "control_dt": 2.0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # v0, v1: out of date
        env = gym.make(env_id, **kwargs)
    assert settings_of(env_id, kwargs) == env.unwrapped.settings
    env.close()


def test_settings_of_refuses_what_the_env_refuses():
    with pytest.raises(ValueError, match=r"control_dt must be in \(0, 60\] s, got 0"):
        settings_of("tlp_env/StationKeeping-v2", {"control_dt": 0})


def test_compare_makes_only_the_environments_it_runs(monkeypatch):
    """Two policies, one after the other: two ``gymnasium.make`` (the passive twin and the
    actuated id), no probe env for the sea distribution."""
    pytest.importorskip("fatpack")
    from agents import evaluate
    from agents.policy_sets import policy_set

    made: list[str] = []
    real = gym.make

    def counting(env_id, **kwargs):
        made.append(env_id)
        return real(env_id, **kwargs)

    monkeypatch.setattr(evaluate.gym, "make", counting)
    policies = {k: v for k, v in policy_set("tlp_env/StationKeeping-v2", 1.0).items()
                if k in ("passive", "damping")}
    results = evaluate.compare(policies, episodes=1, seed=10_000_000,
                               env_kwargs={"episode_seconds": 5.0},
                               env_id="tlp_env/StationKeeping-v2")
    assert made == ["tlp_env/Passive-v2", "tlp_env/StationKeeping-v2"]
    assert [r[0].steps for r in results.values()] == [5, 5]
