"""Campaign guards: size limits checked up front, missing spec files, unusable output
directories, unreachable schedulers, one campaign per directory, no orphaned workers."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
from test_campaign import _mutate, _to_toml, small_spec

from tlp_env import SeaState, campaign, presets, simulate
from tlp_env.campaign import SpecError, load_spec
from tlp_env.campaign.backends import SchedulerError, make_backend
from tlp_env.campaign.limits import (
    MAX_RUNS,
    MIN_STEADY_SAMPLES,
    n_samples,
    n_steady_samples,
)
from tlp_env.campaign.lock import LOCK, CampaignLockedError, campaign_lock, lock_holder
from tlp_env.campaign.store import RUNS, OutputDirError, ResumeError, check_output_dir
from tlp_env.campaign.tables import SpecFileNotFoundError
from tlp_env.campaign.worker import time_grid
from tlp_env.physics.quantities import QUANTITIES

ROOT = Path(__file__).resolve().parents[1]


def spec_error(path: str, value: object) -> SpecError:
    with pytest.raises(SpecError) as err:
        load_spec(_mutate(path, value))
    return err.value


# --------------------------------------------------------------------------- limits
def test_sample_counts_match_the_time_grid():
    """The closed-form counts equal the simulator's output length and numpy's count of the
    samples after the ramp on the run's time grid (exactly: they are integers)."""
    cfg = presets.quarter_issc(n_nodes=10)
    for duration, dt in ((91.0, 1.0), (100.0, 0.3), (7.0, 0.7)):
        r = simulate(cfg, SeaState(hs=2.0, n_components=5), duration, output_dt=dt)
        assert n_samples(duration, dt) == r.time.size
    rng = np.random.default_rng(3)
    cases = [(200.0, 0.5, 60.0), (1200.0, 0.25, 60.0), (91.0, 1.0, 60.0), (90.0, 1.0, 60.0),
             (100.0, 0.3, 60.0), (200.0, 140.0 / 33.0, 60.0), (61.0, 500.0, 60.0)]
    cases += [(float(rng.uniform(61, 3000)), float(rng.uniform(0.01, 50)),
               float(rng.uniform(0, 60))) for _ in range(200)]
    for duration, dt, ramp in cases:
        t = time_grid(duration, dt)
        assert n_samples(duration, dt) == t.size
        assert n_steady_samples(duration, dt, ramp) == np.count_nonzero(t >= ramp)


def test_run_memory_limit_states_need_and_limit():
    err = spec_error("simulation/duration", 1e9)
    assert err.key == "simulation.duration"
    # 2e9 + 1 samples x 8 bytes x (len(QUANTITIES) + 30 nodes + 2 x 4 outputs + 1)
    need = (2e9 + 1) * 8 * (len(QUANTITIES) + 30 + 2 * 4 + 1) / 1024**3
    assert f"needs {need:.3g} GiB" in str(err) and "limit is 2 GiB per run" in str(err)
    err = spec_error("simulation/output_dt", 1e-9)
    assert err.key == "simulation.output_dt" and "limit is 2 GiB" in str(err)


def test_step_limit_names_a_fixed_time_step():
    d = small_spec()
    d["fixed"]["numerics.dt"] = 1e-6
    with pytest.raises(SpecError) as err:
        load_spec(d)
    assert err.value.key == 'fixed."numerics.dt"'
    assert "2e+08 steps" in str(err.value) and "1e+08 steps per run" in str(err.value)


def test_largest_campaign_is_refused_at_once():
    t0 = time.perf_counter()
    err = spec_error("sampling/count", 1_000_000)
    assert time.perf_counter() - t0 < 5.0  # no design is drawn
    assert err.key == "sampling.count" and f"limit is {MAX_RUNS}" in str(err)
    assert "1000000 runs" in str(err)
    assert load_spec(small_spec(**{"sampling.count": MAX_RUNS,
                                   "outputs.keep_timeseries": False})).n_runs == MAX_RUNS
    d = small_spec(**{"sampling.count": 50_000, "simulation.duration": 20_000.0})
    with pytest.raises(SpecError) as err:  # 50 000 runs x 40 001 samples x 4 outputs kept
        load_spec(d)
    err = err.value
    assert err.key == "outputs.keep_timeseries" and "limit is 4 GiB" in str(err)


def test_load_cases_are_checked_against_the_tendon():
    err = spec_error("simulation/tendon_loads", 99)
    assert err.key == "simulation.tendon_loads"
    assert "[0, 28]" in str(err) and "numerics.n_nodes = 30" in str(err)  # 30 nodes
    assert load_spec(small_spec(**{"simulation.tendon_loads": 28})).tendon_loads == 28
    d = small_spec()
    d["vary"].append({"path": "tendon_loads", "values": [5, 40]})
    d["fixed"] = {}  # presets: 50 nodes
    load_spec(d)
    d["vary"][1]["values"] = [5, 49]
    with pytest.raises(SpecError, match=r"\[0, 48\]") as err:
        load_spec(d)
    assert err.value.key == "vary[1].values[1]"


