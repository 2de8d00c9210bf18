"""Campaigns: spec validation, determinism across backends, resumption, failures, and the
paper's findings (sections 12-15 of Adrezin & Benaroya 1999, docs/model.md)."""

from __future__ import annotations

import copy
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tlp_env import campaign
from tlp_env.campaign import ResumeError, SpecError, load_spec
from tlp_env.campaign import stats as cstats
from tlp_env.campaign.backends import DaskBackend, ProcessBackend, SerialBackend
from tlp_env.campaign.sampling import wave_seed
from tlp_env.campaign.store import RUNS, open_result

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGNS = ROOT / "campaigns"


def small_spec(**changes: object) -> dict:
    """Four 200 s quarter-ISSC runs, C_D sampled, independent waves."""
    spec = {
        "campaign": {"name": "small", "seed": 7, "wave_seeds": "per_run"},
        "simulation": {"preset": "quarter_issc", "duration": 200.0, "output_dt": 0.5},
        "sea": {"hs": 9.0, "current_tidal": -1.0},
        "fixed": {"numerics.n_nodes": 30},
        "vary": [{"path": "hydro.cd", "distribution": "uniform", "low": 0.6, "high": 2.0}],
        "sampling": {"count": 4},
        "outputs": {"series": ["surge", "pitch", "setdown"], "tendon_heights": [242.0],
                    "profile_times": [100.0, 200.0]},
    }
    for path, value in changes.items():
        table, _, key = path.partition(".")
        if value is None:
            spec[table].pop(key, None)
        else:
            spec.setdefault(table, {})[key] = value
    return spec


def assert_same_results(a, b) -> None:
    """Bit-identical campaign datasets (the wall time aside)."""
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        if name == "wall_time":
            continue
        x, y = a[name].values, b[name].values
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), name
        else:
            assert np.array_equal(x, y), name
    for name in a.coords:
        assert np.array_equal(a[name].values, b[name].values), name


# --------------------------------------------------------------------------- spec
def test_spec_design_and_seeds():
    spec = load_spec(small_spec())
    assert spec.n_runs == 4
    assert spec.outputs == ("surge", "pitch", "setdown", "tendon_surge_242m")
    runs = spec.runs()
    cds = [r["params"]["hydro.cd"] for r in runs]
    assert all(0.6 <= c <= 2.0 for c in cds) and len(set(cds)) == 4
    assert len({r["wave_seed"] for r in runs}) == 4  # per_run: independent waves
    assert spec.runs() == load_spec(small_spec()).runs()  # drawn from the seed, reproducibly
    assert load_spec(small_spec(**{"campaign.seed": 8})).runs() != runs
    # run i's wave seed is the first word of child i of SeedSequence(seed) (spawn key (1, i))
    child = np.random.SeedSequence(7).spawn(2)[1].spawn(4)[3]
    assert runs[3]["wave_seed"] == int(child.generate_state(1)[0])
    common = load_spec(small_spec(**{"campaign.wave_seeds": "common"})).runs()
    assert len({r["wave_seed"] for r in common}) == 1
    assert spec.hash != load_spec(small_spec(**{"simulation.duration": 201.0})).hash
    assert spec.hash == load_spec(small_spec(**{"campaign.title": "x"})).hash  # cosmetic


