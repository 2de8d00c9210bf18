"""Telemetry: every step to MCAP and back, crash recovery, re-simulation, rerun replay.

The environment is the real ``TLPEnv`` (``tlp_env/StationKeeping-v0`` with random actions,
so that the tensioner moves). Subprocess tests kill a recording process with SIGKILL and
SIGTERM.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from mcap.reader import make_reader

import tlp_env
from logging_tools import (
    CorruptRecordingError,
    McapRecorder,
    NotMcapError,
    TruncatedRecordingError,
    make_recording_vec_env,
    read_recording,
    resimulate,
    schemas,
    topics,
)
from tlp_env import SeaState, TLPConfig
from tlp_env.cli import main

ROOT = Path(__file__).resolve().parent.parent
ENV_ID = "tlp_env/StationKeeping-v0"
SEA = SeaState(hs=6.0, current_tidal=0.8, n_components=60, seed=3)
N_STEPS = 40


class Spy(gym.Wrapper):
    """Keeps what the (recorded) environment returned, outside the recorder."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.rows: list[dict] = []

    def _keep(self, obs, reward, terminated, truncated, info, action):
        tel = self.env.unwrapped.telemetry()
        self.rows.append(dict(obs=np.array(obs), reward=float(reward), terminated=terminated,
                              truncated=truncated, info=dict(info), tel=tel,
                              action=None if action is None else np.array(action)))

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._keep(obs, 0.0, False, False, info, None)
        return obs, info

    def step(self, action):
        out = self.env.step(action)
        self._keep(*out, action)
        return out


def _record(path: Path, n_steps: int = N_STEPS, *, env_id: str = ENV_ID, seed: int = 7,
            spy: bool = False, **recorder_kwargs):
    env = McapRecorder(gym.make(env_id, control_dt=0.5, episode_seconds=1e4,
                                 max_episode_steps=20_000), path,
                       **recorder_kwargs)
    outer = Spy(env) if spy else env
    outer.reset(seed=seed, options={"sea_state": SEA.to_dict()})
    rng = np.random.default_rng(seed)
    for _ in range(n_steps):
        outer.step(rng.uniform(-1, 1, size=(1,)).astype(np.float32))
    outer.close()
    return env, outer


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """One recorded episode of N_STEPS steps and what the env returned."""
    path = tmp_path_factory.mktemp("rec") / "episode.mcap"
    env, spy = _record(path, spy=True, scene_interval=0.0, flush_interval=1.0)
    return path, env, spy.rows


# ============================================================================ content
def test_every_step_is_in_the_file_equal_to_what_the_env_returned(recorded):
    path, _, rows = recorded
    rec = read_recording(path)
    assert rec.finished and rec.n_steps == N_STEPS
    assert rec.message_counts == dict.fromkeys(topics.TOPICS, N_STEPS + 1)
    tel = rec.telemetry
    np.testing.assert_array_equal(tel["step"], np.arange(N_STEPS + 1))
    for i, row in enumerate(rows):
        t = row["tel"]
        for key in ("time", "surge", "surge_velocity", "pitch", "pitch_rate", "setdown",
                    "tension_top", "tension_bottom", "tension_min", "wave_elevation",
                    "current_hull", "flow_hull", "hull_force", "stroke", "stroke_command",
                    "stroke_rate", "cost"):
            assert tel[key][i] == t[key], (i, key)
        assert tel["keel_dry"][i] == t["keel_dry"] and tel["deck_wet"][i] == t["deck_wet"]
        assert tel["action_applied"][i] == t["action"]
        assert tel["failure"][i] == t["failure"]
        for key in (k for k in t if k.startswith("reward_")):
            assert tel[key][i] == t[key], (i, key)
        assert tel["reward"][i] == row["reward"]
        assert tel["terminated"][i] == row["terminated"]
        assert tel["truncated"][i] == row["truncated"]
        np.testing.assert_array_equal(tel["observation"][i], row["obs"].astype(float))
        if row["action"] is None:
            assert np.all(np.isnan(tel["action"][i]))
        else:
            np.testing.assert_array_equal(tel["action"][i], row["action"].astype(float))
        for key, value in row["info"].items():  # info: in the telemetry or as info.KEY
            if isinstance(value, (bool, int, float)):
                got = tel[f"info.{key}"][i] if f"info.{key}" in tel else tel[key][i]
                assert got == value, (i, key)
        np.testing.assert_array_equal(rec.tendon["x"][i], t["tendon_x"])
        np.testing.assert_array_equal(rec.tendon["y"][i], t["tendon_y"])
        np.testing.assert_array_equal(rec.tendon["velocity"][i], t["tendon_velocity"])
    # the tensioner moved, so the test means something
    assert np.ptp(tel["stroke"]) > 0.0 and np.ptp(tel["surge"]) > 0.0


