"""The Gymnasium environments (docs/python.md "Gymnasium"): registration, the spaces, the
reward and the ends, seeding (single and vector), auto-reset, rendering, check_env."""

import math

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mavguide
import mavguide.gym as mg

MAP = "examples/single-building.geojson"
SCENARIO = "examples/single-building.toml"
CITY = mavguide.World.from_polygons(
    [
        [(x, y), (x + 20, y), (x + 20, y + 20), (x, y + 20)]
        for x in range(0, 200, 40)
        for y in range(0, 200, 40)
    ]
)
CITY_AREA = (-10, -10, 190, 190)


def fly(env, actions):
    """Steps `env` with `actions`, resetting when an episode ends: the observations, rewards
    and ends."""
    out = []
    for a in actions:
        obs, r, term, trunc, info = env.step(np.array([a], dtype=np.float32))
        out.append((obs, r, term, trunc))
        if term or trunc:
            env.reset()
    return out


def test_make_after_import_gives_the_documented_spaces():
    env = gymnasium.make(mg.ENV_ID, map=MAP)
    obs, info = env.reset(seed=3)
    assert env.observation_space.shape == (49 + 5,)
    assert env.observation_space.dtype == np.float32
    assert env.observation_space.contains(obs)
    # The kinematic aircraft's limit: 2 rad/s.
    assert env.action_space.shape == (1,)
    assert env.action_space.low[0] == -2.0 and env.action_space.high[0] == 2.0
    assert env.spec is not None and env.spec.id == "mavguide/UrbanFlight-v0"


def test_check_env_passes():
    check_env(mg.UrbanFlightEnv(map=MAP).unwrapped, skip_render_check=True)
    check_env(mg.UrbanFlightEnv(map=CITY, area=CITY_AREA, render_mode="rgb_array"))


def test_action_bounds_are_the_aircrafts_limit():
    env = mg.UrbanFlightEnv(map=MAP, vehicle={"model": "kinematic", "max_yaw_rate_rps": 0.5})
    assert env.action_space.high[0] == np.float32(0.5)
    assert env.action_space.low[0] == np.float32(-0.5)
    # A command beyond the limit flies as the limit.
    seqs = []
    for command in (0.5, 3.0):
        env.reset(seed=4)
        seqs.append([env.step(np.array([command], dtype=np.float32))[0] for _ in range(50)])
    assert all(np.array_equal(x, y) for x, y in zip(*seqs))
    env.reset(seed=4)
    turned = [env.step(np.array([0.25], dtype=np.float32))[0] for _ in range(50)]
    assert not np.array_equal(turned[-1], seqs[0][-1])
    six = mg.UrbanFlightEnv(map=MAP, vehicle="mav6dof")
    assert 0.1 < six.action_space.high[0] < 10.0
    assert six.action_space.high[0] != np.float32(2.0)


def test_sensor_rays_set_the_observation_size_and_no_return_is_the_range():
    env = mg.UrbanFlightEnv(map=MAP, sensor={"kind": "scan", "rays": 16, "range_m": 25})
    obs, _ = env.reset(seed=0)
    assert obs.shape == (16 + 5,)
    assert env.observation_space.high[0] == 25.0
    # Far from the building (its nearest wall is 70 m north): nothing within range.
    env = mg.UrbanFlightEnv(
        SCENARIO, starts="scenario", sensor={"kind": "scan", "rays": 16, "range_m": 25}
    )
    obs, _ = env.reset(seed=0)
    assert np.all(obs[:16] == 25.0)


def test_scan_runs_from_left_to_right():
    # In the street east of the block (0..20, 0..20), heading north: its wall 5 m to the left,
    # the next block's 15 m to the right.
    env = mg.UrbanFlightEnv(
        map=CITY,
        starts="scenario",
        start={"position": [25, 10], "heading_deg": 0},
        target={"position": [25, 150]},
    )
    obs, _ = env.reset(seed=0)
    left, right = 6, 42  # 49 rays over 240 degrees, 5 degrees apart: ray 0 at -120
    assert obs[left] == pytest.approx(5.0, abs=1e-4)
    assert obs[right] == pytest.approx(15.0, abs=1e-4)
    assert obs[24] == 30.0  # ahead, along the street: no return, the range


