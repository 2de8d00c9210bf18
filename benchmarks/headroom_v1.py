"""Headroom of the v1 benchmark, with the wall time of every policy: the table of
``tlp evaluate none --env tlp_env/StationKeeping-v1`` (passive, the deployable controllers
and the preview oracle on the same held-out test sea states) and the seconds per episode
each policy took (after a short untimed warm-up: the numba compilation).

    PYTHONPATH=. python benchmarks/headroom_v1.py --episodes 20 --seed 10000000 [--no-oracle]

The metrics and the table are :func:`agents.evaluate.compare` and
:func:`agents.metrics.format_table` (passive in ``tlp_env/Passive-v1``, the others in
``tlp_env/StationKeeping-v1``); the oracle (``agents.oracle.PreviewOracle``) is not
deployable: an upper reference.
"""

from __future__ import annotations

import argparse
import time

from agents.evaluate import compare
from agents.metrics import format_table
from agents.policy_sets import is_deployable, policy_set
from agents.sea_states import TEST_SEED_START

V1 = "tlp_env/StationKeeping-v1"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=TEST_SEED_START)
    p.add_argument("--no-oracle", action="store_true")
    a = p.parse_args(argv)
    policies = policy_set(True, oracle=not a.no_oracle)
    compare({"passive": policies["passive"], "active": policies["baseline"]}, episodes=1,
            seed=a.seed, env_id=V1, env_kwargs={"episode_seconds": 5.0})  # warm-up
    results, wall = {}, {}
    for name, policy in policies.items():  # one at a time: the wall time of each
        t0 = time.perf_counter()
        results.update(compare({name: policy}, episodes=a.episodes, seed=a.seed, env_id=V1))
        wall[name] = (time.perf_counter() - t0) / a.episodes
        print(f"<!-- {name}: {wall[name]:.2f} s/ep -->", flush=True)
    hidden = [name for name, policy in policies.items() if not is_deployable(policy)]
    print()
    print(format_table(results, seed=a.seed, not_deployable=hidden))
    print("\nwall time [s/ep]: " + ", ".join(f"{name} {w:.2f}" for name, w in wall.items()))


if __name__ == "__main__":
    main()