def test_hull_transform_and_scene_geometry(recorded):
    path, _, _ = recorded
    rec = read_recording(path)
    tf, tel = rec.transform, rec.telemetry
    length = rec.metadata["config"]["tendon"]["length"]
    np.testing.assert_array_equal(tf["time"], tel["time"])
    np.testing.assert_array_equal(tf["translation.x"], tel["surge"])
    np.testing.assert_allclose(tf["translation.z"], length - tel["setdown"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(tf["rotation.y"], np.sin(tel["pitch"] / 2), atol=1e-15)
    np.testing.assert_allclose(tf["rotation.w"], np.cos(tel["pitch"] / 2), atol=1e-15)
    assert set(tf["parent_frame_id"]) == {topics.ANCHOR_FRAME}
    assert set(tf["child_frame_id"]) == {topics.HULL_FRAME}
    scene = rec["/tlp/scene"]["messages"][7]
    ents = {e.id: e for e in scene.entities}
    assert set(ents) == {"tendon", "hull", "water"}
    pts = ents["tendon"].lines[0].points
    np.testing.assert_array_equal([p.x for p in pts], rec.tendon["y"][7])
    np.testing.assert_array_equal([p.z for p in pts], rec.tendon["x"][7])
    assert all(p.y == 0.0 for p in pts)
    assert ents["hull"].frame_id == topics.HULL_FRAME and ents["hull"].frame_locked
    cyl = ents["hull"].cylinders[0]
    assert cyl.size.z == rec.metadata["config"]["hull"]["length"]
    assert ents["tendon"].timestamp.ToNanoseconds() == round(tel["time"][7] * 1e9)
    water_z = np.array([p.z for p in ents["water"].lines[0].points])
    depth = rec.metadata["config"]["site"]["depth"]
    assert np.all(np.abs(water_z - depth) < 3 * SEA.hs)


# ============================================================================ messages
def test_step_fields_follow_the_documented_rules():
    """Hand-made telemetry and info against the rules of docs/telemetry.md (fields 21-30):
    scalars by name, the applied action, ``reward_*`` terms, other numbers in ``extra``,
    info entries only where the telemetry does not hold the same value."""
    from logging_tools.fields import step_fields

    nan = math.nan
    tel = {"time": 2.0, "surge": 1.5, "keel_dry": 0, "action": np.array([0.25]),
           "reward": 0.5, "reward_alive": 1.0, "episode_min_tension": 3.0, "failure": "slack",
           "both_nan": nan, "tendon_x": np.zeros(3), "sea_state": {"hs": 1.0}, "label": "x"}
    info = {"surge": np.float32(1.5), "tension_min": 7.0, "flag": True, "both_nan": nan,
            "only_nan": nan, "text": "t", "none": None, "nested": {"a": 1}}
    fields = step_fields(tel, step=3, episode=1, action=np.array([[0.5]], np.float32),
                         observation=(1, 2), reward=0.75, terminated=True, info=info)
    extra = fields.pop("extra")
    assert fields == {"time": 2.0, "step": 3, "episode": 1, "reward": 0.75, "terminated": True,
                      "truncated": False, "failure": "slack", "action": [0.5],
                      "observation": [1.0, 2.0], "surge": 1.5, "keel_dry": False,
                      "action_applied": 0.25, "reward_terms": {"reward_alive": 1.0}}
    assert set(extra) == {"episode_min_tension", "both_nan", "info.tension_min", "info.flag",
                          "info.only_nan"}
    assert extra["episode_min_tension"] == 3.0 and extra["info.tension_min"] == 7.0
    assert extra["info.flag"] == 1.0 and math.isnan(extra["info.only_nan"])
    assert isinstance(fields["keel_dry"], bool)


@pytest.mark.parametrize("env_id", ["tlp_env/Passive-v0", "tlp_env/StationKeeping-v2"])
def test_the_recorders_encoder_gives_the_bytes_of_the_documented_rules(env_id):
    """:class:`~logging_tools.fields.StepEncoder` (the recorder's every step, from
    ``telemetry_scalars()``) against :func:`step_fields` of the full public ``telemetry()``
    (the rules tested above), byte for byte, over random steps and an ``info`` with every
    kind of entry: a duplicate, a changed value, a NaN on both sides, a float32, an array
    key, a new key, a non-number. Identical bytes: one process, the same values."""
    from logging_tools.fields import StepEncoder, step_fields, step_message

    env = gym.make(env_id)
    base = env.unwrapped
    encoder = StepEncoder(base.TELEMETRY_SCALARS, ("tendon_x", "tendon_y", "tendon_velocity"))
    obs, info = env.reset(seed=3)
    rng = np.random.default_rng(0)
    for k in range(40):
        action = rng.uniform(-1, 1, size=(1,)).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        if k % 3 == 1:
            info = {**info, "surge": info["surge"] + 1.0, "tendon_x": 2.0, "new": np.float32(3),
                    "time": np.float32(info["time"]), "text": "t", "failure": None}
        if k == 7:
            info["tension_min"] = math.nan
        args = dict(step=k, episode=2, action=action, observation=obs, reward=reward,
                    terminated=terminated, truncated=truncated, info=info)
        expected = step_message(step_fields(base.telemetry(), **args)).SerializeToString()
        data, fields = encoder.encode(base.telemetry_scalars(), **args)
        assert data == expected, k
        assert fields["time"] == base.telemetry()["time"]
    env.close()


def _validate_mcap(path: Path) -> dict[int, int]:
    """``mcap``'s readers with every CRC checked: the data section record by record (chunk
    and data-section CRCs), every message through the indexes, the statistics."""
    from mcap.stream_reader import StreamReader

    with open(path, "rb") as fh:
        records = list(StreamReader(fh, validate_crcs=True).records)
    assert sum(type(r).__name__ == "Message" for r in records) > 0
    counts: dict[int, int] = {}
    with open(path, "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        summary = reader.get_summary()
        for _, channel, message in reader.iter_messages(log_time_order=False):
            assert message.publish_time == message.log_time
            counts[channel.id] = counts.get(channel.id, 0) + 1
    stats = summary.statistics
    assert dict(stats.channel_message_counts) == counts
    assert stats.message_count == sum(counts.values())
    assert stats.chunk_count == len(summary.chunk_indexes) > 0
    assert [c.topic for c in summary.channels.values()] == list(topics.TOPICS)
    return counts


@pytest.mark.parametrize("kwargs", [
    {"control_dt": 1.0},  # a chunk per step
    {"control_dt": 0.5},  # two steps per chunk
    {"control_dt": 1.0, "compression": "lz4"},
    {"control_dt": 0.5, "compression": "zstd", "scene_interval": 0.0},
], ids=["dt1", "dt0.5", "lz4", "zstd-scene"])
def test_recordings_are_valid_indexed_mcap(tmp_path, kwargs):
    kwargs = dict(kwargs)
    dt = kwargs.pop("control_dt")
    env = McapRecorder(gym.make(ENV_ID, control_dt=dt, episode_seconds=1e4,
                                 max_episode_steps=round(1e4 / dt)),
                       tmp_path / "rec.mcap", **kwargs)
    env.reset(seed=2, options={"sea_state": SEA.to_dict()})
    for _ in range(25):
        env.step(env.action_space.sample())
    env.close()
    counts = _validate_mcap(tmp_path / "rec.mcap")
    rec = read_recording(tmp_path / "rec.mcap")
    assert rec.n_steps == 25 and sum(counts.values()) == sum(rec.message_counts.values())
    assert len(rec["/tlp/scene"]["messages"]) == (
        26 if kwargs.get("scene_interval") == 0.0 else len({0.0, *np.arange(
            10.0, 25 * dt + 1e-9, 10.0), 25 * dt}))
    assert rec.metadata["recorder"]["compression"] == kwargs.get("compression", "none")


def test_scene_every_ten_seconds_and_at_the_end(tmp_path):
    env = McapRecorder(gym.make(ENV_ID, control_dt=0.5, episode_seconds=1e4,
                                 max_episode_steps=20_000),
                       tmp_path / "scene.mcap")
    env.reset(seed=1, options={"sea_state": SEA.to_dict()})
    for _ in range(45):
        env.step(env.action_space.sample())
    env.close()
    rec = read_recording(tmp_path / "scene.mcap")
    assert rec.metadata["recorder"]["scene_interval"] == 10.0
    scene = rec["/tlp/scene"]
    np.testing.assert_array_equal(scene["time"], [0.0, 10.0, 20.0, 22.5])
    assert rec.message_counts["/tlp/telemetry"] == rec.message_counts["/tlp/tendon"] == 46
    steps = np.searchsorted(rec.tendon["time"], scene["time"])
    for msg, i in zip(scene["messages"], steps, strict=True):
        pts = {e.id: e for e in msg.entities}["tendon"].lines[0].points
        np.testing.assert_array_equal([p.z for p in pts], rec.tendon["x"][i])
        np.testing.assert_array_equal([p.x for p in pts], rec.tendon["y"][i])


# ============================================================================ metadata
def test_metadata_round_trip(recorded):
    path, env, _ = recorded
    rec = read_recording(path)
    meta = rec.metadata
    base = env.unwrapped
    assert meta["config"] == base.config.to_dict()
    assert TLPConfig.from_dict(meta["config"]) == base.config
    assert SeaState.from_dict(meta["sea_state"]) == SEA
    assert meta["seed"] == 7 and meta["reset_seed"] == 7
    assert meta["env_id"] == ENV_ID
    assert meta["env_kwargs"] == json.loads(json.dumps(base.env_kwargs()))
    assert meta["env_entry_point"] == "tlp_env.env:TLPEnv"
    assert meta["file_format_version"] == topics.FILE_FORMAT_VERSION
    assert meta["versions"]["tlp-env"] == tlp_env.__version__
    for pkg in ("python", "numpy", "numba", "gymnasium", "mcap", "protobuf"):
        assert pkg in meta["versions"]
    assert meta["action_shape"] == [1] and meta["action_dtype"] == "float32"
    assert rec.end["steps"] == N_STEPS and rec.end["closed_by"] == "close"
    assert rec.end["reward_total"] == pytest.approx(float(np.sum(rec.telemetry["reward"])))


def test_resimulation_is_identical(recorded, capsys):
    path, _, _ = recorded
    report = resimulate(path)
    assert report.identical, report.summary()
    assert report.max_deviation == 0.0 and report.steps == N_STEPS
    assert {"surge", "tension_top", "stroke", "tendon.y", "observation"} <= set(
        report.deviations)
    assert main(["replay", "--resimulate", str(path)]) == 0
    assert "identical; largest deviation 0" in capsys.readouterr().out


def test_resimulation_reports_a_deviation(recorded):
    path, _, _ = recorded

    def other_platform(meta):
        env = tlp_env.TLPEnv.from_episode_metadata(meta)
        cfg = env.config.replace(**{"hydro.cd": 1.3})
        return tlp_env.TLPEnv(config=cfg, **meta["env_kwargs"])

    report = resimulate(path, env_factory=other_platform)
    assert not report.identical and report.max_deviation > 0.0
    assert report.deviations["surge"] > 0.0
    assert not report.reproduced and "DIFFERENT" in report.summary()


def test_a_tiny_physical_change_is_beyond_the_reproduction_tolerance(recorded):
    """The tolerance for another CPU's rounding (1e-8 relative) does not hide a parameter
    changed in its eighth digit."""
    path, _, _ = recorded

    def nudged(meta):
        env = tlp_env.TLPEnv.from_episode_metadata(meta)
        cd = env.config.hydro.cd
        cfg = env.config.replace(**{"hydro.cd": cd * (1.0 + 1e-7)})
        return tlp_env.TLPEnv(config=cfg, **meta["env_kwargs"])

    report = resimulate(path, env_factory=nudged)
    assert not report.reproduced, report.summary()


# ============================================================================ files
def test_one_file_per_episode_finished_at_the_episode_end(tmp_path):
    env = McapRecorder(gym.make(ENV_ID, control_dt=1.0, episode_seconds=5.0), tmp_path,
                       name="run")
    for episode in range(2):
        env.reset(seed=episode)
        done = False
        while not done:
            _, _, term, trunc, _ = env.step(env.action_space.sample())
            done = term or trunc
        assert env.current_path is None  # finished at the episode end
    env.reset(seed=5)
    env.step(env.action_space.sample())
    env.close()
    assert [p.name for p in env.paths] == [f"run-ep{k:05d}.mcap" for k in range(3)]
    recs = [read_recording(p) for p in env.paths]
    assert [r.end["closed_by"] for r in recs] == ["truncated", "truncated", "close"]
    assert [r.n_steps for r in recs] == [5, 5, 1]
    assert [r.metadata["episode"] for r in recs] == [0, 1, 2]
    assert recs[0].telemetry["truncated"][-1]


def test_exception_in_step_finishes_the_file(tmp_path):
    class Boom(gym.Wrapper):
        def step(self, action):
            if self.env.unwrapped.telemetry()["time"] >= 3.0:
                raise RuntimeError("sensor fault")
            return self.env.step(action)

    env = McapRecorder(Boom(gym.make(ENV_ID, control_dt=1.0)), tmp_path / "boom.mcap")
    env.reset(seed=1)
    with pytest.raises(RuntimeError, match="sensor fault"):
        for _ in range(10):
            env.step(env.action_space.sample())
    rec = read_recording(tmp_path / "boom.mcap")
    assert rec.n_steps == 3 and "RuntimeError: sensor fault" in rec.end["closed_by"]


def test_vector_env_records_one_file_per_sub_env_and_episode(tmp_path):
    envs = make_recording_vec_env(ENV_ID, 2, tmp_path, control_dt=1.0, episode_seconds=4.0)
    envs.reset(seed=[1, 2])
    for _ in range(9):  # 4 steps, autoreset, 4 steps
        envs.step(envs.action_space.sample())
    envs.close()
    files = sorted(tmp_path.glob("*.mcap"))
    by_env: dict[int, list] = {}
    for f in files:
        rec = read_recording(f)
        by_env.setdefault(rec.metadata["sub_env"], []).append(rec)
    assert sorted(by_env) == [0, 1]
    for recs in by_env.values():
        assert [r.n_steps for r in recs] == [4, 4]
        assert all(r.end["closed_by"] == "truncated" for r in recs)
        seeds = {r.metadata["sea_state"]["seed"] for r in recs}
        assert len(seeds) == 2  # two episodes, two sea states
    assert len({r.metadata["sea_state"]["seed"] for r in by_env[0] + by_env[1]}) == 4


# ============================================================================ errors
def test_truncated_corrupt_and_non_mcap_files_get_clear_errors(recorded, tmp_path):
    path, _, _ = recorded
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(TruncatedRecordingError, match=r"not finished.*tlp recover"):
        read_recording(cut)
    salvaged = read_recording(cut, recover=True)
    assert 0 < salvaged.n_steps < N_STEPS and salvaged.recovery is not None

    damaged = bytearray(data)
    damaged[len(data) // 3: len(data) // 3 + 16] = b"\xff" * 16  # inside a chunk
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(damaged))
    with pytest.raises(CorruptRecordingError, match=r"damaged.*tlp recover"):
        read_recording(bad).telemetry

    summary = bytearray(data)
    summary[-100] ^= 0xFF  # inside the summary section
    bad_summary = tmp_path / "bad_summary.mcap"
    bad_summary.write_bytes(bytes(summary))
    with pytest.raises(CorruptRecordingError, match="CRC of the MCAP summary"):
        read_recording(bad_summary)

    for name, content in (("text.mcap", b"surge,pitch\n1,2\n"), ("empty.mcap", b""),
                          ("random.mcap", os.urandom(4096))):
        (tmp_path / name).write_bytes(content)
        with pytest.raises(NotMcapError, match="is not an MCAP file"):
            read_recording(tmp_path / name)
    with pytest.raises(FileNotFoundError):
        read_recording(tmp_path / "missing.mcap")
    assert main(["replay", str(tmp_path / "text.mcap"), "--save", str(tmp_path / "x.rrd")]) == 2
    assert main(["recover", str(tmp_path / "text.mcap"), "-o", str(tmp_path / "y.mcap")]) == 2


def test_recover_skips_a_damaged_chunk(recorded, tmp_path, capsys):
    path, _, _ = recorded
    damaged = bytearray(path.read_bytes())
    damaged[len(damaged) // 3: len(damaged) // 3 + 16] = b"\xff" * 16
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(damaged))
    out = tmp_path / "fixed.mcap"
    assert main(["recover", str(bad), "-o", str(out)]) == 0
    assert "finished but damaged" in capsys.readouterr().out
    rec = read_recording(out)
    assert rec.recovery["chunks_dropped"] >= 1
    assert N_STEPS - 3 <= rec.n_steps < N_STEPS  # one chunk holds at most 1 s = 2 steps
    assert rec.metadata["seed"] == 7  # metadata kept


def _child(script: str, tmp_path: Path) -> subprocess.Popen:
    code = textwrap.dedent(script)
    return subprocess.Popen([sys.executable, "-c", code], cwd=tmp_path,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})


_RECORDING_CHILD = """
    import gymnasium as gym, numpy as np
    import tlp_env
    from logging_tools import McapRecorder
    env = McapRecorder(gym.make("{env_id}", control_dt={control_dt}, episode_seconds=1e6),
                       "rec.mcap", flush_interval=1.0)
    env.reset(seed=11)
    rng = np.random.default_rng(0)
    with open("progress.txt", "w") as progress:
        for k in range(1, 10**7):
            env.step(rng.uniform(-1, 1, size=(1,)).astype(np.float32))
            progress.seek(0)
            progress.write(f"{{k:012d}}")
            progress.flush()
"""


def _run_until(tmp_path: Path, sig: int, steps: int = 300,
               control_dt: float = 0.25) -> tuple[int, int]:
    child = _child(_RECORDING_CHILD.format(env_id=ENV_ID, control_dt=control_dt), tmp_path)
    progress = tmp_path / "progress.txt"
    deadline = time.monotonic() + 90.0
    try:
        while time.monotonic() < deadline:
            text = progress.read_text() if progress.exists() else ""
            if text.strip() and int(text) >= steps:
                break
            assert child.poll() is None, "the recording process died"
            time.sleep(0.02)
        else:
            pytest.fail("the recording process did not reach its steps in time")
        child.send_signal(sig)
        code = child.wait(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
    return int(progress.read_text()), code


def test_sigkill_mid_episode_then_recover_keeps_the_steps(tmp_path, capsys):
    stepped, code = _run_until(tmp_path, signal.SIGKILL)
    assert code == -signal.SIGKILL
    with pytest.raises(TruncatedRecordingError):
        read_recording(tmp_path / "rec.mcap")
    assert main(["recover", str(tmp_path / "rec.mcap"), "-o", str(tmp_path / "out.mcap")]) == 0
    assert "not finished" in capsys.readouterr().out
    rec = read_recording(tmp_path / "out.mcap")
    assert rec.n_steps >= 0.95 * stepped
    lost_seconds = (stepped - rec.n_steps) * 0.25
    assert lost_seconds <= 1.0  # at most the last simulated second
    np.testing.assert_array_equal(rec.telemetry["step"], np.arange(rec.n_steps + 1))
    assert rec.metadata["seed"] == 11 and rec.end is None
    assert resimulate(tmp_path / "out.mcap").identical  # a salvaged episode re-simulates


def test_sigkill_at_one_second_steps_loses_at_most_one_step(tmp_path, capsys):
    """control_dt = flush_interval = 1 s: every step is its own chunk (one system call)."""
    stepped, code = _run_until(tmp_path, signal.SIGKILL, steps=400, control_dt=1.0)
    assert code == -signal.SIGKILL
    assert main(["recover", str(tmp_path / "rec.mcap"), "-o", str(tmp_path / "out.mcap")]) == 0
    rec = read_recording(tmp_path / "out.mcap")
    assert stepped - 1 <= rec.n_steps <= stepped + 1  # at most the step being written
    lost_seconds = (stepped - rec.n_steps) * 1.0
    assert lost_seconds <= 1.0  # at most the last simulated second
    np.testing.assert_array_equal(rec.telemetry["step"], np.arange(rec.n_steps + 1))
    assert resimulate(tmp_path / "out.mcap").identical


def test_sigterm_finishes_the_file(tmp_path):
    stepped, code = _run_until(tmp_path, signal.SIGTERM, steps=100)
    assert code == -signal.SIGTERM  # still dies of the signal
    rec = read_recording(tmp_path / "rec.mcap")  # finished: no recovery needed
    assert rec.end["closed_by"] == "signal SIGTERM"
    assert rec.n_steps in (stepped, stepped + 1)


# ============================================================================ reader
def test_reader_is_lazy_and_reads_time_windows(recorded):
    path, _, _ = recorded
    rec = read_recording(path)
    assert rec._cache == {}  # nothing decoded on open
    window = rec.read([topics.TOPIC_TELEMETRY], start=5.0, end=10.0)[topics.TOPIC_TELEMETRY]
    np.testing.assert_array_equal(window["time"], np.arange(5.0, 10.0, 0.5))
    assert set(rec._cache) == set()
    rec.load([topics.TOPIC_TELEMETRY, topics.TOPIC_TENDON])
    assert set(rec._cache) == {topics.TOPIC_TELEMETRY, topics.TOPIC_TENDON}
    with pytest.raises(KeyError, match="no topic"):
        rec["/nope"]
    ds = rec.to_xarray()
    assert ds["surge"].attrs["units"] == "m" and ds["tendon_y"].shape == rec.tendon["y"].shape
    assert json.loads(ds.attrs["seed"]) == 7


# ============================================================================ rerun
def _rrd_rows(path: Path) -> dict[str, int]:
    from rerun.chunk import RrdReader

    rows: dict[str, int] = {}
    for chunk in RrdReader(path).stream():
        if not chunk.is_static:
            rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
    return rows


def test_replay_save_writes_an_rrd_with_the_expected_entities(recorded, tmp_path):
    from rerun.chunk import RrdReader

    path, _, _ = recorded
    out = tmp_path / "episode.rrd"
    assert main(["replay", str(path), "--save", str(out)]) == 0
    reader = RrdReader(out)
    assert len(reader.recordings()) == 1 and len(reader.blueprints()) == 1
    rows = _rrd_rows(out)
    n = N_STEPS + 1
    for entity in ("/world/hull", "/world/tendon", "/world/water", "/side/tendon",
                   "/side/hull", "/plots/motion/surge", "/plots/motion/pitch",
                   "/plots/tension/top", "/plots/tension/bottom", "/plots/control/stroke",
                   "/plots/reward/total", "/plots/reward/offset", "/plots/reward/tension"):
        assert rows.get(entity) == n, (entity, rows.get(entity))
    batch = next(c for c in RrdReader(out).stream()
                 if c.entity_path == "/world/hull" and not c.is_static).to_record_batch()
    assert "sim_time" in batch.schema.names and "step" in batch.schema.names


def test_rerun_mcap_loader_accepts_the_recording_and_yields_the_hull_transform(
        recorded, tmp_path):
    import rerun as rr
    from rerun.chunk import RrdReader

    path, _, _ = recorded
    out = tmp_path / "loaded.rrd"
    stream = rr.RecordingStream("tlp_env_test", recording_id="mcap-loader")
    stream.save(out)  # a file sink: headless
    stream.log_file_from_path(path)
    stream.flush()
    stream.disconnect()
    rows = _rrd_rows(out)
    assert rows["/tlp/hull/transform"] == N_STEPS + 1
    assert rows["/tlp/telemetry"] == N_STEPS + 1  # protobuf decoded by schema reflection
    translation = []
    for chunk in RrdReader(out).stream():
        if chunk.entity_path == "/tlp/hull/transform" and not chunk.is_static:
            translation += chunk.to_record_batch().column("Transform3D:translation").to_pylist()
    tf = read_recording(path).transform
    expected = np.stack([tf["translation.x"], tf["translation.y"], tf["translation.z"]], 1)
    got = np.array([row[0] for row in translation])
    np.testing.assert_allclose(np.sort(got[:, 0]), np.sort(expected[:, 0]), rtol=1e-6)
    np.testing.assert_allclose(got[:, 2], expected[:, 2], rtol=1e-6)


def test_rerun_mcap_loader_reads_a_recording_of_one_chunk_per_step(tmp_path):
    import rerun as rr

    path = tmp_path / "dt1.mcap"
    env = McapRecorder(gym.make(ENV_ID, control_dt=1.0, episode_seconds=1e4,
                                 max_episode_steps=10_000), path)
    env.reset(seed=4, options={"sea_state": SEA.to_dict()})
    for _ in range(30):
        env.step(env.action_space.sample())
    env.close()
    out = tmp_path / "dt1.rrd"
    stream = rr.RecordingStream("tlp_env_test", recording_id="mcap-loader-dt1")
    stream.save(out)
    stream.log_file_from_path(path)
    stream.flush()
    stream.disconnect()
    rows = _rrd_rows(out)
    assert rows["/tlp/hull/transform"] == rows["/tlp/telemetry"] == 31
    assert rows["/tlp/tendon"] == 31


# ============================================================================ tlp run
def test_tlp_run_records_the_default_episode(tmp_path, capsys):
    code = main(["run", "--duration", "60", "--out-dir", str(tmp_path), "--name", "demo"])
    assert code == 0
    out = capsys.readouterr().out
    assert "surge mean" in out and "top tension max" in out and "wrote" in out
    rec = read_recording(tmp_path / "demo.mcap")
    assert rec.metadata["env_id"] == "tlp_env/Passive-v0"
    assert rec.metadata["sea_state"]["hs"] == 9.0
    assert rec.metadata["sea_state"]["current_tidal"] == 1.0
    assert math.isclose(rec.telemetry["time"][-1], 60.0)
    assert np.all(rec.telemetry["stroke"] == 0.0)  # the passive platform
    assert _rrd_rows(tmp_path / "demo.rrd")["/world/hull"] == rec.n_steps + 1


# ============================================================================ docs, example
def test_docs_name_every_field_and_topic():
    text = (ROOT / "docs" / "telemetry.md").read_text()
    for spec in (*schemas.STEP_FIELDS, *schemas.TENDON_FIELDS):
        assert f"`{spec.name}`" in text, spec.name
    for topic, spec in topics.TOPICS.items():
        assert f"`{topic}`" in text and spec.schema in text
    for name in (topics.METADATA_EPISODE, topics.METADATA_EPISODE_END,
                 topics.METADATA_RECOVERY):
        assert f"`{name}`" in text


def test_example_recording_is_small_finished_and_readable():
    path = ROOT / "recordings" / "example-passive-hs9.mcap"
    assert path.stat().st_size < 2_000_000
    rec = read_recording(path)
    assert rec.finished and rec.n_steps == 300
    assert rec.metadata["env_id"] == "tlp_env/Passive-v0"
    assert (ROOT / "recordings" / "README.md").exists()


def test_a_recording_of_an_earlier_version_re_simulates():
    """The committed example was recorded before the low-frequency loads and the hull-level
    option existed, under other library versions: its config has no
    ``numerics.hull_level_span`` (so the earlier placement is restored) and its schema no
    fields 31-34 (read with the file's own schema, so no field appears with protobuf's
    default value). It was computed elsewhere, so it is compared within
    ``REPRODUCE_RTOL`` (another CPU's or library's rounding), not bit for bit."""
    path = ROOT / "recordings" / "example-passive-hs9.mcap"
    rec = read_recording(path)
    assert "hull_level_span" not in rec.metadata["config"]["numerics"]
    assert "current_surface" not in rec.telemetry and "surge" in rec.telemetry
    report = resimulate(path)
    assert report.reproduced, report.summary()
    assert report.steps == report.recorded_steps == 300 and not report.gap
