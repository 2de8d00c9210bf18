"""Telemetry robustness: recordings are data, full episodes re-simulate, damaged files are
salvaged chunk by chunk, file names are names.

Every damaged or hostile file here is crafted by the test from a real recording of
``tlp_env/StationKeeping-v0`` (random actions, so that the tensioner moves).
"""

from __future__ import annotations

import io
import json
import struct
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Chunk
from mcap.stream_reader import breakup_chunk
from mcap.writer import Writer

import tlp_env
from logging_tools import McapRecorder, read_recording, recover, resimulate, schemas, topics
from logging_tools.mcap_format import MAGIC
from logging_tools.replay import to_rerun
from logging_tools.resimulation import make_env_from_metadata
from tlp_env import SeaState

OP_CHUNK, OP_DATA_END, OP_METADATA = Opcode.CHUNK, Opcode.DATA_END, Opcode.METADATA
ENV_ID = "tlp_env/StationKeeping-v0"
SEA = SeaState(hs=6.0, current_tidal=0.8, n_components=60, seed=3)
N_STEPS = 60


def _record(path: Path, n_steps: int = N_STEPS, *, control_dt: float = 0.5,
            **recorder_kwargs) -> Path:
    env = McapRecorder(gym.make(ENV_ID, control_dt=control_dt, episode_seconds=1e4,
                                max_episode_steps=round(1e4 / control_dt)), path,
                       **recorder_kwargs)
    env.reset(seed=7, options={"sea_state": SEA.to_dict()})
    rng = np.random.default_rng(7)
    for _ in range(n_steps):
        env.step(rng.uniform(-1, 1, size=(1,)).astype(np.float32))
    env.close()
    return path


@pytest.fixture(scope="module")
def one_chunk_per_step(tmp_path_factory) -> Path:
    """N_STEPS steps, one chunk per step (flush_interval = control_dt)."""
    return _record(tmp_path_factory.mktemp("rec") / "steps.mcap", flush_interval=0.5)


@pytest.fixture(scope="module")
def four_steps_per_chunk(tmp_path_factory) -> Path:
    """N_STEPS steps, four per chunk (flush every 2 s of 0.5 s steps)."""
    return _record(tmp_path_factory.mktemp("rec") / "chunks.mcap", flush_interval=2.0)


def _records(data: bytes) -> list[tuple[int, int, int]]:
    """(start, opcode, length) of the records of the data section, up to the data end
    (or the end of a cut file)."""
    out = []
    pos = len(MAGIC)
    while pos < len(data):
        opcode = data[pos]
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        out.append((pos, opcode, length))
        if opcode == OP_DATA_END:
            return out
        pos += 9 + length
    return out


def _chunk_steps(data: bytes, start: int) -> list[int]:
    """The telemetry steps in the chunk record at ``start`` (decoded from intact bytes)."""
    (length,) = struct.unpack_from("<Q", data, start + 1)
    chunk = Chunk.read(ReadDataStream(io.BytesIO(data[start + 9: start + 9 + length])))
    cls = schemas.message_class(topics.TOPIC_TELEMETRY)
    telemetry_channel = 1  # the recorder registers /tlp/telemetry first
    return [cls.FromString(rec.data).step for rec in breakup_chunk(chunk)
            if getattr(rec, "channel_id", None) == telemetry_channel]


def _killed(data: bytes) -> bytes:
    """The file a SIGKILL after the last chunk leaves: no data end, summary or footer."""
    return data[: _records(data)[-1][0]]


# ============================================================================ A1: data, never code
def _with_metadata(src: Path, dst: Path, **changes) -> Path:
    """A copy of ``src`` whose ``tlp_env.episode`` metadata has ``changes`` (None: removed)."""
    with open(src, "rb") as fh, open(dst, "wb") as out:
        reader = make_reader(fh)
        summary = reader.get_summary()
        writer = Writer(out)
        writer.start(profile="", library="test")
        ids = {}
        for sid, schema in summary.schemas.items():
            ids[sid] = writer.register_schema(schema.name, schema.encoding, schema.data)
        cids = {}
        for cid, ch in summary.channels.items():
            cids[cid] = writer.register_channel(ch.topic, ch.message_encoding,
                                                ids[ch.schema_id], dict(ch.metadata))
        for _, channel, msg in reader.iter_messages(log_time_order=False):
            writer.add_message(cids[channel.id], msg.log_time, msg.data, msg.publish_time,
                               msg.sequence)
        for record in reader.iter_metadata():
            meta = dict(record.metadata)
            if record.name == topics.METADATA_EPISODE:
                for key, value in changes.items():
                    if value is None:
                        meta.pop(key, None)
                    elif isinstance(value, bytes):  # raw text, not JSON-encoded
                        meta[key] = value.decode()
                    else:
                        meta[key] = json.dumps(value)
            writer.add_metadata(record.name, meta)
        writer.finish()
    return dst


