"""Fault injection for the recordings: inputs named as outputs, planted links, two writers
of one name, a file-size limit (``RLIMIT_FSIZE`` in a subprocess, ``SIGXFSZ`` ignored so
that writes fail with ``EFBIG`` as on a full disk), damaged and salvaged files, hostile
metadata, a SIGKILL mid-episode.

Every hostile file is made here from a real recording of ``tlp_env/StationKeeping-v0``.
"""

from __future__ import annotations

import json
import math
import os
import signal
import struct
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from mcap.opcode import Opcode
from test_telemetry_robustness import _record as record_steps  # the same episode

from logging_tools import McapRecorder, read_recording, recover, resimulate
from logging_tools.mcap_format import MAGIC
from tlp_env import SeaState
from tlp_env.base.files import WriteError
from tlp_env.cli import main

ROOT = Path(__file__).resolve().parent.parent
ENV_ID = "tlp_env/StationKeeping-v0"
SEA = SeaState(hs=6.0, current_tidal=0.8, n_components=60, seed=3)
N_STEPS = 40


def _record(path: Path, n_steps: int = N_STEPS, **kwargs) -> Path:
    """``n_steps`` random-action steps of 0.5 s recorded to ``path`` (the episode of
    tests/test_telemetry_robustness.py)."""
    return record_steps(path, n_steps, **kwargs)


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    """N_STEPS steps of 0.5 s, a chunk per step (flush_interval = control_dt)."""
    return _record(tmp_path_factory.mktemp("rec") / "steps.mcap", flush_interval=0.5)


def _chunks(data: bytes) -> list[tuple[int, int]]:
    """(start, length) of the chunk records of the data section."""
    out, pos = [], len(MAGIC)
    while pos < len(data) and data[pos] != Opcode.DATA_END:
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        if data[pos] == Opcode.CHUNK:
            out.append((pos, length))
        pos += 9 + length
    return out


def _tlp(args: list[str], *, fsize: int | None = None, cwd: Path | None = None,
         timeout: float = 300.0) -> subprocess.CompletedProcess:
    """``tlp ARGS`` in a subprocess, optionally under a file-size limit [bytes]."""
    code = textwrap.dedent(f"""
        import resource, signal, sys
        if {fsize!r} is not None:
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # writes then fail with EFBIG
            resource.setrlimit(resource.RLIMIT_FSIZE, ({fsize!r}, {fsize!r}))
        from tlp_env.cli import main
        status = main({args!r})
        # this program's own peak resident set [KiB], as the last line of stderr: VmHWM, the
        # high-water mark of the memory map exec made (getrusage's ru_maxrss keeps the
        # forking parent's size across exec: pytest's, 1.2 GB late in the suite)
        try:
            with open("/proc/self/status") as f:
                hwm = next(line.split()[1] for line in f if line.startswith("VmHWM:"))
        except OSError:
            hwm = "unknown"
        print("peak_rss_kib", hwm, file=sys.stderr)
        sys.exit(status)
    """)
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})


def _one_line(proc: subprocess.CompletedProcess, status: int = 4) -> str:
    """The one error line of a failed command (no traceback); status 4: a failed write
    (``tlp_env.cli.errors.EXIT_WRITE_FAILED``)."""
    assert proc.returncode == status, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr, proc.stderr
    errors = [line for line in proc.stderr.splitlines() if line.startswith("tlp: error:")]
    assert len(errors) == 1, proc.stderr
    return errors[0]