def test_statistics_need_samples_after_the_ramp():
    err = spec_error("simulation/output_dt", 500.0)
    assert err.key == "simulation.output_dt"
    assert f"at least {MIN_STEADY_SAMPLES}" in str(err) and "60 s" in str(err)
    # ramp 60 s, 1 s samples: 91 s gives t = 60..91, 32 samples (enough), 90 s gives 31
    ok = small_spec(**{"simulation.duration": 91.0, "simulation.output_dt": 1.0,
                       "outputs.profile_times": [61.0]})
    assert load_spec(ok).duration == 91.0
    ok["simulation"]["duration"] = 90.0
    with pytest.raises(SpecError, match="gives 31 output sample") as err:
        load_spec(ok)
    assert err.value.key == "simulation.output_dt"


# --------------------------------------------------------------------------- files
def test_missing_spec_file_says_so(tmp_path):
    with pytest.raises(FileNotFoundError) as err:
        load_spec("nonexistent.toml")
    assert isinstance(err.value, SpecFileNotFoundError) and isinstance(err.value, ValueError)
    assert str(err.value) == "campaign spec file 'nonexistent.toml' does not exist"
    with pytest.raises(SpecError, match="cannot read the file") as err:
        load_spec(tmp_path)  # a directory
    assert err.value.key == "<file>"


def test_output_dir_is_checked_before_any_run(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    with pytest.raises(OutputDirError, match=r"--out .*afile.* existing file"):
        check_output_dir(afile)
    with pytest.raises(OutputDirError, match=r"--out .*cannot create"):
        check_output_dir(afile / "sub")
    with pytest.raises(OutputDirError, match=r"--out '/proc/.*'"):
        check_output_dir("/proc/tlp_env_campaign_out")  # not writable, even for root
    new = check_output_dir(tmp_path / "a" / "b")
    assert new.is_dir() and list(new.iterdir()) == []  # the probe is removed
    with pytest.raises(OutputDirError):
        campaign.run(small_spec(), afile, workers=1, plots=False, report=False)
    assert afile.read_text() == "x"


def test_unreachable_scheduler_fails_fast():
    t0 = time.perf_counter()
    with pytest.raises(SchedulerError) as err:
        make_backend(scheduler="tcp://127.0.0.1:1", connect_timeout=1.0)
    assert time.perf_counter() - t0 < 15.0
    text = str(err.value)
    assert isinstance(err.value, ValueError) and "\n" not in text
    assert text.startswith("--scheduler 'tcp://127.0.0.1:1': no Dask scheduler answered "
                           "within 1 s")


# --------------------------------------------------------------------------- the lock
def test_lock_names_the_holder_and_stale_locks_are_taken(tmp_path):
    out = tmp_path / "c"
    out.mkdir()
    spec = small_spec(**{"sampling.count": 1})
    with campaign_lock(out) as me:
        assert lock_holder(out)["pid"] == os.getpid() == me["pid"]
        with pytest.raises(CampaignLockedError) as err:
            campaign.run(spec, out, workers=1, plots=False, report=False)
        assert isinstance(err.value, ResumeError)
        assert f"pid {os.getpid()}" in str(err.value) and me["started"] in str(err.value)
        assert not (out / RUNS).exists()  # refused before anything was written
    assert lock_holder(out) == {}  # released
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    (out / LOCK).write_text(json.dumps({"pid": int(dead.stdout), "host": "x",
                                        "started": "2000-01-01T00:00:00+00:00"}))
    res = campaign.run(spec, out, workers=1, plots=False, report=False)  # stale: taken over
    assert res.n_new == 1 and lock_holder(out) == {}


def test_a_live_holder_is_named_at_once_and_a_killed_one_taken_over(tmp_path):
    """A real holder in another process (filelock's flock): a second lock fails at once
    naming its pid; SIGKILLed, its lock is taken over. A child it forked keeps the lock
    after it dies, and the refusal says so."""
    holder = (f"import os, sys, time\nfrom tlp_env.campaign.lock import campaign_lock\n"
              f"with campaign_lock({str(tmp_path)!r}):\n"
              "    child = os.fork() if sys.argv[1:] else -1\n"
              "    if child == 0:\n"
              "        time.sleep(60); os._exit(0)\n"
              "    print(child, flush=True); time.sleep(60)\n")
    for fork in (False, True):
        proc = subprocess.Popen([sys.executable, "-c", holder, *(["fork"] if fork else [])],
                                stdout=subprocess.PIPE, text=True, cwd=ROOT)
        line = proc.stdout.readline()  # printed once the lock is held
        child = psutil.Process(int(line)) if fork else None
        try:
            t0 = time.perf_counter()
            with pytest.raises(CampaignLockedError) as err, campaign_lock(tmp_path):
                pass
            # at once (timeout=0): a blocking lock would wait for the holder's 60 s; the
            # wait for a record not yet written is 1 s at most; 5 s leaves room for a
            # loaded machine and filelock's first import
            assert time.perf_counter() - t0 < 5.0
            assert err.value.holder["pid"] == proc.pid and f"pid {proc.pid}" in str(err.value)
            assert "that process is gone" not in str(err.value)
        finally:
            proc.kill()
            proc.wait()
        if child is not None:  # the forked child still holds it
            try:
                with pytest.raises(CampaignLockedError, match="that process is gone"), \
                        campaign_lock(tmp_path):
                    pass
            finally:
                child.kill()
                child.wait(timeout=10)
        with campaign_lock(tmp_path) as me:  # taken over
            assert lock_holder(tmp_path) == me
        assert lock_holder(tmp_path) == {}


def test_campaign_names_filelock_when_it_is_missing(tmp_path, capsys, monkeypatch):
    """The lock's package hidden: ``tlp campaign`` ends in one line naming it and its extra,
    exit status 2, before anything is created (``tlp_env.cli.extras``)."""
    from tlp_env.cli import main

    monkeypatch.setitem(sys.modules, "filelock", None)  # "import filelock" now fails
    spec_file = tmp_path / "spec.toml"
    spec_file.write_text(_to_toml(small_spec()))
    code = main(["campaign", str(spec_file), "--out", str(tmp_path / "c")])
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1, lines
    assert lines[0] == ("tlp: error: tlp campaign needs the optional package filelock (the "
                        "directory's lock): pip install 'tlp-env[campaign]'")
    assert not (tmp_path / "c").exists()
    # the library, called without the command's check, names the package too
    with pytest.raises(ImportError, match="filelock"), campaign_lock(tmp_path):
        pass


@pytest.mark.slow
def test_two_campaigns_started_together_on_one_dir(tmp_path):
    spec_file = tmp_path / "two.toml"
    spec_file.write_text(_to_toml(small_spec(**{"simulation.duration": 1500.0,
                                                "simulation.output_dt": 1.0,
                                                "sampling.count": 6})))
    out = tmp_path / "shared"
    cmd = [sys.executable, "-m", "tlp_env.cli", "campaign", str(spec_file), "--out", str(out),
           "--workers", "1", "--no-report"]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              cwd=ROOT) for _ in range(2)]
    results = [(p.pid, *p.communicate(timeout=300), p.returncode) for p in procs]
    codes = sorted(r[3] for r in results)
    assert codes == [0, 2], results
    (winner,) = [r for r in results if r[3] == 0]
    (loser,) = [r for r in results if r[3] == 2]
    assert "in use by another campaign" in loser[2] and f"pid {winner[0]}" in loser[2]
    assert "campaign.json is missing" not in loser[2]
    assert "6 runs (6 run now" in winner[1] and (out / "campaign.nc").exists()


