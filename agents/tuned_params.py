"""The committed tuned parameters of the v2 controllers (``agents/tuned/v2_<name>.json``).

:func:`agents.tuning_v2.tune` writes one record per controller (``baseline``, ``damping``,
``lqg``: its parameters, search space, budget, sampler seed, training and validation scores,
commit and versions); :func:`tuned_parameters` reads its ``parameters``, the keyword
arguments the v2 controllers of :mod:`agents.controllers` and :mod:`agents.lqg` use by
default (``docs/agents.md``, "v2 references").

This module imports only the standard library.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import Any

__all__ = ["TUNED_DIR", "TUNED_NAMES", "tuned_parameters", "tuned_path", "tuned_record"]

TUNED_DIR = Path(__file__).resolve().parent / "tuned"
"""Folder of the committed tuning records."""
TUNED_NAMES = ("baseline", "damping", "lqg")
"""The v2 controllers that have a tuning record."""


def tuned_path(controller: str) -> Path:
    """Path of the committed record of ``controller`` (one of :data:`TUNED_NAMES`)."""
    if controller not in TUNED_NAMES:
        raise ValueError(f"controller must be one of {list(TUNED_NAMES)}, got {controller!r}")
    return TUNED_DIR / f"v2_{controller}.json"


@functools.cache
def _load(controller: str) -> str:
    path = tuned_path(controller)
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise RuntimeError(f"the tuning record {path} of the v2 {controller!r} controller is "
                           f"missing ({exc.strerror}); re-run: python -m agents.tuning_v2 "
                           f"--controller {controller}") from exc


def tuned_record(controller: str) -> dict[str, Any]:
    """The whole committed tuning record of ``controller`` (a fresh dict)."""
    return json.loads(_load(controller))


def tuned_parameters(controller: str) -> dict[str, float]:
    """The tuned keyword arguments of ``controller`` (SI units as in its gains' docstring):
    ``baseline``: :class:`agents.baselines.ScheduledGains` fields; ``damping``:
    :class:`agents.controllers.DampingGains` fields; ``lqg``: ``force_noise`` [N],
    ``q_y`` [-], ``r_u`` [1/m^2], ``offset_margin`` [-] of
    :class:`agents.lqg.LQGController`."""
    return {k: float(v) for k, v in tuned_record(controller)["parameters"].items()}