def test_latin_hypercube_and_grid():
    spec = load_spec(small_spec(**{"sampling.method": "lhs", "sampling.count": 10}))
    u = (np.array([r["params"]["hydro.cd"] for r in spec.runs()]) - 0.6) / 1.4
    assert sorted(np.floor(u * 10).astype(int)) == list(range(10))  # one point per stratum
    d = small_spec()
    d["vary"] = [{"path": "tendon_loads", "values": ["all", 5, "hull"]},
                 {"path": "sea.hs", "values": [9.0, 15.0]},
                 {"path": "hydro.cm", "distribution": "normal", "mean": 2.0, "std": 0.1}]
    d["sampling"] = {"count": 2}
    d["sea"].pop("hs")
    d["campaign"]["wave_seeds"] = "per_sample"
    runs = load_spec(d).runs()
    assert len(runs) == 12
    assert [r["params"]["tendon_loads"] for r in runs[:6]] == ["all"] * 4 + [5] * 2
    assert [r["params"]["sea.hs"] for r in runs[:4]] == [9.0, 9.0, 15.0, 15.0]
    assert runs[0]["params"]["hydro.cm"] == runs[2]["params"]["hydro.cm"]  # shared points
    assert runs[0]["wave_seed"] == runs[2]["wave_seed"] != runs[1]["wave_seed"]
    assert wave_seed(7, "per_sample", 5, 1) == runs[1]["wave_seed"]


def _mutate(path: str, value: object) -> dict:
    d = small_spec()
    keys = path.split("/")
    target = d
    for k in keys[:-1]:
        target = target[int(k)] if isinstance(target, list) else target[k]
    if value is KeyError:
        del target[keys[-1]]
    else:
        target[keys[-1]] = value
    return d


@pytest.mark.parametrize(("path", "value", "key"), [
    ("simulaton", {}, "simulaton"),
    ("campaign/sed", 1, "campaign.sed"),
    ("campaign/seed", -1, "campaign.seed"),
    ("campaign/wave_seeds", "each", "campaign.wave_seeds"),
    ("simulation/preset", "tall", "simulation.preset"),
    ("simulation/duration", KeyError, "simulation.duration"),
    ("simulation/duration", 30.0, "simulation.duration"),  # shorter than the wave ramp
    ("simulation/tendon_loads", "tendon", "simulation.tendon_loads"),
    ("simulation/start", "moving", "simulation.start"),
    ("sea/hs", -1.0, "sea.hs"),
    ("sea/height", 9.0, "sea.height"),
    ("sea/seed", 3, "sea.seed"),
    ("fixed/hydro.cdx", 1.0, 'fixed."hydro.cdx"'),
    ("fixed/hydro.cd", -1.0, 'fixed."hydro.cd"'),
    ("vary/0/path", "hydro.nope", "vary[0].path"),
    ("vary/0/path", "cd", "vary[0].path"),
    ("vary/0/high", 0.5, "vary[0].high"),
    ("vary/0/low", "small", "vary[0].low"),
    ("vary/0/distribution", "beta", "vary[0].distribution"),
    ("vary/0/spread", 1.0, "vary[0].spread"),
    ("sampling/count", KeyError, "sampling.count"),
    ("sampling/count", 0, "sampling.count"),
    ("sampling/method", "sobol", "sampling.method"),
    ("outputs/series", ["surge", "heave"], "outputs.series[1]"),
    ("outputs/tendon_heights", [242.0, 900.0], "outputs.tendon_heights[1]"),
    ("outputs/profile_times", [500.0], "outputs.profile_times[0]"),
    ("outputs/keep_timeseries", "yes", "outputs.keep_timeseries"),
])
def test_spec_errors_name_the_key(path, value, key):
    with pytest.raises(SpecError) as err:
        load_spec(_mutate(path, value))
    assert err.value.key == key
    assert f"'{key}'" in str(err.value)


def test_spec_errors_more(tmp_path):
    d = small_spec()
    d["vary"].append({"path": "hydro.cd", "values": [1.0]})
    with pytest.raises(SpecError, match=r"vary\[1\]\.path.*twice"):
        load_spec(d)
    d = small_spec()
    d["vary"] = [{"path": "preset", "values": ["quarter_issc", "tall"]}]
    with pytest.raises(SpecError, match=r"vary\[0\]\.values\[1\]"):
        load_spec(d)
    d = small_spec()
    d["vary"] = [{"path": "numerics.output_dt", "values": [0.25, 0.5]}]
    with pytest.raises(SpecError, match=r"vary\[0\]\.path.*cannot vary"):
        load_spec(d)
    bad = tmp_path / "bad.toml"
    bad.write_text("[campaign\nname = 1\n")
    with pytest.raises(SpecError, match="<toml>"):
        load_spec(bad)
    with pytest.raises(SpecError, match=r"missing\.toml' does not exist") as err:
        load_spec(tmp_path / "missing.toml")
    assert err.value.key == "<file>" and isinstance(err.value, FileNotFoundError)


