"""Progress of long jobs on stderr, also when it is not a terminal (tlp_env.base.progress)."""

from __future__ import annotations

import io
import json
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tlp_env.base.progress import Progress

ROOT = Path(__file__).resolve().parent.parent


def test_off_a_terminal_progress_is_whole_lines_with_done_total_and_time_left():
    out = io.StringIO()  # not a terminal
    with Progress("tlp evaluate", 4, "episode", stream=out, interval=0.05) as bar:
        for _ in range(4):
            time.sleep(0.06)
            bar.update(1, policy="lqg")
    lines = out.getvalue().splitlines()
    assert "\r" not in out.getvalue()
    assert lines[0].startswith("tlp evaluate: 0/4 episodes (0 %)")
    assert lines[-1].startswith("tlp evaluate: 4/4 episodes (100 %)")
    assert "left" in lines[-1] and "policy=lqg" in lines[-1]
    assert len(lines) >= 3  # a line per interval, not only the first and the last


def test_progress_lines_are_spaced_by_the_interval():
    out = io.StringIO()
    with Progress("job", 1000, "run", stream=out, interval=60.0) as bar:
        for _ in range(1000):
            bar.update()
    assert len(out.getvalue().splitlines()) == 2  # the start and the end, nothing between


def test_disabled_progress_prints_nothing():
    out = io.StringIO()
    with Progress("job", 3, stream=out, enabled=False) as bar:
        bar.update(3)
        bar.write("hidden")
    assert out.getvalue() == ""


def _run_redirected(tmp_path: Path, argv: list[str], timeout: float = 900) -> tuple[int, str]:
    """``tlp argv`` in a fresh process with stdout and stderr redirected to files."""
    with open(tmp_path / "stdout.txt", "w") as so, open(tmp_path / "stderr.txt", "w") as se:
        code = subprocess.run([sys.executable, "-m", "tlp_env.cli", *argv], stdout=so,
                              stderr=se, cwd=ROOT, timeout=timeout).returncode
    return code, (tmp_path / "stderr.txt").read_text()


@pytest.mark.slow
def test_evaluate_shows_progress_with_its_output_redirected(tmp_path):
    pytest.importorskip("stable_baselines3")
    code, err = _run_redirected(tmp_path, [
        "evaluate", "none", "--episodes", "2", "--seed", "5",
        "--env-kwargs", json.dumps({"episode_seconds": 30.0})])
    assert code == 0, err
    # v2 (the default): passive, baseline, damping, lqg and static, 2 episodes each
    assert "tlp evaluate: 10/10 episodes (100 %)" in err
    # the policy of the chunk that finished last (worker processes: any of them)
    assert re.search(r"policy=(passive|baseline|damping|lqg|static)\n", err), err


@pytest.mark.slow
def test_campaign_shows_progress_with_its_output_redirected(tmp_path):
    pytest.importorskip("xarray")
    spec = tmp_path / "spec.toml"
    spec.write_text('[campaign]\nname = "tiny"\nseed = 1\n'
                    '[simulation]\npreset = "quarter_issc"\nduration = 120.0\n'
                    '[sea]\nhs = 3.0\n[sampling]\ncount = 2\n'
                    '[[vary]]\npath = "hydro.cd"\ndistribution = "uniform"\n'
                    'low = 0.6\nhigh = 2.0\n')
    code, err = _run_redirected(tmp_path, ["campaign", str(spec), "--out",
                                           str(tmp_path / "c"), "--workers", "1",
                                           "--no-plots"])
    assert code == 0, err
    assert "campaign tiny: 2/2 runs (100 %)" in err and "failed=0" in err


@pytest.mark.slow
def test_train_shows_its_set_up_and_timesteps_with_its_output_redirected(tmp_path):
    pytest.importorskip("stable_baselines3")
    conf = tmp_path / "ppo.json"
    conf.write_text(json.dumps({"env_kwargs": {"episode_seconds": 30.0}, "eval_episodes": 1,
                                "algo_kwargs": {"n_steps": 64, "batch_size": 32,
                                                "n_epochs": 1}}))
    code, err = _run_redirected(tmp_path, ["train", "--algo", "ppo", "--timesteps", "128",
                                           "--seed", "3", "--out", str(tmp_path / "run"),
                                           "--config", str(conf), "--eval-freq", "0",
                                           "--checkpoint-freq", "0"])
    assert code == 0, err
    assert "tlp train: setting up 1 env(s) and the ppo model" in err
    assert "tlp train: 128/128 steps (100 %)" in err
