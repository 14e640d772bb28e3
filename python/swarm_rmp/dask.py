"""Monte Carlo studies across machines with Dask: the shards of a study run as tasks on any
``dask.distributed`` cluster (a ``LocalCluster``, dask-jobqueue on Slurm, Kubernetes) and are
merged into exactly the result of one ``Scenario.montecarlo`` call with the same seed (rows
bit-identical on one backend).

A scenario travels as its TOML text, so workers need only this package. A shard is a pure
function of the study and its index: a task that fails (a worker lost mid-run) is run again
by Dask, and the merge refuses a rollout that comes twice.

Needs ``pip install "./python[dask]"``.

>>> from dask.distributed import Client, LocalCluster     # doctest: +SKIP
>>> import swarm_rmp, swarm_rmp.dask                       # doctest: +SKIP
>>> client = Client(LocalCluster(n_workers=2, threads_per_worker=1))   # doctest: +SKIP
>>> s = swarm_rmp.Scenario.builtin("goal-swap-decentralized")          # doctest: +SKIP
>>> study = swarm_rmp.dask.montecarlo(s, 1000, seed=1, client=client, shards=4)  # doctest: +SKIP
"""

from . import Scenario, merge
from .errors import InputError


def run_shard(text, name, rollouts, seed, shard, shards, backend, batch, options):
    """Shard ``shard`` of ``shards`` of the study: the task each worker runs."""
    scenario = Scenario.from_toml(text, name=name)
    return scenario.montecarlo(rollouts, seed, backend=backend, batch=batch, shard=(shard, shards), **options)


def montecarlo(scenario, rollouts, seed, client, shards=None, backend="cpu", batch=None, retries=3, **options):
    """Runs ``rollouts`` rollouts of ``scenario`` with ``seed`` as ``shards`` tasks on the
    Dask ``client`` (default: two per worker) and merges them.

    Each task may be retried ``retries`` times (a worker that dies, a task that fails);
    ``options`` (``duration``, ``dt``, ``integrator``, ``framework``, ``precision``) are
    passed on to every shard. Returns a :class:`swarm_rmp.MonteCarloResult` equal to
    ``scenario.montecarlo(rollouts, seed, backend=backend, **options)`` but for its wall time.
    """
    if shards is None:
        shards = max(1, 2 * len(client.scheduler_info().get("workers", {})))
    if shards < 1 or shards > rollouts:
        raise InputError(f"shards: expected 1 to {rollouts} (the rollouts), got {shards}")
    text, name = scenario.to_toml(), scenario.name
    futures = [
        client.submit(
            run_shard,
            text,
            name,
            rollouts,
            seed,
            k,
            shards,
            backend,
            batch,
            options,
            key=f"swarm-rmp-{name}-seed{seed}-r{rollouts}-shard{k}of{shards}",
            retries=retries,
            pure=False,
        )
        for k in range(shards)
    ]
    return merge(client.gather(futures))
