"""The one episode loop (``tlp_env.env.episode``) under ``tlp run`` and the evaluation, and
the recorder's :meth:`~logging_tools.recorder.McapRecorder.begin` (``tlp run`` resets once,
checks the reset state, then records that episode)."""

from __future__ import annotations

import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import tlp_env  # noqa: E402,F401 - registers the ids
from tlp_env.env.episode import (  # noqa: E402
    run_policy,
    telemetry_statistics,
    zero_actions,
)
from tlp_env.sea import SeaState  # noqa: E402

PASSIVE = "tlp_env/Passive-v0"


def test_telemetry_statistics_of_hand_made_columns():
    """Five samples, the ramp at t = 2 s: the statistics of the last three, written out by
    hand (exact in binary: every value a small multiple of 1/4)."""
    columns = {"time": np.array([0.0, 1.0, 2.0, 3.0, 4.0]),
               "surge": np.array([9.0, 9.0, 1.0, -2.0, 4.0]),
               "tension_min": np.array([5.0, -1.0, 0.0, 3.0, -2.0]),
               "stroke": np.array([0.0, -0.5, 0.25, 0.0, 0.0]),
               "reward": np.array([0.0, 1.0, 1.0, 0.5, 0.25])}
    stats = telemetry_statistics(columns, ramp=2.0)
    assert stats["surge_mean"] == 1.0  # (1 - 2 + 4) / 3
    assert stats["surge_std"] == math.sqrt((0.0 + 9.0 + 9.0) / 3.0)  # population std
    assert stats["surge_max_abs"] == 4.0
    # over every sample: smallest tension; slack entered at steps 1 and 4 (<= 0 at 1, 2)
    assert stats["min_tension"] == -2.0 and stats["slack_events"] == 2.0
    assert stats["stroke_max_abs"] == 0.5 and stats["reward_total"] == 2.75
    assert "setdown_mean" not in stats  # only the columns given
    # a run within the ramp: every sample
    assert telemetry_statistics(columns, ramp=10.0)["surge_mean"] == 21.0 / 5.0


def _short_env(env_id: str = PASSIVE):
    return gym.make(env_id, episode_seconds=20.0)


def test_run_policy_stops_at_max_steps_time_or_episode_end():
    env = _short_env()
    obs, _ = env.reset(seed=1, options={"sea_state": SeaState(hs=6.0, seed=1)})
    seen = []
    run = run_policy(env, zero_actions(env.action_space), obs, max_steps=3,
                     on_step=lambda reward, info: seen.append(info["time"]))
    assert (run.steps, run.terminated, run.truncated) == (3, False, False)
    assert seen == [1.0, 2.0, 3.0] and run.info["time"] == 3.0  # control_dt 1 s
    obs, _ = env.reset(seed=1, options={"sea_state": SeaState(hs=6.0, seed=1)})
    assert run_policy(env, zero_actions(env.action_space), obs, until=5.0).steps == 5
    obs, _ = env.reset(seed=1, options={"sea_state": SeaState(hs=6.0, seed=1)})
    run = run_policy(env, zero_actions(env.action_space), obs)  # to the 20 s time limit
    assert (run.steps, run.truncated) == (20, True)
    env.close()
    # 5.5 m/s: the first waves break the tension band at 25 s (tests/test_cli_errors.py)
    env = gym.make(PASSIVE, episode_seconds=60.0)
    obs, _ = env.reset(seed=1, options={"sea_state": SeaState(hs=9.0, current_tidal=5.5,
                                                              seed=1)})
    run = run_policy(env, zero_actions(env.action_space), obs)
    assert run.terminated and run.info["failure"] == "tension_max" and run.steps == 25
    env.close()


def test_begin_records_the_file_that_reset_records(tmp_path):
    """The same episode through ``reset()`` and through a reset outside then ``begin()``
    (:func:`~logging_tools.recorder.record_episode`, what ``tlp run`` calls): every
    telemetry value and metadata entry equal (but the clock's)."""
    pytest.importorskip("mcap")
    from logging_tools.reader import read_recording
    from logging_tools.recorder import McapRecorder, record_episode

    sea = SeaState(hs=9.0, current_tidal=1.0, seed=4)
    paths = tmp_path / "reset.mcap", tmp_path / "begin.mcap"
    first = McapRecorder(_short_env(), paths[0])
    obs, _ = first.reset(seed=4, options={"sea_state": sea})
    run_policy(first, zero_actions(first.action_space), obs, max_steps=6)
    first.close()
    env = _short_env()
    obs, info = env.reset(seed=4, options={"sea_state": sea})
    run, kept, end = record_episode(env, paths[1], zero_actions(env.action_space), obs, info,
                                    seed=4, options={"sea_state": sea}, max_steps=6)
    a, b = (read_recording(p) for p in paths)
    assert run.steps == a.n_steps == b.n_steps == 6 and set(a.telemetry) == set(b.telemetry)
    for key in a.telemetry:
        np.testing.assert_array_equal(a.telemetry[key], b.telemetry[key], err_msg=key)
    clock = {"created_utc", "wall_time"}
    assert {k: v for k, v in a.metadata.items() if k not in clock} == \
        {k: v for k, v in b.metadata.items() if k not in clock}
    assert {k: v for k, v in a.end.items() if k not in clock} == \
        {k: v for k, v in b.end.items() if k not in clock}
    assert end == b.end and end["closed_by"] == "close"
    # what tlp run summarises (collected while running) is what the file holds
    for key, values in kept.items():
        np.testing.assert_array_equal(values, b.telemetry[key], err_msg=key)


def test_tlp_run_prints_the_statistics_of_its_recording(capsys, tmp_path):
    """The table printed by `tlp run` (from the telemetry collected as it ran) is the table
    of the recording it wrote, read back."""
    pytest.importorskip("mcap")
    from logging_tools.reader import read_recording
    from tlp_env import cli
    from tlp_env.cli.summary import format_summary, recording_statistics

    assert cli.main(["run", "--duration", "45", "--no-rrd", "--out", str(tmp_path),
                     "--name", "r"]) == 0
    printed = capsys.readouterr().out.splitlines()
    rec = read_recording(tmp_path / "r.mcap")
    ramp = rec.metadata["config"]["numerics"]["ramp_duration"]
    table = format_summary(recording_statistics(rec, ramp), ramp=ramp, duration=45.0,
                           notes=["45 steps to t = 45.0 s", "episode end: close"])
    assert "\n".join(printed[1:1 + len(table.splitlines())]) == table
