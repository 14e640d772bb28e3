"""Monte Carlo on Dask: shards on a LocalCluster merge into exactly one process's result, and
a shard whose task fails is run again, never merged twice."""

import pathlib

import pytest

distributed = pytest.importorskip("dask.distributed")

import swarm_rmp  # noqa: E402
import swarm_rmp.dask  # noqa: E402
from swarm_rmp import Scenario  # noqa: E402

SCENARIO = "goal-swap-decentralized"


def single():
    return Scenario.builtin(SCENARIO).montecarlo(16, 5, duration=1.0)


def test_four_shards_on_two_workers_equal_one_run():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            result = swarm_rmp.dask.montecarlo(Scenario.builtin(SCENARIO), 16, 5, client, shards=4, duration=1.0)
    expected = single()
    assert result.csv == expected.csv
    assert result.summary["complete"] and result.summary["rollouts"] == 16
    assert result.summary["success_ci95"] == expected.summary["success_ci95"]


def test_a_failed_shard_is_retried_and_merged_once(tmp_path, monkeypatch):
    marker = pathlib.Path(tmp_path) / "failed-once"
    real = swarm_rmp.dask.run_shard

    def flaky(*args):
        # Shard 1's first attempt dies mid-study, as a lost worker would.
        if args[4] == 1 and not marker.exists():
            marker.write_text("")
            raise RuntimeError("worker lost")
        return real(*args)

    monkeypatch.setattr(swarm_rmp.dask, "run_shard", flaky)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            result = swarm_rmp.dask.montecarlo(Scenario.builtin(SCENARIO), 16, 5, client, shards=4, duration=1.0)
    assert marker.exists()
    assert result.csv == single().csv


@pytest.mark.parametrize("shards", [0, 17])
def test_shards_out_of_range_are_refused_by_name(shards):
    # Checked before the client is asked anything.
    with pytest.raises(swarm_rmp.InputError, match=rf"shards: expected 1 to 16 \(the rollouts\), got {shards}"):
        swarm_rmp.dask.montecarlo(Scenario.builtin(SCENARIO), 16, 5, client=None, shards=shards)