def test_shipped_campaigns_are_valid():
    specs = {p.stem: load_spec(p) for p in sorted(CAMPAIGNS.glob("*.toml"))}
    assert set(specs) == {"current", "load_cases", "wave_height", "cd_monte_carlo",
                          "cm_monte_carlo", "mass_ratio", "gusts"}
    assert all(s.name == stem for stem, s in specs.items())
    cd, cm = specs["cd_monte_carlo"], specs["cm_monte_carlo"]
    for s, path in ((cd, "hydro.cd"), (cm, "hydro.cm")):
        assert s.n_runs == 20 and s.preset == "tall_tlp" and s.duration == 1200.0
        assert s.sampled[0].path == path and (s.sampled[0].a, s.sampled[0].b) == (0.6, 2.0)
        assert s.sea["hs"] == 15.0 and s.sea["current_tidal"] < 0
    assert cm.fixed == {"hydro.cd": 2.0, "hydro.ca": 1.0} and cd.fixed == {"hydro.cm": 2.0}
    assert specs["load_cases"].grid[0].values == ("all", 5, "hull")
    assert specs["wave_height"].tendon_heights == (825.0,)
    assert specs["load_cases"].tendon_heights == (242.0,)
    assert specs["mass_ratio"].n_runs == 8
    gusts = specs["gusts"]
    assert gusts.n_runs == 4 and gusts.sea["wind_spectrum"] == "npd"
    assert gusts.fixed["hull.topsides_area"] == 1500.0 and gusts.sea["current_std"] > 0.0


@pytest.mark.slow
def test_gust_campaign_runs_and_gusts_grow_with_the_wind(tmp_path):
    """The shipped gust campaign (4 runs of 1800 s): the wind force's standard deviation
    and the mean offset grow with the mean wind speed."""
    ds = campaign.run(CAMPAIGNS / "gusts.toml", tmp_path / "gusts", workers=1, plots=False,
                      report=False).dataset
    force_std = ds["wind_force"].sel(statistic="std").values
    offset = ds["surge"].sel(statistic="mean").values
    assert np.all(np.diff(force_std) > 0.0) and np.all(np.diff(offset) > 0.0)
    assert force_std[2] > 3e4  # 20 m/s on 1,500 m^2: of the order of 80 kN


