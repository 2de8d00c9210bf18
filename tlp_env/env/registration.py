"""Registers the Gymnasium ids of :class:`tlp_env.env.TLPEnv` (run by ``import tlp_env``).

* ``"tlp_env/StationKeeping-v0"``: the tensioner acts.
* ``"tlp_env/Passive-v0"``: the passive platform (``actuation=False``).
* ``"tlp_env/StationKeeping-v1"``, ``"tlp_env/Passive-v1"``: the v1 benchmark
  (:mod:`tlp_env.env.v1`: site climate with storms and eddies, gusts, drift, 1 h episodes).
* ``"tlp_env/StationKeeping-v2"``, ``"tlp_env/Passive-v2"``: v2 (:mod:`tlp_env.env.v2`).

Every id is registered with its default horizon as ``max_episode_steps``
(:data:`tlp_env.env.ids.REGISTERED_STEPS`: 600, 3600, 3600 steps), so tools that read the
registry see it; the entry points (:mod:`tlp_env.env.entry`) add a ``TimeLimit`` of
``round(episode_seconds / control_dt)`` steps when the keyword arguments change it.

v2 is the default of every command; v0 and v1 stay registered (their published results
reproduce) as legacy ids, and gymnasium's ``make`` warns that they are "out of date" (a
``DeprecationWarning``, shown where Python shows those): the right signal, not silenced here.

This module imports only :mod:`.ids` and, when it registers, gymnasium: the entry points are
strings, so the environment and the physics load at the first ``gymnasium.make``.
:func:`register_when_gymnasium_loads` (what ``import tlp_env`` calls) registers at once if
gymnasium is already imported, and otherwise right after it is, so ``import tlp_env``
itself imports neither.
"""

from __future__ import annotations

import importlib.abc
import importlib.util
import sys
from types import ModuleType

from .ids import REGISTERED_STEPS, VERSIONS

__all__ = ["register_envs", "register_when_gymnasium_loads"]

#: The entry point of each version.
_ENTRY_POINTS = {"v0": "tlp_env.env:make_time_limited", "v1": "tlp_env.env:make_v1",
                 "v2": "tlp_env.env:make_v2"}


def register_envs() -> None:
    """Register the six ids (idempotent; imports gymnasium)."""
    from gymnasium.envs.registration import register, registry

    for env_id, (version, actuation) in VERSIONS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=_ENTRY_POINTS[version],
                     kwargs={"actuation": actuation}, max_episode_steps=REGISTERED_STEPS[env_id])


class _AfterGymnasiumImport(importlib.abc.MetaPathFinder):
    """Finds nothing itself: asked for gymnasium, it returns the spec the other finders give,
    with gymnasium's loader wrapped so that :func:`register_envs` runs once gymnasium's
    ``__init__`` has run. It stays in ``sys.meta_path`` until then: a look-up that imports
    nothing (``importlib.util.find_spec("gymnasium")``, as ``tlp``'s check of the extras
    does) must not use it up."""

    def find_spec(self, fullname: str, path: object = None, target: object = None):
        if fullname != "gymnasium":
            return None
        for finder in sys.meta_path:
            if finder is self or not hasattr(finder, "find_spec"):
                continue
            spec = finder.find_spec(fullname, path, target)
            if spec is not None:
                break
        else:
            return None
        if spec.loader is not None and not isinstance(spec.loader, _RegisteringLoader):
            spec.loader = _RegisteringLoader(spec.loader, self)
        return spec


class _RegisteringLoader(importlib.abc.Loader):
    """gymnasium's own loader, which registers the ids after executing the module."""

    def __init__(self, loader: importlib.abc.Loader, finder: _AfterGymnasiumImport) -> None:
        self._loader = loader
        self._finder = finder

    def __getattr__(self, name: str):  # get_resource_reader, get_data, ...: gymnasium's
        return getattr(self._loader, name)

    def create_module(self, spec):  # type: ignore[no-untyped-def]
        return self._loader.create_module(spec)

    def exec_module(self, module: ModuleType) -> None:
        self._loader.exec_module(module)  # type: ignore[attr-defined]
        if self._finder in sys.meta_path:
            sys.meta_path.remove(self._finder)
        register_envs()


def register_when_gymnasium_loads() -> None:
    """Register the ids now if gymnasium is imported, else right after its import (nothing
    if gymnasium is not installed or blocked, ``sys.modules["gymnasium"] = None``)."""
    if sys.modules.get("gymnasium") is not None:
        register_envs()
    elif "gymnasium" not in sys.modules and \
            not any(isinstance(f, _AfterGymnasiumImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _AfterGymnasiumImport())
