"""Size limits of a campaign, checked when the spec is read (before any run starts).

A spec beyond them is refused with a :class:`~.tables.SpecError` that names the key, states
what the campaign would need and the limit: :data:`MAX_RUN_BYTES` (2 GiB of one run's
output arrays), :data:`MAX_STEPS` (1e8 time steps of one run), :data:`MAX_RUNS` (100 000),
:data:`MAX_RESULT_BYTES` (4 GiB of ``campaign.nc``) and :data:`MIN_STEADY_SAMPLES` (32
samples after the wave ramp). Their reasons: ``docs/campaigns.md``, "Limits".
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from ..params import presets
from ..physics.quantities import QUANTITIES
from . import sampling
from . import stats as _stats
from .sampling import GridAxis
from .tables import SpecError

__all__ = [
    "MAX_RESULT_BYTES",
    "MAX_RUNS",
    "MAX_RUN_BYTES",
    "MAX_STEPS",
    "MIN_STEADY_SAMPLES",
    "check_campaign_size",
    "check_run_size",
    "check_spec_size",
    "n_samples",
    "n_steady_samples",
]

MAX_RUN_BYTES = 2 * 1024**3
MAX_STEPS = 100_000_000
MAX_RUNS = 100_000
MAX_RESULT_BYTES = 4 * 1024**3
MIN_STEADY_SAMPLES = 32

_GIB = 1024.0**3


def n_samples(duration: float, output_dt: float) -> int:
    """Output samples of a run of ``duration`` [s] every ``output_dt`` [s], both ends
    included (as :func:`tlp_env.simulate` produces them)."""
    return math.floor(duration / output_dt + 1e-9) + 1


def n_steady_samples(duration: float, output_dt: float, ramp: float) -> int:
    """Output samples at times ``k * output_dt >= ramp`` [s] (those the statistics use),
    computed as ``numpy.arange(n) * output_dt >= ramp`` would, without the array."""
    n = n_samples(duration, output_dt)
    first = max(0, math.ceil(ramp / output_dt))
    while first > 0 and (first - 1) * output_dt >= ramp:
        first -= 1
    while first < n and first * output_dt < ramp:
        first += 1
    return max(0, n - first)


def check_run_size(*, duration: float, output_dt: float, ramp: float, n_nodes: int,
                   n_outputs: int, fixed_dt: float | None, default_dt: float,
                   keys: dict[str, str], source: str | None) -> None:
    """Refuse a run too large for a worker or too short for its statistics.

    Parameters
    ----------
    duration, output_dt, ramp : float
        Simulated time, output interval and wave ramp [s].
    n_nodes : int
        Largest number of tendon nodes of the runs.
    n_outputs : int
        Outputs (series and tendon surges) per run.
    fixed_dt : float or None
        ``numerics.dt`` [s] if fixed (else the step is at most ``output_dt``).
    default_dt : float
        The preset's ``numerics.output_dt`` [s]: a finer ``output_dt`` is named as the cause
        of too large a run, else ``duration`` is.
    keys : dict
        Spec keys to name: ``"duration"``, ``"output_dt"`` and ``"dt"``.
    source : str, optional
        Spec file, for the message.

    Raises
    ------
    SpecError
        With the memory or the steps the run would need and the limit, or the samples after
        the ramp and :data:`MIN_STEADY_SAMPLES`.
    """
    n = n_samples(duration, output_dt)
    # simulator output (one value per quantity and the tendon shape per sample), then the worker's
    # padded series (twice) and time grid
    per_sample = 8 * (len(QUANTITIES) + n_nodes + 2 * n_outputs + 1)
    need = n * per_sample
    which = keys["output_dt"] if output_dt < default_dt else keys["duration"]
    if need > MAX_RUN_BYTES:  # in floats, divided first: duration = 1e308 must not overflow
        need_gib = float(duration / output_dt + 1.0) * (per_sample / _GIB)
        raise SpecError(which, f"a run of {duration:g} s sampled every {output_dt:g} s has "
                               f"{float(n):.3g} output samples and needs {need_gib:.3g} GiB of "
                               f"memory; the limit is {MAX_RUN_BYTES / _GIB:g} GiB per run "
                               f"(fewer than {MAX_RUN_BYTES // per_sample:.3g} samples)",
                        source)
    step = min(output_dt, fixed_dt) if fixed_dt else output_dt
    steps = duration / step
    if steps > MAX_STEPS:
        if fixed_dt and fixed_dt < output_dt:
            which = keys["dt"]
        raise SpecError(which, f"a run of {duration:g} s with time steps of at most {step:g} s "
                               f"takes at least {steps:.3g} steps; the limit is "
                               f"{MAX_STEPS:.0e} steps per run", source)
    steady = n_steady_samples(duration, output_dt, ramp)
    if steady < MIN_STEADY_SAMPLES:
        largest = (duration - ramp) / (MIN_STEADY_SAMPLES + 1)  # floor/ceil margin
        raise SpecError(keys["output_dt"], f"gives {steady} output sample(s) after the wave "
                                           f"ramp ({ramp:g} s) of a {duration:g} s run; "
                                           f"statistics need at least {MIN_STEADY_SAMPLES}: "
                                           f"use output_dt <= {largest:.4g} s or a longer "
                                           "duration", source)


def check_campaign_size(*, n_runs: int, run_result_bytes: int, key: str,
                        result_key: str, source: str | None) -> None:
    """Refuse a campaign with more than :data:`MAX_RUNS` runs or a combined result over
    :data:`MAX_RESULT_BYTES`.

    Parameters
    ----------
    n_runs : int
        Runs of the campaign.
    run_result_bytes : int
        Bytes one run adds to the combined result.
    key, result_key : str
        Spec keys to name for too many runs and for too large a result.
    source : str, optional
        Spec file, for the message.
    """
    if n_runs > MAX_RUNS:
        raise SpecError(key, f"the campaign has {n_runs} runs; the limit is {MAX_RUNS} "
                             "(split it into several campaigns)", source)
    need = n_runs * run_result_bytes
    if need > MAX_RESULT_BYTES:
        raise SpecError(result_key, f"the combined result of {n_runs} runs would take "
                                    f"{need / _GIB:.3g} GiB; the limit is "
                                    f"{MAX_RESULT_BYTES / _GIB:g} GiB (keep_timeseries = "
                                    "false, fewer outputs or fewer runs)", source)


def check_spec_size(*, duration: float, sample_dt: float, ramp: float, cfg: Any, preset: str,
                    output_dt_given: bool, fixed: dict[str, Any], grid: Sequence[GridAxis],
                    count: int, n_nodes: int, n_outputs: int, n_statistics: int,
                    n_snapshots: int, keep: bool, source: str | None) -> None:
    """All the limits of a spec: one run's memory, steps and samples after the ramp
    (:func:`check_run_size`), the number of runs and the size of the combined result
    (:func:`check_campaign_size`). Called by :func:`~.spec.spec_from_dict` with the values
    it has read (``cfg``: the base configuration, ``n_nodes``: the largest of the runs)."""
    if output_dt_given:
        dt_key = "simulation.output_dt"
    elif "numerics.output_dt" in fixed:
        dt_key = 'fixed."numerics.output_dt"'
    else:
        dt_key = "simulation.duration"
    check_run_size(
        duration=duration, output_dt=sample_dt, ramp=ramp, n_nodes=n_nodes,
        n_outputs=n_outputs, fixed_dt=cfg.numerics.dt,
        default_dt=presets.by_name(preset).numerics.output_dt,
        keys={"duration": "simulation.duration", "output_dt": dt_key,
              "dt": 'fixed."numerics.dt"'}, source=source)
    n_freq = _stats.welch_segment(n_steady_samples(duration, sample_dt, ramp)) // 2 + 1
    n_time = n_samples(duration, sample_dt) if keep else 0
    per_run = 8 * (n_outputs * (n_statistics + n_freq + n_time)
                   + (n_snapshots + 1) * n_nodes + 32)
    check_campaign_size(
        n_runs=sampling.n_runs(grid, count), run_result_bytes=per_run,
        key="sampling.count" if count > 1 or not grid else "vary",
        result_key="outputs.keep_timeseries" if keep else "sampling.count", source=source)
