"""What the figures of :mod:`agents.plots` and :mod:`agents.scorecard_figure` share:
matplotlib with the Agg backend (imported when called), the one way they write a PNG
(:func:`tlp_env.base.files.atomic_path`) and read their JSON inputs."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from tlp_env.base.files import atomic_path

__all__ = ["pyplot", "read_json", "save_png"]


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend (no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(plt: Any, fig: Any, path: str | os.PathLike[str]) -> Path:
    """Write ``fig`` as a PNG at ``path`` through :func:`tlp_env.base.files.atomic_path`."""
    out = Path(path)
    try:
        with atomic_path(out, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=110, format="png")
    finally:
        plt.close(fig)
    return out


def read_json(path: str | os.PathLike[str], where: str) -> Any:
    """The JSON in ``path``; a one-line ``ValueError`` ``"{where} cannot be read: ..."``
    for a file that is missing, unreadable, not UTF-8 or not JSON."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{where} cannot be read: {exc}") from None
