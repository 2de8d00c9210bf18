"""Quiet by default: no deprecation warning for the ids the project keeps, no third-party
log lines from gymnasium's checker on a headless machine."""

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


def test_making_a_v0_id_warns_nothing():
    """gymnasium says an id is "out of date" when a later version is registered; v0 and v1
    are two kept tasks, so tlp_env silences that for its own ids (and only those)."""
    err = _stderr_of("""
        import warnings
        warnings.simplefilter("always")
        import gymnasium as gym
        import tlp_env
        for env_id in ("tlp_env/StationKeeping-v0", "tlp_env/Passive-v0"):
            gym.make(env_id).close()
    """)
    assert "out of date" not in err, err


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
