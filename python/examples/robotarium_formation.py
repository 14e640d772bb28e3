"""The paper's formation experiment in the Robotarium's own Python simulator.

The same loop as ``formation_unicycle.py``, with the Robotarium doing the unicycle side: its
``uni_to_si_states`` gives the look-ahead points, the RMP policy their accelerations, and its
``si_to_uni_dyn`` turns the integrated point velocities into commands that it clips and steps
(0.033 s). The built-in ``robotarium-formation`` lies in the Robotarium's 3.2 m x 2 m arena,
and is this experiment run inside the library (``swarm-rmp run robotarium-formation``).

    pip install robotarium_python_simulator    # the simulator (rps)
    python python/examples/robotarium_formation.py [--show]
"""

import argparse

import numpy as np
import rps.robotarium as robotarium
from rps.utilities.transformations import create_si_to_uni_mapping

import swarm_rmp

def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--show", action="store_true", help="draw the arena (matplotlib)")
    parser.add_argument("--steps", type=int, default=750)
    args = parser.parse_args()

    scenario = swarm_rmp.Scenario.builtin("robotarium-formation")
    policy = scenario.policy(backend="cpu")
    n = scenario.robots
    si_to_uni_dyn, uni_to_si_states = create_si_to_uni_mapping()
    start = np.vstack([(scenario.positions - [0.05, 0.0]).T, np.zeros(n)])  # facing right
    r = robotarium.Robotarium(number_of_robots=n, show_figure=args.show, sim_in_real_time=args.show,
                              initial_conditions=start)
    side = np.linalg.norm(scenario.positions[0] - scenario.positions[1])
    dt = 0.033
    previous, worst = None, 0.0
    for k in range(args.steps):
        poses = r.get_poses()  # once per step, as the Robotarium requires
        points = uni_to_si_states(poses).T  # (N, 2)
        velocities = np.zeros_like(points) if previous is None else (points - previous) / dt
        desired = velocities + dt * policy.accel(points, velocities, k * dt)
        r.set_velocities(np.arange(n), si_to_uni_dyn(desired.T, poses))
        r.step()
        previous = points
        worst = max(worst, max(abs(np.linalg.norm(points[i] - points[(i + 1) % n]) - side) / side for i in range(n)))
    print(f"leader at {points[0].round(3)} of goal (0.7, 0.85); "
          f"largest relative edge error {worst:.3f}")
    r.call_at_scripts_end()


if __name__ == "__main__":
    main()
