"""tlp evaluate over worker processes: the same metrics, bit for bit, as in one process; a
loaded model travels to a worker as its file (loaded again, digests checked)."""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import tlp_env  # noqa: F401 - registers the ids
from agents.evaluate import DEFAULT_MODEL_V1, compare, load_agent
from agents.policy_sets import policy_set
from tlp_env.cli import main

V2 = "tlp_env/StationKeeping-v2"
SHORT = {"episode_seconds": 300.0}


@pytest.mark.slow
def test_workers_give_the_serial_metrics_bit_for_bit():
    """Each episode is reset by its seed and pinned sea state, so where it runs cannot
    change a number: 3 policies x 3 episodes, serially and on two worker processes (chunks
    of one episode, finishing in any order), compared exactly (same machine, same build)."""
    policies = {k: v for k, v in policy_set(V2).items() if k in ("passive", "baseline", "lqg")}
    serial_samples: dict = {}
    pooled_samples: dict = {}
    serial = compare(policies, episodes=3, seed=10_000_011, env_kwargs=SHORT, env_id=V2,
                     samples=serial_samples)
    pooled = compare({k: policy_set(V2)[k] for k in policies},
                     episodes=3, seed=10_000_011, env_kwargs=SHORT, env_id=V2, workers=2,
                     samples=pooled_samples)
    assert list(pooled) == list(serial)
    for name in serial:
        assert pooled[name] == serial[name], name  # dataclass equality: every field exact
        for (a1, t1), (a2, t2) in zip(serial_samples[name], pooled_samples[name], strict=True):
            assert np.array_equal(a1, a2) and np.array_equal(t1, t2)
    assert [e.seed for e in pooled["lqg"]] == [10_000_011, 10_000_012, 10_000_013]


def test_a_loaded_model_pickles_as_its_file():
    """The committed v1 model (a residual on a controller): the SB3 part pickles as its
    file and loads again to the same network; the controller pickles as itself."""
    policy = load_agent(DEFAULT_MODEL_V1)
    blob = pickle.dumps(policy)
    assert len(blob) < 10_000  # the file's path, not the network's weights
    again = pickle.loads(blob)
    assert again.agent is not policy.agent and again.agent.source == policy.agent.source
    obs = np.linspace(-1.0, 1.0, policy.agent.model.observation_space.shape[0],
                      dtype=np.float32)
    assert np.array_equal(policy.agent.predict(obs)[0], again.agent.predict(obs)[0])


def test_workers_flag_is_checked(capsys):
    assert main(["evaluate", "none", "--episodes", "1", "--workers", "0"]) == 2
    err = capsys.readouterr().err
    assert "--workers must be in [1," in err and len(err.strip().splitlines()) == 1


def test_tlp_evaluate_json_carries_the_scorecard_and_metadata(tmp_path, capsys):
    out, figure = tmp_path / "card.json", tmp_path / "card.png"
    assert main(["evaluate", "none", "--episodes", "2", "--seed", "10000011", "--workers",
                 "2", "--no-progress", "--env-kwargs", json.dumps(SHORT),
                 "--json", str(out), "--figure", str(figure)]) == 0
    assert f"wrote {figure}" in capsys.readouterr().out  # the scorecard as a figure
    assert figure.read_bytes()[:4] == b"\x89PNG"
    data = json.loads(out.read_text())
    meta, card, policies = data["metadata"], data["scorecard"], data["policies"]
    assert meta["env_id"] == V2 and meta["seeds"] == [10_000_011, 10_000_012]
    assert meta["commit"] and "numpy" in meta["versions"]
    assert card["baseline"] in policies and card["baseline"] != "passive"
    passive = card["policies"]["passive"]
    assert passive["all"]["mean"] == 0.0 and passive["all"]["n"] == 2
    assert passive["cost"]["limit"] == pytest.approx(3.0)  # 1 % of the 300 s episode
    assert "site" in passive  # v2: weighted back to the site climate
    for name, entry in card["policies"].items():  # the card's returns are the metrics'
        assert entry["return"]["mean"] == pytest.approx(
            np.mean([e["reward"] for e in policies[name]["episodes"]]), rel=1e-12)


def test_a_script_without_a_main_guard_gets_the_evaluations_reason(tmp_path):
    """Spawned workers import the main module: a script read from stdin has none to import,
    so the workers die; the error says what to do (not the campaigns' "runs are kept")."""
    code = ("from agents.evaluate import compare\n"
            "from agents.policy_sets import policy_set\n"
            "p = policy_set('tlp_env/StationKeeping-v2')\n"
            "compare({'passive': p['passive']}, episodes=2, seed=0, workers=2,\n"
            "        env_kwargs={'episode_seconds': 60.0})\n")
    proc = subprocess.run([sys.executable, "-"], input=code, capture_output=True, text=True,
                          cwd=tmp_path, timeout=300,
                          env={**os.environ,
                               "PYTHONPATH": str(Path(__file__).resolve().parents[1])})
    assert proc.returncode != 0
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("RuntimeError: a worker process of the evaluation died"), last
    assert "__main__" in last and "workers=1" in last
