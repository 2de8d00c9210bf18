"""Start-up time of the command line: ``tlp --help`` and every ``tlp COMMAND --help``
against a bare interpreter.

Runs, in one session and alternating rounds, ``python -c pass`` (the interpreter's own
start, the baseline), ``tlp --help`` (the installed console script), ``python -m
tlp_env.cli --help`` and ``python -m tlp_env.cli COMMAND --help`` for each command of
:data:`tlp_env.cli.COMMANDS`, each in a new process, and prints the median wall time [s] of
each and its time above the baseline. Nothing is asserted (tests/test_imports.py checks what
each help imports, not how long it takes).

Usage (from the repository root, so that the checkout is the one imported)::

    PYTHONPATH=$PWD python benchmarks/bench_help.py [--rounds 5] [--commands run,train]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time

from tlp_env.cli import COMMANDS


def _wall(cmd: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, check=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5, help="rounds (default: %(default)s)")
    parser.add_argument("--commands", default=",".join(COMMANDS),
                        help="the commands whose --help is timed, comma-separated "
                             "(default: all)")
    args = parser.parse_args()
    chosen = [c for c in args.commands.split(",") if c]
    unknown = sorted(set(chosen) - set(COMMANDS))
    if unknown:
        parser.error(f"--commands: unknown {', '.join(unknown)} (known: {', '.join(COMMANDS)})")
    tlp = shutil.which("tlp")
    module = [sys.executable, "-m", "tlp_env.cli"]
    commands = {"python -c pass": [sys.executable, "-c", "pass"],
                "python -m tlp_env.cli --help": [*module, "--help"]}
    if tlp:
        commands["tlp --help"] = [tlp, "--help"]
    for name in chosen:
        commands[f"python -m tlp_env.cli {name} --help"] = [*module, name, "--help"]
    times: dict[str, list[float]] = {name: [] for name in commands}
    for _ in range(args.rounds):
        for name, cmd in commands.items():
            times[name].append(_wall(cmd))
    base = statistics.median(times["python -c pass"])
    width = max(len(name) for name in commands)
    for name, values in times.items():
        median = statistics.median(values)
        print(f"{name:<{width}}  median {median:6.3f} s  (+{median - base:6.3f} s over the "
              f"interpreter; rounds: {', '.join(f'{v:.3f}' for v in values)})")


if __name__ == "__main__":
    main()
