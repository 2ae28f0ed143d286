"""Your own guidance from Python: flown by the same simulator, judged the same way, in
`fly`, `batch` and `compare` beside the built-in modes."""

import math

import numpy as np
import pandas as pd
import pytest

import mavguide

SCENARIO = "examples/single-building.toml"
MAP = "examples/single-building.geojson"
AREA = (-200, -200, 200, 200)


class Pursuit:
    """Steers for the target; turns hard right when a wall is close ahead."""

    name = "pursuit"

    def __init__(self):
        self.resets = 0
        self.seen = []

    def reset(self):
        self.resets += 1

    def step(self, obs):
        self.seen.append((obs.t_s, obs.position, None if obs.ranges is None else obs.ranges.min()))
        if obs.ranges is not None:
            ahead = np.abs(obs.ray_offsets_rad) < 0.3
            if obs.ranges[ahead].min() < 10.0:
                return obs.max_yaw_rate_rps
        return 2.0 * obs.target_bearing_rad


def test_replaying_the_thesis_commands_flies_the_thesis_flight():
    """The thesis flight's commands (as its trajectory records them, to 1e-6 rad/s), given
    back by a Python guidance, fly the same flight: same simulator, same judge."""
    ref = mavguide.fly(SCENARIO)
    commands = ref.trajectory["yaw_rate_cmd_rps"]
    run = mavguide.fly(SCENARIO, guidance=lambda obs: float(commands[round(obs.t_s / 0.01)]))
    assert (run.outcome, run.time_s) == (ref.outcome, ref.time_s)
    assert run.path_length_m == pytest.approx(ref.path_length_m, abs=1e-3)
    for name in ("east_m", "north_m"):
        assert np.allclose(run.trajectory[name], ref.trajectory[name], atol=1e-3), name
    assert run.state_sequence == ["AGENT"]
    # No scenario is recorded: `mavguide report` could not re-fly a Python guidance.
    assert "scenario" not in run.report


def test_the_observation_is_what_the_aircraft_sees(tmp_path):
    agent = Pursuit()
    run = mavguide.fly(SCENARIO, guidance=agent, sensor={"kind": "scan", "rays": 31})
    assert run.outcome == "reached"
    assert agent.resets == 1
    traj = run.trajectory
    steps = len(agent.seen)
    # One call a step, at the trajectory's times and positions (the CSV rounds to 1e-6 m).
    assert steps == len(traj["t_s"]) - 1
    t, pos, nearest = zip(*agent.seen)
    assert np.allclose(t, traj["t_s"][:steps])
    assert np.allclose([p[0] for p in pos], traj["east_m"][:steps], atol=1e-6)
    # No ray sees a wall closer than the flight ever came to one.
    assert min(nearest) >= run.min_clearance_m - 1e-9
    seen = {}
    mavguide.fly(SCENARIO, guidance=lambda o: seen.setdefault("o", o) and 0.0, sensor="scan")
    o = seen["o"]
    assert o.ranges.shape == (49,) and o.ray_offsets_rad.shape == (49,)
    assert not o.ray_offsets_rad.flags.writeable
    assert o.line_of_sight_m is None and o.direct_path_m is None
    assert o.heading_rad == 0.0 and o.position == (0.0, 0.0)
    assert o.target_distance_m == pytest.approx(math.hypot(*o.target))
    rays = []
    mavguide.fly(SCENARIO, guidance=lambda o: rays.append(o) or 0.0, sensor="rays")
    assert rays[0].ranges is None and rays[0].ray_offsets_rad is None
    # Flying north at the building 100 m ahead: the direct-path ray sees it within 20 m.
    hits = [o for o in rays if o.direct_path_m is not None]
    assert hits and all(0 < o.direct_path_m <= 20 for o in hits)
    assert all(o.direct_path_wall is not None for o in hits)
    run.plot(tmp_path / "agent.png")
    assert (tmp_path / "agent.png").stat().st_size > 0


def test_commands_are_clipped_to_the_aircraft_limit():
    run = mavguide.fly(SCENARIO, guidance=lambda o: 100.0)
    cmd = run.trajectory["yaw_rate_cmd_rps"]
    assert np.allclose(cmd[:-1], 2.0)  # the kinematic aircraft's 2 rad/s


def test_a_python_guidance_is_compared_with_the_built_in_modes():
    agent = Pursuit()
    frame = mavguide.compare(map=MAP, guidance=["thesis", agent], spacing=100, area=AREA)
    thesis = frame[frame.guidance == "thesis"].reset_index(drop=True)
    mine = frame[frame.guidance == "pursuit"].reset_index(drop=True)
    assert len(mine) == len(thesis) > 0
    # The same runs, judged against the same optimum.
    for c in ("index", "start_east_m", "start_north_m", "target_east_m", "optimal_length_m"):
        pd.testing.assert_series_equal(mine[c], thesis[c])
    assert agent.resets == len(mine)
    assert (mine["scenario"] == "").all() and thesis["scenario"].iloc[0] != ""
    modes = [g["mode"] for g in frame.attrs["summary"]["maps"][0]["guidance"]]
    assert modes == ["thesis", "pursuit"]
    reached = mine.outcome == "reached"
    assert np.array_equal(mine.spl[reached] > 0, np.ones(reached.sum(), bool))
    # The same as a batch of it alone, and as a dict names it.
    alone = mavguide.batch(map=MAP, guidance=Pursuit(), spacing=100, area=AREA)
    pd.testing.assert_frame_equal(alone.drop(columns="scenario"),
                                  mine.drop(columns=["map", "guidance", "scenario"]))
    named = mavguide.compare(map=MAP, guidance={"mine": Pursuit()}, spacing=100, area=AREA)
    assert set(named.guidance) == {"mine"}


def test_a_python_guidance_is_deterministic():
    a = mavguide.batch(map=MAP, guidance=Pursuit(), protocol="random", runs=4, area=AREA)
    b = mavguide.batch(map=MAP, guidance=Pursuit(), protocol="random", runs=4, area=AREA)
    pd.testing.assert_frame_equal(a, b)


def test_its_errors_reach_the_caller():
    def fails(obs):
        if obs.t_s > 0.5:
            raise KeyError("mine")
        return 0.0

    with pytest.raises(KeyError, match="mine"):
        mavguide.fly(SCENARIO, guidance=fails)
    with pytest.raises(KeyError, match="mine"):
        mavguide.batch(map=MAP, guidance=fails, spacing=100, area=AREA)
    with pytest.raises(mavguide.InputError, match="step returned NaN at t = 0 s"):
        mavguide.fly(SCENARIO, guidance=lambda o: float("nan"))
    with pytest.raises(mavguide.InputError, match="step returned 'left' at t = 0 s"):
        mavguide.fly(SCENARIO, guidance=lambda o: "left")

    class Broken:
        def reset(self):
            raise RuntimeError("no reset")

        def step(self, obs):
            return 0.0

    with pytest.raises(RuntimeError, match="no reset"):
        mavguide.fly(SCENARIO, guidance=Broken())
    with pytest.raises(mavguide.InputError, match="`thesis` cannot name a Python guidance"):
        mavguide.compare(map=MAP, guidance=[("thesis", Pursuit())])
    with pytest.raises(mavguide.InputError, match="`pursuit` is named twice"):
        mavguide.compare(map=MAP, guidance=[Pursuit(), Pursuit()])
    with pytest.raises(mavguide.InputError, match="expected a mode's name or a Python guidance"):
        mavguide.compare(map=MAP, guidance=[3])
