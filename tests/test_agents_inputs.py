"""Checks of the inputs of training and evaluation before anything is created
(agents/validation.py, agents/config.py), and training writes only under its directory."""

from __future__ import annotations

import inspect
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("stable_baselines3")

from agents import validation
from agents.config import (
    ALGORITHMS,
    NOISE_KWARGS,
    TrainConfig,
    algo_kwarg_keys,
    check_algo_kwargs,
)
from tlp_env.env import TLPEnv

ROOT = Path(__file__).resolve().parent.parent


# ---------------------------------------------------------------------------- --algo-kwarg
def test_algo_kwargs_are_parsed_and_checked_naming_the_flag():
    assert validation.parse_algo_kwargs(
        ["learning_rate=1e-3", "batch_size=64", "use_sde=true", "ent_coef=auto_0.1"],
        "sac") == {"learning_rate": 1e-3, "batch_size": 64, "use_sde": True,
                   "ent_coef": "auto_0.1"}
    assert validation.parse_algo_kwargs(None, "td3") == {}
    for items, pattern in ((["noequals"], r"^--algo-kwarg expects KEY=VALUE.*'noequals'"),
                           (["=3"], r"^--algo-kwarg expects KEY=VALUE"),
                           (["learning_rate=abc"], r"^--algo-kwarg learning_rate must be > 0"),
                           (["batch_size=0.5"], r"^--algo-kwarg batch_size must be an int"),
                           (["gamma=1.5"], r"^--algo-kwarg gamma must be in \[0, 1\]"),
                           (["use_sde=maybe"], r"^--algo-kwarg use_sde must be True or False"),
                           (["n_steps=64"], r"^--algo-kwarg has key\(s\) \['n_steps'\]")):
        with pytest.raises(ValueError, match=pattern) as err:
            validation.parse_algo_kwargs(items, "sac")
        assert "\n" not in str(err.value)
    with pytest.raises(ValueError, match=r"--algo-kwarg action_noise must be one of"):
        validation.parse_algo_kwargs(["action_noise=pink"], "td3")
    # the same checks guard config files
    with pytest.raises(ValueError, match=r"TrainConfig\.algo_kwargs\.learning_rate must be"):
        TrainConfig(algo_kwargs={"learning_rate": "abc"})


@pytest.mark.parametrize("algo", ALGORITHMS)
def test_accepted_algo_kwargs_are_keywords_of_the_sb3_constructor(algo):
    """The accepted keys are parameters of the SB3 class, and SB3's own default of each
    passes the check of its type and range (the table cannot drift from the library)."""
    import stable_baselines3

    cls = getattr(stable_baselines3, algo.upper())
    params = inspect.signature(cls).parameters
    keys = algo_kwarg_keys(algo) - (NOISE_KWARGS if algo == "td3" else set())
    assert keys <= set(params), sorted(keys - set(params))
    for key in keys:
        default = params[key].default
        if default is None or isinstance(default, (bool, int, float, str)):
            check_algo_kwargs(algo, {key: default})


# ---------------------------------------------------------------------------- --out
def test_training_out_is_checked_before_anything_is_created(tmp_path):
    from agents.training import train

    cfg = TrainConfig(timesteps=10, progress_bar=False, eval_freq=0, checkpoint_freq=0)
    afile = tmp_path / "afile"
    afile.write_text("x")
    with pytest.raises(ValueError, match=r"^--out .*afile' is a file, not a directory"):
        train(cfg, afile)
    with pytest.raises(ValueError, match=r"^--out .* cannot be created: .*afile' is a file"):
        train(cfg, afile / "run")
    used = tmp_path / "used"
    used.mkdir()
    (used / "run.json").write_text("{}")
    with pytest.raises(ValueError, match=r"^--out .*used' already holds files.*force"):
        train(cfg, used)
    with pytest.raises(ValueError, match=r"^TrainConfig\.env_kwargs has unknown key"):
        train(cfg.replace(env_kwargs={"foo": 1}), tmp_path / "bad-env")
    with pytest.raises(ValueError, match=r"^TrainConfig\.env_kwargs: control_dt must be"):
        train(cfg.replace(env_kwargs={"control_dt": -1.0}), tmp_path / "bad-env")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "used"]
    assert [p.name for p in used.iterdir()] == ["run.json"]
    assert validation.check_train_out(used, force=True) == used
    assert validation.check_train_out(tmp_path / "new" / "run") == tmp_path / "new" / "run"
    (tmp_path / "empty").mkdir()
    validation.check_train_out(tmp_path / "empty")
    assert not (tmp_path / "new").exists()


