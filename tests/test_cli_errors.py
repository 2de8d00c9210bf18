"""Every user mistake of ``tlp`` ends in one line ``tlp: error: ...`` naming the input, exit
status 2, before the long work and without leaving an output file behind."""

from __future__ import annotations

import json
import re
import sys
import time
from pathlib import Path

import pytest

from tlp_env.cli import main

SPEC = """
[campaign]
name = "cli_errors"
[simulation]
preset = "quarter_issc"
duration = 100.0
[[vary]]
path = "tendon_loads"
values = ["all", "hull"]
"""


def usage_error(capsys, argv, *words, absent=()):
    """Run ``tlp argv``; assert status 2, one stderr line naming ``words``, no ``absent``."""
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("tlp: error: "), err
    assert "Traceback" not in err
    for word in words:
        assert word in lines[0], (word, lines[0])
    for path in absent:
        assert not Path(path).exists(), path
    return lines[0]


@pytest.fixture
def a_file(tmp_path):
    path = tmp_path / "a_file"
    path.write_text("not a directory\n")
    return path


# ============================================================================ tlp simulate
@pytest.mark.parametrize(("flags", "words"), [
    (["--tp", "1e300"], ["--tp"]),
    (["--cutoff", "1e300"], ["--cutoff"]),
    (["--current", "50"], ["--current 50", "beyond what the platform can hold"]),
    (["--current", "1", "--set", "hydro.cd=1e300"], ["--set hydro.cd=1e300"]),
    # a finite but tiny drag time step (1e30: 3e-30 s; it once overflowed the kernels' ints)
    (["--set", "hydro.cd=1e30"], ["--set hydro.cd=1e30", "stable time step of these inputs",
                                  "time steps; the limit is 2e+09"]),
    (["--current-wind", "1e300"], ["--current-wind", "relative speeds up to 1.2e+300 m/s"]),
    (["--set", "hydro.cm=1e300"], ["--set hydro.cm", "mass matrix beyond floating point"]),
    (["--duration", "1e9"], ["--duration", "memory", "limit"]),
    (["--output-dt", "1e-9"], ["--output-dt", "memory", "limit"]),
    (["--set", "numerics.dt=1e-12"], ["numerics.dt", "time steps", "limit of 2e+09"]),
    (["--duration", "0"], ["--duration", "> 0 s"]),
    (["--duration", "nan"], ["--duration"]),
    (["--hs", "-1"], ["--hs", "SeaState.hs"]),
    (["--set", "hydro.cdd=1"], ["--set", "hydro.cdd"]),
    (["--set", "noequals"], ["--set", "KEY=VALUE"]),
    (["--loads", "tendon"], ["--loads"]),
    # a fixed step that does not resolve the sea's shortest wave (PM Hs 1 mm: 57 ms)
    (["--hs", "0.001", "--set", "numerics.dt=0.01"],
     ["numerics.dt", "does not resolve the sea", "--tp", "--hs"]),
])
def test_simulate_mistakes(capsys, tmp_path, flags, words):
    out = tmp_path / "run.nc"
    t0 = time.perf_counter()
    usage_error(capsys, ["simulate", "--hs", "5", "--duration", "100", "--out", out, *flags],
                *words, absent=[out])
    assert time.perf_counter() - t0 < 30.0  # refused up front, not after the run


def test_simulate_memory_and_steps_are_stated(capsys):
    line = usage_error(capsys, ["simulate", "--duration", "1e9"], "--duration")
    # 4e9 samples x 8 bytes x (23 quantities + 50 nodes) = 2.18e3 GiB
    assert "2.18e+03 GiB of memory; the limit is 4 GiB" in line
    line = usage_error(capsys, ["simulate", "--duration", "1200",
                                "--set", "numerics.dt=1e-12"], "numerics.dt")
    assert "1.2e+15 time steps" in line  # 1200 s / 1e-12 s


@pytest.mark.parametrize("where", ["missing", "directory"])
def test_simulate_out_checked_before_running(capsys, tmp_path, where):
    out = tmp_path / "no" / "run.nc" if where == "missing" else tmp_path
    t0 = time.perf_counter()
    usage_error(capsys, ["simulate", "--duration", "3000", "--out", out], "--out", str(out))
    assert time.perf_counter() - t0 < 5.0  # a 3000 s simulation takes longer than this


