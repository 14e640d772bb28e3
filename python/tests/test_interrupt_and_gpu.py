"""Long calls honour Ctrl-C (they raise KeyboardInterrupt long before they would end), and the
GPU backend (lavapipe where there is no GPU) gives the CLI's digits or the CLI's error."""

import signal
import subprocess
import sys
import time

import pytest

from swarm_rmp import Scenario, SwarmRmpError

# Each call below runs for minutes when left alone (100,000 rollouts at about 350 per second;
# 10^7 steps), so returning within this many seconds of the signal can only be the interrupt.
# It leaves room for a slow, shared CI machine: the stop is checked every 100 steps.
PROMPT = 60.0

LONG_CALLS = {
    "montecarlo": "s.montecarlo(100_000, seed=1)",
    "run": "s.run(duration=100_000.0, every=100_000)",
}


@pytest.mark.parametrize("call", sorted(LONG_CALLS))
def test_ctrl_c_stops_a_long_call(call):
    script = (
        "import sys, time, swarm_rmp\n"
        "s = swarm_rmp.Scenario.builtin('goal-swap-decentralized')\n"
        "print('started', flush=True)\n"
        "try:\n"
        f"    {LONG_CALLS[call]}\n"
        "    print('finished', flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "started"
        time.sleep(1.0)
        child.send_signal(signal.SIGINT)
        signalled = time.monotonic()
        out, _ = child.communicate(timeout=PROMPT)
        assert out.strip() == "interrupted", out
        assert time.monotonic() - signalled < PROMPT
    finally:
        child.kill()


@pytest.mark.parametrize("framework", ["centralized", "decentralized"])
def test_gpu_accel_has_the_digits_of_the_cli(cli, framework):
    name = "goal-swap-rmpa" if framework == "centralized" else "goal-swap-decentralized"
    code, out, err = cli("accel", name, "--backend", "gpu")
    s = Scenario.builtin(name)
    if code != 0:
        # No adapter here: Python refuses with the CLI's message.
        with pytest.raises(SwarmRmpError) as refused:
            s.accel(s.positions, s.velocities, backend="gpu")
        assert f"error: {refused.value}" == err.strip().splitlines()[-1]
        return
    a = s.accel(s.positions, s.velocities, backend="gpu")
    rows = [line.split(",") for line in out.strip().splitlines()[1:]]
    # One adapter, one shader, one order of operations: the same floats, printed to 17 digits.
    assert a.tolist() == [[float(c) for c in row[1:]] for row in rows]