def test_a_recording_naming_a_function_is_refused_and_runs_nothing(one_chunk_per_step,
                                                                  tmp_path):
    marker = tmp_path / "X"
    hostile = _with_metadata(one_chunk_per_step, tmp_path / "hostile.mcap",
                             env_entry_point="subprocess:run",
                             env_kwargs={"args": f"touch {marker}", "shell": True})
    with pytest.raises(ValueError, match=r"env_entry_point 'subprocess:run'"):
        resimulate(hostile)
    assert not marker.exists()


def test_an_env_id_outside_tlp_env_is_refused(one_chunk_per_step, tmp_path):
    marker = tmp_path / "Y"
    kwargs = {"args": f"touch {marker}", "shell": True}
    other = _with_metadata(one_chunk_per_step, tmp_path / "other.mcap",
                           env_entry_point=None, env_id="CartPole-v1", env_kwargs=kwargs)
    with pytest.raises(ValueError, match=r"env_id 'CartPole-v1'"):
        resimulate(other)
    # an id that looks like ours but is registered with a foreign entry point
    gym.register(id="tlp_env/Hostile-v0", entry_point="subprocess:run")
    try:
        hostile = _with_metadata(one_chunk_per_step, tmp_path / "hostile.mcap",
                                 env_entry_point=None, env_id="tlp_env/Hostile-v0",
                                 env_kwargs=kwargs)
        with pytest.raises(ValueError, match=r"env_id 'tlp_env/Hostile-v0'.*outside tlp_env"):
            resimulate(hostile)
    finally:
        del gym.registry["tlp_env/Hostile-v0"]
    assert not marker.exists()
    # a bad time limit is named
    with pytest.raises(ValueError, match="max_episode_steps"):
        make_env_from_metadata({**read_recording(one_chunk_per_step).metadata,
                                "max_episode_steps": "rm -rf /"})


def test_metadata_nested_too_deep_is_text_and_refused(one_chunk_per_step, tmp_path):
    deep = _with_metadata(one_chunk_per_step, tmp_path / "deep.mcap",
                          config=b"[" * 100_000)
    meta = read_recording(deep).metadata  # no RecursionError: the value stays text
    assert isinstance(meta["config"], str) and meta["seed"] == 7
    with pytest.raises(ValueError, match="config that is not a JSON object"):
        resimulate(deep)


def test_a_python_factory_still_builds_any_env(one_chunk_per_step):
    report = resimulate(one_chunk_per_step,
                        env_factory=lambda meta: tlp_env.TLPEnv.from_episode_metadata(meta))
    assert report.identical, report.summary()


# ============================================================================ A2: time limit
def test_a_full_default_episode_resimulates_identically(tmp_path):
    """``tlp run``'s episode: 600 steps of the passive platform, truncated by its time limit
    at the last step; the re-simulation must truncate at the same step."""
    path = tmp_path / "full.mcap"
    env = McapRecorder(gym.make("tlp_env/Passive-v0"), path)
    env.reset(seed=1, options={"sea_state": SeaState(hs=9.0, current_tidal=1.0,
                                                     seed=1).to_dict()})
    truncated = terminated = False
    steps = 0
    while not (terminated or truncated):
        _, _, terminated, truncated, _ = env.step(np.zeros(1, dtype=np.float32))
        steps += 1
    env.close()
    assert truncated and steps == 600
    report = resimulate(path)
    assert report.identical, report.summary()
    assert report.steps == report.recorded_steps == 600
    assert report.deviations["truncated"] == 0.0
    # a recording without max_episode_steps: the limit from episode_seconds / control_dt
    older = _with_metadata(path, tmp_path / "older.mcap", max_episode_steps=None)
    assert "max_episode_steps" not in read_recording(older).metadata
    assert resimulate(older).identical


# ============================================================================ A3: salvage
def _recover(data: bytes, tmp_path: Path, name: str):
    src = tmp_path / f"{name}.mcap"
    src.write_bytes(data)
    out = tmp_path / f"{name}-recovered.mcap"
    report = recover(src, out)
    return report, read_recording(out)


def _metadata_value_at(data: bytes, key: str) -> int:
    """Offset of the JSON value of ``key`` in the ``tlp_env.episode`` record."""
    meta = next(pos for pos, op, _ in _records(data) if op == OP_METADATA and
                data[pos + 13: pos + 13 + len(topics.METADATA_EPISODE)] ==
                topics.METADATA_EPISODE.encode())
    needle = struct.pack("<I", len(key)) + key.encode()
    at = data.index(needle, meta) + len(needle) + 4
    return at


