"""Models are code: digests of model files are checked before anything is unpickled
(agents/trust.py, agents.evaluate.load_agent)."""

from __future__ import annotations

import base64
import json
import pathlib
import pickle
import shutil
import warnings
import zipfile

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("stable_baselines3")

import tlp_env  # noqa: E402, F401 - registers the ids
from agents import evaluate, trust  # noqa: E402

MODELS = evaluate.DEFAULT_MODEL.parent
PKL = "station_keeping_td3_vecnormalize.pkl"


class _Touch:
    """Unpickling this creates ``marker`` (a harmless stand-in for arbitrary code)."""

    def __init__(self, marker: pathlib.Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (pathlib.Path.touch, (pathlib.Path(self.marker),))


def _crafted_zip(path: pathlib.Path, marker: pathlib.Path) -> None:
    """A stable-baselines3-shaped zip whose ``data`` holds a ``:serialized:`` entry (as SB3
    writes for spaces and schedules) that creates ``marker`` when SB3 deserialises it."""
    payload = base64.b64encode(pickle.dumps(_Touch(marker))).decode()
    data = {"policy_class": {":type:": "<class 'abc.ABCMeta'>",
                             "__module__": "stable_baselines3.td3.policies"},
            "observation_space": {":type:": "<class 'gymnasium.spaces.box.Box'>",
                                  ":serialized:": payload}}
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("data", json.dumps(data))


def _crafted_run(tmp_path: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path, pathlib.Path]:
    run = tmp_path / "run"
    run.mkdir()
    zip_marker, pkl_marker = tmp_path / "zip-ran", tmp_path / "pkl-ran"
    _crafted_zip(run / "model.zip", zip_marker)
    (run / "vecnormalize.pkl").write_bytes(pickle.dumps(_Touch(pkl_marker)))
    return run, zip_marker, pkl_marker


def _write_run_json(run: pathlib.Path, digests: dict[str, str]) -> None:
    (run / "run.json").write_text(json.dumps({"algo": "td3", "digests": digests}))


def test_crafted_zip_with_a_wrong_digest_is_refused_before_unpickling(tmp_path):
    run, zip_marker, pkl_marker = _crafted_run(tmp_path)
    _write_run_json(run, {"model.zip": trust.sha256_bytes(b"the model that was trained"),
                          "vecnormalize.pkl": trust.sha256_file(run / "vecnormalize.pkl")})
    with pytest.raises(ValueError, match=r"model\.zip: SHA-256 .* does not match") as err:
        evaluate.load_agent(run)
    assert isinstance(err.value, trust.ModelDigestError)
    assert "\n" not in str(err.value)
    assert not zip_marker.exists() and not pkl_marker.exists()  # nothing was unpickled
    # control: the crafted files do run code when SB3 or pickle loads them
    from stable_baselines3.common.save_util import load_from_zip_file

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # SB3 warns that the object is not a space
        load_from_zip_file(run / "model.zip")
    assert zip_marker.exists()
    pickle.loads((run / "vecnormalize.pkl").read_bytes())
    assert pkl_marker.exists()


def test_a_wrong_normalisation_digest_is_refused_before_the_model_loads(tmp_path):
    run, zip_marker, pkl_marker = _crafted_run(tmp_path)
    _write_run_json(run, {"model.zip": trust.sha256_file(run / "model.zip"),
                          "vecnormalize.pkl": "0" * 64})
    with pytest.raises(ValueError, match=r"vecnormalize\.pkl: SHA-256"):
        evaluate.load_agent(run / "model.zip")
    assert not zip_marker.exists() and not pkl_marker.exists()


def test_committed_model_digests_are_recorded_and_checked(tmp_path, monkeypatch):
    side = json.loads(evaluate.DEFAULT_MODEL.with_suffix(".json").read_text())
    assert side["digests"] == {evaluate.DEFAULT_MODEL.name:
                               trust.sha256_file(evaluate.DEFAULT_MODEL),
                               PKL: trust.sha256_file(MODELS / PKL)}
    # a copy whose sidecar records another digest is refused
    for name in (evaluate.DEFAULT_MODEL.name, PKL):
        shutil.copy(MODELS / name, tmp_path / name)
    side["digests"][PKL] = "f" * 64
    (tmp_path / "station_keeping_td3.json").write_text(json.dumps(side))
    with pytest.raises(ValueError, match=PKL):
        evaluate.load_agent(tmp_path / evaluate.DEFAULT_MODEL.name)
    # the committed model without a recorded digest is refused, not just warned about
    (tmp_path / "station_keeping_td3.json").unlink()
    monkeypatch.setattr(evaluate, "DEFAULT_MODEL", tmp_path / evaluate.DEFAULT_MODEL.name)
    with pytest.raises(ValueError, match="no SHA-256 digest recorded"):
        evaluate.load_agent(evaluate.DEFAULT_MODEL)


def test_a_model_of_unknown_origin_loads_with_one_warning(tmp_path):
    for name in (evaluate.DEFAULT_MODEL.name, PKL):
        shutil.copy(MODELS / name, tmp_path / name)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        agent = evaluate.load_agent(tmp_path / evaluate.DEFAULT_MODEL.name)
    untrusted = [w for w in caught if issubclass(w.category, trust.UntrustedModelWarning)]
    assert len(untrusted) == 1, [str(w.message) for w in caught]
    message = str(untrusted[0].message)
    assert "\n" not in message and "code" in message and PKL in message
    # it is the committed model: the same actions
    committed = evaluate.load_agent(evaluate.DEFAULT_MODEL)
    env = gym.make("tlp_env/StationKeeping-v0", episode_seconds=10.0)
    obs, _ = env.reset(seed=10_000_000)
    np.testing.assert_array_equal(agent.predict(obs)[0], committed.predict(obs)[0])


def test_trust_note_says_models_are_code():
    assert trust.TRUST_NOTE.startswith("Models are code")
    assert "\n" not in trust.TRUST_NOTE


def test_one_load_reads_each_record_file_once(monkeypatch):
    """load_agent reads the model's record files once (its record and the digests of the
    zip and the .pkl come from the same read), and still checks both digests."""
    reads: list[pathlib.Path] = []
    read = trust._read_record
    monkeypatch.setattr(trust, "_read_record", lambda p: reads.append(p) or read(p))
    checked: list[pathlib.Path] = []
    digest = trust.sha256_bytes
    monkeypatch.setattr(trust, "sha256_bytes", lambda d: checked.append(len(d)) or digest(d))
    evaluate.load_agent(evaluate.DEFAULT_MODEL)
    assert sorted(reads) == sorted(set(reads)) == sorted(trust.record_files(
        evaluate.DEFAULT_MODEL))
    assert len(checked) == 2  # the zip and its normalisation
