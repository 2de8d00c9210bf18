"""Quiet where it should be: no deprecation warning for the default v2 ids, gymnasium's
"out of date" warning for the legacy v0/v1 ids (the right signal, not silenced by the
library), no third-party log lines from gymnasium's checker on a headless machine."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

pytest.importorskip("gymnasium")


def _stderr_of(code: str) -> str:
    res = subprocess.run([sys.executable, "-W", "default", "-c", textwrap.dedent(code)],
                         capture_output=True, text=True, timeout=600,
                         env={k: v for k, v in os.environ.items()
                              if k not in ("DISPLAY", "WAYLAND_DISPLAY")})  # headless
    assert res.returncode == 0, res.stderr
    return res.stderr


def test_v2_warns_nothing_and_the_legacy_ids_are_out_of_date():
    """gymnasium says an id is "out of date" when a later version is registered: with v2 the
    default, that is the right signal for v0 and v1, and importing tlp_env no longer hides
    it; making the v2 ids warns nothing."""
    err = _stderr_of("""
        import sys
        import warnings
        warnings.simplefilter("always")
        import gymnasium as gym
        import tlp_env
        for env_id in ("tlp_env/StationKeeping-v2", "tlp_env/Passive-v2"):
            gym.make(env_id).close()
        print("---", file=sys.stderr, flush=True)
        for env_id in ("tlp_env/StationKeeping-v0", "tlp_env/Passive-v1"):
            gym.make(env_id).close()
    """)
    v2, legacy = err.split("---\n")
    assert "out of date" not in v2 and "Warning" not in v2, v2
    for env_id in ("tlp_env/StationKeeping-v0", "tlp_env/Passive-v1"):
        assert f"The environment {env_id} is out of date" in legacy, legacy


def test_check_env_on_a_headless_machine_prints_no_viewer_log():
    """gymnasium's checker makes a render_mode='human' env; headless, its frames go to
    memory and are discarded quietly on close (rerun logged 'Dropping data in MemorySink')."""
    err = _stderr_of("""
        import gymnasium as gym
        import tlp_env
        from gymnasium.utils.env_checker import check_env
        check_env(gym.make("tlp_env/StationKeeping-v0").unwrapped)
    """)
    assert "MemorySink" not in err and "re_sdk" not in err, err


def test_plain_tlp_run_does_not_warn_about_its_own_default(tmp_path):
    """Plain `tlp run` records the paper's passive platform, `tlp_env/Passive-v0`, by its
    own choice: gymnasium's "out of date" warning, which the user could not avoid, is not
    shown; the same id asked for with --env keeps it."""
    pytest.importorskip("mcap")
    run = [sys.executable, "-m", "tlp_env.cli", "run", "--duration", "2", "--no-rrd",
           "--force", "--out", str(tmp_path)]
    for extra, shown in (([], False), (["--env", "tlp_env/Passive-v0"], True)):
        res = subprocess.run(run + extra, capture_output=True, text=True, timeout=600)
        assert res.returncode == 0, res.stderr
        assert ("tlp_env/Passive-v0 is out of date" in res.stderr) is shown, res.stderr
