"""Start-up time of the command line: ``tlp --help`` against a bare interpreter.

Runs, in one session and alternating rounds, ``python -c pass`` (the interpreter's own
start, the baseline), ``tlp --help`` (the installed console script) and ``python -m
tlp_env.cli --help``, each in a new process, and prints the median wall time [s] of each and
the command's time above the baseline. Nothing is asserted (tests/test_imports.py checks
what ``tlp --help`` imports, not how long it takes).

Usage (from the repository root, so that the checkout is the one imported)::

    PYTHONPATH=$PWD python benchmarks/bench_help.py [--rounds 5]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time


def _wall(cmd: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, check=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5, help="rounds (default: %(default)s)")
    args = parser.parse_args()
    tlp = shutil.which("tlp")
    commands = {"python -c pass": [sys.executable, "-c", "pass"],
                "python -m tlp_env.cli --help": [sys.executable, "-m", "tlp_env.cli", "--help"]}
    if tlp:
        commands["tlp --help"] = [tlp, "--help"]
    times: dict[str, list[float]] = {name: [] for name in commands}
    for _ in range(args.rounds):
        for name, cmd in commands.items():
            times[name].append(_wall(cmd))
    base = statistics.median(times["python -c pass"])
    for name, values in times.items():
        median = statistics.median(values)
        print(f"{name:<30} median {median:6.3f} s  (+{median - base:6.3f} s over the "
              f"interpreter; rounds: {', '.join(f'{v:.3f}' for v in values)})")


if __name__ == "__main__":
    main()
