"""Riemannian Motion Policies for robot swarms, from Python, on numpy arrays.

The scenarios, accelerations, runs and Monte Carlo studies of the ``swarm-rmp`` command, with
the same numbers (digit for digit) and the same error messages, and a policy to call from a
control loop of one's own.

>>> import numpy as np, swarm_rmp
>>> s = swarm_rmp.Scenario.builtin("goal-swap-decentralized")
>>> s.robots, s.dim, s.framework
(3, 2, 'decentralized')
>>> a = s.accel(s.positions, s.velocities)            # (3, 2) float64
>>> run = s.run(duration=2.0)                          # run.t (T,), run.x and run.v (T, 3, 2)
>>> run.x.shape, run.summary["collisions"]
((201, 3, 2), 0)
>>> study = s.montecarlo(rollouts=20, seed=1)          # rows as numpy columns, and statistics
>>> len(study.rollouts["min_pair_distance"]), study.summary["rollouts"]
(20, 20)
>>> policy = s.policy(backend="cpu")                   # for a loop of one's own
>>> np.array_equal(policy.accel(s.positions, s.velocities, 0.0), a)
True
"""

from ._native import MonteCarloResult, Policy, RunResult, Scenario, builtins, merge
from .errors import DeviceError, FileError, InputError, SimulationError, SwarmRmpError

__all__ = [
    "Scenario",
    "RunResult",
    "MonteCarloResult",
    "Policy",
    "builtins",
    "merge",
    "SwarmRmpError",
    "InputError",
    "SimulationError",
    "DeviceError",
    "FileError",
]