@pytest.mark.parametrize("flip", [0x80, 0x01], ids=["not-utf8", "not-json"])
def test_a_flipped_bit_in_the_episode_metadata_keeps_every_step(one_chunk_per_step, tmp_path,
                                                               flip):
    data = bytearray(_killed(one_chunk_per_step.read_bytes()))
    data[_metadata_value_at(bytes(data), "config")] ^= flip  # the '{' of the config
    report, rec = _recover(bytes(data), tmp_path, "flipped")
    assert rec.n_steps == N_STEPS
    np.testing.assert_array_equal(rec.telemetry["step"], np.arange(N_STEPS + 1))
    assert any("'config'" in text for text in report.metadata_damaged), report.summary()
    assert "config" not in rec.metadata and rec.metadata["seed"] == 7  # the rest is kept


def test_an_implausible_chunk_length_costs_only_that_chunk(one_chunk_per_step, tmp_path):
    original = one_chunk_per_step.read_bytes()
    chunks = [pos for pos, op, _ in _records(original) if op == OP_CHUNK]
    victim = chunks[3]
    lost = _chunk_steps(original, victim)
    assert lost == [3]
    data = bytearray(original)
    struct.pack_into("<Q", data, victim + 1, 2**62)
    assert read_recording(_write(tmp_path / "indexed.mcap", data)).n_steps == N_STEPS
    cut = len(_killed(original))
    for name, damaged in (("finished", bytes(data)), ("killed", bytes(data[:cut]))):
        report, rec = _recover(damaged, tmp_path, name)
        kept = [s for s in range(N_STEPS + 1) if s not in lost]
        np.testing.assert_array_equal(rec.telemetry["step"], kept)
        assert report.chunks == len(chunks) - 1 and report.chunks_dropped == 1
        assert report.damaged and "implausible length" in report.damaged[0]


def _write(path: Path, data: bytes | bytearray) -> Path:
    path.write_bytes(bytes(data))
    return path