def test_heading_bearing_distance_airspeed():
    env = mg.UrbanFlightEnv(SCENARIO, starts="scenario", target={"position": [100, 0]})
    obs, _ = env.reset(seed=0)
    sin_h, cos_h, bearing, distance, airspeed = obs[-5:]
    assert (sin_h, cos_h) == (0.0, 1.0)  # heading north
    assert bearing == pytest.approx(math.pi / 2)  # the target to the right
    assert distance == pytest.approx(100.0)
    assert airspeed == 10.0
    obs, _, _, _, _ = env.step(np.array([2.0], dtype=np.float32))
    assert obs[-4] > 0.0  # turning right: cos(heading) still positive ...
    assert obs[-5] > 0.0  # ... and sin(heading) now positive
    assert obs[-3] < math.pi / 2


def test_collision_terminates_with_the_penalty():
    env = mg.UrbanFlightEnv(SCENARIO, starts="scenario")
    env.reset(seed=0)
    rewards = []
    while True:
        _, r, term, trunc, info = env.step(np.array([0.0], dtype=np.float32))
        rewards.append(r)
        if term or trunc:
            break
    assert term and not trunc
    assert info["outcome"] == "collided"
    assert 7.0 < info["t_s"] < 8.0  # the building's south wall, about 77 m north
    # Straight at the target: 0.1 m closer each step, less the time cost.
    assert rewards[0] == pytest.approx(0.1 - 0.01, abs=1e-4)
    assert rewards[-1] == pytest.approx(-100.0 + 0.1 - 0.01, abs=1e-3)


def red_pixels(image):
    """The pixels of the collision's red "x" (`mavguide run --plot`'s colour, #d61e1e)."""
    r, g, b = (image[..., k].astype(int) for k in range(3))
    return int(((r > 180) & (g < 80) & (b < 80)).sum())


def test_render_marks_the_collision():
    env = mg.UrbanFlightEnv(SCENARIO, starts="scenario", render_mode="rgb_array")
    env.reset(seed=0)
    fly(env, np.zeros(300))  # not yet at the wall
    assert red_pixels(env.render()) == 0
    while True:
        _, _, term, trunc, info = env.step(np.array([0.0], dtype=np.float32))
        if term or trunc:
            break
    assert info["outcome"] == "collided"
    assert red_pixels(env.render()) > 20


def test_capture_terminates_with_the_bonus():
    env = mg.UrbanFlightEnv(
        SCENARIO, starts="scenario", target={"position": [0, 30]}, reward={"capture": 7.0}
    )
    env.reset(seed=0)
    total, steps = 0.0, 0
    while True:
        _, r, term, trunc, info = env.step(np.array([0.0], dtype=np.float32))
        total += r
        steps += 1
        if term or trunc:
            break
    assert term and not trunc and info["outcome"] == "reached"
    # 29 m of progress (captured 1 m short), the bonus, the time cost of every step.
    assert total == pytest.approx(29.0 + 7.0 - 0.01 * steps, abs=0.05)


def test_time_limit_truncates():
    env = mg.UrbanFlightEnv(
        SCENARIO,
        starts="scenario",
        start={"position": [0, 0], "heading_deg": 180},
        sim={"max_time_s": 0.5},
    )
    env.reset(seed=0)
    rewards = []
    for k in range(1000):
        _, r, term, trunc, info = env.step(np.array([0.0], dtype=np.float32))
        rewards.append(r)
        if term or trunc:
            break
    assert trunc and not term and info["outcome"] == "timeout"
    assert info["t_s"] == pytest.approx(0.5)
    # 50 steps flying away from the target (0.1 m farther each, and the time cost), then the
    # step that finds the time up (no move, the time cost).
    assert len(rewards) == 51
    assert rewards[:50] == pytest.approx([-0.11] * 50, abs=1e-4)
    assert rewards[50] == pytest.approx(-0.01, abs=1e-6)


def actions(n, seed=0):
    return np.random.default_rng(seed).uniform(-2, 2, n).astype(np.float32)


@pytest.mark.parametrize("starts", ["random", "perimeter"])
def test_same_seed_same_episodes_other_seed_others(starts):
    a = actions(1500)

    def run(seed):
        env = mg.UrbanFlightEnv(map=CITY, area=CITY_AREA, starts=starts, spacing=40)
        first, _ = env.reset(seed=seed)
        return [first] + [o for o, *_ in fly(env, a)], [r for _, r, *_ in fly_again(env, a)]

    def fly_again(env, a):
        env.reset(seed=None)
        return fly(env, a)

    obs1, rew1 = run(5)
    obs2, rew2 = run(5)
    obs3, _ = run(6)
    assert all(np.array_equal(x, y) for x, y in zip(obs1, obs2)) and rew1 == rew2
    assert not np.array_equal(obs1[0], obs3[0])


