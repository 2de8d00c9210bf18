"""The policies an evaluation compares, per environment version, and the controllers by name.

* v0 (``tlp_env/StationKeeping-v0``): ``passive`` and ``baseline``
  (:class:`~agents.baselines.ScheduledController`).
* v1 (``tlp_env/StationKeeping-v1``): ``passive``, ``baseline``, every further controller of
  :func:`agents.controllers.v1_policies` (e.g. ``damping``, ``lqg``) and ``oracle``
  (:class:`agents.oracle.PreviewOracle`: it reads the future wind and current from the
  env, so it is a bound, not deployable). Without those modules: passive and the
  scheduled baseline only.

Policies follow SB3's ``predict(obs, state, episode_start, deterministic)``; the optional
attribute ``deployable`` (default True) and method ``reset(env)`` (called by
:func:`agents.evaluate.run_episode` right after every ``env.reset`` with ``env.unwrapped``)
extend it. :func:`controller` builds a deployable controller by name (the ``--residual``
of ``tlp train``).
"""

from __future__ import annotations

import inspect
from importlib import import_module
from typing import Any

from .baselines import PassiveController, ScheduledController

__all__ = ["controller", "controller_names", "is_deployable", "policy_set"]


def _v1_controllers(control_dt: float) -> dict[str, Any]:
    """:func:`agents.controllers.v1_policies` if that module exists, else passive and the
    scheduled baseline."""
    try:
        module = import_module(f"{__package__}.controllers")
    except ModuleNotFoundError as exc:
        if exc.name != f"{__package__}.controllers":
            raise
        module = None
    factory = getattr(module, "v1_policies", None)
    if factory is None:
        return {"passive": PassiveController(),
                "baseline": ScheduledController(control_dt=control_dt)}
    found = dict(factory(control_dt=control_dt))
    out = {"passive": found.pop("passive", PassiveController()),
           "baseline": found.pop("baseline", ScheduledController(control_dt=control_dt))}
    out.update(found)
    return out


def _oracle(control_dt: float) -> Any | None:
    """A :class:`agents.oracle.PreviewOracle` if that module exists, else None."""
    try:
        module = import_module(f"{__package__}.oracle")
    except ModuleNotFoundError as exc:
        if exc.name != f"{__package__}.oracle":
            raise
        return None
    cls = module.PreviewOracle
    params = inspect.signature(cls).parameters
    return cls(control_dt=control_dt) if "control_dt" in params else cls()


def policy_set(v1: bool, control_dt: float = 1.0, *, oracle: bool = True) -> dict[str, Any]:
    """The reference policies of an evaluation, in the order of the tables.

    :param v1: the v1 benchmark (else v0: passive and the baseline).
    :param control_dt: control step of the env [s] (the controllers' filters).
    :param oracle: include the (non-deployable) preview oracle, if it exists.
    """
    if not v1:
        return {"passive": PassiveController(),
                "baseline": ScheduledController(control_dt=control_dt)}
    out = _v1_controllers(control_dt)
    if oracle:
        bound = _oracle(control_dt)
        if bound is not None:
            out["oracle"] = bound
    return out


def controller_names() -> tuple[str, ...]:
    """Names :func:`controller` accepts: the deployable v1 controllers (``passive``,
    ``baseline`` and those of :func:`agents.controllers.v1_policies`)."""
    return tuple(name for name, p in _v1_controllers(1.0).items() if is_deployable(p))


def controller(name: str, control_dt: float = 1.0) -> Any:
    """A fresh deployable controller by name (:func:`controller_names`).

    :raises ValueError: an unknown name (the message lists the names).
    """
    found = _v1_controllers(control_dt)
    if name not in found or not is_deployable(found[name]):
        raise ValueError(f"unknown controller {name!r}; one of {list(controller_names())}")
    return found[name]


def is_deployable(policy: Any) -> bool:
    """``policy.deployable`` (default True): False for those that read the future."""
    return bool(getattr(policy, "deployable", True))