@pytest.mark.parametrize("where", ["records", "header"])
def test_a_damaged_middle_chunk_costs_only_that_chunk(four_steps_per_chunk, tmp_path, where):
    original = four_steps_per_chunk.read_bytes()
    chunks = [(pos, length) for pos, op, length in _records(original) if op == OP_CHUNK]
    victim, length = chunks[len(chunks) // 2]
    lost = _chunk_steps(original, victim)
    assert len(lost) == 4
    data = bytearray(original)
    at = victim + length // 2 if where == "records" else victim
    data[at: at + 16] = b"\xff" * 16  # the header: opcode and length
    report, rec = _recover(bytes(data[: len(_killed(original))]), tmp_path, where)
    np.testing.assert_array_equal(rec.telemetry["step"],
                                  [s for s in range(N_STEPS + 1) if s not in lost])
    assert report.chunks == len(chunks) - 1
    assert report.bytes_dropped >= length  # the damaged chunk, not the chunks after it
    assert report.bytes_dropped < length + 2000  # (and its message indexes)
    assert rec.metadata["seed"] == 7


def _unchunked_copy(src: Path, dst: Path, schema_data) -> Path:
    """A copy of ``src`` written without chunks (schemas, channels and messages as
    top-level records, which have no CRC, as other writers do), its schemas passed through
    ``schema_data(name, data)``."""
    with open(src, "rb") as fh, open(dst, "wb") as out:
        reader = make_reader(fh)
        summary = reader.get_summary()
        writer = Writer(out, use_chunking=False)
        writer.start(profile="", library="other-writer")
        ids = {sid: writer.register_schema(sc.name, sc.encoding, schema_data(sc.name, sc.data))
               for sid, sc in summary.schemas.items()}
        cids = {cid: writer.register_channel(ch.topic, ch.message_encoding, ids[ch.schema_id],
                                             dict(ch.metadata))
                for cid, ch in summary.channels.items()}
        for record in reader.iter_metadata():
            writer.add_metadata(record.name, dict(record.metadata))
        for _, channel, msg in reader.iter_messages(log_time_order=False):
            writer.add_message(cids[channel.id], msg.log_time, msg.data, msg.publish_time,
                               msg.sequence)
        writer.finish()
    return dst


@pytest.mark.parametrize("damage", ["field-name", "length"])
def test_a_damaged_schema_is_detected_and_rebuilt(one_chunk_per_step, tmp_path, damage):
    """A schema record outside chunks has no CRC: its content is checked against this
    project's definition and rebuilt from it."""
    ours = schemas.file_descriptor_set(schemas.message_class(topics.TOPIC_TELEMETRY))

    def damaged(name: str, data: bytes) -> bytes:
        if name != "tlp_env.telemetry.Step":
            return data
        data = bytearray(data)
        if damage == "field-name":
            data[data.index(b"tension_top")] ^= 0x02  # "vension_top": still a descriptor
        else:
            data[1] = 0xFF  # the first file's length: no longer parses
        return bytes(data)

    src = _unchunked_copy(one_chunk_per_step, tmp_path / "other.mcap", damaged)
    report, rec = _recover(_killed(src.read_bytes()), tmp_path, damage)
    assert any("tlp_env.telemetry.Step" in text for text in report.schemas_rebuilt), \
        report.summary()
    with open(tmp_path / f"{damage}-recovered.mcap", "rb") as fh:
        summary = make_reader(fh).get_summary()
    by_topic = {ch.topic: summary.schemas[ch.schema_id] for ch in summary.channels.values()}
    assert by_topic[topics.TOPIC_TELEMETRY].data == ours
    assert rec.n_steps == N_STEPS
    np.testing.assert_array_equal(rec.telemetry["tension_top"],
                                  read_recording(one_chunk_per_step).telemetry["tension_top"])


def test_a_lost_first_chunk_keeps_the_later_steps(one_chunk_per_step, tmp_path):
    """The recorder's first chunk holds the schemas and channels (mcap's writer puts them
    there) and step 0: when it is damaged, the later chunks are kept, their channels and
    schemas rebuilt from the recorder's fixed layout."""
    original = one_chunk_per_step.read_bytes()
    first, length = next((pos, n) for pos, op, n in _records(original) if op == OP_CHUNK)
    data = bytearray(original)
    data[first + length // 2] ^= 0xFF  # inside the chunk: its CRC fails
    report, rec = _recover(bytes(data[: len(_killed(original))]), tmp_path, "first")
    assert report.chunks_dropped == 1
    assert any("channel 1 (/tlp/telemetry)" in text for text in report.schemas_rebuilt), \
        report.summary()
    np.testing.assert_array_equal(rec.telemetry["step"], np.arange(1, N_STEPS + 1))
    np.testing.assert_array_equal(rec.telemetry["surge"],
                                  read_recording(one_chunk_per_step).telemetry["surge"][1:])
    assert rec.metadata["seed"] == 7


def test_an_intact_file_recovers_with_nothing_damaged(one_chunk_per_step, tmp_path):
    report, rec = _recover(one_chunk_per_step.read_bytes(), tmp_path, "intact")
    assert report.complete and not report.damaged and not report.schemas_rebuilt
    assert report.bytes_dropped == 0 and report.chunks_dropped == 0
    assert rec.n_steps == N_STEPS
    assert "finished and intact" in report.summary()


# ============================================================================ A4: paths
@pytest.mark.parametrize("name", ["", ".", "..", "../escape", "a/b", "/tmp/abs", "x\0y"])
def test_recorder_name_must_be_a_file_name(tmp_path, name):
    with pytest.raises(ValueError, match=r"^name must be a file name"):
        McapRecorder(gym.make(ENV_ID), tmp_path, name=name)
    assert list(tmp_path.iterdir()) == []


def test_to_rerun_refuses_a_missing_directory_before_any_work(tmp_path):
    missing = tmp_path / "missing" / "out.rrd"
    with pytest.raises(ValueError, match=r"^save .*: the directory .*missing' does not exist"):
        to_rerun(tmp_path / "not-even-read.mcap", save=missing)
    with pytest.raises(ValueError, match="is a directory"):
        to_rerun(tmp_path / "not-even-read.mcap", save=tmp_path)


def test_recover_refuses_directories_and_the_input_as_output(one_chunk_per_step, tmp_path):
    with pytest.raises(ValueError, match=r"the input .* is a directory"):
        recover(tmp_path, tmp_path / "out.mcap")
    with pytest.raises(ValueError, match=r"the output .* is a directory"):
        recover(one_chunk_per_step, tmp_path)
    with pytest.raises(ValueError, match="different file than the input"):
        recover(one_chunk_per_step, one_chunk_per_step)
    assert not (tmp_path / "out.mcap").exists()


# ============================================================================ layers
def test_format_and_salvage_sit_below_the_reader():
    """mcap_format imports no mcap; salvage does not import the reader (no cycle)."""
    code = ("import sys, logging_tools.mcap_format; assert 'mcap' not in sys.modules; "
            "import logging_tools.salvage; assert 'logging_tools.reader' not in sys.modules; "
            "import logging_tools.episode_file; assert 'logging_tools.recorder' not in "
            "sys.modules; import logging_tools; assert callable(logging_tools.recover)")
    subprocess.run([sys.executable, "-c", code], check=True)
