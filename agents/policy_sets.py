"""The policies an evaluation compares, per environment version, and the controllers by name.

* v0 (``tlp_env/StationKeeping-v0``): ``passive`` and ``baseline``
  (:class:`~agents.baselines.ScheduledController`).
* v1 (``tlp_env/StationKeeping-v1``): ``passive``, ``baseline``, every further controller of
  :func:`agents.controllers.v1_policies` (e.g. ``damping``, ``lqg``) and ``oracle``
  (:class:`agents.oracle.PreviewOracle`: it reads the future wind and current from the
  env, so it is a bound, not deployable).
* v2 (``tlp_env/StationKeeping-v2``, the default): ``passive``, ``baseline``, ``damping``
  and ``lqg`` of :data:`agents.controllers.V2_CONTROLLERS` on v2's observation, with their
  committed tuned parameters (:mod:`agents.tuning_v2`), and ``static``
  (:class:`agents.static_oracle.StaticOracle`: the best constant stroke of each episode in
  hindsight, not deployable; the scorecard's dynamic headroom is measured from it). The
  preview oracle's model and reward are v1's: it is not in the v2 set.

Policies follow SB3's ``predict(obs, state, episode_start, deterministic)``; the optional
attribute ``deployable`` (default True) and method ``reset(env)`` (called by
:func:`agents.evaluate.run_episode` right after every ``env.reset`` with ``env.unwrapped``)
extend it. :func:`controller` builds a deployable controller by name (the ``--residual``
of ``tlp train``).
"""

from __future__ import annotations

from typing import Any

from .baselines import PassiveController, ScheduledController
from .controllers import CONTROLLERS, V1_CONTROLLERS, policies
from .env_ids import version_of
from .oracle import PreviewOracle
from .static_oracle import StaticOracle

__all__ = ["controller", "controller_names", "is_deployable", "policy_set"]


def _version(env: bool | str) -> str:
    """``"v0"``, ``"v1"`` or ``"v2"`` of an env id, a version or the legacy bool (v1)."""
    if isinstance(env, bool):
        return "v1" if env else "v0"
    return env if env in ("v0", "v1", "v2") else version_of(env)


def policy_set(env: bool | str, control_dt: float = 1.0, *, oracle: bool = True
               ) -> dict[str, Any]:
    """The reference policies of an evaluation, in the order of the tables.

    :param env: the env id (``tlp_env/StationKeeping-vN``) or its version ``"vN"`` (a bool:
        True for v1, False for v0, as before v2).
    :param control_dt: control step of the env [s] (the controllers' filters).
    :param oracle: include the (non-deployable) hindsight reference: the preview oracle on
        v1, the static oracle on v2.
    """
    version = _version(env)
    if version == "v0":
        return {"passive": PassiveController(),
                "baseline": ScheduledController(control_dt=control_dt)}
    out = policies(version, control_dt)
    if oracle and version == "v1":
        out["oracle"] = PreviewOracle()
    if oracle and version == "v2":
        out["static"] = StaticOracle()
    return out


def controller_names() -> tuple[str, ...]:
    """Names :func:`controller` accepts: the deployable controllers (``passive``,
    ``baseline`` and those of :data:`agents.controllers.V1_CONTROLLERS`)."""
    return tuple(V1_CONTROLLERS)


def controller(name: str, control_dt: float = 1.0, env: bool | str = "v1") -> Any:
    """A fresh deployable controller by name (:func:`controller_names`) for the env id or
    version ``env`` (default v1; v0 has ``passive`` and ``baseline`` only).

    :raises ValueError: an unknown name (the message lists the names).
    """
    version = _version(env)
    if version == "v0":
        table = policy_set("v0", control_dt)
        if name in table:
            return table[name]
        raise ValueError(f"unknown controller {name!r} for v0; one of {list(table)}")
    if name not in CONTROLLERS[version]:
        raise ValueError(f"unknown controller {name!r}; one of {list(controller_names())}")
    return CONTROLLERS[version][name](control_dt)


def is_deployable(policy: Any) -> bool:
    """``policy.deployable`` (default True): False for those that read the future."""
    return bool(getattr(policy, "deployable", True))
