"""The Gymnasium environments: API compliance (check_env), seeding and
determinism, errors for bad input, and that the level handed over is in
control."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import toponav
from _policies import PRIMITIVES, first_allowed, steer


@pytest.mark.parametrize(
    "env_id",
    ["TopoNav/Open-v0", "TopoNav/FeaturesHigh-v0", "TopoNav/Terrain-v0", "TopoNav/TurtleBot3World-v0"],
)
def test_check_env(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_check_env_high_level_on_a_map():
    env = gym.make("TopoNav/Map-v0", map_yaml=toponav.TURTLEBOT3_WORLD, level="high")
    check_env(env.unwrapped, skip_render_check=True)


def rollout(env, seed, policy=first_allowed, max_steps=10_000, options=None):
    obs, info = env.reset(seed=seed, options=options)
    trace = [obs]
    total = 0.0
    for _ in range(max_steps):
        obs, r, term, trunc, info = env.step(policy(obs, info))
        trace.append(obs)
        total += r
        if term or trunc:
            return trace, total, info, term
    raise AssertionError("episode did not end")


def flat(o):
    return np.concatenate([o[k] for k in sorted(o)]) if isinstance(o, dict) else o


def test_same_seed_same_episode_different_seed_different_episode():
    env = toponav.LowLevelEnv(scenario="open")
    a, ra, ia, _ = rollout(env, 5)
    b, rb, ib, _ = rollout(env, 5)
    c, rc, _, _ = rollout(env, 6)
    assert len(a) == len(b) and ra == rb
    assert all(np.array_equal(flat(x), flat(y)) for x, y in zip(a, b))
    assert (len(a), ra) != (len(c), rc)


def test_reset_without_seed_continues_the_stream():
    env = toponav.LowLevelEnv(scenario="open")
    env.reset(seed=1)
    e1 = env.episode
    env.reset()
    e2 = env.episode
    env.reset(seed=1)
    assert env.episode == e1 and e2 != e1


def test_options_fix_the_episode_and_splits_are_disjoint():
    env = toponav.LowLevelEnv(scenario="features", split="validation")
    _, info = env.reset(seed=0)
    assert 1_000_000 <= info["episode"]["world_seed"] < 2_000_000
    _, info = env.reset(options={"world_seed": 2_000_003, "pair": 4, "episode_seed": 2_000_003_004})
    assert info["episode"] == {"world_seed": 2_000_003, "pair": 4, "episode_seed": 2_000_003_004}
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"wrold_seed": 1})


def test_a_policy_that_steers_to_the_subgoal_reaches_goals():
    """The low level is in control: steering toward the subgoal (the
    observation's bearing) reaches the goal in open worlds, turning in
    place never does."""
    env = toponav.LowLevelEnv(scenario="open")
    assert np.allclose(env.describe()["primitives"], PRIMITIVES)
    successes = 0
    for seed in range(3):
        _, _, info, _ = rollout(env, seed, policy=steer)
        successes += bool(info["success"])
    assert successes >= 2, successes
    _, _, info, term = rollout(env, 0, policy=lambda obs, info: 5)
    assert not info["success"] and not term


def test_high_level_rewards_and_candidates():
    env = toponav.HighLevelEnv(scenario="open")
    obs, info = env.reset(seed=3)
    assert obs.shape == env.observation_space.shape
    assert info["action_mask"][0], "slot 0 is the goal"
    n = info["action_mask"].sum()
    assert (info["candidates"][:n, 2] >= 0).all() and (info["candidates"][n:, 2] == -1).all()
    assert info["candidates"][0, 2] == 0
    done, steps, returns = False, 0, 0.0
    while not done:
        obs, r, term, trunc, info = env.step(0)
        returns += r
        steps += 1
        done = term or trunc
        assert info["option_decisions"] >= 1 or done
    assert steps >= 1 and np.isfinite(returns)
    ext = toponav.HighLevelEnv(scenario="open", reward="extrinsic")
    _, total, info, term = rollout(ext, 3, policy=lambda obs, info: 0)
    assert total == (1.0 if info["success"] else 0.0)


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValueError, match="scenario `forest`"):
        toponav.LowLevelEnv(scenario="forest")
    with pytest.raises(ValueError, match="no such map file"):
        toponav.LowLevelEnv(scenario=None, map_yaml="/nonexistent/map.yaml")
    with pytest.raises(ValueError, match="no meta-controller"):
        toponav.HighLevelEnv(method="toponav-no-hierarchy")
    with pytest.raises(ValueError, match="not a learned method"):
        toponav.LowLevelEnv(method="dwa")
    with pytest.raises(ValueError, match="split"):
        toponav.LowLevelEnv(split="test")
    with pytest.raises(ValueError, match="start and goal go together"):
        toponav.LowLevelEnv(scenario=None, map_yaml=toponav.TURTLEBOT3_WORLD, start=(0, 0, 0))
    env = toponav.LowLevelEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="outside Discrete"):
        env.step(7)
    with pytest.raises(RuntimeError, match="pair 12"):
        env.reset(options={"world_seed": 5, "pair": 12, "episode_seed": 1})


def test_map_with_a_fixed_start_and_goal():
    env = toponav.LowLevelEnv(
        scenario=None, map_yaml=toponav.TURTLEBOT3_WORLD, start=(-2.0, -0.5, 0.0), goal=(2.0, 0.5)
    )
    obs, info = env.reset(seed=0)
    assert info["episode"]["pair"] == 0
    assert np.allclose(info["pose"][:2], [0.0, 0.0], atol=1e-6), "odom frame starts at the start pose"


@pytest.mark.parametrize("level", ["low", "high"])
def test_rgb_array_render(level):
    env = gym.make("TopoNav/Open-v0", level=level, render_mode="rgb_array", render_px=200)
    check_env(env.unwrapped)
    obs, info = env.reset(seed=2)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert max(first.shape[:2]) == 200 and "frame" not in info
    for _ in range(5):
        obs, r, te, tr, info = env.step(first_allowed(obs, info))
        if te or tr:
            break
    later = env.render()
    assert later.shape == first.shape and not np.array_equal(later, first), "the path grew"
    assert toponav.LowLevelEnv().render() is None
    with pytest.raises(ValueError, match="render_mode"):
        toponav.LowLevelEnv(render_mode="human")
