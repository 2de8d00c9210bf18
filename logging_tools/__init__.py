"""Telemetry of tlp-env: every environment step to MCAP, read back as numpy arrays,
salvaged after a crash, replayed in rerun, re-simulated bit for bit.

::

    import gymnasium as gym
    import tlp_env
    from logging_tools import McapRecorder, read_recording

    env = McapRecorder(gym.make("tlp_env/Passive-v0"), "recordings/")
    env.reset(seed=1)
    ...
    rec = read_recording(env.paths[0])
    rec.telemetry["surge"], rec.metadata["sea_state"]

The modules and their layers: ``docs/telemetry.md``, "Modules". Recordings are data:
nothing read from one is imported or called ("Trust"). Needs the ``telemetry`` extra:
``pip install 'tlp-env[telemetry]'``.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_WHERE = {
    "McapRecorder": "recorder",
    "make_recording_vec_env": "recorder",
    "record_episode": "recorder",
    "CorruptRecordingError": "mcap_format",
    "NotMcapError": "mcap_format",
    "Recording": "reader",
    "RecordingError": "mcap_format",
    "TruncatedRecordingError": "mcap_format",
    "read_recording": "reader",
    "RecoveryReport": "salvage",
    "recover": "salvage",
    "ResimulationReport": "resimulation",
    "resimulate": "resimulation",
    "to_rerun": "replay",
}
__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    """Import on first use, so that reading a file does not import gymnasium or rerun."""
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'logging_tools' has no attribute {name!r}")
    try:
        value = getattr(import_module(f".{module}", __name__), name)
    except ImportError as exc:
        if exc.name and exc.name.split(".")[0] in ("mcap", "google", "foxglove_schemas_protobuf",
                                                    "mcap_protobuf", "rerun", "gymnasium"):
            raise ImportError(f"logging_tools.{name} needs the telemetry extra ({exc.name} is "
                              "missing): pip install 'tlp-env[telemetry]'") from exc
        raise
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
