"""Stochastic response campaigns: Monte Carlo and grids of simulations, their statistics,
figures and report, on this machine or a Dask cluster.

::

    from tlp_env import campaign
    res = campaign.run("campaigns/cd_monte_carlo.toml", "out/cd")   # all cores
    res.dataset["surge"].sel(statistic="mean")                      # xarray

Modules (a newcomer finds each idea in the file named after it):

* :mod:`.spec` — the TOML spec: parsing, validation (:class:`SpecError` names the key),
  the runs it defines; :mod:`.tables` — reading its TOML tables; :mod:`.limits` — the
  largest run and campaign accepted; :mod:`.sampling` — grids, random / Latin-hypercube
  samples, seeds.
* :mod:`.worker` — one run: sample, simulate, statistics (all backends call it).
* :mod:`.backends` — serial, local process pool, Dask.
* :mod:`.store` — the campaign directory: checks, atomic run files, resuming, the NetCDF
  result; :mod:`.lock` — one campaign at a time per directory.
* :mod:`.stats` — statistics and PSDs; :mod:`.plots` (matplotlib) and :mod:`.report`.
* :mod:`.runner` — :func:`run`, tying them together; :mod:`.cli` — ``tlp campaign``.

Attributes are imported lazily: ``import tlp_env.campaign`` costs nothing until used.
"""

from __future__ import annotations

import importlib
from typing import Any

_WHERE = {
    "CampaignResult": "runner", "run": "runner",
    "CampaignSpec": "spec", "SpecError": "spec", "SpecFileNotFoundError": "spec",
    "load_spec": "spec",
    "DaskBackend": "backends", "ProcessBackend": "backends", "SerialBackend": "backends",
    "SchedulerError": "backends", "connect_scheduler": "backends",
    "ResumeError": "store", "OutputDirError": "store", "check_output_dir": "store",
    "open_result": "store",
    "CampaignLockedError": "lock",
}
__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        value = getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
