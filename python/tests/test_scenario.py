"""Scenarios and accelerations from Python against the `swarm-rmp` command: the same digits,
the same errors; arrays of any layout accepted, wrong ones refused by name."""

import numpy as np
import pytest

import swarm_rmp
from swarm_rmp import InputError, Scenario, SwarmRmpError

# The sized built-ins at a size that keeps the reference quick.
SIZES = {
    "circle-swap": 12,
    "random-goals": 12,
    "sphere-swap": 12,
    "crossing-flows": 12,
    "facing-lines": 12,
    "mixed-densities": 12,
}


def scenario(name):
    return Scenario.builtin(name, robots=SIZES.get(name))


def size_args(name):
    return ["--robots", SIZES[name]] if name in SIZES else []


@pytest.mark.parametrize("name", swarm_rmp.builtins())
@pytest.mark.parametrize("framework", ["centralized", "decentralized"])
@pytest.mark.parametrize("backend", ["reference", "cpu"])
def test_accel_has_the_digits_of_the_cli(cli, name, framework, backend):
    code, out, err = cli("accel", name, *size_args(name), "--framework", framework, "--backend", backend)
    s = scenario(name)
    if code != 0:
        # The CLI refused (a framework the scenario does not have): Python refuses alike, in
        # its own words (a keyword argument where the CLI names its flag).
        with pytest.raises(SwarmRmpError) as refused:
            s.accel(s.positions, s.velocities, backend=backend, framework=framework)
        said = err.strip().splitlines()[-1]
        assert f"--framework {framework}" in said
        assert f"error: {refused.value}" == said.replace(f"--framework {framework}", f'framework="{framework}"')
        return
    a = s.accel(s.positions, s.velocities, backend=backend, framework=framework)
    assert a.shape == (s.robots, s.dim) and a.dtype == np.float64
    rows = [line.split(",") for line in out.strip().splitlines()[1:]]
    # The CLI prints 17 significant digits, which read back to the very same double.
    assert a.tolist() == [[float(c) for c in row[1:]] for row in rows]


def test_properties_and_toml_round_trip():
    s = Scenario.builtin("goal-swap-decentralized")
    assert (s.name, s.robots, s.dim, s.framework, s.dt, s.duration) == (
        "goal-swap-decentralized", 3, 2, "decentralized", 0.01, 20.0)
    again = Scenario.from_toml(s.to_toml(), name=s.name)
    assert np.array_equal(again.accel(again.positions, again.velocities), s.accel(s.positions, s.velocities))
    sized = Scenario.builtin("circle-swap", robots=8)
    assert sized.robots == 8 and Scenario.from_toml(sized.to_toml()).robots == 8


def test_a_sized_builtin_takes_the_paper_leaves_on_request():
    crowd = Scenario.builtin("circle-swap", robots=8)
    paper = Scenario.builtin("circle-swap", robots=8, paper_leaves=True)
    assert "closing_weight = 0.001" in crowd.to_toml() and "cutoff = 0.5" in crowd.to_toml()
    assert "closing_weight = 1.0" in paper.to_toml() and "cutoff = 1.0" in paper.to_toml()
    assert "gyroscopic = 30.0\nanticipation = 2.0" in crowd.to_toml() and "gyroscopic" not in paper.to_toml()
    assert "frequency_bound = 200.0" in crowd.to_toml() and "frequency_bound" not in paper.to_toml()
    assert "dt = 0.005" in crowd.to_toml() and "dt = 0.01" in paper.to_toml()
    assert np.array_equal(crowd.positions, paper.positions)
    with pytest.raises(ValueError, match="paper_leaves"):
        Scenario.builtin("goal-swap-rmpa", paper_leaves=True)


def test_load_reads_a_file(tmp_path):
    path = tmp_path / "swap.toml"
    path.write_text(Scenario.builtin("goal-swap-rmpa").to_toml())
    s = Scenario.load(path)
    assert s.name == "swap" and s.robots == 3
    with pytest.raises(swarm_rmp.FileError, match="nowhere.toml"):
        Scenario.load(tmp_path / "nowhere.toml")


def test_any_array_layout_gives_the_same_accelerations():
    s = Scenario.builtin("formation-rmpa")
    x, v = s.positions, s.velocities + 0.1
    expected = s.accel(x, v)
    wide = np.zeros((s.robots, 2 * s.dim))
    wide[:, ::2] = x  # a non-contiguous view
    for x_like in (np.asfortranarray(x), wide[:, ::2], x.tolist(), x.astype(">f8")):
        assert np.array_equal(s.accel(x_like, v), expected)
    # Integers are converted once to float64.
    assert np.array_equal(s.accel(np.zeros((s.robots, s.dim), dtype=np.int64), v),
                          s.accel(np.zeros((s.robots, s.dim)), v))


def test_bad_states_are_refused_naming_the_argument():
    s = Scenario.builtin("goal-swap-decentralized")
    x, v = s.positions, s.velocities
    with pytest.raises(InputError, match=r"invalid x: expected an array of shape \(3, 2\).*got shape \(3, 3\)"):
        s.accel(np.zeros((3, 3)), v)
    with pytest.raises(InputError, match=r"invalid v: .*got shape \(4, 2\)"):
        s.accel(x, np.zeros((4, 2)))
    bad = x.copy()
    bad[2, 1] = np.nan
    with pytest.raises(InputError, match="invalid x: robot 2, coordinate 1 is NaN"):
        s.accel(bad, v)
    with pytest.raises(ValueError, match='invalid backend: expected one of "reference", "cpu", "gpu", got "cuda"'):
        s.accel(x, v, backend="cuda")


def test_bad_scenarios_name_the_key_and_line():
    text = Scenario.builtin("goal-swap-decentralized").to_toml().replace("eta = 0.2", "eta = -0.2", 1)
    with pytest.raises(InputError) as e:
        Scenario.from_toml(text)
    assert "eta" in str(e.value) and "line" in str(e.value)
    with pytest.raises(ValueError, match="no built-in scenario `nope`"):
        Scenario.builtin("nope")


def test_a_flat_or_misshapen_state_is_named_with_the_shape_expected():
    s = Scenario.builtin("goal-swap-decentralized")
    expected = r"invalid x: expected an array of shape \(3, 2\): one row per robot, one column per coordinate; got shape "
    with pytest.raises(ValueError, match=expected + r"\(6,\)"):
        s.accel(s.positions.ravel(), s.velocities)
    with pytest.raises(ValueError, match=expected + r"\(3, 2, 1\)"):
        s.accel(s.positions[..., None], s.velocities)
    policy = s.policy(backend="cpu")
    with pytest.raises(ValueError, match=r"invalid v: expected an array of shape \(3, 2\)"):
        policy.accel(s.positions, s.velocities.ravel(), 0.0)


def test_radii_are_the_robots_sizes_where_every_robot_gives_one():
    assert Scenario.builtin("goal-swap-decentralized").radii is None
    text = Scenario.builtin("goal-swap-decentralized").to_toml()
    sized = text.replace("[[robot]]\n", "[[robot]]\nradius = 0.1\n")
    s = Scenario.from_toml(sized)
    assert s.radii.tolist() == [0.1] * s.robots
    # One robot without a radius: none are given.
    partly = text.replace("[[robot]]\n", "[[robot]]\nradius = 0.1\n", 1)
    assert Scenario.from_toml(partly).radii is None


def test_kinds_name_each_robots_kind():
    assert Scenario.builtin("goal-swap-decentralized").kinds == ["point"] * 3
    assert Scenario.builtin("mixed-team-3d").kinds == ["ground"] * 3 + ["point"] * 3