# ---------------------------------------------------------------------------- --env-kwargs
def test_env_kwargs_must_be_an_object_of_the_env_keywords():
    signature = inspect.signature(TLPEnv.__init__).parameters
    assert set(validation.ENV_KWARGS) <= set(signature)
    assert {"control_dt", "episode_seconds", "reward_weights"} <= set(validation.ENV_KWARGS)
    assert "actuation" not in validation.ENV_KWARGS  # the two ids set it
    assert validation.parse_env_kwargs('{"episode_seconds": 60}') == {"episode_seconds": 60}
    assert validation.parse_env_kwargs(None) == {}
    for text, pattern in (('{"foo": 1}', r"^--env-kwargs has unknown key\(s\) \['foo'\]"),
                          ("[1,2]", r"^--env-kwargs must be a JSON object .* got list"),
                          ("{nope", r"^--env-kwargs must be a JSON object such as"),
                          ('{"actuation": false}', r"^--env-kwargs has unknown key"),
                          ('{"control_dt": 0}', r"^--env-kwargs: control_dt must be")):
        with pytest.raises(ValueError, match=pattern) as err:
            validation.parse_env_kwargs(text)
        assert "\n" not in str(err.value)
    with pytest.raises(ValueError, match=r"^--env-kwargs has unknown key"):
        validation.check_env_kwargs({"episode_second": 60.0})


# ---------------------------------------------------------------------------- --json, --record
def test_json_and_record_destinations_are_checked_without_creating_them(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    ok = tmp_path / "out.json"
    assert validation.check_output_file(ok, "--json") == ok and not ok.exists()
    assert validation.check_output_file(afile, "--json") == afile  # replaced
    for path, pattern in ((tmp_path, r"^--json .* is a directory"),
                          (tmp_path / "missing" / "r.json", r"^--json .*missing' does not exist"),
                          (afile / "r.json", r"^--json .*afile' is a file, not a directory"),
                          ("", r"^--json must name a path")):
        with pytest.raises(ValueError, match=pattern):
            validation.check_output_file(path, "--json")
    rec = tmp_path / "rec" / "deeper"
    assert validation.check_output_dir(rec, "--record") == rec
    assert not (tmp_path / "rec").exists()
    validation.check_output_dir(tmp_path, "--record")
    with pytest.raises(ValueError, match=r"^--record .*afile' is a file"):
        validation.check_output_dir(afile, "--record")
    with pytest.raises(ValueError, match=r"^--record .* cannot be created: .*afile' is a"):
        validation.check_output_dir(afile / "rec", "--record")


# ---------------------------------------------------------------------------- outputs
def test_training_writes_nothing_outside_its_directory(tmp_path):
    """A tiny training in a fresh interpreter whose temp directory is an empty folder:
    afterwards that folder is still empty (SB3's default logger would have made
    ``SB3-<date>`` there) and every output is under OUT. torch keeps a per-user compile
    cache (``torchinductor_<user>``) in the temp directory when torch._dynamo is imported;
    TORCHINDUCTOR_CACHE_DIR moves it, as a user may, so the check can be strict.
    ``force=True`` replaces the outputs of an earlier run and keeps other files."""
    temp, out, cache = tmp_path / "temp", tmp_path / "out", tmp_path / "torch-cache"
    temp.mkdir()
    (out / "best").mkdir(parents=True)
    (out / "best" / "best_model.zip").write_text("an earlier run's")
    (out / "notes.txt").write_text("mine")
    code = textwrap.dedent(f"""
        from agents.config import TrainConfig
        from agents.evaluate import load_agent
        from agents.training import train
        cfg = TrainConfig(algo="td3", timesteps=200, n_envs=1, eval_freq=0,
                          checkpoint_freq=100, progress_bar=False, verbose=1,
                          env_kwargs={{"episode_seconds": 60.0}},
                          algo_kwargs={{"learning_starts": 50, "batch_size": 16}})
        train(cfg, {str(out)!r}, command="test", force=True)
        load_agent({str(out)!r})
    """)
    env = {**os.environ, "TMPDIR": str(temp), "TORCHINDUCTOR_CACHE_DIR": str(cache),
           "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert list(temp.iterdir()) == []
    assert "SB3-" not in proc.stdout + proc.stderr  # no "Logging to /tmp/SB3-..."
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert files == ["checkpoints/model_100_steps.zip", "checkpoints/model_200_steps.zip",
                     "checkpoints/model_vecnormalize_100_steps.pkl",
                     "checkpoints/model_vecnormalize_200_steps.pkl", "log/progress.csv",
                     "model.zip", "notes.txt", "run.json", "vecnormalize.pkl"]
    assert (out / "notes.txt").read_text() == "mine"
    assert "best/best_model.zip" not in json.loads((out / "run.json").read_text())["digests"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "temp", "torch-cache"]