def test_cli_builds_without_heavy_imports():
    code = ("import sys; from tlp_env.cli import build_parser; build_parser(); "
            "print([m for m in ('xarray', 'matplotlib', 'dask', 'distributed', "
            "'tlp_env.campaign.runner') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


# --------------------------------------------------------------------------- statistics
def test_statistics_of_known_signals():
    dt = 0.25
    t = np.arange(0, 2000.0, dt)
    w0 = 0.5
    y = 3.0 + 2.0 * np.sin(w0 * t)
    values, omega, s = cstats.series_statistics(y, dt)
    assert values["mean"] == pytest.approx(3.0, abs=1e-3)
    assert values["std"] == pytest.approx(2.0 / np.sqrt(2.0), rel=1e-3)
    assert values["highest_third"] == pytest.approx(4.0, rel=1e-3)  # double amplitude
    assert values["peak_frequency"] == pytest.approx(w0, abs=omega[1])
    rng = np.random.default_rng(0)
    noise = rng.normal(0.0, 1.5, 40_000)
    _, omega, s = cstats.series_statistics(noise, dt)
    assert np.trapezoid(s, omega) == pytest.approx(1.5**2, rel=0.03)  # PSD integral = variance
    assert np.isnan(cstats.highest_third(np.ones(10)))
    dep = cstats.dependence([1.0, 2.0, 3.0, 4.0], [2.0, 4.1, 5.9, 8.0])
    assert dep["slope"] == pytest.approx(1.98, abs=0.05) and dep["p_value"] < 0.01
    assert dep["ratio"] == pytest.approx(4.0)
    from scipy.stats import linregress

    x, y = rng.random(20), rng.normal(size=20)
    ref, dep = linregress(x, y), cstats.dependence(x, y)
    assert dep["slope"] == pytest.approx(ref.slope, rel=1e-12)
    assert dep["p_value"] == pytest.approx(ref.pvalue, rel=1e-9)
    assert dep["r"] == pytest.approx(ref.rvalue, rel=1e-12)


# --------------------------------------------------------------------------- execution
def test_run_resume_and_result_file(tmp_path, capsys):
    out = tmp_path / "c"
    res = campaign.run(small_spec(), out, workers=1, plots=False, progress=True)
    assert (res.n_runs, res.n_new, res.n_skipped, res.n_failed) == (4, 4, 0, 0)
    assert "campaign small: 4/4 runs (100 %)" in capsys.readouterr().err  # the last line
    ds = res.dataset
    assert ds["surge"].dims == ("run", "statistic")
    assert ds["surge_series"].shape == (4, 401)
    assert ds["tendon_profile"].shape == (4, 2, 30)
    assert list(ds["snapshot_time"].values) == [100.0, 200.0]
    mean = ds["surge"].sel(statistic="mean").values
    assert np.all(mean < 0)  # current along -y: negative offset
    # statistics match the simulator's own summary of the same run
    from tlp_env import SeaState, presets, simulate

    cfg = presets.quarter_issc(n_nodes=30).replace(**{"hydro.cd": float(ds["hydro.cd"][2])})
    sea = SeaState(hs=9.0, current_tidal=-1.0, seed=int(ds["wave_seed"][2]))
    r = simulate(cfg, sea, 200.0, output_dt=0.5)
    assert mean[2] == r.summary()["surge_mean"]
    assert ds["surge"].sel(statistic="std").values[2] == r.summary()["surge_std"]
    assert np.array_equal(ds["tendon_surge_242m_series"].values[2], r.surge_at(242.0))
    # the result file holds everything, with the spec and versions
    disk = open_result(out)
    assert_same_results(ds, disk)
    assert json.loads(disk.attrs["spec"])["sampled"][0]["path"] == "hydro.cd"
    assert "numba" in json.loads(disk.attrs["versions"])
    assert disk.attrs["spec_hash"] == res.spec.hash
    # same command again: nothing re-run, same numbers
    again = campaign.run(small_spec(), out, workers=2, plots=False, report=False)
    assert (again.n_new, again.n_skipped) == (0, 4)
    assert_same_results(ds, again.dataset)
    # a lost run file is run again, alone
    (out / RUNS / "run_00001.npz").unlink()
    again = campaign.run(small_spec(), out, workers=1, plots=False, report=False)
    assert (again.n_new, again.n_skipped) == (1, 3)
    assert_same_results(ds, again.dataset)


def test_changed_spec_is_not_mixed(tmp_path):
    out = tmp_path / "c"
    spec = small_spec(**{"sampling.count": 2})
    campaign.run(spec, out, workers=1, plots=False, report=False)
    changed = copy.deepcopy(spec)
    changed["sea"]["hs"] = 5.0
    with pytest.raises(ResumeError, match="different spec"):
        campaign.run(changed, out, workers=1, plots=False, report=False)
    res = campaign.run(changed, out, workers=1, plots=False, report=False, restart=True)
    assert (res.n_new, res.n_skipped) == (2, 0)


def test_failed_runs_are_recorded_and_the_rest_go_on(tmp_path):
    d = small_spec(**{"simulation.duration": 100.0, "outputs.profile_times": None})
    d["sea"] = {"hs": 0.0, "current_profile": "uniform"}
    d["vary"] = [{"path": "hydro.cd", "values": [1.0, -1.0]},
                 {"path": "sea.current_tidal", "values": [-0.5, -10.0]}]
    d.pop("sampling")
    res = campaign.run(d, tmp_path / "f", workers=1, plots=True, report=True)
    ds = res.dataset
    status = list(ds["status"].values)
    reasons = list(ds["reason"].values)
    assert status == ["ok", "failed", "failed", "failed"]
    assert reasons[0] == ""
    # 10 m/s: the equilibrium's 58 m of set-down puts the deck under water (refused before
    # the run; 6 m/s "diverged" here before the time step used the equilibrium's tension)
    assert reasons[1].startswith("invalid sample:") and "deck" in reasons[1]
    assert reasons[2].startswith("invalid sample:") and "hydro.cd" in reasons[2]
    assert res.failures() == [(1, reasons[1]), (2, reasons[2]), (3, reasons[3])]
    assert np.isfinite(ds["surge"].sel(statistic="mean").values[0])
    assert np.isnan(ds["surge"].values[1:]).all()
    report = (tmp_path / "f" / "report.md").read_text()
    assert "## Failed runs" in report and "invalid sample" in report


def test_slack_is_recorded_not_fatal(tmp_path):
    d = small_spec(**{"simulation.duration": 300.0, "sampling.count": None,
                      "campaign.wave_seeds": "common"})
    d["sea"] = {"hs": 25.0}
    d["vary"] = []
    d["fixed"] = {}
    res = campaign.run(d, tmp_path / "s", workers=1, plots=False, report=False)
    ds = res.dataset
    assert ds["status"].values[0] == "ok"
    assert ds["slack_episodes"].values[0] > 0 and ds["min_tension"].values[0] < 0
    assert ds["slack_duration"].values[0] > 0
    assert "compression/slack" in str(ds["warnings"].values[0])


def test_cli_campaign(tmp_path, capsys):
    from tlp_env.cli import main

    spec = tmp_path / "spec.toml"
    spec.write_text("""
[campaign]
name = "cli_grid"
wave_seeds = "common"
[simulation]
preset = "quarter_issc"
duration = 150.0
output_dt = 0.5
[sea]
hs = 9.0
current_tidal = -1.0
[[vary]]
path = "tendon_loads"
values = ["all", "hull"]
[outputs]
tendon_heights = [200.0]
""")
    out = tmp_path / "out"
    assert main(["campaign", str(spec), "--out", str(out), "--workers", "1"]) == 0
    text = capsys.readouterr().out
    assert "cli_grid: 2 runs (2 run now" in text
    assert (out / "campaign.nc").exists() and (out / "spec.toml").read_text() == spec.read_text()
    figures = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert figures == ["overlay.png", "profiles.png", "psd.png"]  # no scatter of 2 values
    report = (out / "report.md").read_text()
    assert all(f"figures/{f}" in report for f in figures)
    assert main(["campaign", str(spec), "--out", str(out), "--workers", "1",
                 "--no-plots"]) == 0
    assert "0 run now" in capsys.readouterr().out
    bad = tmp_path / "bad.toml"
    bad.write_text("[simulation]\nduration = -1\n")
    assert main(["campaign", str(bad), "--out", str(out)]) == 2
    assert "simulation.duration" in capsys.readouterr().err


@pytest.mark.slow
def test_serial_local_parallel_and_dask_agree(tmp_path):
    spec = small_spec()
    serial = campaign.run(spec, tmp_path / "serial", backend=SerialBackend(), plots=False,
                          report=False).dataset
    with ProcessBackend(2, context="spawn") as pool:
        local = campaign.run(spec, tmp_path / "local", backend=pool, plots=False,
                             report=False).dataset
    assert_same_results(serial, local)
    fork = campaign.run(spec, tmp_path / "fs", workers=2, context="forkserver", plots=False,
                        report=False).dataset
    assert_same_results(serial, fork)
    with DaskBackend(n_local=2) as dask:
        dsk = campaign.run(spec, tmp_path / "dask", backend=dask, plots=False,
                           report=False)
    assert dsk.backend.startswith("dask LocalCluster(2)")
    assert_same_results(serial, dsk.dataset)
    assert len(set(serial["wave_seed"].values)) == 4


@pytest.mark.slow
def test_resume_after_kill(tmp_path):
    spec_dict = small_spec(**{"simulation.duration": 1500.0, "simulation.output_dt": 1.0,
                              "sampling.count": 20})
    spec_file = tmp_path / "kill.toml"
    spec_file.write_text(_to_toml(spec_dict))
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "tlp_env.cli", "campaign", str(spec_file), "--out",
           str(out), "--workers", "2", "--no-plots", "--no-report"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, cwd=ROOT)
    runs = out / RUNS
    t0 = time.perf_counter()
    try:
        while len(list(runs.glob("run_*.npz"))) < 3 and time.perf_counter() - t0 < 120:
            assert proc.poll() is None, "the campaign ended before it could be killed"
            time.sleep(0.005)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the campaign and its worker processes
        proc.wait()
    done = len(list(runs.glob("run_*.npz")))
    assert 3 <= done < 20, done
    assert not (out / "campaign.nc").exists()
    resumed = campaign.run(spec_file, out, workers=1, plots=False, report=False)
    assert resumed.n_skipped >= 3 and resumed.n_new == 20 - resumed.n_skipped
    clean = campaign.run(spec_file, tmp_path / "clean", workers=1, plots=False, report=False)
    assert_same_results(clean.dataset, resumed.dataset)
    assert not list(runs.glob(".*.tmp"))


