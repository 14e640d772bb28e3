"""The paper's formation experiment driven from a Python control loop, as on the Robotarium.

Five unicycle robots keep a pentagon (distance RMPa on its edges) while robot 0 is led to a
goal. Each control step reads the robots' poses, asks the RMP policy for the accelerations of
the points a little ahead of each robot (``policy.accel``), integrates them into desired point
velocities, and turns those into unicycle commands (linear speed v, turn rate w) with the
Robotarium's single-integrator-to-unicycle map: the point p = (x, y) + l (cos t, sin t) moves
with p' = R(t) (v, l w), so (v, w) = (cos t ux + sin t uy, (-sin t ux + cos t uy) / l).
Commands are clipped to the Robotarium's limits. Plain numpy; writes formation.csv. The
built-in ``robotarium-formation`` runs this loop inside the library, on every backend
(``python/tests/test_unicycle.py`` checks the two against each other).

    python python/examples/formation_unicycle.py
"""

import numpy as np

import swarm_rmp

LOOKAHEAD = 0.05  # m, the point each robot steers (the Robotarium's projection distance)
MAX_SPEED = 0.2  # m/s, a Robotarium GRITSBot's
MAX_TURN = 3.6  # rad/s


def unicycle_commands(poses, u):
    """(v, w) per robot that move each look-ahead point with velocity u (N, 2)."""
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    v = c * u[:, 0] + s * u[:, 1]
    w = (-s * u[:, 0] + c * u[:, 1]) / LOOKAHEAD
    return np.clip(v, -MAX_SPEED, MAX_SPEED), np.clip(w, -MAX_TURN, MAX_TURN)


def points(poses):
    """The look-ahead points (N, 2) of poses (N, 3)."""
    return poses[:, :2] + LOOKAHEAD * np.stack([np.cos(poses[:, 2]), np.sin(poses[:, 2])], axis=1)


def point_velocities(poses, v, w):
    """Their velocities under commands (v, w)."""
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    return np.stack([v * c - LOOKAHEAD * w * s, v * s + LOOKAHEAD * w * c], axis=1)


def drive(scenario, steps, dt, backend="cpu"):
    """The loop: `steps` steps of `dt` of the scenario's robots as unicycles facing right,
    placed so that their look-ahead points are its start. Yields each step's look-ahead
    points (before it) and, after the last step, the final ones and the final poses."""
    policy = scenario.policy(backend=backend)
    poses = np.zeros((scenario.robots, 3))
    poses[:, :2] = scenario.positions - [LOOKAHEAD, 0.0]
    u = np.zeros((scenario.robots, 2))
    for k in range(steps):
        p = points(poses)
        yield k * dt, p, poses
        a = policy.accel(p, u, k * dt)
        u = u + dt * a  # the desired point velocities
        v, w = unicycle_commands(poses, u)
        u = point_velocities(poses, v, w)  # what the clipped commands really give
        poses[:, 0] += dt * v * np.cos(poses[:, 2])
        poses[:, 1] += dt * v * np.sin(poses[:, 2])
        poses[:, 2] += dt * w
    yield steps * dt, points(poses), poses


def main(duration=25.0, dt=0.033):  # the Robotarium steps at 30 Hz
    scenario = swarm_rmp.Scenario.builtin("formation-rmpa")
    edges = [(i, (i + 1) % 5) for i in range(5)]
    side = np.linalg.norm(scenario.positions[0] - scenario.positions[1])
    rows = []
    for t, p, _ in list(drive(scenario, int(duration / dt), dt))[:-1]:
        error = max(abs(np.linalg.norm(p[i] - p[j]) - side) / side for i, j in edges)
        rows.append([t, error, *p[0]])
    np.savetxt("formation.csv", rows, delimiter=",", header="t,max_edge_error,leader_x,leader_y", comments="")
    final = rows[-1]
    print(f"after {final[0]:.1f} s: leader at ({final[2]:.3f}, {final[3]:.3f}) (goal (1.5, 1.4)), "
          f"largest relative edge error over the run {max(r[1] for r in rows):.3f}, at the end {final[1]:.4f}")


if __name__ == "__main__":
    main()
