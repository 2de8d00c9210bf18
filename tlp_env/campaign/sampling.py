"""Parameter designs of a campaign: grids, random and Latin-hypercube samples, seeds.

Everything random flows from one :class:`numpy.random.SeedSequence` of the spec's ``seed``:
``spawn_key=(0,)`` draws the sampled parameters once, up front; ``spawn_key=(1, i)`` is the
child of run (or sample) ``i``, whose first 32-bit word is its wave-phase seed, so adding
runs never changes the seeds of the existing ones (``docs/campaigns.md``, "Seeds and
determinism"). This module imports only numpy and scipy.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.special import ndtri

__all__ = [
    "DISTRIBUTIONS",
    "METHODS",
    "WAVE_SEED_MODES",
    "Distribution",
    "GridAxis",
    "design",
    "wave_seed",
]

#: Sampled-parameter distributions and the keys each one takes.
DISTRIBUTIONS: dict[str, tuple[str, ...]] = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),
    "lognormal": ("mu", "sigma"),
}

#: How sampled parameters are drawn: independent uniform variates ("random") or one
#: Latin-hypercube stratum per run and parameter ("lhs").
METHODS = ("random", "lhs")

#: How wave seeds are assigned: one independent realisation per run ("per_run"), one per
#: sampled point shared by all grid cells ("per_sample"), or one for the whole campaign
#: ("common", common random numbers: runs differ only in their parameters).
WAVE_SEED_MODES = ("per_run", "per_sample", "common")


@dataclass(frozen=True)
class Distribution:
    """A sampled parameter: ``kind`` in :data:`DISTRIBUTIONS` and its two parameters.

    ``uniform``: ``low < high``; ``normal``: ``mean``, ``std > 0``; ``lognormal``: ``mu`` and
    ``sigma > 0`` of ``ln X`` (numpy's convention; the median is ``exp(mu)``).
    """

    path: str
    kind: str
    a: float
    b: float

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """Inverse cumulative distribution at probabilities ``u`` in (0, 1)."""
        if self.kind == "uniform":
            return self.a + u * (self.b - self.a)
        if self.kind == "normal":
            return self.a + self.b * ndtri(u)
        return np.exp(self.a + self.b * ndtri(u))


@dataclass(frozen=True)
class GridAxis:
    """A grid parameter: every run of a grid cell takes one of ``values``."""

    path: str
    values: tuple[Any, ...]


def _uniform_variates(method: str, count: int, dims: int, rng: np.random.Generator) -> np.ndarray:
    """``(count, dims)`` probabilities in (0, 1): independent, or Latin-hypercube strata."""
    if method == "random":
        u = rng.random((count, dims))
    else:  # lhs: one point in each of `count` equal strata, strata shuffled per dimension
        u = np.empty((count, dims))
        for j in range(dims):
            u[:, j] = (rng.permutation(count) + rng.random(count)) / count
    # keep strictly inside (0, 1) so that normal and lognormal ppf stay finite
    return np.clip(u, np.finfo(float).tiny, 1.0 - np.finfo(float).epsneg)


def design(seed: int, grid: Sequence[GridAxis], sampled: Sequence[Distribution], count: int,
           method: str = "random") -> list[dict[str, Any]]:
    """All runs of a campaign, in run order.

    Runs are the Cartesian product of the grid values (the first axis varying slowest) with
    ``count`` points per grid cell; sampled parameters are drawn once and shared by all cells
    (common points make cells comparable). Run ``i`` belongs to cell ``i // count`` and sample
    ``i % count``.

    Parameters
    ----------
    seed : int
        The spec's root seed (>= 0).
    grid : sequence of GridAxis
        Grid parameters.
    sampled : sequence of Distribution
        Sampled parameters.
    count : int
        Points per grid cell (sampled points, or replicates when nothing is sampled), >= 1.
    method : {"random", "lhs"}
        How sampled parameters are drawn.

    Returns
    -------
    list of dict
        ``{"index", "cell", "sample", "params"}`` per run; ``params`` maps each varied path to
        its value (plain Python ``float`` for sampled parameters).
    """
    if sampled:
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0,)))
        u = _uniform_variates(method, count, len(sampled), rng)
        columns = [d.ppf(u[:, j]) for j, d in enumerate(sampled)]
        points = [{d.path: float(columns[j][s]) for j, d in enumerate(sampled)}
                  for s in range(count)]
    else:
        points = [{} for _ in range(count)]
    cells = list(itertools.product(*(axis.values for axis in grid))) if grid else [()]
    runs = []
    for c, values in enumerate(cells):
        for s, point in enumerate(points):
            params = {axis.path: v for axis, v in zip(grid, values, strict=True)}
            params.update(point)
            runs.append({"index": c * count + s, "cell": c, "sample": s, "params": params})
    return runs


def wave_seed(seed: int, mode: str, index: int, sample: int) -> int:
    """Wave-phase seed of a run: the first word of its ``SeedSequence`` child.

    Parameters
    ----------
    seed : int
        The spec's root seed.
    mode : {"per_run", "per_sample", "common"}
        Which child: run ``index``, sample ``sample``, or child 0 for every run.
    index, sample : int
        The run's index and sample number.
    """
    key = {"per_run": index, "per_sample": sample, "common": 0}[mode]
    child = np.random.SeedSequence(seed, spawn_key=(1, key))
    return int(child.generate_state(1)[0])


def n_runs(grid: Sequence[GridAxis], count: int) -> int:
    """Number of runs of a design."""
    return math.prod(len(a.values) for a in grid) * count