def _to_toml(d: dict) -> str:
    """Minimal TOML writer for the test specs (tables, arrays of tables, scalars, lists)."""
    def value(v: object) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    lines = []
    for table, body in d.items():
        items = body if isinstance(body, list) else [body]
        for item in items:
            lines.append(f"[[{table}]]" if isinstance(body, list) else f"[{table}]")
            lines += [f'"{k}" = {value(v)}' for k, v in item.items()]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- the paper
@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    """The shipped paper campaigns at full duration (about 50 runs, serial: ~10 s)."""
    base = tmp_path_factory.mktemp("paper")
    names = ("cd_monte_carlo", "cm_monte_carlo", "current", "load_cases", "wave_height",
             "mass_ratio")
    with ProcessBackend(2) as pool:
        return {n: campaign.run(CAMPAIGNS / f"{n}.toml", base / n, backend=pool, plots=False,
                                report=False).dataset for n in names}


def _offset(ds):
    return ds["surge"].sel(statistic="mean").values


@pytest.mark.slow
def test_paper_cd_monte_carlo(paper):
    """Section 15.1: offset and amplitude depend on C_D; max/min hull offset about 3.

    "Near 3": the paper's own figure is "about triple" for 20 draws in [0.6, 2.0]. A static
    drag offset proportional to C_D would give at most 2.0/0.6 = 3.3; set-down raises the
    tension with the offset, so the offset grows slightly less than C_D (about C_D^0.87
    here) and 20 draws rarely reach the range's ends. We accept 2 to 4."""
    ds = paper["cd_monte_carlo"]
    assert (ds["status"].values == "ok").all()
    off = np.abs(_offset(ds))
    ratio = off.max() / off.min()
    assert 2.0 <= ratio <= 4.0, ratio
    cd = ds["hydro.cd"].values
    assert np.all(np.diff(off[np.argsort(cd)]) > 0)  # offset increases with C_D throughout
    dep = cstats.dependence(cd, ds["surge"].sel(statistic="std").values)
    assert dep["p_value"] < 1e-3 and dep["relative_change"] > 0.05  # amplitude depends too


