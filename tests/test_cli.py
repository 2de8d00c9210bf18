"""The ``tlp`` command line: ``tlp simulate`` prints a summary and writes NetCDF."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tlp_env import cli


def test_simulate_prints_summary_table(capsys, tmp_path):
    out = tmp_path / "run.nc"
    code = cli.main(["simulate", "--hs", "9", "--current", "1.0", "--duration", "120",
                     "--seed", "3", "--out", str(out)])
    assert code == 0
    text = capsys.readouterr().out
    for row in ("surge mean", "surge std", "surge max", "set-down mean", "top tension min",
                "bottom tension max", "pitch std", "slack episodes"):
        assert row in text
    assert out.exists() and out.stat().st_size > 1000
    xr = pytest.importorskip("xarray")
    ds = xr.open_dataset(out)
    assert ds["surge"].attrs["units"] == "m" and "config" in ds.attrs
    ds.close()


def test_simulate_json_and_overrides(capsys):
    import json

    code = cli.main(["simulate", "--preset", "tall_tlp", "--set", "hydro.cd=1.5",
                     "--current", "-1", "--duration", "100", "--json", "--loads", "5"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["summary"]["surge_mean"] < 0.0 and data["status"] == "ok"


def test_bad_input_is_a_clear_error(capsys):
    assert cli.main(["simulate", "--hs", "-1", "--duration", "10"]) == 2
    assert "SeaState.hs" in capsys.readouterr().err
    assert cli.main(["simulate", "--set", "hydro.cdd=1", "--duration", "10"]) == 2
    assert "hydro.cdd" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["simulate", "--preset", "nonexistent"])


def test_module_help_runs():
    res = subprocess.run([sys.executable, "-m", "tlp_env.cli", "simulate", "--help"],
                         capture_output=True, text=True, check=True)
    assert "significant wave height [m]" in res.stdout