def test_faults_are_seeded_by_the_episode():
    faults = {"wind_mps": [3, 0], "turbulence": "light"}

    def run(seed):
        env = mg.UrbanFlightEnv(SCENARIO, starts="scenario", faults=faults)
        env.reset(seed=seed)
        return np.array([o for o, *_ in fly(env, np.zeros(300))])

    assert np.array_equal(run(1), run(1))
    assert not np.array_equal(run(1), run(2))


def test_vector_env_is_deterministic_per_seed_and_matches_single_envs():
    n = 6
    a = np.random.default_rng(1).uniform(-2, 2, (800, n)).astype(np.float32)

    def run(seed):
        venv = mg.UrbanFlightVectorEnv(n, map=CITY, area=CITY_AREA)
        first, _ = venv.reset(seed=seed)
        steps = [venv.step(a[k]) for k in range(len(a))]
        return first, steps

    first1, steps1 = run(10)
    first2, steps2 = run(10)
    _, steps3 = run(11)
    assert np.array_equal(first1, first2)
    for s1, s2 in zip(steps1, steps2):
        for x, y in zip(s1[:4], s2[:4]):
            assert np.array_equal(x, y)
    assert not np.array_equal(steps1[-1][0], steps3[-1][0])
    # Flight i of reset(seed=s) is the single environment reset with seed s + i, until its
    # first episode ends.
    for i in range(n):
        env = mg.UrbanFlightEnv(map=CITY, area=CITY_AREA)
        obs, _ = env.reset(seed=10 + i)
        assert np.array_equal(obs, first1[i])
        for k in range(len(a)):
            obs, r, term, trunc, _ = env.step(a[k, i : i + 1])
            assert np.array_equal(obs, steps1[k][0][i])
            assert np.float32(r) == steps1[k][1][i]
            assert (term, trunc) == (steps1[k][2][i], steps1[k][3][i])
            if term or trunc:
                break
    # Episodes ended and others began within the sequences compared.
    assert sum(int(s[2].sum() + s[3].sum()) for s in steps1) >= n


def test_vector_env_resets_at_the_next_step():
    venv = mg.UrbanFlightVectorEnv(2, SCENARIO, starts="scenario", sim={"max_time_s": 0.05})
    first, _ = venv.reset(seed=0)
    zeros = np.zeros(2, dtype=np.float32)
    for _ in range(5):
        obs, rew, term, trunc, _ = venv.step(zeros)
        assert not term.any() and not trunc.any()
    obs, rew, term, trunc, _ = venv.step(zeros)
    assert trunc.all() and not term.any()
    # The next step starts the next episode: its action unused, reward 0, no end.
    obs, rew, term, trunc, _ = venv.step(np.full(2, 2.0, dtype=np.float32))
    assert np.array_equal(obs, first) and not rew.any() and not term.any() and not trunc.any()
    assert venv.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP


def test_make_vec_uses_the_vector_env():
    venv = gymnasium.make_vec(mg.ENV_ID, num_envs=4, vectorization_mode="vector_entry_point",
                              map=CITY, area=CITY_AREA)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (4, 54)
    obs, rew, term, trunc, _ = venv.step(venv.action_space.sample())
    assert rew.shape == (4,) and term.dtype == bool


def test_render_rgb_array_is_the_map_picture():
    env = mg.UrbanFlightEnv(SCENARIO, starts="scenario", render_mode="rgb_array")
    env.reset(seed=0)
    before = env.render()
    fly(env, np.zeros(200))
    after = env.render()
    assert before.shape == (400, 400, 3) and before.dtype == np.uint8
    assert before.min() < 100 < before.max()  # the map drawn, not a blank
    assert not np.array_equal(before, after)  # the path flown so far is drawn
    assert mg.UrbanFlightEnv(map=MAP).render() is None


def test_bad_arguments_are_input_errors():
    with pytest.raises(mavguide.InputError, match="starts: unknown `nowhere`"):
        mg.UrbanFlightEnv(map=MAP, starts="nowhere")
    with pytest.raises(mavguide.ScenarioError, match="observes the scan sensor"):
        mg.UrbanFlightEnv(map=MAP, sensor="rays")
    with pytest.raises(mavguide.InputError, match="num_envs"):
        mg.UrbanFlightVectorEnv(0, map=MAP)
    with pytest.raises(mavguide.InputError, match="num_envs must be 1 to 65536"):
        mg.UrbanFlightVectorEnv(65537, map=MAP)
    env = mg.UrbanFlightVectorEnv(2, map=MAP)
    env.reset(seed=0)
    with pytest.raises(mavguide.InputError, match="not a yaw rate"):
        env.step(np.array([0.0, np.nan], dtype=np.float32))
