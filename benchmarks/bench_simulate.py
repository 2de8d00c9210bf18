"""Speed of the physics core: simulated seconds per wall-clock second.

Prints, for the quarter-ISSC TLP at the default discretisation (50 nodes):

* the target case, Hs 15 m Pierson-Moskowitz sea with a 1 m/s tidal current, and in the
  same process the baselines (still water, current only, loads on the hull only, 200 wave
  components, twice the nodes), each the median of several 1200 s runs;
* the numba JIT compile time, measured apart in a fresh process with an empty cache;
* the start of a second process with the cache warm (import + first short simulation).

Usage::

    python benchmarks/bench_simulate.py [--repeats 7] [--duration 1200]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # run from a checkout too

#: The low-frequency loads of the last case: NPD gusts at 20 m/s on a 1,500 m^2 deck, an
#: Ornstein-Uhlenbeck current (0.1 m/s, 600 s) and the wave drift force.
LF_CONFIG = {"hull.topsides_area": 1500.0, "hull.topsides_height": 40.0,
             "hydro.wave_drift": True}
LF_SEA = {"wind_speed": 20.0, "wind_spectrum": "npd", "current_std": 0.1,
          "current_timescale": 600.0}

_PROBE = r"""
import json, time
t0 = time.perf_counter()
import tlp_env
t1 = time.perf_counter()
cfg = tlp_env.params.presets.quarter_issc()
sea = tlp_env.SeaState(hs=15.0, current_tidal=1.0, seed=1)
tlp_env.simulate(cfg, sea, 10.0)
t2 = time.perf_counter()
tlp_env.simulate(cfg, sea, 10.0)
t3 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "first": t2 - t1, "second": t3 - t2}))
"""


def _probe(cache_dir: str) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True,
                         text=True, check=True)
    wall = time.perf_counter() - t0
    data = json.loads(out.stdout.strip().splitlines()[-1])
    data["process_wall"] = wall
    return data


def _median_rate(fn, duration: float, repeats: int) -> tuple[float, float]:
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(duration)
        walls.append(time.perf_counter() - t0)
    med = statistics.median(walls)
    return duration / med, med


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--duration", type=float, default=1200.0, help="simulated time per run [s]")
    p.add_argument("--skip-cold", action="store_true", help="skip the compile-time probes")
    args = p.parse_args(argv)

    if not args.skip_cold:
        with tempfile.TemporaryDirectory() as cache:
            cold = _probe(cache)
            warm = _probe(cache)
        print("JIT (fresh process, empty numba cache):")
        print(f"  import tlp_env               {cold['import']:7.2f} s")
        print(f"  compile + first 10 s run    {cold['first']:7.2f} s")
        print(f"  second 10 s run             {cold['second']:7.3f} s")
        print(f"  => compile time             {cold['first'] - cold['second']:7.2f} s")
        print("warm start (second process, cache populated):")
        print(f"  import tlp_env               {warm['import']:7.2f} s")
        print(f"  first 10 s run (cache load) {warm['first']:7.2f} s")
        print(f"  whole process               {warm['process_wall']:7.2f} s "
              "(interpreter start + import + first run; target < 2 s)")

    import tlp_env
    from tlp_env import SeaState, presets, simulate

    cfg = presets.quarter_issc()
    simulate(cfg, SeaState(hs=15.0, current_tidal=1.0), 10.0)  # load the cache
    cases = [
        ("Hs 15 m + 1 m/s current (target)", cfg, SeaState(hs=15.0, current_tidal=1.0, seed=1),
         "all"),
        ("still water (baseline)", cfg, SeaState(), "all"),
        ("1 m/s current, no waves", cfg, SeaState(current_tidal=1.0), "all"),
        ("Hs 15 m + current, hull loads only", cfg,
         SeaState(hs=15.0, current_tidal=1.0, seed=1), "hull"),
        ("Hs 15 m + current, 200 components", cfg,
         SeaState(hs=15.0, current_tidal=1.0, seed=1, n_components=200), "all"),
        ("Hs 15 m + current, 100 nodes", cfg.replace(**{"numerics.n_nodes": 100}),
         SeaState(hs=15.0, current_tidal=1.0, seed=1), "all"),
        ("tall TLP, Hs 15 m + current", presets.tall_tlp(),
         SeaState(hs=15.0, current_tidal=1.0, seed=1), "all"),
        ("Hs 15 m + current + all LF loads", cfg.replace(**LF_CONFIG),
         SeaState(hs=15.0, current_tidal=1.0, seed=1, **LF_SEA), "all"),
    ]
    print(f"\nsimulated s per wall s (median of {args.repeats} runs of {args.duration:g} s, "
          f"one core, tlp-env {tlp_env.__version__}):")
    import warnings

    for name, c, sea, loads in cases:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            simulate(c, sea, 10.0, tendon_loads=loads)
            rate, med = _median_rate(
                lambda d, c=c, sea=sea, loads=loads: simulate(c, sea, d, tendon_loads=loads),
                args.duration, args.repeats)
        dt = simulate(c, sea, 1.0, tendon_loads=loads).dt
        print(f"  {name:<38} {rate:10,.0f}   ({med * 1e3:7.1f} ms per run, dt {dt:.4f} s)")
    print("target: >= 10,000 for the first line (MoorDyn, 50 segments: about 50); the last "
          "line (gusts on a 1,500 m^2 deck, a varying current, wave drift) >= 70 % of the "
          "first")
    return 0


if __name__ == "__main__":
    sys.exit(main())