# ============================================================================ inputs, links
@pytest.mark.parametrize("command", ["recover", "replay"])
def test_an_output_that_is_the_input_is_refused_and_the_input_kept(recording, tmp_path,
                                                                   command, capsys):
    src = tmp_path / "z.mcap.part"  # a name like a temporary one of the output
    src.write_bytes(recording.read_bytes())
    link = tmp_path / "link.mcap"
    link.symlink_to(src)
    flag = "--out" if command == "recover" else "--save"
    for out in (src, link):
        assert main([command, str(src), flag, str(out), "--force"]) == 2
        assert "is the same file as" in capsys.readouterr().err
    assert src.read_bytes() == recording.read_bytes()
    if command == "recover":  # the case: the output's old temporary name as input
        assert main(["recover", str(src), "--out", str(tmp_path / "z.mcap")]) == 0
        assert src.read_bytes() == recording.read_bytes()
        assert sorted(p.name for p in tmp_path.iterdir()) == ["link.mcap", "z.mcap",
                                                              "z.mcap.part"]


@pytest.mark.parametrize("command", ["recover", "replay"])
def test_an_existing_output_needs_force(recording, tmp_path, command, capsys):
    out = tmp_path / ("out.mcap" if command == "recover" else "out.rrd")
    out.write_bytes(b"keep me")
    flag = "--out" if command == "recover" else "--save"
    assert main([command, str(recording), flag, str(out)]) == 2
    assert "exists; give another name or --force" in capsys.readouterr().err
    assert out.read_bytes() == b"keep me"
    assert main([command, str(recording), flag, str(out), "--force"]) == 0
    assert out.read_bytes() != b"keep me"


def test_a_planted_link_at_the_recording_is_refused_or_replaced_never_followed(tmp_path):
    outside = tmp_path / "outside.txt"
    outside.write_text("precious")
    rec_dir = tmp_path / "rec"
    rec_dir.mkdir()
    for name in ("a.mcap", "a.rrd"):
        (rec_dir / name).symlink_to(outside)
    args = ["run", "--duration", "5", "--out", str(rec_dir), "--name", "a"]
    assert main(args) == 2  # exists (a link): refused without --force
    assert main([*args, "--force"]) == 0  # the links are replaced, their target untouched
    assert outside.read_text() == "precious"
    for name in ("a.mcap", "a.rrd"):
        assert not (rec_dir / name).is_symlink()
    assert read_recording(rec_dir / "a.mcap").n_steps == 5
    # a link planted after the check: O_EXCL | O_NOFOLLOW refuses it
    (rec_dir / "b.mcap").symlink_to(outside)
    env = McapRecorder(gym.make(ENV_ID), rec_dir / "b.mcap")
    with pytest.raises(WriteError, match="already exists"):
        env.reset(seed=1)
    assert outside.read_text() == "precious"


def test_two_writers_of_one_name_never_both_succeed(tmp_path):
    path = tmp_path / "same.mcap"
    first = McapRecorder(gym.make(ENV_ID, control_dt=1.0), path)
    second = McapRecorder(gym.make(ENV_ID, control_dt=1.0), path)
    first.reset(seed=1)
    with pytest.raises(WriteError, match="already exists"):
        second.reset(seed=2)
    for _ in range(3):
        first.step(first.action_space.sample())
    with pytest.warns(UserWarning, match="outside an episode"):  # (no file: not recorded)
        second.step(second.action_space.sample())
    first.close()
    second.close()
    rec = read_recording(path)
    assert rec.n_steps == 3 and rec.metadata["seed"] == 1


def test_run_name_with_a_control_character_is_refused(tmp_path, capsys):
    for name in ("a\nb", "a\x1b[2Jb", "tab\there"):
        assert main(["run", "--out", str(tmp_path), "--name", name]) == 2
        assert "control characters" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


# ============================================================================ size limit
def test_run_under_a_file_size_limit_is_one_line_and_the_recording_salvageable(tmp_path):
    assert _tlp(["run", "--duration", "2", "--out", str(tmp_path / "warm"), "--no-rrd"]
                ).returncode == 0  # numba's cache is written without the limit
    proc = _tlp(["run", "--duration", "120", "--out", str(tmp_path), "--name", "big",
                 "--no-rrd"], fsize=40_000)
    line = _one_line(proc)
    assert "big.mcap" in line and "file-size limit" in line and "tlp recover" in line
    assert main(["recover", str(tmp_path / "big.mcap"), "-o", str(tmp_path / "ok.mcap")]) == 0
    rec = read_recording(tmp_path / "ok.mcap")
    assert 5 < rec.n_steps < 120
    np.testing.assert_array_equal(rec.telemetry["step"], np.arange(rec.n_steps + 1))


