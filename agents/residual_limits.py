"""The limits of a residual agent's filter and decision interval (``TrainConfig.residual_filter``,
``TrainConfig.residual_hold``; :mod:`agents.residual`). :mod:`agents.config` re-exports them;
they live apart to keep that module under the 500-line bound of
``tests/test_architecture.py``."""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError as PydanticError

from .config_schema import kwargs_model, real
from .constants import RESIDUAL_FILTER_MAX, RESIDUAL_HOLD_MAX

__all__ = ["RESIDUAL_FILTER_MAX", "RESIDUAL_HOLD_MAX", "hold_steps", "residual_filter_error"]



def hold_steps(hold: float, control_dt: float) -> int:
    """The decision interval ``hold`` [s] in control steps of ``control_dt`` [s] (1 for 0).

    :raises ValueError: ``hold`` is not a whole number of control steps.
    """
    if hold == 0.0:
        return 1
    n = round(hold / control_dt)
    if n < 1 or abs(n * control_dt - hold) > 1e-9 * max(hold, 1.0):
        raise ValueError(f"TrainConfig.residual_hold must be a whole number of control steps "
                         f"({control_dt:g} s), got {hold!r} s")
    return int(n)


def residual_filter_error(tau: Any) -> str | None:
    """Why ``tau`` is not a residual filter time constant (None: it is one): a real number
    of seconds in ``[0, RESIDUAL_FILTER_MAX]``."""
    try:
        _FILTER.model_validate({"tau": tau})
    except PydanticError:
        return f"must be in [0, {RESIDUAL_FILTER_MAX:g}] s, got {tau!r}"
    return None


_FILTER = kwargs_model("ResidualFilter", {"tau": real(ge=0.0, le=RESIDUAL_FILTER_MAX)})
