"""The policies an evaluation compares, per environment version, and the controllers by name.

* v0 (``tlp_env/StationKeeping-v0``): ``passive`` and ``baseline``
  (:class:`~agents.baselines.ScheduledController`).
* v1 (``tlp_env/StationKeeping-v1``): ``passive``, ``baseline``, every further controller of
  :func:`agents.controllers.v1_policies` (e.g. ``damping``, ``lqg``) and ``oracle``
  (:class:`agents.oracle.PreviewOracle`: it reads the future wind and current from the
  env, so it is a bound, not deployable).

Policies follow SB3's ``predict(obs, state, episode_start, deterministic)``; the optional
attribute ``deployable`` (default True) and method ``reset(env)`` (called by
:func:`agents.evaluate.run_episode` right after every ``env.reset`` with ``env.unwrapped``)
extend it. :func:`controller` builds a deployable controller by name (the ``--residual``
of ``tlp train``).
"""

from __future__ import annotations

from typing import Any

from .baselines import PassiveController, ScheduledController
from .controllers import V1_CONTROLLERS, v1_policies
from .oracle import PreviewOracle

__all__ = ["controller", "controller_names", "is_deployable", "policy_set"]


def policy_set(v1: bool, control_dt: float = 1.0, *, oracle: bool = True) -> dict[str, Any]:
    """The reference policies of an evaluation, in the order of the tables.

    :param v1: the v1 benchmark (else v0: passive and the baseline).
    :param control_dt: control step of the env [s] (the controllers' filters).
    :param oracle: include the (non-deployable) preview oracle.
    """
    if not v1:
        return {"passive": PassiveController(),
                "baseline": ScheduledController(control_dt=control_dt)}
    out = v1_policies(control_dt)
    if oracle:
        out["oracle"] = PreviewOracle()
    return out


def controller_names() -> tuple[str, ...]:
    """Names :func:`controller` accepts: the deployable v1 controllers (``passive``,
    ``baseline`` and those of :func:`agents.controllers.v1_policies`)."""
    return tuple(V1_CONTROLLERS)


def controller(name: str, control_dt: float = 1.0) -> Any:
    """A fresh deployable controller by name (:func:`controller_names`).

    :raises ValueError: an unknown name (the message lists the names).
    """
    if name not in V1_CONTROLLERS:
        raise ValueError(f"unknown controller {name!r}; one of {list(controller_names())}")
    return V1_CONTROLLERS[name](control_dt)


def is_deployable(policy: Any) -> bool:
    """``policy.deployable`` (default True): False for those that read the future."""
    return bool(getattr(policy, "deployable", True))
