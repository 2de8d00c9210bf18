"""The learning curves over training seeds and the scorecard as a figure (agents.plots,
agents.learning_curve, ``python -m agents.plots``, ``tlp evaluate --figure``).

References: the band is checked against scipy's one-sample t-test interval
(``scipy.stats.ttest_1samp(...).confidence_interval``, another code path than the band's
``t.ppf``) and against a printed t-table value; the synthetic run directories are written
here with known returns; the scorecard's numbers are read back from the drawn error bars.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

pytest.importorskip("matplotlib")
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from agents.learning_curve import (
    curve_groups,
    read_references,
    read_run,
    run_references,
    seed_band,
)
from agents.plots import (
    curves_figure,
    plot_learning_curves,
    plot_scorecard,
    scorecard_figure,
)
from agents.plots import main as plots_main
from agents.scorecard import scorecard

V2 = "tlp_env/StationKeeping-v2"
REFS = {"passive": -1000.0, "baseline": -850.0, "damping": -860.0, "lqg": -845.0}
ROOT = Path(__file__).resolve().parents[1]


def write_run(path: Path, returns: np.ndarray, steps: np.ndarray | None = None, *,
              algo: str = "td3", seed: int = 0, residual: str | None = "lqg",
              env_id: str = V2, refs: dict[str, float] | None = REFS,
              lagrangian: bool | None = None) -> Path:
    """A run directory as tlp train writes it: run.json and eval/evaluations.npz."""
    returns = np.asarray(returns, dtype=float)
    steps = np.arange(1, returns.shape[0] + 1) * 36_000 if steps is None else steps
    (path / "eval").mkdir(parents=True)
    np.savez(path / "eval" / "evaluations.npz", timesteps=steps, results=returns,
             ep_lengths=np.full(returns.shape, 3600))
    config = {"algo": algo, "seed": seed, "env_id": env_id, "env_kwargs": {},
              "eval_episodes": returns.shape[1], "residual": residual}
    if lagrangian is not None:
        config["lagrangian"] = lagrangian
    record = {"config": config,
              "validation_seeds": [9_000_000, 9_000_000 + returns.shape[1] - 1]}
    if refs is not None:
        record["validation_references"] = refs
    (path / "run.json").write_text(json.dumps(record))
    return path


def synthetic_runs(tmp_path: Path, seeds=(0, 1, 2), evaluations: int = 4,
                   episodes: int = 5, **kw) -> tuple[list[Path], dict[int, np.ndarray]]:
    rng = np.random.default_rng(7)
    dirs, data = [], {}
    for s in seeds:
        r = -900.0 + 25.0 * np.arange(evaluations)[:, None] + rng.normal(0, 15, (evaluations,
                                                                               episodes))
        data[s] = r
        dirs.append(write_run(tmp_path / f"run{s}", r, seed=s, **kw))
    return dirs, data


def files_under(root: Path) -> set[Path]:
    return {p for p in root.rglob("*") if p.is_file()}


# ---------------------------------------------------------------------------- the band
def test_seed_band_is_the_student_t_interval_of_the_mean_over_seeds():
    x = np.array([[1.0, 10.0], [2.0, 12.0], [3.0, 11.0], [4.0, 19.0]])  # 4 seeds, 2 evals
    mean, low, high = seed_band(x)
    for k in range(2):  # scipy's t-test interval: another code path; rounding only
        ci = stats.ttest_1samp(x[:, k], 0.0).confidence_interval(0.95)
        np.testing.assert_allclose([low[k], high[k]], [ci.low, ci.high], rtol=1e-12)
    # by hand: 2.5 +/- t_{0.975,3} s / 2, t = 3.182446 (printed t tables), s = sqrt(5/3);
    # the table's 7 digits bound the tolerance
    half = 3.182446 * np.sqrt(5.0 / 3.0) / 2.0
    np.testing.assert_allclose([mean[0], low[0], high[0]], [2.5, 2.5 - half, 2.5 + half],
                               rtol=1e-6)
    m1, lo1, hi1 = seed_band(x[:1])
    assert lo1 is None and hi1 is None and np.array_equal(m1, x[0])


def test_groups_by_algo_residual_lagrangian_with_the_band_over_seeds(tmp_path):
    dirs, data = synthetic_runs(tmp_path / "a")
    dirs += [write_run(tmp_path / "ppo", data[0] + 30.0, algo="ppo", residual=None, seed=3)]
    dirs += [write_run(tmp_path / "lag", data[1], seed=0, lagrangian=True)]
    groups = curve_groups([read_run(d) for d in dirs])
    assert [g.name for g in groups] == ["td3 + residual on lqg", "ppo",
                                        "td3 + residual on lqg, lagrangian"]
    assert [len(g.runs) for g in groups] == [3, 1, 1]
    per_seed = np.array([data[s].mean(axis=1) for s in (0, 1, 2)])
    for k in range(per_seed.shape[1]):
        ci = stats.ttest_1samp(per_seed[:, k], 0.0).confidence_interval(0.95)
        assert groups[0].low[k] == pytest.approx(ci.low, rel=1e-12)
        assert groups[0].high[k] == pytest.approx(ci.high, rel=1e-12)
    np.testing.assert_allclose(groups[0].mean, per_seed.mean(axis=0), rtol=1e-12)
    assert groups[1].low is None and groups[1].label == "ppo: 1 seed (no band)"
    assert groups[0].label.startswith("td3 + residual on lqg: mean of 3 seeds, 95%")


def test_the_figure_draws_the_band_the_seeds_and_the_references(tmp_path):
    dirs, data = synthetic_runs(tmp_path / "runs")
    dirs.append(write_run(tmp_path / "runs" / "ppo", data[0][:2], algo="ppo", residual=None))
    groups = curve_groups([read_run(d) for d in dirs])
    fig = curves_figure(plt, groups, REFS, "t")
    ax, ax_d = fig.axes
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend[:2] == [groups[0].label, "ppo: 1 seed (no band)"]
    assert legend[2:] == [f"{k}: {v:.1f}" for k, v in REFS.items()]
    [band] = ax.collections  # one band: the single-seed group has none
    y = band.get_paths()[0].vertices[:, 1]
    per_seed = np.array([data[s].mean(axis=1) for s in (0, 1, 2)])
    lo, hi = stats.t.interval(0.95, 2, loc=per_seed.mean(0),
                              scale=stats.sem(per_seed, axis=0))
    for v in (*lo, *hi):
        assert np.min(np.abs(y - v)) < 1e-9 * abs(v)
    assert len(ax.lines) == (3 + 1) + (1 + 1) + 4  # seeds + mean per group, 4 references
    [d_band] = ax_d.collections  # below: minus the best reference other than passive
    assert np.min(np.abs(d_band.get_paths()[0].vertices[:, 1] - (hi[-1] + 845.0))) < 1e-6
    plt.close(fig)
    before = files_under(tmp_path)
    out = tmp_path / "curves.png"
    assert plot_learning_curves(dirs, None, out) == out  # references from run.json
    assert files_under(tmp_path) - before == {out} and out.read_bytes()[:4] == b"\x89PNG"


def test_a_group_takes_the_evaluations_all_its_seeds_have(tmp_path):
    dirs, data = synthetic_runs(tmp_path, seeds=(0, 1))
    short = write_run(tmp_path / "interrupted", data[0][:2] + 5.0, seed=4)
    [group] = curve_groups([read_run(d) for d in (*dirs, short)])
    assert group.timesteps.tolist() == [36_000, 72_000]
    assert group.mean[1] == pytest.approx(np.mean([data[0][1].mean(), data[1][1].mean(),
                                                   data[0][1].mean() + 5.0]), rel=1e-12)


@pytest.mark.parametrize(("change", "words"), [
    ({"env_id": "tlp_env/StationKeeping-v1"}, "different episodes (env id"),
    ({"episodes": 6}, "different episodes (validation seeds"),
    ({"seed": 0}, "both seed 0"),
])
def test_runs_on_other_episodes_or_a_seed_twice_are_refused(tmp_path, change, words):
    dirs, _ = synthetic_runs(tmp_path, seeds=(0, 1))
    r = np.zeros((4, change.pop("episodes", 5)))
    other = write_run(tmp_path / "other", r, **{"seed": 7, **change})
    with pytest.raises(ValueError, match=words.replace("(", r"\(")):
        curve_groups([read_run(d) for d in (*dirs, other)])


def test_references_of_the_runs_must_agree(tmp_path):
    dirs, _ = synthetic_runs(tmp_path, seeds=(0, 1))
    assert run_references([read_run(d) for d in dirs]) == REFS
    odd = write_run(tmp_path / "odd", np.zeros((4, 5)), seed=5, refs={**REFS, "lqg": -800.0})
    with pytest.raises(ValueError, match=r"references .* differ"):
        run_references([read_run(d) for d in (*dirs, odd)])
    none = write_run(tmp_path / "none", np.zeros((4, 5)), seed=6, refs=None)
    assert run_references([read_run(d) for d in (*dirs, none)]) is None
    f = tmp_path / "refs.json"
    f.write_text(json.dumps({"passive": 1, "lqg": 2.5}))
    assert read_references(f) == {"passive": 1.0, "lqg": 2.5}
    assert read_references(dirs[0] / "run.json") == REFS


def test_tlp_trains_curve_draws_passive_the_best_classical_and_the_agent_minus_it(
        tmp_path, monkeypatch):
    from types import SimpleNamespace

    import agents.plots as plots

    figures = []  # the figure, kept open instead of written
    monkeypatch.setattr(plots, "save_png", lambda _plt, fig, path: figures.append(fig) or path)
    run = write_run(tmp_path / "run", np.array([[-900.0, -880.0], [-850.0, -830.0]]))
    config = SimpleNamespace(algo="td3", residual="lqg", env_id=V2, eval_episodes=2)
    refs = {"passive": -1000.0, "damping": -845.0, "lqg": -845.0, "baseline": -850.0}
    assert plots.write_learning_curve(config, run, refs) == "learning_curve.png"
    [fig] = figures
    ax, ax_d = fig.axes
    assert ax.get_title() == f"td3 + residual on lqg, {V2}: 2 validation sea states"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "agent (validation, mean of 2)", "passive: -1000.0",
        "best classical (damping): -845.0"]  # of a tie the first; baseline is lower
    assert [t.get_text() for t in ax_d.get_legend().get_texts()] == [
        "best classical (damping)", "agent - best classical (damping)"]
    # means -890 and -840 minus -845: exact in binary floating point
    np.testing.assert_array_equal(ax_d.lines[1].get_ydata(), [-45.0, 5.0])
    plt.close(fig)


# ---------------------------------------------------------------------------- scorecard
def synthetic_card() -> dict:
    rng = np.random.default_rng(3)
    regimes = ["calm"] * 6 + ["storm"] * 5 + ["eddy inside"] * 5
    p = rng.normal(-100, 30, 16)
    returns = {"passive": p, "baseline": p + rng.normal(20, 5, 16),
               "lqg": p + rng.normal(15, 20, 16), "static": p + 30.0}
    costs = {k: rng.uniform(0, 60, 16) for k in returns}
    card = scorecard(returns, regimes=regimes, static="static", baseline="baseline",
                     weights=rng.uniform(0.1, 2, 16), costs=costs, cost_limit=36.0,
                     n_bootstrap=200)
    card["baseline"] = "baseline"
    return {"policies": {}, "scorecard": card,
            "metadata": {"env_id": V2, "seeds": list(range(16)), "commit": "abc",
                         "not_deployable": ["static"]}}


def test_scorecard_figure_draws_each_score_with_its_interval():
    data = synthetic_card()
    sc = data["scorecard"]
    fig = scorecard_figure(plt, sc, data["metadata"])
    ax, ax_d, ax_c = fig.axes
    names, columns = list(sc["policies"]), ["calm", "storm", "eddy inside", "all", "site"]
    assert [t.get_text().split("\n")[0] for t in ax.get_xticklabels()] == [
        *columns[:4], "site-"]
    bars = ax.containers  # one ErrorbarContainer per point, policy by policy
    assert len(bars) == len(names) * len(columns)
    for j, name in enumerate(names):
        for i, g in enumerate(columns):
            entry = sc["policies"][name][g]
            (x,), (y,) = bars[j * len(columns) + i].lines[0].get_data()
            assert y == pytest.approx(entry["mean"], rel=1e-12)
            assert abs(x - i) < 0.5
            segs = bars[j * len(columns) + i].lines[2][0].get_segments()
            if segs:  # passive's interval is a point: [0, 0]
                np.testing.assert_allclose(sorted(segs[0][:, 1]), entry["ci"], rtol=1e-12)
    cost = [c.lines[0].get_data()[1][0] for c in ax_c.containers]
    np.testing.assert_allclose(cost, [sc["policies"][n]["cost"]["mean"] for n in names])
    assert ax_c.get_legend().get_texts()[0].get_text() == "limit 36 s per episode"
    diff = [c.lines[0].get_data()[1][0] for c in ax_d.containers]
    np.testing.assert_allclose(diff, [sc["policies"][n]["difference"]["mean"] for n in names])
    assert "static (not deployable)" in [t.get_text() for t in ax.get_legend().get_texts()]
    plt.close(fig)


def test_the_committed_scorecard_renders(tmp_path):
    out = tmp_path / "card.png"
    plot_scorecard(ROOT / "docs" / "results" / "v2_validation_60.json", out)
    assert out.stat().st_size > 20_000 and list(tmp_path.iterdir()) == [out]


# ---------------------------------------------------------------------------- the command
def test_cli_writes_only_the_figure(tmp_path, capsys):
    dirs, _ = synthetic_runs(tmp_path / "runs")
    refs = tmp_path / "refs.json"
    refs.write_text(json.dumps({"passive": -1000.0, "baseline": -860.0}))
    card = tmp_path / "card.json"
    card.write_text(json.dumps(synthetic_card()))
    before = files_under(tmp_path)
    out = tmp_path / "c.png"
    assert plots_main(["curves", *map(str, dirs), "--out", str(out),
                       "--references", str(refs)]) == 0
    assert "3 seed(s) [0, 1, 2]" in capsys.readouterr().out
    assert plots_main(["scorecard", str(card), "--out", str(tmp_path / "s.png")]) == 0
    assert files_under(tmp_path) - before == {out, tmp_path / "s.png"}


@pytest.mark.parametrize(("argv", "words"), [
    (["curves", "{runs}/run0", "{runs}/missing", "--out", "{tmp}/o.png"],
     "is not a directory"),
    (["curves", "{tmp}/empty", "--out", "{tmp}/o.png"], "has no run.json"),
    (["curves", "{runs}/run0", "--out", "{tmp}/o.pdf"], "must name a .png"),
    (["curves", "{runs}/run0", "--out", "{tmp}/no/o.png"], "does not exist"),
    (["curves", "{runs}/run0", "--out", "{tmp}/exists.png"], "exists; give another"),
    (["curves", "{runs}/run0", "--out", "{tmp}/o.png", "--references", "{tmp}/bad.json"],
     "must be a finite number"),
    (["curves", "{runs}/run0", "--out", "{tmp}/o.png", "--references", "{tmp}/exists.png"],
     "cannot be read"),
    (["curves", "{runs}/run0", "--out", "{tmp}/exists.png", "--references",
      "{tmp}/exists.png", "--force"], "is the same file as --references"),
    (["curves", "{runs}/run0", "{runs}/run0", "--out", "{tmp}/o.png"], "both seed 0"),
    (["curves", "--out", "{tmp}/o.png"], "the following arguments are required"),
    (["scorecard", "{tmp}/bad.json", "--out", "{tmp}/o.png"], "has no scorecard"),
    (["scorecard", "{tmp}/exists.png", "--out", "{tmp}/o.png"], "cannot be read"),
])
def test_cli_mistakes_are_one_line_and_write_nothing(tmp_path, capsys, argv, words):
    runs = tmp_path / "runs"
    synthetic_runs(runs, seeds=(0,))
    (tmp_path / "empty").mkdir()
    (tmp_path / "exists.png").write_bytes(b"x")
    (tmp_path / "bad.json").write_text(json.dumps({"passive": "low"}))
    before = files_under(tmp_path)
    argv = [a.replace("{tmp}", str(tmp_path)).replace("{runs}", str(runs)) for a in argv]
    assert plots_main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("python -m agents.plots: error: ")
    assert words in err[0]
    assert files_under(tmp_path) == before


def test_module_runs_as_a_command(tmp_path):
    import subprocess
    import sys

    card = tmp_path / "card.json"
    card.write_text(json.dumps(synthetic_card()))
    r = subprocess.run([sys.executable, "-m", "agents.plots", "scorecard", str(card),
                        "--out", str(tmp_path / "s.png")], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "s.png").read_bytes()[:4] == b"\x89PNG"


# ---------------------------------------------------------------------------- tlp evaluate
@pytest.mark.parametrize(("extra", "words"), [
    (["--figure", "{tmp}/card.pdf"], "--figure '{tmp}/card.pdf' must name a .png"),
    (["--figure", "{tmp}/no/card.png"], "does not exist"),
    (["--figure", "{tmp}/exists.png"], "exists; give another name or --force"),
    (["--figure", "{tmp}/c.png", "--json", "{tmp}/c.png"], "is the same file as --json"),
])
def test_tlp_evaluate_checks_the_figure_before_the_run(tmp_path, capsys, extra, words):
    """(The figure of a real evaluation: tests/test_evaluate_parallel.py, with --json.)"""
    from tlp_env.cli import main

    (tmp_path / "exists.png").write_bytes(b"x")
    extra = [a.replace("{tmp}", str(tmp_path)) for a in extra]
    assert main(["evaluate", "none", "--episodes", "1", "--no-progress", *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("tlp: error: ")
    assert words.replace("{tmp}", str(tmp_path)) in err[0]
    assert [p.name for p in tmp_path.iterdir()] == ["exists.png"]