def test_simulate_within_the_ramp_warns(capsys):
    assert main(["simulate", "--duration", "10"]) == 0
    captured = capsys.readouterr()
    warning = captured.err.strip().splitlines()
    assert len(warning) == 1 and warning[0].startswith("tlp: warning: ")
    assert "60 s wave ramp" in warning[0] and "whole run" in warning[0]
    assert "statistics of the whole run" in captured.out
    assert "statistics after the" not in captured.out


# ============================================================================ tlp run
RUN = ["run", "--duration", "5", "--no-rrd"]


@pytest.mark.parametrize(("flags", "words"), [
    (["--env", "CartPole-v1"], ["--env", "CartPole-v1", "tlp_env/"]),
    (["--env", "tlp_env/Nope-v0"], ["--env", "tlp_env/Passive-v0"]),
    (["--current", "50"], ["--current 50", "beyond what the platform can hold"]),
    (["--tp", "1e300"], ["--tp"]),
    (["--duration", "0"], ["--duration", "> 0 s"]),
    (["--duration", "-5"], ["--duration", "> 0 s"]),
    (["--duration", "1e9"], ["--duration must be <= 1e+07 s", "116 days"]),
    (["--name", "../../escape"], ["--name", "'../../escape'"]),
    (["--name", "sub/run"], ["--name"]),
    (["--name", ".."], ["--name"]),
    # an eddy that would start or end after the episode would never be seen (as simulate)
    (["--eddy-to", "1.5"], ["--eddy-start", "must be <= the run duration 5 s"]),
])
def test_run_mistakes_leave_no_file(capsys, tmp_path, flags, words):
    pytest.importorskip("mcap")
    out = tmp_path / "recordings"
    usage_error(capsys, [*RUN, "--out", out, *flags], *words)
    assert not out.exists() or not any(out.iterdir())
    assert not list(tmp_path.parent.glob("escape*")) and not (tmp_path / "escape.mcap").exists()


def test_run_out_must_be_a_writable_directory(capsys, a_file):
    pytest.importorskip("mcap")
    usage_error(capsys, [*RUN, "--out", a_file], "--out", "is a file")
    # under a file: no directory can be made there (tests run as root: no chmod case)
    usage_error(capsys, [*RUN, "--out", a_file / "sub"], "--out", "not a directory")
    usage_error(capsys, [*RUN, "--out", ""], "--out must name a path")  # not the cwd


def test_run_episode_size_is_checked_before_recording(tmp_path):
    """Too many physics steps, or more recording than the free disk space: refused before
    the episode (the steps check is unreachable from tlp run's flags at the default time
    step, so it is called directly, with a stand-in env)."""
    from types import SimpleNamespace

    from tlp_env.cli.common import UsageError
    from tlp_env.cli.run import check_episode_size

    base = SimpleNamespace(model=SimpleNamespace(dt=1e-6, n=49), control_dt=1.0)
    with pytest.raises(UsageError, match=r"needs 1e\+13 time steps of 1e-06 s, more than the"):
        check_episode_size(base, 1e7, tmp_path, rrd=False)
    base.model.dt = 0.05
    check_episode_size(base, 600.0, tmp_path, rrd=True)  # 1.5 MB: fits
    base.control_dt = 1e-4  # 9e11 control steps of ~4.6 kB: petabytes, beyond any disk
    with pytest.raises(UsageError, match=r"would record about .* free under --out"):
        check_episode_size(base, 9e7, tmp_path, rrd=True)


def test_run_longer_than_the_default_episode_runs_to_its_duration(capsys, tmp_path):
    """--duration beyond the env's 600 s episode: the whole duration is recorded (the
    run once stopped at 600 s, the env's own time limit, in a file named ...-900s), and the
    recording re-simulates identically (its metadata carries the longer episode)."""
    pytest.importorskip("mcap")
    from logging_tools.reader import read_recording
    from logging_tools.resimulation import resimulate

    assert main(["run", "--duration", "900", "--no-rrd", "--out", str(tmp_path)]) == 0
    assert "900 steps to t = 900.0 s" in capsys.readouterr().out
    path = tmp_path / "passive-zero-hs9-u1-seed1-900s.mcap"
    rec = read_recording(path)
    assert rec.n_steps == 900 and float(rec.telemetry["time"][-1]) == 900.0
    report = resimulate(path)
    assert report.identical and report.steps == 900, report


