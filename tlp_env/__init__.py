"""tlp-env: a simulator of single-tendon tension leg platforms (Adrezin & Benaroya, 1999).

Public physics API::

    from tlp_env import presets, SeaState, simulate, static_equilibrium
    cfg = presets.quarter_issc()
    sea = SeaState(hs=15.0, current_tidal=1.0, seed=1)
    res = simulate(cfg, sea, 1200.0)

The public names load their module at first use (PEP 562 ``__getattr__``): ``import
tlp_env`` itself imports neither numpy's dependants (scipy, numba) nor gymnasium, so the
``tlp`` command starts fast. With gymnasium installed, the ids ``tlp_env/*`` are registered
as soon as gymnasium is imported, before or after this package
(:func:`tlp_env.env.registration.register_when_gymnasium_loads`). The folders are the
layers of the code (README, Architecture; ``tests/test_architecture.py`` checks them).
"""

from __future__ import annotations

import importlib
from typing import Any

from .base.version import __version__
from .env.registration import register_when_gymnasium_loads as _register

#: public name -> (module, name in it; None: the module itself)
_LAZY: dict[str, tuple[str, str | None]] = {
    "EquilibriumError": (".physics.statics", "EquilibriumError"),
    "HullParams": (".params.groups", "HullParams"),
    "HydroParams": (".params.groups", "HydroParams"),
    "Modes": (".model.linear", "Modes"),
    "NumericsParams": (".params.groups", "NumericsParams"),
    "Response": (".model.simulate", "Response"),
    "SeaState": (".sea", "SeaState"),
    "SiteParams": (".params.groups", "SiteParams"),
    "StaticResult": (".model.simulate", "StaticResult"),
    "TLPConfig": (".params.config", "TLPConfig"),
    "TendonParams": (".params.groups", "TendonParams"),
    "TendonSlackWarning": (".model.simulate", "TendonSlackWarning"),
    "linear_modes": (".model.linear", "linear_modes"),
    "presets": (".params.presets", None),
    "simulate": (".model.simulate", "simulate"),
    "static_equilibrium": (".model.simulate", "static_equilibrium"),
}

__all__ = ["__version__", *sorted(_LAZY)]


def __getattr__(name: str) -> Any:
    if name == "TLPEnv":  # the Gymnasium environment: the "env" extra
        try:
            value = importlib.import_module(".env.core", __name__).TLPEnv
        except ModuleNotFoundError as exc:  # hasattr(tlp_env, "TLPEnv") is then False
            raise AttributeError(f"tlp_env.TLPEnv needs gymnasium ({exc}): "
                                 "pip install 'tlp-env[env]'") from exc
    elif name in _LAZY:
        module_name, attr = _LAZY[name]
        module = importlib.import_module(module_name, __name__)
        value = module if attr is None else getattr(module, attr)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY) | {"TLPEnv"})


_register()