def test_recover_and_replay_under_a_file_size_limit_leave_nothing(recording, tmp_path):
    size = recording.stat().st_size
    for args in (["recover", str(recording), "-o", str(tmp_path / "out.mcap")],
                 ["replay", str(recording), "--save", str(tmp_path / "out.rrd")]):
        line = _one_line(_tlp(args, fsize=size // 10))
        assert "file-size limit" in line and "out." in line
        assert list(tmp_path.iterdir()) == []  # no result, no temporary file
    assert recording.stat().st_size == size


def test_the_library_raises_a_write_error_not_a_thread_traceback(recording, tmp_path):
    """to_rerun builds the .rrd in memory and writes it itself: a full disk is a
    WriteError of the caller's thread (run in a subprocess under a size limit)."""
    code = textwrap.dedent(f"""
        import resource, signal
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (20000, 20000))
        from logging_tools import to_rerun
        from tlp_env.base.files import WriteError
        try:
            to_rerun({str(recording)!r}, save={str(tmp_path / "x.rrd")!r})
        except WriteError as exc:
            assert isinstance(exc, OSError)
            print("WriteError:", exc)
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=120)
    assert proc.returncode == 0 and "WriteError: cannot write" in proc.stdout, proc.stderr
    assert "Traceback" not in proc.stderr and list(tmp_path.iterdir()) == []


# ============================================================================ salvaged files
def test_replay_of_an_empty_salvaged_recording_is_one_line(recording, tmp_path, capsys):
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(recording.read_bytes()[:200])  # the header and part of the metadata
    out = tmp_path / "salvaged.mcap"
    assert main(["recover", str(empty), "-o", str(out)]) == 1  # nothing to keep
    capsys.readouterr()
    for args in (["--save", str(tmp_path / "x.rrd")], ["--resimulate"]):
        assert main(["replay", str(out), *args]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "no" in err, err
    assert not (tmp_path / "x.rrd").exists()


def test_a_recording_with_dropped_chunks_is_verified_up_to_its_first_gap(recording, tmp_path,
                                                                         capsys):
    data = bytearray(recording.read_bytes())
    chunks = _chunks(bytes(data))
    for pos, length in chunks[10:13] + chunks[20:21]:  # steps 10-12 and 20 (a chunk each)
        data[pos + length // 2] ^= 0xFF
    bad = tmp_path / "gaps.mcap"
    bad.write_bytes(bytes(data))
    report = recover(bad, tmp_path / "fixed.mcap")
    assert report.chunks_dropped == 4, report.summary()  # every dropped chunk is counted
    assert "dropped 4 damaged chunk(s)" in report.summary()
    sim = resimulate(tmp_path / "fixed.mcap")
    assert sim.reproduced and sim.identical, sim.summary()  # never a false DIFFERENT
    assert sim.steps == 9 and sim.recorded_steps == N_STEPS
    assert "steps 10 to 12 missing" in sim.gap and "up to the first gap" in sim.summary()
    assert main(["replay", "--resimulate", str(tmp_path / "fixed.mcap")]) == 0
    assert "DIFFERENT" not in capsys.readouterr().out


def test_trailing_bytes_after_the_footer_are_named(recording, tmp_path, capsys):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(recording.read_bytes() + os.urandom(10_000))
    assert main(["replay", str(junk), "--resimulate"]) == 2
    assert "10000 trailing bytes after the footer" in capsys.readouterr().err
    report = recover(junk, tmp_path / "clean.mcap")
    assert report.trailing_bytes == 10_000 and report.complete
    assert "10000 trailing byte(s) after the footer" in report.summary()
    assert read_recording(tmp_path / "clean.mcap").n_steps == N_STEPS


def test_recover_of_a_sparse_4_gib_file_stays_small(recording, tmp_path):
    """A killed recording followed by 4 GiB of holes: read in blocks, never mapped whole."""
    big = tmp_path / "sparse.mcap"
    data = recording.read_bytes()
    big.write_bytes(data[: _chunks(data)[-1][0]])
    os.truncate(big, 4 << 30)
    proc = _tlp(["recover", str(big), "-o", str(tmp_path / "out.mcap")])
    assert proc.returncode == 0, proc.stderr
    # The child's own peak (RUSAGE_CHILDREN in this process would be the largest of every
    # child the suite has waited for, a training run's among them; the child's ru_maxrss
    # includes pytest's size at the fork, so the child reads its VmHWM).
    last = proc.stderr.strip().splitlines()[-1].split()
    assert last[0] == "peak_rss_kib", proc.stderr
    if last[1] == "unknown":
        pytest.skip("no /proc/self/status (not Linux): the peak resident set is unknown")
    used = int(last[1]) * 1024
    assert used < 1 << 30, used  # a whole map would be 4.4 GB; python + numpy + mcap ~ 0.1 GB
    assert read_recording(tmp_path / "out.mcap").n_steps == N_STEPS - 1


# ============================================================================ metadata
def _with_episode_metadata(src: Path, dst: Path, **changes: str) -> Path:
    """A copy of ``src`` whose ``tlp_env.episode`` entries are replaced by raw text."""
    from mcap.reader import make_reader
    from mcap.writer import Writer

    with open(src, "rb") as fh, open(dst, "wb") as out:
        reader = make_reader(fh)
        summary = reader.get_summary()
        writer = Writer(out)
        writer.start(profile="", library="test")
        ids = {sid: writer.register_schema(s.name, s.encoding, s.data)
               for sid, s in summary.schemas.items()}
        cids = {cid: writer.register_channel(c.topic, c.message_encoding, ids[c.schema_id],
                                             dict(c.metadata))
                for cid, c in summary.channels.items()}
        for _, channel, msg in reader.iter_messages(log_time_order=False):
            writer.add_message(cids[channel.id], msg.log_time, msg.data, msg.publish_time,
                               msg.sequence)
        for record in reader.iter_metadata():
            meta = dict(record.metadata)
            if record.name == "tlp_env.episode":
                meta.update(changes)
            writer.add_metadata(record.name, meta)
        writer.finish()
    return dst


@pytest.mark.parametrize(("config", "expected"), [
    ("[1, 2]", "'config' is not a JSON object"),
    ('"text"', "'config' is not a JSON object"),
    ("[" * 5000 + "]" * 5000, "'config' is not a JSON object"),  # nested too deep
])
def test_a_config_that_is_not_an_object_is_one_line(recording, tmp_path, capsys, config,
                                                    expected):
    bad = _with_episode_metadata(recording, tmp_path / "bad.mcap", config=config)
    assert main(["replay", str(bad), "--save", str(tmp_path / "x.rrd")]) == 2
    assert expected in capsys.readouterr().err
    assert main(["replay", str(bad), "--resimulate"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "config" in err and "not a JSON object" in err
    assert not (tmp_path / "x.rrd").exists()


def test_a_bad_value_in_the_recording_is_blamed_on_its_metadata_field(recording, tmp_path,
                                                                      capsys):
    meta = read_recording(recording).metadata
    config = json.loads(json.dumps(meta["config"]))
    config["numerics"]["dt"] = -1.0
    sea = {**meta["sea_state"], "hs": -3.0}
    for key, value, field in (("config", config, "config"), ("sea_state", sea, "sea_state")):
        bad = _with_episode_metadata(recording, tmp_path / f"{key}.mcap",
                                     **{key: json.dumps(value)})
        assert main(["replay", str(bad), "--resimulate"]) == 2
        err = capsys.readouterr().err
        assert f"metadata field '{field}'" in err and "--set" not in err and "--hs" not in err


# ============================================================================ reader API
def test_reader_refuses_bad_windows_and_takes_one_topic(recording):
    rec = read_recording(recording)
    with pytest.raises(ValueError, match=r"start \(100 s\) must not be after end \(50 s\)"):
        rec.read(["/tlp/telemetry"], start=100, end=50)
    for bad in (math.nan, math.inf, "10"):
        with pytest.raises(ValueError, match="start must be a"):
            rec.read(["/tlp/telemetry"], start=bad)
    one = rec.read("/tlp/telemetry", start=5.0, end=10.0)
    assert list(one) == ["/tlp/telemetry"]
    np.testing.assert_array_equal(one["/tlp/telemetry"]["time"], np.arange(5.0, 10.0, 0.5))


def test_a_pipe_is_not_called_a_directory(tmp_path, capsys):
    fifo = tmp_path / "fifo.mcap"
    os.mkfifo(fifo)
    for args in (["replay", str(fifo), "--resimulate"],
                 ["recover", str(fifo), "-o", str(tmp_path / "o.mcap")]):
        assert main(args) == 2
        err = capsys.readouterr().err
        assert "not a regular file" in err and "directory" not in err


# ============================================================================ SIGKILL
_CHILD = """
    import gymnasium as gym, numpy as np
    import tlp_env
    from logging_tools import McapRecorder
    env = McapRecorder(gym.make("tlp_env/Passive-v0"), "rec.mcap")
    env.reset(seed=1)
    with open("progress.txt", "w") as progress:
        for k in range(1, 601):
            env.step(np.zeros(1, dtype=np.float32))
            progress.seek(0)
            progress.write(f"{k:012d}")
            progress.flush()
            if k == 600:
                import time; time.sleep(600)  # killed here, before the file is finished
"""


def test_sigkill_at_the_end_of_a_600_step_episode_keeps_99_percent(tmp_path, capsys):
    """The default recorder (control_dt 1 s, a flush every 5 simulated seconds) killed
    after 600 steps (before ``close()``): ``tlp recover`` keeps at least 99 % of the steps
    (issue 22), i.e. it loses at most the last flush interval."""
    child = subprocess.Popen([sys.executable, "-c", textwrap.dedent(_CHILD)], cwd=tmp_path,
                             env={**os.environ, "PYTHONPATH": str(ROOT)})
    progress = tmp_path / "progress.txt"
    deadline = time.monotonic() + 180.0
    try:
        while time.monotonic() < deadline:
            text = progress.read_text() if progress.exists() else ""
            if text.strip() and int(text) >= 600:
                break
            assert child.poll() is None, "the recording process died"
            time.sleep(0.05)
        else:
            pytest.fail("the recording process did not reach 600 steps in time")
        child.send_signal(signal.SIGKILL)
        assert child.wait(timeout=30) == -signal.SIGKILL
    finally:
        if child.poll() is None:
            child.kill()
    assert main(["recover", str(tmp_path / "rec.mcap"), "-o", str(tmp_path / "out.mcap")]) == 0
    rec = read_recording(tmp_path / "out.mcap")
    assert rec.n_steps >= 0.99 * 600, rec.n_steps
    np.testing.assert_array_equal(rec.telemetry["step"], np.arange(rec.n_steps + 1))
    assert resimulate(tmp_path / "out.mcap").reproduced


def test_replay_to_the_viewer_on_a_headless_machine_is_one_line(recording, monkeypatch,
                                                                 capsys):
    """No display: one line saying to write a file, before rerun's viewer tries (and logs
    ten lines of its own while it fails)."""
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["replay", str(recording)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--save out.rrd" in err, err
