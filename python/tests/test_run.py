"""Runs from Python against `swarm-rmp run`: the same summary (wall time aside), the same
files, the trajectory as arrays."""

import json

import numpy as np
import pytest

from swarm_rmp import Scenario, SimulationError


@pytest.mark.parametrize("backend", ["reference", "cpu"])
def test_run_summary_and_files_are_the_cli_s(cli, tmp_path, backend):
    code, _, err = cli("run", "goal-swap-decentralized", "--duration", "1.5", "--every", "10",
                       "--backend", backend, "--out", tmp_path / "cli")
    assert code == 0, err
    s = Scenario.builtin("goal-swap-decentralized")
    run = s.run(duration=1.5, every=10, backend=backend)
    expected = json.loads((tmp_path / "cli" / "summary.json").read_text())
    for summary in (expected, run.summary):
        summary.pop("wall_seconds")
    assert run.summary == expected
    # The outcome line the command prints.
    assert run.outcome in err.splitlines()
    assert "of 3 robots home" in run.outcome and run.outcome.endswith(", 1.5 s simulated"), run.outcome
    run.save(tmp_path / "py")
    for name in ("trajectory.csv", "trajectory.npz", "plot.svg", "viewer.html"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    # trajectory.npz holds the kept states as numpy reads them.
    with np.load(tmp_path / "cli" / "trajectory.npz") as arrays:
        assert sorted(arrays.files) == ["t", "v", "x"]
        np.testing.assert_array_equal(arrays["t"], run.t)
        np.testing.assert_array_equal(arrays["x"], run.x)
        np.testing.assert_array_equal(arrays["v"], run.v)
    assert (tmp_path / "py" / "plot.png").exists()
    # Jupyter shows the viewer inline.
    inline = run._repr_html_()
    assert inline.startswith("<iframe srcdoc=") and "swarm-rmp viewer" in inline and "</iframe>" in inline
    # The kept states as arrays: every 10th of 150 steps and the first.
    assert run.t.shape == (16,) and run.x.shape == (16, 3, 2) and run.v.shape == (16, 3, 2)
    np.testing.assert_array_equal(run.x[0], s.positions)
    assert run.t[-1] == pytest.approx(1.5)


def test_a_diverging_run_raises_with_the_cli_s_message(cli):
    code, _, err = cli("run", "goal-swap-rmpa", "--dt", "5", "--duration", "500", "--out", "/tmp/swarm-rmp-diverge")
    assert code != 0
    with pytest.raises(SimulationError) as e:
        Scenario.builtin("goal-swap-rmpa").run(dt=5.0, duration=500.0)
    # The same message, its suggestion in Python's words: a keyword argument, not a flag.
    assert "smaller dt than 5 s" in str(e.value) and "--" not in str(e.value)
    assert f"error: {e.value}" == err.strip().splitlines()[-1].replace("--dt", "dt")
    assert isinstance(e.value, RuntimeError)


def test_settings_are_checked_by_name():
    s = Scenario.builtin("goal-swap-rmpa")
    with pytest.raises(ValueError, match="invalid integrator"):
        s.run(integrator="leapfrog")
    with pytest.raises(ValueError, match="invalid every"):
        s.run(every=0)


def test_animate_plays_the_kept_states_in_the_plot_s_colours(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.animation import FuncAnimation
    from PIL import Image

    run = Scenario.builtin("goal-swap-decentralized").run(duration=2.0, every=10)
    anim = run.animate(frames=8, trail=3)
    assert isinstance(anim, FuncAnimation)
    anim.save(tmp_path / "run.gif", writer="pillow", fps=10)
    with Image.open(tmp_path / "run.gif") as gif:
        assert gif.n_frames == 8
    # After the last frame the dots sit at the last kept positions, one colour per robot.
    dots = anim._fig.axes[0].collections[-1]
    np.testing.assert_array_equal(np.asarray(dots.get_offsets()), run.x[-1])
    assert len({tuple(c) for c in dots.get_facecolors()}) == 3
    assert "t = 2.00 s" in anim._fig.axes[0].get_title()
    with pytest.raises(ValueError, match="invalid frames"):
        run.animate(frames=0)


def test_a_swarm_keeps_a_bounded_trajectory_unless_asked():
    # 2,000 robots over 200 steps (of 0.005 s): 402,000 states at every step; by default about 200,000.
    s = Scenario.builtin("random-goals", robots=2000)
    run = s.run(duration=1.0)
    assert run.summary["every"] == 2 and run.x.shape == (101, 2000, 2)
    assert s.run(duration=0.05, every=1).x.shape == (11, 2000, 2)


def test_errors_speak_python():
    s = Scenario.builtin("goal-swap-rmpa")
    with pytest.raises(ValueError, match=r'use backend="cpu" or backend="gpu" for f32'):
        s.run(backend="reference", precision="f32")
    with pytest.raises(ValueError, match="invalid robots: `two-teams` is not a sized built-in; robots applies to"):
        Scenario.builtin("two-teams", robots=5)
    with pytest.raises(ValueError, match=r'use duration=20.01 or a dt'):
        Scenario.builtin("goal-swap-decentralized").run(dt=0.03)


def test_a_run_that_fails_raises_with_its_states_up_to_the_failure(tmp_path):
    # Run centralized, cyclic pursuit's root metric becomes nearly singular at t ≈ 15.4 s
    # (tests/cli.rs): the CPU pipeline refuses its solve then.
    with pytest.raises(SimulationError) as e:
        Scenario.builtin("cyclic-pursuit").run(framework="centralized", duration=20.0)
    partial = e.value.partial
    assert "ill-conditioned" in str(e.value) and "ill-conditioned" in partial.summary["failure"]
    assert partial.outcome.startswith("failed, states kept up to its failure")
    assert repr(partial).startswith("<RunResult: 8 robots in 2-D, ") and "failed, states kept" in repr(partial)
    assert 15.0 < partial.t[-1] < 15.5 and np.isfinite(partial.x).all()
    partial.save(tmp_path)
    assert json.loads((tmp_path / "summary.json").read_text())["failure"] == partial.summary["failure"]
    assert (tmp_path / "viewer.html").exists()
