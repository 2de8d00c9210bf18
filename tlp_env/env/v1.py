"""The defaults of the v1 benchmark (``tlp_env/StationKeeping-v1``, ``tlp_env/Passive-v1``).

v1 is :class:`~tlp_env.env.TLPEnv` with other defaults (docs/env.md, "v1"):

* the platform :func:`v1_platform`: the quarter-ISSC TLP with topsides
  (:func:`tlp_env.params.presets.station_keeping_platform`) and second-order wave drift;
* episodes from the site climate :class:`tlp_env.sea.climate.SiteClimate` (winter storms,
  Loop Current eddies with onsets and decays, NPD gusts);
* one hour per episode (:data:`V1_EPISODE_SECONDS`: 31 periods of the 117 s surge mode) at
  the 1 s control step;
* ``task="v1"``: the anemometer in the observation, a reward and cost of peak offset, time
  outside the watch circle and tension excursions.

Every default can be overridden by a keyword argument of ``gymnasium.make``.
"""

from __future__ import annotations

from typing import Any

from ..params import presets
from ..params.config import TLPConfig
from ..sea.climate import SiteClimate
from .ids import V1_EPISODE_SECONDS

__all__ = ["V1_EPISODE_SECONDS", "v1_kwargs", "v1_platform"]


def v1_platform() -> TLPConfig:
    """The v1 platform: :func:`~tlp_env.params.presets.station_keeping_platform` with
    ``hydro.wave_drift = True``."""
    return presets.station_keeping_platform().replace(**{"hydro.wave_drift": True})


def v1_kwargs(**kwargs: Any) -> dict[str, Any]:
    """The keyword arguments of a v1 :class:`~tlp_env.env.TLPEnv`: the v1 defaults, then
    ``kwargs`` (which win)."""
    out: dict[str, Any] = {"task": "v1", "episode_seconds": V1_EPISODE_SECONDS}
    out.update(kwargs)
    if out.get("config") is None:
        out["config"] = v1_platform()
    if out.get("sea_distribution") is None:
        out["sea_distribution"] = SiteClimate()
    return out
