"""The built-in ``robotarium-formation`` (unicycles driven inside the library) against the
Python control loop of ``python/examples/formation_unicycle.py`` on the same scenario."""

import importlib.util
import pathlib

import numpy as np
import pytest

import swarm_rmp

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "formation_unicycle.py"


def example():
    spec = importlib.util.spec_from_file_location("formation_unicycle", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("backend", ["reference", "cpu"])
def test_robotarium_formation_is_the_example_loop(backend):
    loop = example()
    scenario = swarm_rmp.Scenario.builtin("robotarium-formation")
    assert scenario.kinds == ["unicycle"] * 5
    steps, dt = 750, 0.033
    run = scenario.run(backend=backend, every=1)
    assert run.x.shape == (steps + 1, 5, 2) and run.headings.shape == (steps + 1, 5, 3)
    states = list(loop.drive(scenario, steps, dt, backend="reference"))
    points = np.array([p for _, p, _ in states])
    headings = np.array([poses[:, 2] for _, _, poses in states])
    # The same arithmetic in another order (numpy's, and the pose kept as the look-ahead point
    # here): rounding, some 1e-16 a step, grown over 750 steps of a stable formation.
    assert np.abs(run.x - points).max() < 1e-12
    assert np.abs(run.headings[-1, :, 0] - headings[-1]).max() < 1e-12
    # The leader reaches its goal (0.7, 0.85) in the Robotarium's arena (±1.6 m × ±1 m).
    assert np.linalg.norm(run.x[-1, 0] - [0.7, 0.85]) < 0.01
    assert np.all(np.abs(run.x[..., 0]) < 1.6) and np.all(np.abs(run.x[..., 1]) < 1.0)
    # The commands stay within the GRITSBot's limits (this slow formation never reaches them:
    # no clip, as the summary says).
    assert np.abs(run.headings[..., 1]).max() <= 0.2 and np.abs(run.headings[..., 2]).max() <= 3.6
    assert not run.summary["limits_active"]


def test_the_robotarium_simulator_accepts_the_experiment():
    # python/examples/robotarium_formation.py in the Robotarium's own simulator (rps): its
    # checks of the arena, collisions and actuator limits report no errors, and the leader
    # ends at its goal (0.7, 0.85).
    import os
    import subprocess
    import sys

    example = EXAMPLE.parent / "robotarium_formation.py"
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, str(example)], capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "No errors in your simulation!" in done.stdout, done.stdout
    leader = done.stdout.split("leader at [")[1].split("]")[0].split()
    assert np.linalg.norm(np.array(leader, dtype=float) - [0.7, 0.85]) < 0.01, done.stdout