# --------------------------------------------------------------------------- orphans
@pytest.mark.slow
def test_workers_exit_when_the_campaign_is_killed(tmp_path):
    spec_file = tmp_path / "orphans.toml"
    spec_file.write_text(_to_toml(small_spec(**{"simulation.duration": 1500.0,
                                                "simulation.output_dt": 1.0,
                                                "sampling.count": 60})))
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "tlp_env.cli", "campaign", str(spec_file), "--out",
           str(out), "--workers", "2", "--no-plots", "--no-report"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, cwd=ROOT)
    children: list[psutil.Process] = []
    try:
        t0 = time.perf_counter()
        while not list((out / RUNS).glob("run_*.npz")) and time.perf_counter() - t0 < 180:
            assert proc.poll() is None, "the campaign ended before it could be killed"
            time.sleep(0.01)
        children = psutil.Process(proc.pid).children(recursive=True)
        assert proc.poll() is None, "the campaign ended before it could be killed"
        assert len(children) >= 3  # 2 workers and the resource tracker
        proc.send_signal(signal.SIGKILL)  # the main process only
        proc.wait()
        _, alive = psutil.wait_procs(children, timeout=10.0)
        assert not alive, [p.cmdline()[-2:] for p in alive]
    finally:
        for p in children:
            if p.is_running():
                p.kill()
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert 1 <= len(list((out / RUNS).glob("run_*.npz"))) < 60


def test_make_backend_refuses_more_workers_than_four_per_core():
    """The library refuses what the command line refuses (workers=100000 once tried to
    start 100,000 processes), before any process starts."""
    import os

    from tlp_env.campaign.backends import MAX_WORKERS_PER_CORE, make_backend

    most = MAX_WORKERS_PER_CORE * (os.cpu_count() or 1)
    for kwargs in ({"workers": most + 1}, {"workers": 0}, {"dask_local": 100_000}):
        with pytest.raises(ValueError, match=rf"must be in \[1, {most}\]"):
            make_backend(**kwargs)
    make_backend(workers=1).close()
