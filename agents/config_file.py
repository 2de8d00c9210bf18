"""Reading a training config file (``.toml`` or ``.json``), bounded before it is parsed.

A file is read only if it is at most :data:`MAX_CONFIG_BYTES`, UTF-8, and nests at most
:data:`tlp_env.base.validation.MAX_NESTING` levels (a 100,000-deep JSON array or a 5000-deep
TOML table ended in ``RecursionError`` tracebacks). Its values are checked by
:class:`agents.config.TrainConfig`.

This module imports only the standard library and :mod:`tlp_env.base.validation`.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Any

from tlp_env.base.validation import MAX_NESTING, ValidationError, check_nesting

__all__ = ["MAX_CONFIG_BYTES", "read_config_file"]

#: Largest training config file read [bytes]: 1 MiB (the committed ones are under 2 kB).
MAX_CONFIG_BYTES = 1024 * 1024


def read_config_file(path: str | Path) -> dict[str, Any]:
    """The raw table of a ``.toml`` or ``.json`` training config file (not validated)."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"config file {str(p)!r} does not exist")
    if p.suffix.lower() not in (".toml", ".json"):
        raise ValueError(f"config file must end in .toml or .json, got {str(p)!r}")
    size = p.stat().st_size
    if size > MAX_CONFIG_BYTES:
        raise ValueError(f"{p}: {size} bytes; a training config has at most "
                         f"{MAX_CONFIG_BYTES}")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    deep = f"{p}: tables or arrays nest more than {MAX_NESTING} levels deep; no config does"
    try:
        if p.suffix.lower() == ".toml":
            data = tomllib.loads(text)
        else:
            data = json.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{p}: invalid TOML: {exc}") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{p}: invalid JSON: {exc}") from None
    except RecursionError:
        raise ValueError(deep) from None
    if not isinstance(data, dict):
        raise ValueError(f"{p}: a training config must be a table/object")
    try:
        check_nesting(str(p), data)
    except ValidationError:
        raise ValueError(deep) from None
    return data
