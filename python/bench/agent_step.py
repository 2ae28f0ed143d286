"""The per-step cost of your own guidance from Python (docs/python.md "Your own guidance").

    python python/bench/agent_step.py [--runs R]

Flies the same random runs over the bundled single-building map (kinematic aircraft, one
thread) three ways and prints the CPU time per simulation step of each:

- ``thesis``: the built-in thesis mode, all in Rust (the simulator's own step with a guidance);
- ``python no-op, rays`` / ``python no-op, scan``: a Python guidance that only returns a
  constant command, reading the ray or the scan sensor: the simulator's step plus the cost
  of calling into Python (building the observation, the call, reading the command back);
- ``python pursuit, scan``: a Python guidance that steers for the target and away from
  close walls with numpy, as a user's first guidance might.

The difference between a no-op's step and the built-in mode's is the overhead of a Python
guidance per step. Steps are counted from the flights' times (``time_s / dt``).
"""

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

import mavguide

MAP = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "single-building.geojson")
DT_S = 0.01


def noop(obs: mavguide.Observation) -> float:
    return 0.1


def pursuit(obs: mavguide.Observation) -> float:
    assert obs.ranges is not None and obs.ray_offsets_rad is not None
    ahead = np.abs(obs.ray_offsets_rad) < 0.3
    if np.min(obs.ranges[ahead]) < 10.0:
        return obs.max_yaw_rate_rps
    return float(np.clip(2.0 * obs.target_bearing_rad, -obs.max_yaw_rate_rps, obs.max_yaw_rate_rps))


def per_step(runs: int, **kwargs: object) -> "tuple[float, int]":
    """CPU microseconds per step, and the steps flown."""
    common = dict(map=MAP, protocol="random", runs=runs, seed=3, min_distance=100,
                  area=(-150, -150, 150, 150), threads=1, max_time=60)
    common.update(kwargs)
    t = time.process_time()
    frame = mavguide.batch(**common)  # type: ignore[arg-type]
    cpu = time.process_time() - t
    steps = int(round(float(frame["time_s"].sum()) / DT_S))
    return 1e6 * cpu / steps, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=32)
    a = parser.parse_args()
    cases = [
        ("thesis (built in)", dict(guidance="thesis")),
        ("python no-op, rays", dict(guidance=noop, sensor="rays")),
        ("python no-op, scan", dict(guidance=noop, sensor="scan")),
        ("python pursuit, scan", dict(guidance=pursuit, sensor="scan")),
    ]
    print(f"{'guidance':<22} {'steps':>8} {'us/step':>8}")
    for name, kwargs in cases:
        us, steps = per_step(a.runs, **kwargs)
        print(f"{name:<22} {steps:>8} {us:>8.2f}")


if __name__ == "__main__":
    main()