def test_run_names_say_what_ran_and_are_not_overwritten(capsys, tmp_path):
    pytest.importorskip("mcap")
    assert main([*RUN, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    path = tmp_path / "passive-zero-hs9-u1-seed1-5s.mcap"  # env, agent, sea, seed, duration
    assert path.exists() and str(path) in out
    stamp = path.stat().st_mtime_ns
    usage_error(capsys, [*RUN, "--out", tmp_path], "exists", "--force")
    assert path.stat().st_mtime_ns == stamp
    assert main([*RUN, "--out", str(tmp_path), "--force"]) == 0
    assert path.stat().st_mtime_ns != stamp
    assert main([*RUN, "--agent", "random", "--out-dir", str(tmp_path)]) == 0  # old spelling
    # an agent other than zero acts in the default v2 (the version is in the name)
    assert (tmp_path / "stationkeeping_v2-random-hs9-u1-seed1-5s.mcap").exists()


def test_run_says_when_it_compiles(capsys, tmp_path, monkeypatch):
    pytest.importorskip("mcap")
    from tlp_env.cli import run

    monkeypatch.setattr(run, "numba_cache_is_cold", lambda modules: True)
    assert main([*RUN, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out.splitlines()
    notice = next(i for i, line in enumerate(out) if line.startswith("compiling the simulator"))
    table = next(i for i, line in enumerate(out) if line.startswith("quantity"))
    assert notice < table
    assert re.search(r"about \d+ s on this machine when idle, up to \d+ s when it is busy",
                     out[notice])
    assert "x real time after the first step; compiling" in out[-1]


def test_compile_estimate_is_a_range_from_idle_to_busy():
    """The announced compile: the calibrated ratio times the probe for an idle machine,
    rounded to 5 s (9.7 s at the 3.36 ms probe of 2026-12-18, which measured 7.9 s: 10 s;
    15.0 s at the 5.17 ms probe of 2026-12-23, which measured 15.3 s: 15 s; never below
    5 s), and up to twelve times that when the machine is busy (62.8 s was measured for an
    announced 5 s), never below a minute."""
    from tlp_env.cli.run import compile_estimate, speed_probe

    assert compile_estimate(3.36e-3) == (10, 120)
    assert compile_estimate(5.17e-3) == (15, 180)
    assert compile_estimate(0.0) == (5, 60)
    probe = speed_probe()
    assert 0.0 < probe < 1.0  # a few milliseconds of CPython work
    idle, busy = compile_estimate(probe)
    assert 5 <= idle < busy and busy >= 60


def test_numba_cache_is_cold_follows_the_index_files(tmp_path, monkeypatch):
    """A fresh module with a cache=True function is cold until its first call compiles
    and writes the index; a newer source makes it cold again (numba recompiles)."""
    import importlib
    import os

    from tlp_env.cli.common import numba_cache_is_cold

    source = tmp_path / "cold_probe.py"
    source.write_text("import numba\n\n@numba.njit(cache=True)\ndef f(x):\n    return x + 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("cold_probe")
    assert numba_cache_is_cold([module])
    assert module.f(1) == 2
    assert not numba_cache_is_cold([module])
    later = time.time() + 10
    os.utime(source, (later, later))
    assert numba_cache_is_cold([module])
    sys.modules.pop("cold_probe", None)


# ============================================================================ replay, recover
def test_replay_and_recover_paths(capsys, tmp_path, a_file):
    pytest.importorskip("mcap")
    rec = tmp_path / "rec.mcap"
    rec.write_bytes(b"\x89MCAP0\r\n")
    usage_error(capsys, ["replay", rec, "--save", tmp_path / "no" / "out.rrd"], "--save",
                "does not exist", absent=[tmp_path / "no"])
    usage_error(capsys, ["replay", tmp_path / "missing.mcap", "--save", tmp_path / "x.rrd"],
                "missing.mcap", "does not exist")
    usage_error(capsys, ["recover", tmp_path, "--out", tmp_path / "y.mcap"], "is a directory",
                absent=[tmp_path / "y.mcap"])
    usage_error(capsys, ["recover", rec, "--out", tmp_path], "--out", "is a directory")
    usage_error(capsys, ["recover", rec, "-o", a_file / "y.mcap"], "--out")


# ============================================================================ train, evaluate
def test_train_mistakes(capsys, tmp_path, a_file):
    pytest.importorskip("stable_baselines3")
    out = tmp_path / "run"
    usage_error(capsys, ["train", "--out", out, "--algo-kwarg", "learning_rate=abc"],
                "--algo-kwarg learning_rate", "must be > 0", "'abc'", absent=[out])
    usage_error(capsys, ["train", "--out", out, "--algo-kwarg", "noequals"],
                "--algo-kwarg", "KEY=VALUE", absent=[out])
    usage_error(capsys, ["train", "--out", a_file], "--out", "is a file, not a directory")
    for flag, value in (("--timesteps", "10000000000000"), ("--n-envs", "100000"),
                        ("--eval-episodes", "100000000")):  # extra zeros: refused, no dir
        usage_error(capsys, ["train", "--out", out, flag, value],
                    f"{flag} must be an int in [1, ",  # the flag given, not the field
                    absent=[out])
    usage_error(capsys, ["train", "--out", out, "--config", tmp_path / "none.toml"],
                "--config", "does not exist", absent=[out])
    out.mkdir()
    (out / "run.json").write_text("{}")
    usage_error(capsys, ["train", "--out", out], "--out", "--force")
    assert (out / "run.json").read_text() == "{}"


@pytest.mark.parametrize(("flags", "words"), [
    (["--env-kwargs", '{"foo": 1}'], ["--env-kwargs", "foo"]),
    (["--env-kwargs", "[1,2]"], ["--env-kwargs", "JSON object"]),
    (["--env-kwargs", "{nope"], ["--env-kwargs", "JSON object"]),
    (["--episodes", "0"], ["--episodes"]),
    (["--episodes", "100000000"], ["--episodes must be in [1, 100000]"]),  # ran for ever
    (["--seed", "-1"], ["--seed must be >= 0"]),
])
def test_evaluate_mistakes(capsys, flags, words):
    pytest.importorskip("stable_baselines3")
    usage_error(capsys, ["evaluate", "baseline", *flags], *words)


def test_evaluate_outputs_checked_before_running(capsys, tmp_path, a_file):
    pytest.importorskip("stable_baselines3")
    kw = json.dumps({"episode_seconds": 600.0})
    for flags, flag in ((["--json", tmp_path / "no" / "m.json"], "--json"),
                        (["--json", tmp_path], "--json"),
                        (["--record", a_file], "--record"),
                        (["--record", a_file / "sub"], "--record")):
        t0 = time.perf_counter()
        usage_error(capsys, ["evaluate", "baseline", "--episodes", "50", "--env-kwargs", kw,
                             *flags], flag, absent=[tmp_path / "no"])
        assert time.perf_counter() - t0 < 5.0
    usage_error(capsys, ["evaluate", tmp_path / "none.zip"], "MODEL", "does not exist")


def test_evaluate_help_says_models_are_code(capsys):
    with pytest.raises(SystemExit):
        main(["evaluate", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "Models are code" in text and "trust" in text and "run Python" in text


# ============================================================================ campaign
def test_campaign_mistakes(capsys, tmp_path, a_file):
    pytest.importorskip("xarray")
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC)
    out = tmp_path / "out"
    usage_error(capsys, ["campaign", tmp_path / "none.toml", "--out", out], "none.toml",
                "does not exist", absent=[out])
    usage_error(capsys, ["campaign", spec, "--out", a_file], "--out", "is a file")
    usage_error(capsys, ["campaign", spec, "--out", a_file / "sub"], "--out")
    t0 = time.perf_counter()
    usage_error(capsys, ["campaign", spec, "--out", out, "--scheduler", "tcp://127.0.0.1:1"],
                "--scheduler", "tcp://127.0.0.1:1", absent=[out])
    assert time.perf_counter() - t0 < 10.0  # not the 30 s of Dask's connection timeout
    usage_error(capsys, ["campaign", spec, "--out", out, "--scheduler", "nonsense"],
                "--scheduler", absent=[out])
    for flag in ("--workers", "--dask-local"):  # once started 100,000 processes
        usage_error(capsys, ["campaign", spec, "--out", out, flag, "100000"],
                    f"{flag} must be in [1, ", "per core", absent=[out])


def test_campaign_with_failed_runs_exits_3_and_keeps_the_results(capsys, tmp_path):
    """Runs whose samples the model rejects fail one by one; the campaign finishes, writes
    its results and report, names the failures, and says so in its status (3, as tlp
    simulate stopped early): a script no longer reads 'all failed' as success."""
    pytest.importorskip("xarray")
    spec = tmp_path / "spec.toml"
    spec.write_text(SPEC.replace('values = ["all", "hull"]', 'values = ["all"]')
                    + '[[vary]]\npath = "hydro.cd"\nvalues = [1.0, -1.0]\n')
    out = tmp_path / "out"
    assert main(["campaign", str(spec), "--out", str(out), "--workers", "1", "--no-plots"]) == 3
    text = capsys.readouterr().out
    assert "2 runs" in text and "1 failed" in text
    assert "run 1 failed: invalid sample: hydro.cd must be >= 0, got -1.0" in text
    assert (out / "campaign.nc").exists() and (out / "report.md").exists()


# ============================================================================ missing extras
@pytest.mark.parametrize(("argv", "module", "extra"), [
    (["simulate", "--duration", "10", "--out", "{tmp}/r.nc"], "xarray", "io"),
    (["run", "--duration", "5", "--out", "{tmp}"], "mcap", "telemetry"),
    (["run", "--duration", "5", "--out", "{tmp}"], "gymnasium", "telemetry"),
    (["replay", "{tmp}/r.mcap", "--save", "{tmp}/r.rrd"], "mcap", "telemetry"),
    (["recover", "{tmp}/r.mcap", "--out", "{tmp}/s.mcap"], "mcap", "telemetry"),
    (["train", "--out", "{tmp}/run"], "stable_baselines3", "rl"),
    (["evaluate", "baseline"], "gymnasium", "rl"),
    (["campaign", "{tmp}/spec.toml", "--out", "{tmp}/c"], "xarray", "campaign"),
    (["simulate", "--duration", "10", "--out", "{tmp}/r.nc"], "netCDF4", "io"),
    (["run", "--duration", "5", "--out", "{tmp}"], "rerun", "telemetry"),
    (["run", "--duration", "5", "--out", "{tmp}"], "foxglove_schemas_protobuf", "telemetry"),
    (["run", "--duration", "5", "--out", "{tmp}"], "google.protobuf", "telemetry"),
    (["replay", "{tmp}/r.mcap"], "rerun", "telemetry"),
    (["replay", "{tmp}/r.mcap", "--resimulate"], "gymnasium", "telemetry"),
    (["train", "--out", "{tmp}/run"], "torch", "rl"),
    (["train", "--algo", "tqc", "--out", "{tmp}/run"], "sb3_contrib", "rl"),
    (["train", "--config", "agents/configs/td3_v1.toml", "--out", "{tmp}/run"], "control",
     "control"),
    (["train", "--env", "tlp_env/StationKeeping-v1", "--out", "{tmp}/run"], "control",
     "control"),
    (["evaluate", "default", "--env", "tlp_env/StationKeeping-v1"], "control", "control"),
    (["evaluate", "none", "--env", "tlp_env/StationKeeping-v1", "--policies", "oracle"],
     "casadi", "control"),
    (["evaluate", "none", "--record", "{tmp}/rec"], "mcap", "telemetry"),
    (["evaluate", "none", "--plots", "{tmp}/plots"], "matplotlib", "viz"),
    (["evaluate", "none", "--figure", "{tmp}/card.png"], "matplotlib", "viz"),
    (["campaign", "{tmp}/spec.toml", "--out", "{tmp}/c"], "netCDF4", "campaign"),
    (["campaign", "{tmp}/spec.toml", "--out", "{tmp}/c"], "matplotlib", "campaign"),
    (["campaign", "{tmp}/spec.toml", "--out", "{tmp}/c", "--dask-local", "1"], "distributed",
     "campaign"),
    (["campaign", "{tmp}/spec.toml", "--out", "{tmp}/c", "--dask-local", "1"], "dask",
     "campaign"),
])
def test_missing_extra_names_what_to_install(capsys, tmp_path, monkeypatch, argv, module,
                                             extra):
    """Each optional package hidden in turn: every command that needs it ends in one line
    naming the package and its extra (torch: how to get its CPU build), before any work:
    nothing is created. Checked up front (``tlp_env.cli.extras``), not when the import
    happens minutes later."""
    monkeypatch.setitem(sys.modules, module, None)  # "import module" now fails
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    package = "protobuf" if module == "google.protobuf" else module
    words = ([package, "download.pytorch.org/whl/cpu", "tlp-env[rl]"] if module == "torch"
             else [f"pip install 'tlp-env[{extra}]'", package])
    usage_error(capsys, argv, *words,
                absent=[tmp_path / "r.nc", tmp_path / "run", tmp_path / "c",
                        tmp_path / "rec", tmp_path / "plots"])
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(("message", "flag"), [
    ("SeaState.tp must be in (0, 1e4] s, got 1e+300", "--tp"),
    ("SeaState.cutoff must be finite rad/s, got 1e+300", "--cutoff"),
    ("hydro.cd must be in [0, 100], got 1e+300", "--set hydro.cd"),
    ("output_dt must be > 0 s, got 0", "--output-dt"),
    ("the run needs 1e+15 time steps, more than the limit", "--duration 100"),
])
def test_library_value_errors_name_the_flag(capsys, monkeypatch, message, flag):
    """When the core raises ValueError itself (a sea-state check, a core size check), the
    line names the flag of the field, or the flags given when it names no field."""
    from tlp_env.model import simulate as command  # tlp simulate calls it from there

    def refuse(*args, **kwargs):
        raise ValueError(message)

    monkeypatch.setattr(command, "simulate", refuse)
    line = usage_error(capsys, ["simulate", "--duration", "100"], flag)
    assert message in line


def test_the_installed_command_exits_2_with_one_line(tmp_path):
    """Through the real entry point (a fresh process): no traceback, status 2, no file."""
    import subprocess

    res = subprocess.run([sys.executable, "-m", "tlp_env.cli", "run", "--env", "CartPole-v1",
                          "--out", str(tmp_path / "rec")], capture_output=True, text=True)
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [
        "tlp: error: --env must be a tlp_env/* environment id (e.g. tlp_env/Passive-v0, "
        "tlp_env/StationKeeping-v0), got 'CartPole-v1'"]
    assert not (tmp_path / "rec").exists()


# ============================================================ loads the platform cannot hold
def test_run_refuses_a_current_whose_static_equilibrium_breaks_the_tension_band(capsys,
                                                                                tmp_path):
    """--current 10: the static top tension (121 MN) is above the env's allowable band
    (2 x T0 = 69 MN), so the first step would terminate: refused before any file."""
    line = usage_error(capsys, ["run", "--current", "10", "--out", tmp_path / "rec"],
                       "--current 10", "tension_max", "top tension 121", "69.2 MN",
                       absent=[tmp_path / "rec"])
    assert "first step" in line


def test_run_that_stops_early_exits_3_with_one_line_saying_when(capsys, tmp_path):
    """--current 5.5 holds statically (top tension inside the band) but the first waves
    pull the tension past it: the run keeps its recording and says why and when."""
    code = main(["run", "--current", "5.5", "--duration", "60", "--no-rrd", "--out",
                 str(tmp_path)])
    captured = capsys.readouterr()
    assert code == 3
    stops = [ln for ln in captured.err.splitlines() if "stopped early" in ln]
    assert len(stops) == 1 and "tension_max" in stops[0], captured.err
    assert re.search(r"at t = \d+\.\d s of 60 s", stops[0])
    assert "nan" not in captured.out
    assert len(list(tmp_path.glob("*.mcap"))) == 1


def test_simulate_refuses_a_current_that_submerges_the_deck(capsys, tmp_path):
    """--current 10: 58 m of set-down against 32.5 m of freeboard (the quarter ISSC's 67.5 m
    column at 35 m draft): outside the hull model (the waterline must stay on the column);
    refused before any work. (It used to run 1.9 s and stop on a numerical instability: the
    time step assumed the still-water tension, 35 MN, where the equilibrium has 121 MN.)"""
    line = usage_error(capsys, ["simulate", "--current", "10", "--out", tmp_path / "r.nc"],
                       "--current 10", "deck", "under water", absent=[tmp_path / "r.nc"])
    assert "set-down" in line


def test_a_strong_current_the_platform_holds_runs_stably():
    """5-8 m/s: the equilibrium's tension (57-100 MN) outgrows the time step's margin over
    the still-water tension; the model is rebuilt with it and the platform stays at its
    equilibrium (it stopped on 'geometry' after 2-6 s at 6 and 8 m/s before)."""
    import warnings

    import numpy as np

    from tlp_env import EquilibriumError, SeaState, presets, simulate, static_equilibrium

    cfg = presets.quarter_issc()
    for speed in (6.0, 8.0):
        sea = SeaState(hs=0.0, current_tidal=speed)
        static = static_equilibrium(cfg, sea)
        assert static.broken_limit() == "" and static.tension_top > 1.5 * cfg.tension_top_still
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # no early stop
            res = simulate(cfg, sea, 60.0)
        assert res.status == "ok"
        # at rest from the equilibrium, no waves: it stays there (to 1 mm)
        assert np.max(np.abs(res.surge - static.surge)) < 1e-3
    # 10 m/s floods the deck at equilibrium: the library refuses it (a ValueError)
    sea = SeaState(hs=0.0, current_tidal=10.0)
    assert "deck" in static_equilibrium(cfg, sea).broken_limit()
    with pytest.raises(EquilibriumError, match=r"puts the deck .* under water"):
        simulate(cfg, sea, 60.0)
