"""Headroom of the v1 benchmark: passive, the deployable controllers and the preview oracle
on the same held-out test sea states; prints a Markdown table.

    PYTHONPATH=. python benchmarks/headroom_v1.py --episodes 20 --seed 10000000

Passive runs in ``tlp_env/Passive-v1`` (locked tensioner), every other policy in
``tlp_env/StationKeeping-v1``; episode ``k`` is ``env.reset(seed=seed + k)`` for all. The
oracle (``agents.oracle.PreviewOracle``) is not deployable: an upper reference.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from agents.controllers import v1_policies
from agents.oracle import PreviewOracle
from agents.rollout_v1 import make_v1_env, run_v1_episode
from agents.sea_states import TEST_SEED_START

COLUMNS = ("return", "mean_offset", "max_offset", "surge_std", "outside", "tension_rms",
           "cost", "travel", "wall")
HEADER = ("return/ep", "mean abs offset [m]", "max abs offset [m]", "surge std [m]",
          "outside circle [s/ep]", "tension excursion RMS [%]", "cost/ep", "travel [m/ep]",
          "wall [s/ep]")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=TEST_SEED_START)
    p.add_argument("--no-oracle", action="store_true")
    a = p.parse_args(argv)
    seeds = [a.seed + k for k in range(a.episodes)]
    policies = dict(v1_policies())
    if not a.no_oracle:
        policies["oracle"] = PreviewOracle()
    envs = {True: make_v1_env(passive=True), False: make_v1_env()}
    rows = {}
    t0 = time.perf_counter()
    for name, policy in policies.items():
        env = envs[name == "passive"]
        eps = [run_v1_episode(env, policy, seed=s) for s in seeds]
        rows[getattr(policy, "name", name)] = {
            c: (float(np.max([e[c] for e in eps])) if c == "max_offset"
                else float(np.mean([e[c] for e in eps]))) for c in COLUMNS}
        print(f"<!-- {name}: {time.perf_counter() - t0:.0f} s -->", flush=True)
    print(f"\n{a.episodes} test sea states, seeds {seeds[0]}..{seeds[-1]} "
          "(max abs offset: the largest over the episodes; the others: means per episode)\n")
    print("| policy | " + " | ".join(HEADER) + " |")
    print("|---" * (len(HEADER) + 1) + "|")
    for name, r in rows.items():
        print(f"| {name} | " + " | ".join(f"{r[c]:.1f}" if c != "return" else f"{r[c]:.0f}"
                                          for c in COLUMNS) + " |")


if __name__ == "__main__":
    main()
