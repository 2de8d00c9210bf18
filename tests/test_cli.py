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


# ============================================================================ the package
ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
HEAVY = ("xarray", "matplotlib", "dask", "distributed", "mcap", "rerun", "stable_baselines3",
         "torch", "tlp_env.campaign.runner", "logging_tools.recorder", "agents.training")


def test_help_imports_nothing_heavy():
    code = ("import sys; from tlp_env.cli import build_parser; build_parser(); "
            f"print([m for m in {HEAVY!r} if m in sys.modules])")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT)
    assert res.stdout.strip() == "[]"


def test_nothing_imports_the_cli():
    """The command line is the top layer: no module outside tlp_env/cli imports it."""
    import re

    pattern = re.compile(r"^\s*(from\s+(tlp_env\.cli|\.+cli)\b|import\s+tlp_env\.cli)", re.M)
    offenders = []
    for package in ("tlp_env", "logging_tools", "agents"):
        for path in (ROOT / package).rglob("*.py"):
            if "cli" in path.relative_to(ROOT).parts[:2]:
                continue
            if pattern.search(path.read_text()):
                offenders.append(str(path.relative_to(ROOT)))
    assert offenders == []
    for old in ("tlp_env/cli.py", "logging_tools/cli.py", "agents/cli.py",
                "tlp_env/campaign/cli.py"):
        assert not (ROOT / old).exists(), old


def test_cli_modules_are_short():
    for path in (ROOT / "tlp_env" / "cli").glob("*.py"):
        assert len(path.read_text().splitlines()) <= 600, path.name


def test_command_table_help_is_each_parsers_help():
    """``tlp --help`` lists the commands from ``cli.COMMANDS`` without building their
    parsers: each one-line help there is the help its own builder gives."""
    def helps(parser):
        return {a.dest: a.help for a in parser._subparsers._group_actions[0]._choices_actions}

    listed = helps(cli.build_parser(commands=()))
    built = helps(cli.build_parser())
    assert list(listed) == list(built) == list(cli.COMMANDS)
    assert listed == built == {name: entry[2] for name, entry in cli.COMMANDS.items()}


def test_presets_are_named_once():
    from tlp_env import presets

    action = next(a for a in cli.build_parser()._subparsers._group_actions[0]
                  .choices["simulate"]._actions if a.dest == "preset")
    assert tuple(action.choices) == presets.NAMES


@pytest.mark.parametrize("command", list(cli.COMMANDS))
def test_every_help_shows_defaults(command, capsys):
    """Every option with a default value says it in --help."""
    import argparse

    parser = cli.build_parser()._subparsers._group_actions[0].choices[command]
    with pytest.raises(SystemExit):
        cli.main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for action in parser._actions:
        if (not action.option_strings or action.help == argparse.SUPPRESS
                or action.default is None or action.default is False
                or action.default == argparse.SUPPRESS):
            continue
        help_text = " ".join((action.help % {"default": action.default}
                              if "%(default)" in action.help else action.help).split())
        shown = f"{help_text} (default: {action.default})"
        assert ("default" in help_text and help_text in text) or shown in text, action.dest


def test_output_flags_are_out_with_old_aliases():
    parser = cli.build_parser()
    for argv, value in ((["run", "--out", "d"], "d"), (["run", "--out-dir", "d"], "d"),
                        (["recover", "in.mcap", "--out", "o"], "o"),
                        (["recover", "in.mcap", "-o", "o"], "o"),
                        (["recover", "in.mcap", "--output", "o"], "o"),
                        (["campaign", "s.toml", "--out", "o"], "o"),
                        (["train", "--out", "o"], "o")):
        assert parser.parse_args(argv).out == value
    assert str(parser.parse_args(["replay", "r.mcap", "--out", "x.rrd"]).save) == "x.rrd"


def test_one_summary_table_for_a_response_and_a_recording():
    """The table of `tlp run` (from recorded telemetry) computes the statistics of
    Response.summary (`tlp simulate`) on the same samples: identical to rounding."""
    import numpy as np

    from tlp_env import SeaState, presets, simulate
    from tlp_env.cli.summary import (
        ROWS,
        format_summary,
        recording_statistics,
        response_statistics,
    )

    res = simulate(presets.quarter_issc(), SeaState(hs=9.0, current_tidal=1.0, seed=2), 150.0)
    columns = ("time", "surge", "setdown", "pitch", "tension_top", "tension_bottom",
               "tension_min")

    from types import SimpleNamespace

    # the part of logging_tools.Recording the table reads
    rec = SimpleNamespace(telemetry={c: getattr(res, c) for c in columns})
    from_response = response_statistics(res)
    from_recording = recording_statistics(rec, res.ramp_duration)
    for key in from_response:
        if key in ("min_tension", "slack_events"):  # the core tracks these at every step
            continue
        np.testing.assert_allclose(from_recording[key], from_response[key], rtol=1e-12)
    assert from_recording["min_tension"] >= from_response["min_tension"]  # samples only
    text = format_summary(from_response, ramp=res.ramp_duration, duration=150.0)
    labels = [label for key, label, _, _ in ROWS if key in from_response]
    assert [line.split("  ")[0].strip() for line in text.splitlines()[2:-1]] == labels
    assert "statistics after the 60 s wave ramp" in text

