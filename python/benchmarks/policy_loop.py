"""The cost of a control loop written in Python around ``policy.accel``, against the same loop
inside Rust (``policy.euler``): 1,000 semi-implicit Euler steps of ``random-goals`` with 1,000
robots on the CPU backend, each loop timed ``--repeats`` times (the best kept), both in one
run. Prints JSON with the two times and their ratio.

    python python/benchmarks/policy_loop.py [--robots 1000] [--steps 1000] [--backend cpu]
"""

import argparse
import json
import time

import numpy as np

import swarm_rmp


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=1000)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--backend", default="cpu")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    scenario = swarm_rmp.Scenario.builtin("random-goals", robots=args.robots)
    policy = scenario.policy(backend=args.backend)
    dt = scenario.dt

    def python_loop():
        x, v = scenario.positions.copy(), scenario.velocities.copy()
        for k in range(args.steps):
            v += dt * policy.accel(x, v, k * dt)
            x += dt * v
        return x, v

    def rust_loop():
        return policy.euler(scenario.positions, scenario.velocities, dt, args.steps)

    times = {}
    for name, loop in (("python_loop", python_loop), ("rust_loop", rust_loop)):
        best = float("inf")
        for _ in range(args.repeats):
            started = time.perf_counter()
            result = loop()
            best = min(best, time.perf_counter() - started)
        times[name] = (best, result)
    (py, (px, pv)), (rs, (rx, rv)) = times["python_loop"], times["rust_loop"]
    print(json.dumps({
        "scenario": "random-goals", "robots": args.robots, "steps": args.steps, "backend": args.backend,
        "python_loop_seconds": py, "rust_loop_seconds": rs, "ratio": py / rs,
        "same_final_state": bool(np.array_equal(px, rx) and np.array_equal(pv, rv)),
    }))


if __name__ == "__main__":
    main()
