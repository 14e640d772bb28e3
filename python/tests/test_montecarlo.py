"""Monte Carlo studies from Python against `swarm-rmp montecarlo`: the same rows and
statistics; shards merged equal one run; results survive pickling (as Dask moves them)."""

import json
import pickle

import numpy as np
import pytest

import swarm_rmp
from swarm_rmp import Scenario


def study(**kwargs):
    return Scenario.builtin("goal-swap-decentralized").montecarlo(12, 3, duration=1.0, **kwargs)


def test_rows_and_summary_are_the_cli_s(cli, tmp_path):
    code, _, err = cli("montecarlo", "goal-swap-decentralized", "--rollouts", 12, "--seed", 3,
                       "--duration", 1.0, "--quiet", "--out", tmp_path)
    assert code == 0, err
    result = study()
    assert result.csv == (tmp_path / "rollouts.csv").read_text()
    expected, got = json.loads((tmp_path / "summary.json").read_text()), result.summary
    for summary in (expected, got):
        for timing in ("wall_seconds", "rollouts_per_second", "robot_steps_per_second"):
            summary.pop(timing)
    assert got == expected


def test_columns_hold_the_rows():
    result = study()
    columns = result.rollouts
    assert list(columns)[:3] == ["index", "collision[0].eta", "min_pair_distance"]
    assert columns["index"].dtype == np.int64 and list(columns["index"]) == list(range(12))
    assert columns["min_pair_distance"].dtype == np.float64 and len(result) == 12
    # An empty cell (no collision) is NaN; the CSV's first data row has the same numbers.
    assert np.isnan(columns["first_collision_time"]).all()
    first = result.csv.splitlines()[1].split(",")
    assert float(first[2]) == columns["min_pair_distance"][0]
    assert columns["failure"] == [None] * 12


def test_shards_merge_into_the_unsharded_result():
    whole = study()
    parts = [study(shard=(k, 3), batch=2) for k in range(3)]
    merged = swarm_rmp.merge(parts)
    assert merged.csv == whole.csv
    assert merged.summary["collision_ci95"] == whole.summary["collision_ci95"]
    with pytest.raises(ValueError, match="rollout 0 is in more than one"):
        swarm_rmp.merge([parts[0], parts[0]])


def test_results_pickle_as_their_files(tmp_path):
    result = study()
    again = pickle.loads(pickle.dumps(result))
    assert again.csv == result.csv and again.summary == result.summary
    result.save(tmp_path)
    # goal-swap-decentralized varies a parameter: its panel against the outcome too.
    files = {"rollouts.csv", "summary.json", "histograms.svg", "parameters.svg", "study.html"}
    assert {p.name for p in tmp_path.iterdir()} == files


def test_to_pandas():
    pandas = pytest.importorskip("pandas")
    frame = study().to_pandas()
    assert isinstance(frame, pandas.DataFrame) and len(frame) == 12


def test_bad_requests_are_named():
    s = Scenario.builtin("goal-swap-decentralized")
    with pytest.raises(ValueError, match="invalid rollouts"):
        s.montecarlo(0, 1)
    with pytest.raises(ValueError, match="invalid shard: K/N needs"):
        s.montecarlo(10, 1, shard=(3, 2))


def test_a_study_without_randomization_is_refused_and_sigmas_are_keywords():
    s = Scenario.builtin("circle-swap", robots=12)
    with pytest.raises(ValueError, match="has no randomization") as refused:
        s.montecarlo(4, 1, duration=0.5)
    assert "give the study position_sigma, velocity_sigma, goal_sigma or sensing_sigma" in str(refused.value)
    assert "[montecarlo]\nposition_sigma = 0.01" in str(refused.value)
    noisy = s.montecarlo(4, 1, duration=0.5, position_sigma=0.01)
    assert noisy.summary["sigmas"] == {"position": 0.01, "velocity": 0.0, "goal": 0.0, "sensing": 0.0}
    assert len(set(noisy.rollouts["min_pair_distance"])) > 1
    with pytest.raises(ValueError, match="invalid goal_sigma: must be a number of at least 0"):
        s.montecarlo(4, 1, goal_sigma=-1.0)


def test_a_misspelled_builtin_gets_a_did_you_mean():
    with pytest.raises(ValueError, match="did you mean `circle-swap`"):
        Scenario.builtin("cirle-swap")


def test_kept_rollouts_are_the_cli_s_and_saved_as_it_writes_them(cli, tmp_path):
    code, _, err = cli("montecarlo", "goal-swap-decentralized", "--rollouts", 12, "--seed", 3,
                       "--duration", 1.0, "--quiet", "--keep", 2, "--out", tmp_path / "cli")
    assert code == 0, err
    result = study(keep=2)
    kept = result.kept
    cli_kept = sorted(p.name for p in (tmp_path / "cli").iterdir() if p.name.startswith("rollout-"))
    assert sorted(f"rollout-{r}" for r in kept) == cli_kept
    worst = next(iter(kept))
    run = kept[worst]
    assert run.x.shape[1:] == (3, 2) and "of 3 robots home" in run.outcome
    result.save(tmp_path / "py")
    for name in cli_kept:
        for file in ("trajectory.csv", "trajectory.npz", "viewer.html"):
            assert (tmp_path / "py" / name / file).read_bytes() == (tmp_path / "cli" / name / file).read_bytes()
    page = (tmp_path / "py" / "study.html").read_text()
    assert f'href="rollout-{worst}/viewer.html"' in page
    # Without keep=, nothing is kept.
    assert study().kept == {}


def test_a_shard_says_it_is_part_of_a_study():
    assert study().warnings == []
    part = study(shard=(0, 3))
    assert part.warnings == ["the results hold 4 of the study's 12 rollouts (ranges [[0, 4]])"]


def test_a_failed_rollout_is_kept_up_to_its_failure(tmp_path):
    # Velocities of 10^5 m/s: every rollout diverges within its first steps.
    wild = Scenario.builtin("goal-swap-decentralized").montecarlo(4, 3, duration=1.0, velocity_sigma=1e5, keep=2)
    assert wild.summary["failures"] == 4
    assert len(wild.kept) == 2 and wild.warnings == []
    for index, run in wild.kept.items():
        assert "diverged at step" in run.summary["failure"]
        assert run.outcome.startswith("failed, states kept up to its failure")
        assert np.isfinite(run.x).all() and len(run.t) >= 1
    wild.save(tmp_path)
    worst = next(iter(wild.kept))
    assert json.loads((tmp_path / f"rollout-{worst}" / "summary.json").read_text())["failure"]
    assert f'href="rollout-{worst}/viewer.html"' in (tmp_path / "study.html").read_text()
