"""Fault injection (issue 23): planted links, a file-size limit, damaged run files, hostile
configs and specs, Ctrl-C, and the overwrite rule of every writing command.

Each case checks what a user sees (one line, a stated exit status, no traceback) and what
is left on disk (nothing outside the output directory changed, no partial file under a
result's name, a campaign that resumes to the numbers of an uninterrupted one).
"""

from __future__ import annotations

import os
import re
import resource
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from test_campaign import _to_toml, assert_same_results

from tlp_env import campaign
from tlp_env.campaign import load_spec
from tlp_env.campaign.lock import LOCK, LockFileError, campaign_lock
from tlp_env.campaign.store import RUNS, finished_runs, open_result, run_path

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def tiny_spec(**changes: object) -> dict:
    """Two 100 s runs of a 10-node quarter-ISSC tendon, a C_D grid (some 0.5 s each)."""
    spec = {
        "campaign": {"name": "tiny", "seed": 3},
        "simulation": {"preset": "quarter_issc", "duration": 100.0, "output_dt": 1.0},
        "sea": {"hs": 5.0, "n_components": 10},
        "fixed": {"numerics.n_nodes": 10},
        "vary": [{"path": "hydro.cd", "values": [0.8, 1.6]}],
        "outputs": {"series": ["surge", "pitch"]},
    }
    for path, value in changes.items():
        table, _, key = path.partition(".")
        spec.setdefault(table, {})[key] = value
    return spec


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted campaign of :func:`tiny_spec` (this environment, so the
    comparisons below are bit for bit)."""
    out = tmp_path_factory.mktemp("reference") / "c"
    return campaign.run(tiny_spec(), out, workers=1, plots=False, report=False).dataset


def tlp(*args: str, limit: int | None = None, cwd: Path | None = None,
        timeout: float = 300) -> subprocess.CompletedProcess:
    """``tlp ARGS`` in a subprocess; ``limit``: RLIMIT_FSIZE [bytes] with SIGXFSZ ignored
    (so that a write past it fails with EFBIG, as under ``ulimit -f``)."""
    def preexec() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, resource.RLIM_INFINITY))

    return subprocess.run([sys.executable, "-m", "tlp_env.cli", *args], capture_output=True,
                          text=True, cwd=cwd or ROOT, env=ENV, timeout=timeout,
                          preexec_fn=preexec if limit is not None else None)


_PROGRESS = re.compile(r"^[\w :]+: \d+/\d+ \w+ \(\d+ %\) \[")


def one_line(proc: subprocess.CompletedProcess, status: int, *words: str) -> str:
    """The single stderr line of a failed command, checked for its status and words (the
    progress lines of a long job, ``<job>: n/N ...``, are not messages and are left out)."""
    lines = [ln for ln in proc.stderr.strip().splitlines() if not _PROGRESS.match(ln)]
    assert proc.returncode == status, (proc.returncode, proc.stderr[-3000:])
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr[-3000:]
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def outside(tmp_path: Path) -> Path:
    victim = tmp_path / "outside.txt"
    victim.write_text("precious")
    return victim


# --------------------------------------------------------------------------- links
def test_a_link_at_the_lock_is_refused_and_its_target_untouched(tmp_path):
    victim = outside(tmp_path)
    out = tmp_path / "c"
    out.mkdir()
    (out / LOCK).symlink_to(victim)
    with pytest.raises(LockFileError, match="is a link"), campaign_lock(out):
        pass
    assert victim.read_text() == "precious"
    os.unlink(out / LOCK)
    # a hard link: refused (the record would be written into the target); filelock before
    # 4.2.1 emptied the target before the refusal could happen (measured: 4.2.0), the
    # reason for the floor in pyproject.toml
    os.link(victim, out / LOCK)
    with pytest.raises(LockFileError, match="is a link"), campaign_lock(out):
        pass
    assert victim.read_text() == "precious" and victim.stat().st_nlink == 2
    os.unlink(out / LOCK)
    spec = tmp_path / "tiny.toml"
    spec.write_text(_to_toml(tiny_spec()))
    (out / LOCK).symlink_to(victim)
    one_line(tlp("campaign", str(spec), "--out", str(out), "--workers", "1"), 2, "is a link")
    assert victim.read_text() == "precious"


def test_a_fifo_or_a_directory_at_the_lock_is_refused_without_waiting(tmp_path):
    """A FIFO at the lock path is opened without blocking (no writer needed) and refused;
    a directory is refused; both are left as they were, and nothing else is written."""
    out = tmp_path / "c"
    out.mkdir()
    os.mkfifo(out / LOCK)
    errors: list[BaseException] = []

    def lock() -> None:
        try:
            with campaign_lock(out):
                pass
        except BaseException as exc:  # collected for the assertion below
            errors.append(exc)

    thread = threading.Thread(target=lock, daemon=True)
    thread.start()
    thread.join(timeout=10.0)  # an open that waited for a writer would never return
    assert not thread.is_alive(), "the lock waited on the FIFO"
    assert len(errors) == 1 and isinstance(errors[0], LockFileError), errors
    assert "is a link or not a regular file" in str(errors[0])
    assert stat.S_ISFIFO(os.lstat(out / LOCK).st_mode)
    os.unlink(out / LOCK)
    (out / LOCK).mkdir()
    with pytest.raises(LockFileError, match="not a regular file"), campaign_lock(out):
        pass
    assert (out / LOCK).is_dir() and sorted(p.name for p in out.iterdir()) == [LOCK]


def test_links_planted_at_every_result_are_replaced_never_followed(tmp_path, reference):
    victim = outside(tmp_path)
    out = tmp_path / "c"
    spec = tmp_path / "tiny.toml"
    spec.write_text(_to_toml(tiny_spec()))
    campaign.run(spec, out, workers=1, plots=False)
    names = ["spec.toml", "campaign.nc", "report.md", "runs/run_00000.npz"]
    for name in names:  # planted after a first pass: the second replaces every one
        (out / name).unlink()
        (out / name).symlink_to(victim)
    proc = tlp("campaign", str(spec), "--out", str(out), "--workers", "1", "--no-plots")
    assert proc.returncode == 0, proc.stderr
    assert victim.read_text() == "precious"
    for name in names:
        assert not (out / name).is_symlink() and (out / name).is_file(), name
    assert_same_results(open_result(out), reference)
    # a link at the manifest is read (it is not one: refused), never written through
    (out / "campaign.json").unlink()
    (out / "campaign.json").symlink_to(victim)
    one_line(tlp("campaign", str(spec), "--out", str(out), "--workers", "1"), 2,
             "not a campaign manifest")
    assert victim.read_text() == "precious"


def test_a_link_as_runs_directory_is_refused(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = tmp_path / "c"
    out.mkdir()
    (out / RUNS).symlink_to(elsewhere, target_is_directory=True)
    spec = tmp_path / "tiny.toml"
    spec.write_text(_to_toml(tiny_spec()))
    one_line(tlp("campaign", str(spec), "--out", str(out), "--workers", "1"), 2,
             "runs is a link")
    assert list(elsewhere.iterdir()) == []


# --------------------------------------------------------------------------- size limit
def test_campaign_under_a_file_size_limit_then_resumes_to_the_same_numbers(tmp_path,
                                                                           reference):
    spec = tmp_path / "tiny.toml"
    spec.write_text(_to_toml(tiny_spec()))
    out = tmp_path / "c"
    # 20 kB: the run files (some 6 kB) fit, campaign.nc (some 60 kB) does not
    line = one_line(tlp("campaign", str(spec), "--out", str(out), "--workers", "1",
                        "--no-plots", limit=20_000), 4, "campaign.nc", "file-size limit",
                    "resumes")
    assert "cannot write" in line
    assert not (out / "campaign.nc").exists()
    assert not [p for p in out.rglob("*") if p.name.endswith(".tmp") or ".tmp." in p.name]
    assert len(finished_runs(out, load_spec(tiny_spec()))) == 2
    proc = tlp("campaign", str(spec), "--out", str(out), "--workers", "1", "--no-plots")
    assert proc.returncode == 0 and "2 already done" in proc.stdout, proc.stderr
    assert_same_results(open_result(out), reference)


def test_simulate_out_under_a_file_size_limit_leaves_no_file(tmp_path):
    line = one_line(tlp("simulate", "--hs", "5", "--duration", "300", "--out",
                        str(tmp_path / "x.nc"), limit=30_000), 4, "x.nc", "file-size limit")
    assert line.startswith("tlp: error: cannot write")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_train_under_a_file_size_limit_leaves_no_truncated_model(tmp_path):
    out = tmp_path / "run"
    line = one_line(tlp("train", "--algo", "td3", "--timesteps", "100", "--eval-freq", "0",
                        "--checkpoint-freq", "0", "--no-progress", "--algo-kwarg",
                        "learning_starts=50", "--out", str(out), limit=20_000),
                    4, "model.zip", "file-size limit")
    assert line.startswith("tlp: error: cannot write")
    assert not (out / "model.zip").exists()
    assert not [p for p in out.rglob("*") if ".tmp" in p.name]


# --------------------------------------------------------------------------- damaged runs
def _damage(path: Path, how: str) -> None:
    data = path.read_bytes()
    if how == "truncated":
        path.write_bytes(data[: len(data) // 2])
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "bit_flipped":  # one byte inside the stats array's data (a stored zip)
        i = data.index(b"stats.npy") + 200
        path.write_bytes(data[:i] + bytes([data[i] ^ 0xFF]) + data[i + 1:])
    elif how == "wrong_shape":
        with np.load(path) as z:
            arrays = {k: z[k] for k in z.files}
        arrays["psd"] = arrays["psd"][:, :3]
        np.savez(path, **arrays)


@pytest.mark.parametrize("how", ["truncated", "empty", "bit_flipped", "wrong_shape"])
def test_a_damaged_run_file_is_redone_on_resume(tmp_path, reference, how):
    spec = load_spec(tiny_spec())
    out = tmp_path / "c"
    campaign.run(spec, out, workers=1, plots=False, report=False)
    _damage(run_path(out, 1), how)
    assert set(finished_runs(out, spec)) == {0}  # counted as not done
    res = campaign.run(spec, out, workers=1, plots=False, report=False)
    assert (res.n_new, res.n_skipped) == (1, 1)
    assert_same_results(open_result(out), reference)


def test_campaign_results_honour_the_umask(tmp_path):
    spec = tmp_path / "tiny.toml"
    spec.write_text(_to_toml(tiny_spec()))
    old = os.umask(0o027)
    try:
        campaign.run(spec, tmp_path / "c", workers=1, plots=False)
    finally:
        os.umask(old)
    files = [p for p in (tmp_path / "c").rglob("*") if p.is_file() and p.name != LOCK]
    assert {p.name for p in files} >= {"campaign.json", "spec.toml", "campaign.nc",
                                       "report.md", "run_00000.npz"}
    for p in files:
        assert p.stat().st_mode & 0o777 == 0o640, p


# --------------------------------------------------------------------------- hostile inputs
@pytest.mark.parametrize(("change", "words"), [
    ({"vary": [{"path": "hydro.cd", "values": [1.0, "x", True]}]},
     ["vary[0].values[1]", "must be a number"]),
    ({"campaign.name": "ti\x00ny"}, ["campaign.name", "control characters"]),
    ({"campaign.name": "n" * 256}, ["campaign.name", "at most 255"]),
    ({"simulation.duration": 1e308}, ["simulation.duration", "GiB"]),
])
def test_hostile_specs_end_in_one_line_and_create_nothing(tmp_path, change, words):
    d = tiny_spec()
    for key, value in change.items():
        if "." in key:
            table, _, k = key.partition(".")
            d[table][k] = value
        else:
            d[key] = value
    spec = tmp_path / "s.toml"
    spec.write_text(_to_toml(d))
    one_line(tlp("campaign", str(spec), "--out", str(tmp_path / "c")), 2, *words)
    assert not (tmp_path / "c").exists()


def test_deep_files_are_refused_in_one_line(tmp_path):
    (tmp_path / "deep.toml").write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    one_line(tlp("campaign", str(tmp_path / "deep.toml"), "--out", str(tmp_path / "c")), 2,
             "nest")
    (tmp_path / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    one_line(tlp("train", "--config", str(tmp_path / "deep.json"), "--out",
                 str(tmp_path / "t")), 2, "deep.json", "nest")
    assert not (tmp_path / "c").exists() and not (tmp_path / "t").exists()


@pytest.mark.parametrize(("config", "words"), [
    ('env_id = "CartPole-v1"\n', ["env_id must be one of", "CartPole-v1"]),
    ('algo = "sac"\n[algo_kwargs]\nbuffer_size = 1000000000000\n',
     ["algo_kwargs.buffer_size", "GiB", "limit is 8 GiB"]),
    ("net_arch = [1000000000]\n", ["net_arch", "GiB"]),
])
def test_hostile_training_configs_are_refused_before_allocating(tmp_path, config, words):
    (tmp_path / "c.toml").write_text(config)
    one_line(tlp("train", "--config", str(tmp_path / "c.toml"), "--out", str(tmp_path / "t")),
             2, "c.toml: ", *words)
    assert not (tmp_path / "t").exists()


def test_a_module_named_by_a_config_is_never_imported(tmp_path):
    marker = tmp_path / "imported"
    (tmp_path / "evil_mod.py").write_text(f"open({str(marker)!r}, 'w').close()\n")
    (tmp_path / "c.toml").write_text('env_id = "evil_mod:Nothing-v0"\n')
    proc = subprocess.run([sys.executable, "-m", "tlp_env.cli", "train", "--config",
                           str(tmp_path / "c.toml"), "--out", str(tmp_path / "t")],
                          capture_output=True, text=True, cwd=tmp_path, timeout=300,
                          env={**ENV, "PYTHONPATH": f"{ROOT}{os.pathsep}{tmp_path}"})
    one_line(proc, 2, "env_id must be one of")
    assert not marker.exists()


def test_odd_paths_are_named_for_what_they_are(tmp_path):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    line = one_line(tlp("campaign", str(fifo), "--out", str(tmp_path / "c")), 2, "FIFO")
    assert "directory" not in line
    one_line(tlp("simulate", "--out", "/dev/zero"), 2, "character device")
    long = "x" * 300
    one_line(tlp("simulate", "--out", str(tmp_path / f"{long}.nc")), 2, "at most 255")
    spec = tmp_path / "tiny.toml"
    spec.write_text(_to_toml(tiny_spec()))
    (tmp_path / "c1").mkdir()
    (tmp_path / "c1" / "runs").write_text("a file")
    one_line(tlp("campaign", str(spec), "--out", str(tmp_path / "c1")), 2,
             "runs is a file")
    (tmp_path / "c2" / "report.md").mkdir(parents=True)
    one_line(tlp("campaign", str(spec), "--out", str(tmp_path / "c2"), "--force"), 2,
             "report.md is a directory")


# --------------------------------------------------------------------------- overwrite rule
def test_existing_outputs_are_refused_without_force(tmp_path):
    out = tmp_path / "x.nc"
    out.write_text("old")
    one_line(tlp("simulate", "--duration", "100", "--out", str(out)), 2, "--out", "--force")
    assert out.read_text() == "old"
    proc = tlp("simulate", "--duration", "100", "--out", str(out), "--force")
    assert proc.returncode == 0 and out.read_bytes()[:4] == b"\x89HDF", proc.stderr
    js = tmp_path / "m.json"
    js.write_text("old")
    one_line(tlp("evaluate", "none", "--episodes", "1", "--json", str(js)), 2, "--json",
             "--force")
    plots = tmp_path / "plots"
    plots.mkdir()
    (plots / "offset_distribution.png").write_text("old")
    one_line(tlp("evaluate", "none", "--episodes", "1", "--plots", str(plots)), 2,
             "--plots", "--force")
    record = tmp_path / "rec"
    record.mkdir()
    (record / "passive-ep10000000.mcap").write_text("old")
    one_line(tlp("evaluate", "none", "--episodes", "1", "--record", str(record)), 2,
             "--record", "--force")
    assert js.read_text() == "old" and (record / "passive-ep10000000.mcap").read_text() == "old"


def test_campaign_out_holding_other_files_needs_force_but_resuming_does_not(tmp_path):
    spec = tmp_path / "tiny.toml"
    spec.write_text(_to_toml(tiny_spec()))
    out = tmp_path / "c"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    one_line(tlp("campaign", str(spec), "--out", str(out)), 2, "not a campaign directory",
             "--force")
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    (out / "notes.txt").unlink()
    for _ in range(2):  # the second is a resume of its own directory, not an overwrite
        proc = tlp("campaign", str(spec), "--out", str(out), "--workers", "1", "--no-plots")
        assert proc.returncode == 0, proc.stderr
    assert "2 already done" in proc.stdout


# --------------------------------------------------------------------------- Ctrl-C
def _interrupt(args: list[str], ready: object, timeout: float = 240) -> tuple[int, str]:
    """Start ``tlp ARGS``, send SIGINT once ``ready`` (a string) appears on stderr or
    ``ready()`` is true, and return (status, stderr)."""
    # SIGINT handled as under a shell (a disposition of SIG_IGN is inherited through exec:
    # if anything in this test process left SIGINT ignored, the command would never see it)
    proc = subprocess.Popen([sys.executable, "-m", "tlp_env.cli", *args], cwd=ROOT, env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    seen: list[str] = []
    reader = threading.Thread(target=lambda: seen.extend(iter(lambda: proc.stderr.read(1),
                                                             "")), daemon=True)
    reader.start()
    t0 = time.monotonic()
    while not (ready() if callable(ready) else ready in "".join(seen)):
        assert proc.poll() is None and time.monotonic() - t0 < timeout, "".join(seen)
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    status = proc.wait(timeout=120)
    reader.join(timeout=10)
    return status, "".join(seen)


@pytest.mark.slow
def test_ctrl_c_ends_in_one_line_with_status_130(tmp_path):
    spec = tmp_path / "long.toml"
    # 80 runs of 60,000 s of a 10-node tendon (0.1-0.8 s each), so that the interrupt
    # surely lands while runs remain (6 runs of 3,000 s all finished before it on a quiet
    # machine); the interrupted command's status is read before it could finish
    spec.write_text(_to_toml(tiny_spec(**{"simulation.duration": 60000.0,
                                          "sampling.count": 40})))
    out = tmp_path / "c"
    status, err = _interrupt(["campaign", str(spec), "--out", str(out), "--workers", "1",
                              "--no-plots"], run_path(out, 0).exists)
    assert status == 130 and "Traceback" not in err, err
    assert err.strip().splitlines()[-1].startswith("tlp: interrupted: the finished runs")
    status, err = _interrupt(["simulate", "--duration", "200000", "--progress", "--out",
                              str(tmp_path / "x.nc")], "simulating")
    assert status == 130 and "Traceback" not in err, err
    assert "tlp: interrupted: no" in err and not (tmp_path / "x.nc").exists()
    rec = tmp_path / "rec"
    status, err = _interrupt(["evaluate", "none", "--episodes", "1000", "--record", str(rec)],
                             lambda: len(list(rec.glob("*.mcap"))) >= 2)
    assert status == 130 and "Traceback" not in err, err
    assert "tlp: interrupted: no metrics were written" in err