@pytest.mark.slow
def test_paper_cm_monte_carlo(paper):
    """Section 15.2: no significant dependence of the response on C_M (C_D = 2).

    Criterion: the regression of the mean hull offset on C_M changes it by less than 5 % over
    the whole range [0.6, 2.0] (the C_D campaign: about 90 %), and the offsets of all 20 runs
    lie within 15 % of each other (C_D campaign: a factor of about 2.6)."""
    ds = paper["cm_monte_carlo"]
    assert (ds["status"].values == "ok").all()
    dep = cstats.dependence(ds["hydro.cm"].values, _offset(ds))
    assert abs(dep["relative_change"]) < 0.05, dep
    assert dep["ratio"] < 1.15, dep
    cd = cstats.dependence(paper["cd_monte_carlo"]["hydro.cd"].values,
                           _offset(paper["cd_monte_carlo"]))
    assert abs(dep["relative_change"]) < abs(cd["relative_change"]) / 10


@pytest.mark.slow
def test_paper_current_load_cases_wave_height_and_mass_ratio(paper):
    # Section 12.1: waves alone oscillate about the vertical; a current about an offset,
    # with set-down and a higher tendon tension
    cur = paper["current"]
    off = _offset(cur)
    std = cur["surge"].sel(statistic="std").values
    assert abs(off[0]) < 0.1 * std[0] and off[1] < -std[1]
    setdown = cur["setdown"].sel(statistic="mean").values
    tension = cur["tension_top"].sel(statistic="mean").values
    assert setdown[1] > 1.5 * setdown[0] and tension[1] > tension[0]
    # Section 12.2, Fig. 9: whole tendon > hull + top 5 nodes > hull only (offset)
    lc = paper["load_cases"]
    assert list(lc["tendon_loads"].values) == ["all", "5", "hull"]
    off = np.abs(_offset(lc))
    assert off[0] > off[1] > off[2]
    # Section 13.1, Fig. 11: about the same offset in Hs 9 and 15 m, larger peaks in 15 m
    wh = paper["wave_height"]
    off = np.abs(_offset(wh))
    assert abs(off[1] / off[0] - 1.0) < 0.2
    peak = np.abs(wh["surge"].sel(statistic="min").values)  # most negative surge
    assert peak[1] > 1.2 * peak[0]
    std = wh["surge"].sel(statistic="std").values
    assert std[1] > 1.5 * std[0]
    # Section 14: tendon forces change the light hull's surge strongly, the heavy one's barely
    mr = paper["mass_ratio"]
    std = mr["surge"].sel(statistic="std").values.reshape(2, 2, 2)  # hull, Hs, loads
    change = np.abs(std[:, :, 0] / std[:, :, 1] - 1.0)  # all vs hull-only loads
    assert change[1].max() < 0.02  # heavy hull: < 2 %
    assert change[0, 0] > 0.1  # light hull, Hs 9 m: > 10 %


def test_spec_json_schema_declares_every_table_and_unit():
    """The declared schema is the one the parser uses: its tables are the spec's tables,
    unknown keys are refused, and a field's unit travels with it."""
    from tlp_env.campaign.schema import CampaignFile
    schema = CampaignFile.model_json_schema()
    assert set(schema["properties"]) == {"campaign", "simulation", "sea", "fixed", "vary",
                                         "sampling", "outputs", "report"}
    assert schema["required"] == ["simulation"]
    sim = schema["$defs"]["SimulationTable"]
    assert sim["additionalProperties"] is False
    duration = sim["properties"]["duration"]
    assert duration["unit"] == "s" and duration["exclusiveMinimum"] == 0
    for table in ("campaign", "simulation", "sampling", "outputs", "report"):
        d = small_spec()
        d.setdefault(table, {})["no_such_key"] = 1
        with pytest.raises(SpecError) as err:
            load_spec(d)
        assert err.value.key == f"{table}.no_such_key"
