"""The stepping interface: `policy.accel` in a user's loop equals the scenario's accelerations,
and its Euler loop in Python equals the same loop inside Rust."""

import numpy as np
import pytest

from swarm_rmp import InputError, Scenario


@pytest.mark.parametrize("backend", ["reference", "cpu"])
def test_policy_accel_at_any_state_and_time(backend):
    s = Scenario.builtin("cyclic-pursuit")
    policy = s.policy(backend=backend)
    rng = np.random.default_rng(1)
    for t in (0.0, 0.7):
        x = s.positions + 0.05 * rng.standard_normal(s.positions.shape)
        v = 0.1 * rng.standard_normal(s.positions.shape)
        a = policy.accel(x, v, t)
        assert a.shape == (s.robots, s.dim)
        np.testing.assert_allclose(a, s.accel(x, v, t, backend="reference"), rtol=1e-10, atol=1e-12)


def test_a_python_loop_equals_the_loop_inside_rust():
    s = Scenario.builtin("goal-swap-decentralized")
    policy = s.policy()
    x, v, dt = s.positions.copy(), s.velocities.copy(), 0.01
    for k in range(200):
        v += dt * policy.accel(x, v, k * dt)
        x += dt * v
    rx, rv = policy.euler(s.positions, s.velocities, dt, 200)
    assert np.array_equal(x, rx) and np.array_equal(v, rv)


def test_policy_refuses_bad_states():
    s = Scenario.builtin("goal-swap-decentralized")
    policy = s.policy()
    with pytest.raises(InputError, match=r"invalid x: .*got shape \(3, 3\)"):
        policy.accel(np.zeros((3, 3)), s.velocities, 0.0)
    v = s.velocities.copy()
    v[0, 0] = np.inf
    with pytest.raises(InputError, match="invalid v: robot 0, coordinate 0 is inf"):
        policy.accel(s.positions, v, 0.0)
