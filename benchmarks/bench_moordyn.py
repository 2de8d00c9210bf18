"""Speed of MoorDyn (an independent lumped-mass code) against tlp_env on the quarter-ISSC TLP.

Prints simulated seconds per wall-clock second, the median of several runs, all in the same
process:

* MoorDyn (``benchmarks/_moordyn_reference.py``: extensible tendon line with bending stiffness,
  free hull body with a surface-piercing column rod and a pontoon point) at 20 and 50 tendon
  segments, in still water (free surge decay from 1 m) and under the 1 m/s 1/7-power tidal
  current (MoorDyn's steady current grid), stepping in 0.25 s coupling intervals (MoorDyn
  sub-steps at its ``dtM``) and reading the keel position after each;
* tlp_env (``tlp_env.simulate``, default quarter-ISSC configuration, 50 nodes, and 21 nodes
  = 20 segments)
  with an Hs 15 m Pierson-Moskowitz sea plus the 1 m/s tidal current, in still water, and
  with the current alone (MoorDyn's cases).

MoorDyn's time step is ``courant * l_seg / sqrt(EA / m)`` (explicit RK2; 3.7 ms at 20 and
1.5 ms at 50 segments with the default ``courant = 0.9``; the tendon's axial stiffness sets it).
MoorDyn cannot run tlp_env's random sea from the same inputs, so the wave case is tlp_env only.
MoorDyn's cost per step hardly depends on the loading, except that its steady current table
is searched linearly at every node and evaluation (100 rows here, as in the tests; the cost
grows with the rows). Both wall and CPU time are printed: on a shared machine the CPU time is
the steadier of the two.

Usage::

    python benchmarks/bench_moordyn.py [--repeats 5] [--md-duration 120] [--tlp-duration 1200]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import tlp_env
from benchmarks import _moordyn_reference as mdt
from benchmarks._moordyn_reference import moordyn_kwargs
from tlp_env import SeaState, presets


def moordyn_model(cfg, **numerics) -> mdt.MoorDynTLP:
    """The MoorDyn description of ``cfg`` (plain floats only)."""
    return mdt.MoorDynTLP(**moordyn_kwargs(cfg), **numerics)


def moordyn_run(model: mdt.MoorDynTLP, current: float, duration: float,
                coupling_dt: float = 0.25) -> tuple[float, float, float]:
    """(wall time, CPU time of the stepping, wall time of Create + Init) for one run."""
    if current:
        y0 = mdt._straight_estimate(model, current, "power")
    else:
        y0 = 1.0
    z0 = math.sqrt(model.length**2 - y0**2) - model.length
    t0 = time.perf_counter()
    with mdt.Run(model, current, "power", surge0=y0, heave0=z0) as run:
        t1, c1 = time.perf_counter(), time.process_time()
        for _ in range(round(duration / coupling_dt)):
            run.step(coupling_dt)
            run.keel()
        t2, c2 = time.perf_counter(), time.process_time()
    return t2 - t1, c2 - c1, t1 - t0


def median_rate(fn, duration: float, repeats: int) -> tuple[float, float, float]:
    """Median simulated-s-per-wall-s, median wall time [s], median simulated-s-per-CPU-s of
    ``repeats`` calls of ``fn() -> (wall, cpu)``."""
    walls, cpus = [], []
    for _ in range(repeats):
        wall, cpu = fn()
        walls.append(wall)
        cpus.append(cpu)
    med = statistics.median(walls)
    return duration / med, med, duration / statistics.median(cpus)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--md-duration", type=float, default=120.0,
                   help="simulated time per MoorDyn run [s]")
    p.add_argument("--tlp-duration", type=float, default=1200.0,
                   help="simulated time per tlp_env run [s]")
    p.add_argument("--segments", type=int, nargs="+", default=[20, 50])
    args = p.parse_args(argv)

    try:
        from importlib.metadata import version

        import moordyn  # noqa: F401
        md_version = version("moordyn")
    except ImportError:
        print("moordyn is not installed (pip install moordyn)")
        return 1

    cfg = presets.quarter_issc()
    print(f"quarter-ISSC TLP; medians of {args.repeats} runs in one process; "
          f"moordyn {md_version}, tlp_env {tlp_env.__version__}")
    print()
    print(f"MoorDyn ({args.md_duration:.0f} s per run, 0.25 s coupling steps; Create+Init "
          "not timed)")
    print(f"  {'case':<40}{'dtM [ms]':>9}{'sim s / wall s':>16}{'sim s / CPU s':>15}"
          f"{'median wall [s]':>17}{'init [s]':>10}")
    md_rates = {}
    for nseg in args.segments:
        model = moordyn_model(cfg, n_segments=nseg)
        for label, current in (("still water (surge decay)", 0.0),
                               ("1 m/s tidal current", 1.0)):
            inits = []

            def once(model=model, current=current, inits=inits):
                wall, cpu, init = moordyn_run(model, current, args.md_duration)
                inits.append(init)
                return wall, cpu

            rate, med, cpu_rate = median_rate(once, args.md_duration, args.repeats)
            md_rates[(nseg, current)] = (rate, cpu_rate)
            name = f"{nseg} segments, {label}"
            print(f"  {name:<40}{1e3 * model.time_step:9.2f}{rate:16.0f}{cpu_rate:15.0f}"
                  f"{med:17.3f}{statistics.median(inits):10.3f}")
    print()

    print(f"tlp_env ({args.tlp_duration:.0f} s per run, default output_dt; JIT warmed up "
          "before timing)")
    print(f"  {'case':<44}{'dt [ms]':>9}{'sim s / wall s':>16}{'sim s / CPU s':>15}"
          f"{'median wall [s]':>17}")
    seas = (
        ("Hs 15 m PM + 1 m/s tidal current", SeaState(hs=15.0, current_tidal=1.0, seed=1)),
        ("1 m/s tidal current only", SeaState(current_tidal=1.0)),
        ("still water (surge decay from 1 m)", SeaState()),
    )
    tl_rates = {}
    for nodes in (50, 21):
        c = cfg if nodes == 50 else cfg.replace(**{"numerics.n_nodes": nodes})
        for label, sea in seas:
            kwargs = {"start": "rest", "initial_surge": 1.0} if not sea.current_tidal else {}
            tlp_env.simulate(c, sea, 20.0, **kwargs)  # JIT warm-up / cache load

            def once(c=c, sea=sea, kwargs=kwargs):
                t0, c0 = time.perf_counter(), time.process_time()
                tlp_env.simulate(c, sea, args.tlp_duration, **kwargs)
                return time.perf_counter() - t0, time.process_time() - c0

            rate, med, cpu_rate = median_rate(once, args.tlp_duration, args.repeats)
            res = tlp_env.simulate(c, sea, 1.0, **kwargs)
            tl_rates[(nodes, label)] = (rate, cpu_rate)
            name = f"{nodes} nodes, {label}"
            print(f"  {name:<44}{1e3 * res.dt:9.2f}{rate:16.0f}{cpu_rate:15.0f}{med:17.3f}")
    print()
    print("ratio tlp_env / MoorDyn in wall time (in CPU time), same loading; MoorDyn 20 segments "
          "vs tlp_env 21 nodes, 50 segments vs the default 50 nodes:")
    for nseg in args.segments:
        nodes = 21 if nseg <= 20 else 50
        if (nseg, 0.0) not in md_rates:
            continue
        parts = []
        for label, tl_case, md_current in (
            ("still water", "still water (surge decay from 1 m)", 0.0),
            ("1 m/s current", "1 m/s tidal current only", 1.0),
            ("tlp_env with Hs 15 m waves too", "Hs 15 m PM + 1 m/s tidal current", 1.0),
        ):
            tl, md = tl_rates[(nodes, tl_case)], md_rates[(nseg, md_current)]
            parts.append(f"{label} x{tl[0] / md[0]:.0f} (x{tl[1] / md[1]:.0f})")
        print(f"  {nseg} segments vs {nodes} nodes: " + ", ".join(parts))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
