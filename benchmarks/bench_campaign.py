"""Benchmark: the paper's 40-run Monte Carlo end to end (section 15).

Tall TLP (1415 m tendon), Hs 15 m with a -1 m/s current, 20 runs over C_D and 20 over C_M
in [0.6, 2.0], 1200 s each (the shipped ``campaigns/cd_monte_carlo.toml`` and
``cm_monte_carlo.toml``): spec parsing, a process pool on all cores (started once, shared by
both campaigns), the runs, one file per run, the NetCDF result files, the figures and the
reports. The paper needed "about 2 weeks of CPU time" on a 200 MHz Pentium Pro.

Usage::

    python benchmarks/bench_campaign.py            # numba cache as it is (warm after a run)
    python benchmarks/bench_campaign.py --cold     # empty numba cache (NUMBA_CACHE_DIR)
    python benchmarks/bench_campaign.py --workers 1 --no-plots

Prints numbers; asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPECS = ("cd_monte_carlo", "cm_monte_carlo")
PAPER_CPU_SECONDS = 14 * 24 * 3600.0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--cold", action="store_true",
                   help="run in a child process with an empty numba cache")
    p.add_argument("--no-plots", action="store_true", help="skip figures and reports")
    p.add_argument("--out", default=None, help="output directory (default: a fresh temp dir)")
    args = p.parse_args()
    if args.cold:
        with tempfile.TemporaryDirectory(prefix="numba_cold_") as cache:
            env = {**os.environ, "NUMBA_CACHE_DIR": cache}
            argv = [a for a in sys.argv[1:] if a != "--cold"]
            print(f"cold numba cache: NUMBA_CACHE_DIR={cache}")
            return subprocess.call([sys.executable, __file__, *argv], env=env)
    t0 = time.perf_counter()
    from tlp_env import campaign
    from tlp_env.campaign.backends import ProcessBackend, SerialBackend, default_workers

    workers = args.workers or default_workers()
    with tempfile.TemporaryDirectory(prefix="bench_campaign_") as tmp:
        out = Path(args.out) if args.out else Path(tmp)
        backend = SerialBackend() if workers == 1 else ProcessBackend(workers)
        results = []
        with backend:
            for name in SPECS:
                results.append(campaign.run(ROOT / "campaigns" / f"{name}.toml", out / name,
                                            backend=backend, plots=not args.no_plots,
                                            report=not args.no_plots, restart=True,
                                            progress=False))
        wall = time.perf_counter() - t0
    n = sum(r.n_new for r in results)
    simulated = sum(r.n_new * r.spec.duration for r in results)
    cache = os.environ.get("NUMBA_CACHE_DIR")
    print(f"tlp-env campaign benchmark: {n} runs x 1200 s (tall TLP, Hs 15 m, current "
          f"-1 m/s), {backend.describe()}, numba cache "
          f"{'cold (' + cache + ')' if cache else 'as found (warm after a first run)'}")
    for r in results:
        print(f"  {r.spec.name:<15} runs {r.run_time:6.2f} s   end to end {r.wall_time:6.2f} s"
              f"   {r.n_failed} failed   {len(r.figures)} figures")
    print(f"  total wall time (imports, pool start, runs, files, NetCDF, figures, reports): "
          f"{wall:.2f} s")
    print(f"  {simulated:,.0f} simulated s, {simulated / wall:,.0f} x real time overall; "
          f"the paper's ~2 weeks of CPU / this = {PAPER_CPU_SECONDS / wall:,.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
