"""The first `tlp run` on a fresh machine: end to end, with numba's cache cold.

Each round runs the README's first command, ``tlp run`` with its defaults (the passive
quarter-ISSC platform, Hs 9 m, 1 m/s current, 600 s, recorded to .mcap and .rrd), in a new
process whose ``NUMBA_CACHE_DIR`` is a new empty directory (what a fresh checkout has), then
once more with that cache warm. Prints, as medians over the rounds:

* end to end [s]: the process's wall time, interpreter start to exit;
* compile [s]: what ``tlp run`` reports as "compiling" (the static equilibrium's and the
  first step's JIT; the recorder compiles nothing);
* the warm run's end to end [s];
* :func:`tlp_env.cli.run.speed_probe` [ms] in this process before each round, and the
  ratio compile / probe, which calibrates the compile estimate ``tlp run`` announces
  (``COMPILE_PER_PROBE_SECOND``).

Usage::

    python benchmarks/bench_first_run.py [--rounds 5] [--no-rrd]
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # run from a checkout too

from tlp_env.cli.run import COMPILE_PER_PROBE_SECOND, speed_probe

_COMPILING = re.compile(r"compiling ([0-9.]+) s\)")
_ESTIMATE = re.compile(r"compiling the simulator once: about ([0-9]+) s")


def _tlp_run(out: Path, cache: Path, no_rrd: bool) -> tuple[float, str]:
    """Wall time [s] and standard output of one ``tlp run`` into ``out``."""
    cmd = [sys.executable, "-m", "tlp_env.cli", "run", "--out", str(out), "--force"]
    if no_rrd:
        cmd.append("--no-rrd")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.exit(f"tlp run failed ({proc.returncode}): {proc.stderr.strip()[-500:]}")
    return wall, proc.stdout


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=5, help="cold runs (default 5)")
    p.add_argument("--no-rrd", action="store_true", help="record the .mcap only")
    args = p.parse_args()
    if args.rounds < 1:
        p.error("--rounds must be >= 1")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.rounds):
            probe = speed_probe()
            cache = Path(tmp) / f"cache{k}"
            cache.mkdir()
            cold_wall, out = _tlp_run(Path(tmp) / "out", cache, args.no_rrd)
            warm_wall, warm_out = _tlp_run(Path(tmp) / "out", cache, args.no_rrd)
            compiling = float(_COMPILING.search(out).group(1))
            estimate = int(_ESTIMATE.search(out).group(1))
            if _ESTIMATE.search(warm_out):
                sys.exit("the second run compiled again: numba's cache was not used")
            rows.append((cold_wall, compiling, warm_wall, probe, estimate))
            print(f"round {k + 1}: end to end {cold_wall:6.2f} s, compile {compiling:6.2f} s, "
                  f"warm {warm_wall:5.2f} s, probe {probe * 1e3:5.2f} ms, "
                  f"announced about {estimate} s when idle", flush=True)
    cold, comp, warm, probe, est = (list(c) for c in zip(*rows, strict=True))
    med = statistics.median
    print(f"\nfirst `tlp run`{' --no-rrd' if args.no_rrd else ''}, medians of {args.rounds}:")
    print(f"  end to end, cache cold      {med(cold):7.2f} s  (min {min(cold):.2f}, "
          f"max {max(cold):.2f})")
    print(f"  compile (as tlp run says)   {med(comp):7.2f} s")
    print(f"  end to end, cache warm      {med(warm):7.2f} s")
    print(f"  speed probe                 {med(probe) * 1e3:7.2f} ms")
    ratio = med([c / q for c, q in zip(comp, probe, strict=True)])
    print(f"  compile / probe             {ratio:7.0f}"
          f"  (COMPILE_PER_PROBE_SECOND = {COMPILE_PER_PROBE_SECOND:g}; announced "
          f"{med(est):g} s)")


if __name__ == "__main__":
    main()
