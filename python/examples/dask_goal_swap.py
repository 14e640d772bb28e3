"""100,000 goal-swap rollouts on a Dask LocalCluster, merged, with their histograms.

The shards run as Dask tasks (any dask.distributed cluster would do: dask-jobqueue on Slurm,
Kubernetes); the merged result is exactly what one process returns with the same seed, which
``--check`` verifies by running the study again in this process.

    pip install "./python[dask]"
    python python/examples/dask_goal_swap.py --rollouts 100000 --workers 2 --out dask-goal-swap
"""

import argparse
import time

from dask.distributed import Client, LocalCluster

import swarm_rmp
import swarm_rmp.dask


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rollouts", type=int, default=100_000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--shards", type=int, default=None, help="default: two per worker")
    parser.add_argument("--out", default="dask-goal-swap")
    parser.add_argument("--check", action="store_true", help="compare with one process's result")
    args = parser.parse_args()

    scenario = swarm_rmp.Scenario.builtin("goal-swap-decentralized")
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        started = time.perf_counter()
        result = swarm_rmp.dask.montecarlo(scenario, args.rollouts, args.seed, client, shards=args.shards)
        wall = time.perf_counter() - started
    result.save(args.out)
    s = result.summary
    print(f"{s['rollouts']} rollouts on {args.workers} workers in {wall:.1f} s ({s['rollouts'] / wall:.0f}/s): "
          f"collision probability {s['collision_probability']:.4f} {s['collision_ci95']}, "
          f"success {s['success_probability']:.4f} {s['success_ci95']}; wrote {args.out}/histograms.svg")
    if args.check:
        single = scenario.montecarlo(args.rollouts, args.seed)
        same = single.csv == result.csv
        print("the same rows as one process:", same)
        if not same:
            raise SystemExit(1)


if __name__ == "__main__":
    main()
